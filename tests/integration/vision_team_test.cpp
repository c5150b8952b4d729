// A robot config that names a team: the supervisor also runs reflex-bridge for the robot, so a
// team-mate (here reflex-monitor, subscribed to the same team on loopback) sees the robot alive
// and receives its shared vision items while the pipeline runs; at exit the bridge is stopped too.
#include <array>
#include <cstdio>

#include "linux_side/pipeline/config.hpp"
#include "linux_side/pipeline/runtime.hpp"
#include "tests/integration/vision_run.hpp"

using namespace reflex;
using reflex::testing::VisionRun;

namespace {

std::string run_capture(const std::string& cmd) {
  std::string out;
  if (FILE* p = ::popen(cmd.c_str(), "r")) {
    std::array<char, 4096> buf{};
    std::size_t n;
    while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
    ::pclose(p);
  }
  return out;
}

}  // namespace

TEST(VisionTeam, SupervisorRunsTheBridgeAndTeamMatesSeeTheRobot) {
  const std::string team = "it-team-" + std::to_string(::getpid());
  VisionRun run("team", "team: {name: " + team + ", profile: " REFLEX_SOURCE_DIR "/config/dds/loopback.xml}\n");
  auto cfg = pipeline::load_config(run.config);
  ASSERT_TRUE(cfg.has_value()) << cfg.error().message;
  ASSERT_TRUE(cfg->team.enabled);
  run.start({"--duration", "8"});
  // Wait until the pipeline is live (frames flowing), then listen as a team-mate would.
  bool live = false;
  for (int i = 0; i < 1000 && !live; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    auto shm = pipeline::PipelineShm::open(*cfg);
    live = shm && shm->camera(0).frames.load() >= 20;
  }
  ASSERT_TRUE(live) << run.text("stderr.txt");
  const std::string cmd = std::string(REFLEX_MONITOR_BIN) + " --once --json --wait-ms 2500 --team " + team +
                          " --profile " REFLEX_SOURCE_DIR "/config/dds/loopback.xml --rtdb-conf " REFLEX_SOURCE_DIR
                          "/config/rtdb.conf 2>&1";
  const std::string out = run_capture(cmd);
  nlohmann::json snap;
  ASSERT_NO_THROW(snap = nlohmann::json::parse(out.substr(out.find('{')))) << out;
  const nlohmann::json* robot = nullptr;
  for (const auto& a : snap["agents"])
    if (a["name"] == cfg->agent) robot = &a;
  ASSERT_NE(robot, nullptr) << out;
  EXPECT_TRUE((*robot)["alive"].get<bool>()) << out;
  int seen_items = 0;
  for (const auto& it : (*robot)["items"]) seen_items += it["seen"].get<bool>() ? 1 : 0;
  EXPECT_GT(seen_items, 0) << "the robot's shared vision items reached the team: " << out;

  const int rc = run.wait();
  EXPECT_TRUE(reflex::testing::clean_or_late(rc, run.summary())) << rc << "\n" << run.text("stderr.txt");
  // The bridge was the supervisor's child: it is gone with it (no reflex-bridge of this team left).
  // ("reflex-bridg[e]": the pattern does not match the shell that runs pgrep)
  const std::string left = run_capture("pgrep -f 'reflex-bridg[e] .*--team " + team + "' || true");
  EXPECT_TRUE(left.empty()) << left;
}

TEST(VisionTeam, BadTeamSectionStopsBeforeAnythingStarts) {
  VisionRun run("team-bad", "team: {name: x, period_ms: -5}\n");
  run.start({"--duration", "5"});
  EXPECT_NE(run.wait(), 0);
  EXPECT_NE(run.text("stderr.txt").find("period_ms"), std::string::npos) << run.text("stderr.txt");
}
