// SIGINT stops reflex-vision cleanly even when it was started with SIGINT ignored (a background
// job of a non-interactive shell inherits SIGINT as SIG_IGN, and an ignored signal is discarded
// even while blocked for a signalfd): exit status 0, every shm region of the instance removed.
#include <csignal>
#include <fstream>

#include "linux_side/pipeline/config.hpp"
#include "linux_side/pipeline/runtime.hpp"
#include "tests/integration/vision_run.hpp"

using namespace reflex;
using reflex::testing::VisionRun;

namespace {

/// SigBlk / SigCgt of a process, from /proc/<pid>/status (0 if unreadable).
std::uint64_t sig_field(pid_t pid, const std::string& field) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind(field + ":", 0) == 0) return std::stoull(line.substr(field.size() + 1), nullptr, 16);
  return 0;
}

bool shm_exists(const std::string& name) { return shm::Region::inspect(name).exists; }

}  // namespace

TEST(VisionSignals, SigintStopsASupervisorStartedWithSigintIgnored) {
  VisionRun run("sigint", "");
  auto cfg = pipeline::load_config(run.config);
  ASSERT_TRUE(cfg.has_value()) << cfg.error().message;
  const auto names = pipeline::shm_names(*cfg);
  run.start({"--duration", "60"}, /*ignore_sigint=*/true);
  const pid_t pid = run.pid;
  // Wait (condition, bounded) until the supervisor is in its loop: SIGINT caught and blocked,
  // and the cameras publishing.
  const std::uint64_t sigint_bit = std::uint64_t{1} << (SIGINT - 1);
  bool running = false;
  for (int i = 0; i < 1500 && !running; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if ((sig_field(pid, "SigCgt") & sigint_bit) == 0 || (sig_field(pid, "SigBlk") & sigint_bit) == 0) continue;
    auto shm = pipeline::PipelineShm::open(*cfg);
    running = shm && shm->camera(0).frames.load() >= 5;
  }
  ASSERT_TRUE(running) << run.text("stderr.txt");
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  // It must stop by itself well before its 60 s --duration (bounded wait, then fail).
  int st = 0;
  pid_t r = 0;
  for (int i = 0; i < 1000 && r == 0; ++i) {
    r = ::waitpid(pid, &st, WNOHANG);
    if (r == 0) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_EQ(r, pid) << "reflex-vision ignored SIGINT\n" << run.text("stderr.txt");
  run.pid = 0;
  ASSERT_TRUE(WIFEXITED(st)) << "status " << st;
  const auto s = run.summary();
  EXPECT_TRUE(reflex::testing::clean_or_late(WEXITSTATUS(st), s)) << WEXITSTATUS(st) << "\n" << run.text("stderr.txt");
  EXPECT_LT(s["duration_s"].get<double>(), 50.0);
  // No error, except the late-hard-task report a loaded machine may cause (rc 3, said and counted).
  if (WEXITSTATUS(st) == 0) {
    EXPECT_EQ(s["error"], "");
  }
  EXPECT_FALSE(shm_exists(names.pipeline));
  for (const auto& p : names.pools) EXPECT_FALSE(shm_exists(p)) << p;
  EXPECT_FALSE(shm_exists(names.exec));
  EXPECT_FALSE(shm_exists(names.rtdb));
}
