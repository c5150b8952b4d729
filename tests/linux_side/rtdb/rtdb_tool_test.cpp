// reflex-rtdb as a user runs it: check (table and --json; headerfile datatypes are "from headerfile",
// exit 0), errors with file:line and exit 1 (never an abort, whatever the bytes), generate
// (rtdb_user.h and rtdb.ini as xrtdb writes them, loaded by the runtime), --probe of C and C++
// headers (only assigned items, user -I first, first compiler error only, absurd sizes refused),
// dump of a live region, clean of a crashed run's region.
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

TEST_F(RtdbTool, CheckAcceptsHeaderfileDatatypesAndSaysWhereTheirSizeComesFrom) {
  const auto conf = write("cambada.conf",
                          "AGENTS = BASE_STATION, CAMBADA_1, CAMBADA_2;\n"
                          "ITEM ROBOT_WS { datatype = Robot; headerfile = Robot.h; }\n"
                          "ITEM CMD_SYNCIMU { datatype = int; headerfile = stdio.h; }\n"
                          "ITEM REMOTE_CMD { datatype = RemoteCMD; headerfile = rtdb_remoteControl.h; }\n"
                          "SCHEMA BaseStation { }\nSCHEMA Player { shared = ROBOT_WS; local = CMD_SYNCIMU; }\n"
                          "ASSIGNMENT { schema = BaseStation; agents = BASE_STATION; }\n"
                          "ASSIGNMENT { schema = Player; agents = CAMBADA_1, CAMBADA_2; }\n");
  auto r = run("check " + conf.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("ROBOT_WS           Robot              Robot.h                  1    header"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("from its headerfile at build time"), std::string::npos) << r.out;
  std::istringstream lines(r.out);
  for (std::string l; std::getline(lines, l);) EXPECT_LE(l.size(), 80u) << l;
  auto j = run("check --json " + conf.string());
  ASSERT_EQ(j.status, 0) << j.err;
  const auto js = nlohmann::json::parse(j.out);
  EXPECT_TRUE(js["items"][0]["size"].is_null());
  EXPECT_EQ(js["items"][0]["size_from"], "headerfile");
  EXPECT_EQ(js["items"][1]["size"], sizeof(int));
  EXPECT_EQ(js["items"][2]["assigned"], false);
}

TEST_F(RtdbTool, BadBytesAndBadNamesAreErrorsNeverAborts) {
  const auto bytes = write("bytes.conf", "AGENTS = \"r\xff\xfe\";\n");
  auto r = run("check --json " + bytes.string());
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err, "reflex-rtdb: " + bytes.string() + ":1: not UTF-8 text (byte \\xff)\n");
  const auto names = write("names.conf", "AGENTS = BASE, robot-1;\n");
  r = run("check --json " + names.string());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find(":1: agent 'robot-1' is not a C identifier"), std::string::npos) << r.err;
  const auto big = write("big.ini", "# 0 a\n0 5000000000 1 s\n");
  r = run("check " + big.string());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("big.ini:2: item 0: size 5000000000 is more than"), std::string::npos) << r.err;
  // A file name that is not UTF-8 still gives valid JSON.
  const auto odd = write("odd\xff.conf", "AGENTS = a;\nSCHEMA S { }\nASSIGNMENT { schema = S; agents = a; }\n");
  r = run("check --json '" + odd.string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(nlohmann::json::accept(r.out)) << r.out;
}

