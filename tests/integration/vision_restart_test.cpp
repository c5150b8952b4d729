// A soft tracker killed with SIGKILL mid-run: the supervisor restarts it, reclaims the frame
// attachment its dead predecessor held, and the hard tasks do not notice (every frame scanned).
#include <csignal>

#include "linux_side/pipeline/config.hpp"
#include "linux_side/pipeline/runtime.hpp"
#include "tests/integration/vision_run.hpp"

using namespace reflex;
using reflex::testing::VisionRun;

TEST(VisionRestart, KilledTrackerIsRestartedAndItsFrameReclaimed) {
  VisionRun run("restart", "policy:\n  restart_backoff_ms: 100\n");
  auto cfg = pipeline::load_config(run.config);
  ASSERT_TRUE(cfg.has_value()) << cfg.error().message;
  run.start({"--duration", "8"});
  // Find Ball_Fr's pid in the running instance's control region.
  pid_t victim = 0;
  const int bi = cfg->process_index("Ball_Fr");
  for (int i = 0; i < 1000 && victim == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    auto shm = pipeline::PipelineShm::open(*cfg);
    if (!shm) continue;
    if (shm->camera(0).frames.load() < 40) continue;  // let it run ~2 s first
    victim = shm->process(static_cast<std::size_t>(bi)).pid.load();
  }
  ASSERT_GT(victim, 0) << run.text("stderr.txt");
  ASSERT_EQ(::kill(victim, SIGKILL), 0);
  const int rc = run.wait();

  const auto s = run.summary();
  EXPECT_TRUE(reflex::testing::clean_or_late(rc, s)) << rc << "\n" << run.text("stderr.txt");
  const auto* ball = VisionRun::process(s, "Ball_Fr");
  ASSERT_NE(ball, nullptr);
  EXPECT_EQ((*ball)["restarts"], 1);
  const double frames = s["cameras"][0]["frames"].get<double>();
  // It went on tracking after the restart (most of the run's frames, not just the first 2 s).
  EXPECT_GT((*ball)["activations"].get<double>(), 0.6 * frames);
  // Its reader entry (and any attachment) was reclaimed from the front camera's pool.
  EXPECT_GE(s["cameras"][0]["readers_reclaimed"].get<int>(), 1) << run.text("stderr.txt");
  EXPECT_EQ(s["cameras"][0]["acquire_failures"], 0);
  EXPECT_EQ(s["cameras"][0]["readers_attached_at_exit"], 0);
  // Hard tasks unaffected: every frame of their camera scanned.
  for (const char* hard : {"Avoid_Fr", "Avoid_Om"}) {
    const auto* h = VisionRun::process(s, hard);
    ASSERT_NE(h, nullptr);
    const double own = VisionRun::frames(s, std::string(hard) == "Avoid_Fr" ? "front" : "omni");
    EXPECT_GE((*h)["activations"].get<double>(), own - reflex::testing::stall_allowance(own)) << hard;
    EXPECT_LE((*h)["skipped_frames"].get<double>(), reflex::testing::stall_allowance(frames)) << hard;
    EXPECT_EQ((*h)["restarts"], 0);
  }
}
