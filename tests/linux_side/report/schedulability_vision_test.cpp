// reflex-report --schedulability on a real run: reflex-vision on the shipped config for a few
// seconds with --trace, then the report against config/robot.yaml. Asserted: the structure (every
// process of the table analysed, CPUs, the plot), not that every measured response lies below its
// bound — a loaded VM stalls for tens of ms. The margins are printed for the record. A table made
// unschedulable (a WCET margin of 100) exits 3 with the verdict said.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "tests/integration/vision_run.hpp"

namespace {

/// Run a command, its stdout; `rc` its exit status.
std::string run(const std::string& cmd, int& rc) {
  std::FILE* p = ::popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  while (p && std::fgets(buf, sizeof buf, p)) out += buf;
  const int st = p ? ::pclose(p) : -1;
  rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return out;
}

}  // namespace

TEST(SchedulabilityVision, DefaultConfigRunIsAnalysed) {
  reflex::testing::VisionRun v("sched", "");
  v.start({"--duration", "4"});
  const int vrc = v.wait();
  ASSERT_TRUE(vrc == 0 || vrc == 3 || vrc == 4) << "reflex-vision exit " << vrc << "\n" << v.text("stderr.txt");
  const std::string cfg = std::string(REFLEX_SOURCE_DIR) + "/config/robot.yaml";
  const std::string plots = v.dir + "/plots";
  int rc = 0;
  const auto out = run(std::string("cd ") + REFLEX_SOURCE_DIR + " && " + REFLEX_REPORT_BIN + " --schedulability '" + v.trace +
                           "' --config '" + cfg + "' --json --plots '" + plots + "'",
                       rc);
  EXPECT_TRUE(rc == 0 || rc == 3) << out;
  nlohmann::json j;
  ASSERT_NO_THROW(j = nlohmann::json::parse(out)) << out;
  ASSERT_EQ(j["processes"].size(), 10u);
  EXPECT_FALSE(j["cpus"].empty());
  EXPECT_EQ(j["schedulable"].get<bool>(), rc == 0);
  int modelled = 0;
  for (const auto& p : j["processes"]) {
    if (!p["modelled"].get<bool>()) continue;
    ++modelled;
    EXPECT_GT(p["execution"]["n"].get<int>(), 0) << p.dump();
    EXPECT_GE(p["wcet_ms"].get<double>(), p["execution"]["max_ms"].get<double>());
    const double bound = p["bound_ms"].is_null() ? -1 : p["bound_ms"].get<double>();
    std::printf("%-9s cpu %d  measured max %8.3f ms  predicted bound %8.3f ms  margin %+8.3f ms  over %d\n",
                p["name"].get<std::string>().c_str(), p["cpu"].get<int>(), p["measured_max_ms"].get<double>(), bound,
                bound - p["measured_max_ms"].get<double>(), p["measured_over_bound"].get<int>());
  }
  EXPECT_GE(modelled, 2) << "at least the hard tasks ran";
  ASSERT_TRUE(j.contains("plots")) << out;
  EXPECT_TRUE(std::filesystem::exists(j["plots"][0].get<std::string>()));
  // the same trace with every cost multiplied by 100: unschedulable, exit 3, said in the table
  const auto text = run(std::string("cd ") + REFLEX_SOURCE_DIR + " && " + REFLEX_REPORT_BIN + " --schedulability '" + v.trace +
                            "' --config '" + cfg + "' --margin 100",
                        rc);
  EXPECT_EQ(rc, 3) << text;
  EXPECT_NE(text.find("NOT SCHEDULABLE"), std::string::npos) << text;
}
