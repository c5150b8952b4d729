// reflex-rtdb as a user runs it: check (table and --json), errors with file:line and exit 1,
// generate (header + table the runtime loads), --probe for a foreign datatype, dump of a live region.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "linux_side/rtdb/include/reflex_items.h"
#include "linux_side/rtdb/rtdb.hpp"

namespace fs = std::filesystem;
namespace rtdb = reflex::rtdb;

namespace {

struct ToolRun {
  int status = -1;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

class RtdbTool : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("reflex-rtdb-tool-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  ToolRun run(const std::string& args, const std::string& env = "") {
    const auto out = dir_ / "out.txt", err = dir_ / "err.txt";
    const std::string cmd = env + " '" REFLEX_RTDB_TOOL "' " + args + " > '" + out.string() + "' 2> '" + err.string() + "'";
    const int st = std::system(cmd.c_str());
    return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, slurp(out), slurp(err)};
  }
  fs::path write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }
  fs::path dir_;
};

constexpr const char* kConf = REFLEX_SOURCE_DIR "/config/rtdb.conf";

}  // namespace

TEST_F(RtdbTool, CheckPrintsAgentsItemsAndAssignments) {
  auto r = run(std::string("check ") + kConf);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("6 agents, 16 items"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("BALL_FR"), std::string::npos);
  EXPECT_NE(r.out.find("ReflexVisionHealth"), std::string::npos);
  EXPECT_NE(r.out.find("local:  GOAL_LINES"), std::string::npos) << r.out;
}

TEST_F(RtdbTool, CheckJson) {
  auto r = run(std::string("check --json ") + kConf);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["agents"].size(), 6u);
  EXPECT_EQ(j["agents"][1]["name"], "robot1");
  EXPECT_EQ(j["agents"][1]["schema"], "Robot");
  bool found = false;
  for (const auto& it : j["items"])
    if (it["name"] == "BALL_FR") {
      found = true;
      EXPECT_EQ(it["size"], sizeof(ReflexBall));
      EXPECT_EQ(it["datatype"], "ReflexBall");
      EXPECT_EQ(it["headerfile"], "reflex_items.h");
      EXPECT_EQ(it["period_ms"], 50);
    }
  EXPECT_TRUE(found);
}

TEST_F(RtdbTool, CheckFailsWithFileLineAndToken) {
  const auto bad = write("bad.conf", "AGENTS = a;\nITEM BALL { datatype = int; colour = red; }\n");
  auto r = run("check " + bad.string());
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err, "reflex-rtdb: " + bad.string() +
                       ":2: ITEM BALL: unknown key 'colour' (expected datatype, headerfile or period)\n");
  EXPECT_TRUE(r.out.empty());
}

TEST_F(RtdbTool, GenerateWritesHeaderAndTableTheRuntimeLoads) {
  const auto h = dir_ / "rtdb_items.h", t = dir_ / "rtdb.ini";
  auto r = run(std::string("generate ") + kConf + " --header " + h.string() + " --table " + t.string());
  ASSERT_EQ(r.status, 0) << r.err;
  auto conf = rtdb::load_config(kConf, rtdb::TypeRegistry::builtin());
  ASSERT_TRUE(conf);
  const std::string header = slurp(h);
  EXPECT_NE(header.find("#define BALL_FR " + std::to_string(conf->item_index("BALL_FR")) + "\n"), std::string::npos)
      << header;
  auto table = rtdb::load_config(t.string(), rtdb::TypeRegistry());  // no registry needed
  ASSERT_TRUE(table) << table.error().message;
  ASSERT_EQ(table->items.size(), conf->items.size());
  for (std::size_t i = 0; i < conf->items.size(); ++i) {
    EXPECT_EQ(table->items[i].name, conf->items[i].name);
    EXPECT_EQ(table->items[i].size, conf->items[i].size);
  }
  // A process on the table and a process on the rtdb.conf share one region.
  const std::string region = "reflex.rtdb.test.tool." + std::to_string(::getpid());
  rtdb::OpenOptions o;
  o.agent = "robot1";
  o.region_name = region;
  auto a = rtdb::Rtdb::open(std::move(*conf), o);
  ASSERT_TRUE(a) << a.error().message;
  auto b = rtdb::Rtdb::open(std::move(*table), o);
  ASSERT_TRUE(b) << b.error().message;
  EXPECT_FALSE(b->created());
  (void)rtdb::Rtdb::remove(region);
}

TEST_F(RtdbTool, GenerateProbeSizesForeignDatatypes) {
  write("world.h", "typedef struct WorldState { double pose[3]; int team; char tag[12]; } WorldState;\n");
  const auto conf = write("foreign.conf",
                          "AGENTS = a;\nITEM WS { datatype = WorldState; headerfile = world.h; period = 100; }\n"
                          "ITEM N { datatype = int; }\nSCHEMA S { shared = WS; local = N; }\n"
                          "ASSIGNMENT { schema = S; agents = a; }\n");
  auto no = run("check " + conf.string());
  EXPECT_EQ(no.status, 1);
  EXPECT_NE(no.err.find(":2: ITEM WS: unknown datatype 'WorldState'"), std::string::npos) << no.err;
  const auto t = dir_ / "foreign.ini";
  auto r = run("generate --probe " + conf.string() + " --table " + t.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string table = slurp(t);
  EXPECT_NE(table.find("0 40 100 s  # WS WorldState\n"), std::string::npos) << table;
  EXPECT_NE(table.find("1 " + std::to_string(sizeof(int)) + " 0 l  # N int\n"), std::string::npos) << table;
}

TEST_F(RtdbTool, DumpShowsLiveItems) {
  const std::string region = "reflex.rtdb.test.dump." + std::to_string(::getpid());
  rtdb::OpenOptions o;
  o.config_path = kConf;
  o.agent = "robot3";
  o.region_name = region;
  auto db = rtdb::Rtdb::open(o);
  ASSERT_TRUE(db) << db.error().message;
  ReflexBall ball{};
  ASSERT_TRUE(db->put(db->item_id("BALL_OM"), ball));
  ASSERT_TRUE(db->put(db->item_id("BALL_OM"), ball));
  auto r = run("dump --json", std::string("REFLEX_RTDB_CONF='") + kConf + "' AGENT=robot3 REFLEX_RTDB_NAME=" + region);
  (void)rtdb::Rtdb::remove(region);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["self"], 3);
  bool seen = false;
  for (const auto& it : j["agents"][3]["items"])
    if (it["name"] == "BALL_OM") {
      seen = true;
      EXPECT_EQ(it["version"], 2);
      EXPECT_GE(it["age_ms"].get<double>(), 0.0);
    } else if (it["name"] == "BALL_FR") {
      EXPECT_EQ(it["error"], "no data yet");
    }
  EXPECT_TRUE(seen) << r.out;
  auto none = run("dump", "REFLEX_RTDB_CONF='" + std::string(kConf) + "' AGENT=robot3 REFLEX_RTDB_NAME=" + region);
  EXPECT_EQ(none.status, 1);  // gone: dump never creates a region
  EXPECT_NE(none.err.find("does not exist"), std::string::npos) << none.err;
}