TEST_F(RtdbTool, GenerateWritesWhatXrtdbWritesAndTheRuntimeLoadsIt) {
  const auto h = dir_ / "rtdb_user.h", t = dir_ / "rtdb.ini";
  auto r = run(std::string("generate ") + kConf + " --header " + h.string() + " --table " + t.string());
  ASSERT_EQ(r.status, 0) << r.err;
  auto conf = rtdb::load_config(kConf, rtdb::TypeRegistry::builtin());
  ASSERT_TRUE(conf);
  const std::string header = slurp(h);
  EXPECT_NE(header.find("#define BALL_FR\t" + std::to_string(conf->item_index("BALL_FR")) + "\n"), std::string::npos) << header;
  EXPECT_NE(header.find("#define BASE_STATION\t0\n#define robot1\t1\n"), std::string::npos) << header;
  EXPECT_NE(header.find("#define N_AGENTS\t6\n"), std::string::npos) << header;
  const std::string ini = slurp(t);
  EXPECT_NE(ini.find("# 1    robot1\n"), std::string::npos) << ini;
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

TEST_F(RtdbTool, ProbeSizesCHeadersAndOnlyAssignedItems) {
  write("world.h", "typedef struct WorldState { double pose[3]; int team; char tag[12]; } WorldState;\n");
  const auto conf = write("foreign.conf",
                          "AGENTS = a;\nITEM WS { datatype = WorldState; headerfile = world.h; period = 100; }\n"
                          "ITEM N { datatype = int; }\nITEM GONE { datatype = Gone; headerfile = does_not_exist.h; }\n"
                          "SCHEMA S { shared = WS; local = N; }\nASSIGNMENT { schema = S; agents = a; }\n");
  const auto t = dir_ / "foreign.ini";
  auto no = run("generate " + conf.string() + " --table " + t.string());
  EXPECT_EQ(no.status, 1);
  EXPECT_NE(no.err.find(":2: ITEM WS: the size of datatype 'WorldState' comes from its headerfile world.h"), std::string::npos) << no.err;
  auto r = run("generate --probe " + conf.string() + " --table " + t.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("as C ("), std::string::npos) << r.out;
  const std::string table = slurp(t);
  EXPECT_NE(table.find("\n0    40       100  s\n"), std::string::npos) << table;
  EXPECT_NE(table.find("\n1    " + std::to_string(sizeof(int)) + "        1   l\n"), std::string::npos) << table;
}

TEST_F(RtdbTool, ProbeCompilesCxxHeadersAsCxxWithTheUsersIncludesFirst) {
  // CAMBADA's style: a class in a namespace, in a header that includes another one.
  fs::create_directories(dir_ / "user");
  fs::create_directories(dir_ / "conf");
  std::ofstream(dir_ / "user/Vec.h") << "#ifndef VEC_H\n#define VEC_H\nnamespace geom { struct Vec { double x, y; }; }\n#endif\n";
  std::ofstream(dir_ / "user/Robot.h") << "#include \"Vec.h\"\nnamespace cambada {\nclass Robot {\npublic:\n  Robot();\n"
                                          "  int number;\n  bool running;\n  geom::Vec pos, vel;\n};\n}\n";
  // A header of the same name as one of reflex's: the user's comes first.
  std::ofstream(dir_ / "user/reflex_items.h") << "typedef struct { char b[3]; } Mine;\n";
  std::ofstream(dir_ / "conf/rtdb.conf") << "AGENTS = BASE_STATION, CAMBADA_1;\n"
                                             "ITEM ROBOT_WS { datatype = Robot; headerfile = Robot.h; }\n"
                                             "ITEM MINE { datatype = Mine; headerfile = reflex_items.h; }\n"
                                             "SCHEMA B { }\nSCHEMA P { shared = ROBOT_WS; local = MINE; }\n"
                                             "ASSIGNMENT { schema = B; agents = BASE_STATION; }\n"
                                             "ASSIGNMENT { schema = P; agents = CAMBADA_1; }\n";
  const auto t = dir_ / "conf/rtdb.ini";
  auto r = run("generate --probe " + (dir_ / "conf/rtdb.conf").string() + " -I " + (dir_ / "user").string() + " --table " +
               t.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("as C++ ("), std::string::npos) << r.out;
  const std::string table = slurp(t);
  EXPECT_NE(table.find("\n0    40       1   s\n"), std::string::npos) << table;  // int + bool + 2 Vec
  EXPECT_NE(table.find("\n1    3        1   l\n"), std::string::npos) << table;
}

TEST_F(RtdbTool, ProbePrintsOnlyTheFirstCompilerErrorAndRefusesAbsurdSizes) {
  write("broken.h", "struct Broken { int a; undefined_t b; undefined_t c; undefined_t d; };\n");
  const auto conf = write("broken.conf", "AGENTS = a;\nITEM B { datatype = struct Broken; headerfile = broken.h; }\n"
                                         "SCHEMA S { shared = B; }\nASSIGNMENT { schema = S; agents = a; }\n");
  auto r = run("generate --probe " + conf.string() + " --table " + (dir_ / "x.ini").string());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("cannot size struct Broken with the"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("broken.h:1:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("error"), std::string::npos) << r.err;
  EXPECT_LE(std::count(r.err.begin(), r.err.end(), '\n'), 3) << r.err;  // message, first error, "N more lines"
  EXPECT_NE(r.err.find("--verbose shows them"), std::string::npos) << r.err;
  write("huge.h", "typedef struct { char b[1 << 30]; } Huge;\n");
  const auto huge = write("huge.conf", "AGENTS = a;\nITEM H { datatype = Huge; headerfile = huge.h; }\n"
                                       "SCHEMA S { shared = H; }\nASSIGNMENT { schema = S; agents = a; }\n");
  r = run("generate --probe " + huge.string() + " --table " + (dir_ / "h.ini").string());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("huge.conf:2: ITEM H (Huge): size 1073741824 is more than the 16777216 bytes"), std::string::npos) << r.err;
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

TEST_F(RtdbTool, CleanRemovesTheRegionOfACrashedRunAndKeepsOnesInUse) {
  const std::string dead = "reflex.rtdb.test.clean-dead." + std::to_string(::getpid());
  const std::string live = "reflex.rtdb.test.clean-live." + std::to_string(::getpid());
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {  // a run that crashes with its RTDB open
    rtdb::OpenOptions o;
    o.config_path = kConf;
    o.agent = "robot1";
    o.region_name = dead;
    auto db = rtdb::Rtdb::open(o);
    ReflexBall b{};
    if (db) (void)db->put(db->item_id("BALL_OM"), b);
    ::_exit(db ? 0 : 1);  // no destructor runs: as after a crash
  }
  int st = 0;
  ASSERT_EQ(::waitpid(child, &st, 0), child);
  ASSERT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0);
  rtdb::OpenOptions o;
  o.config_path = kConf;
  o.agent = "robot1";
  o.region_name = live;
  auto db = rtdb::Rtdb::open(o);
  ASSERT_TRUE(db) << db.error().message;
  EXPECT_TRUE(rtdb::Rtdb::usage(dead).stale());
  EXPECT_FALSE(rtdb::Rtdb::usage(live).stale());
  auto dry = run("clean --dry-run " + dead + " " + live);
  EXPECT_EQ(dry.status, 1);  // the live one cannot be removed
  EXPECT_NE(dry.out.find(dead), std::string::npos);
  EXPECT_NE(dry.out.find("left by a crashed run: would remove"), std::string::npos) << dry.out;
  EXPECT_NE(dry.out.find("in use by pid " + std::to_string(::getpid()) + ": kept"), std::string::npos) << dry.out;
  auto dump = run("dump", "REFLEX_RTDB_CONF='" + std::string(kConf) + "' AGENT=robot1 REFLEX_RTDB_NAME=" + dead);
  EXPECT_EQ(dump.status, 0) << dump.err;
  EXPECT_NE(dump.out.find("creator pid " + std::to_string(child) + " is gone"), std::string::npos) << dump.out;
  auto r = run("clean --json " + dead);
  EXPECT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("removed (left by a crashed run)"), std::string::npos) << r.out;
  EXPECT_FALSE(rtdb::Rtdb::usage(dead).exists);
  EXPECT_TRUE(rtdb::Rtdb::usage(live).exists);
  (void)rtdb::Rtdb::remove(live);
}
