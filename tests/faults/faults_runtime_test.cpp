// Faults while reflex-vision runs: a stopped RT executive, soft trackers that crash (at start-up
// and later, too often), a supervisor killed with a stopped child, SIGHUP, a truncated
// recording, CPU placement of the hard tasks. Each is said on stderr, counted in the summary and
// VISION_HEALTH, reflected in the exit code — and never stops the hard tasks unless it is theirs.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <filesystem>

#include "linux_side/pipeline/config.hpp"
#include "linux_side/pipeline/runtime.hpp"
#include "rt/executive/stats_reader.hpp"
#include "tests/faults/fault_run.hpp"

using namespace reflex;
using namespace std::chrono_literals;
using reflex::testing::eventually;
using reflex::testing::VisionRun;

namespace {

/// Activations of process `name` in the running instance (its log's stats), -1 if unreadable.
long long activations(const pipeline::RobotConfig& cfg, const std::string& name) {
  auto shm = pipeline::PipelineShm::open(cfg);
  if (!shm) return -1;
  for (std::size_t i = 0; i < shm->process_count(); ++i)
    if (read_name(shm->process(i).name) == name) {
      ActivationStats s;
      return shm->log(i).read_stats(s) ? static_cast<long long>(s.activations) : -1;
    }
  return -1;
}

pipeline::RobotConfig config_of(const VisionRun& run) {
  auto cfg = pipeline::load_config(run.config);
  EXPECT_TRUE(cfg.has_value()) << (cfg ? "" : cfg.error().message);
  return *cfg;
}

}  // namespace

TEST(FaultsRuntime, HardTasksGetACpuEachWhenRtCpusIsEmpty) {
  if (::sysconf(_SC_NPROCESSORS_ONLN) < 2) GTEST_SKIP() << "needs two CPUs";
  VisionRun run("place", "policy: {rt_cpus: []}\n");
  const auto cfg = config_of(run);
  run.start({"--duration", "4"});
  std::optional<exec::ExecStatsReader> rd;
  ASSERT_TRUE(eventually([&] {
    auto r = exec::ExecStatsReader::open(pipeline::shm_names(cfg).exec);
    if (r) rd.emplace(std::move(*r));
    return rd.has_value();
  })) << run.text("stderr.txt");
  std::set<int> cpus;
  for (std::size_t i = 0; i < rd->task_count(); ++i) cpus.insert(rd->info(i).cpu);
  EXPECT_EQ(cpus.size(), rd->task_count()) << "Avoid_Fr and Avoid_Om on different CPUs";
  rd.reset();
  const int rc = run.wait();  // before summary(): the file is complete only once the run ended
  EXPECT_TRUE(reflex::testing::clean_or_late(rc, run.summary())) << rc << "\n" << run.text("stderr.txt");
}

TEST(FaultsRuntime, AStoppedExecutiveIsSaidCountedAndFailsTheRun) {
  VisionRun run("stall", "");
  const auto cfg = config_of(run);
  run.start({"--duration", "6"});
  ASSERT_TRUE(eventually([&] { return activations(cfg, "Avoid_Fr") > 20; })) << run.text("stderr.txt");
  const auto exec = reflex::testing::pids_named("rv-executive", run.pid);
  ASSERT_EQ(exec.size(), 1u);
  ASSERT_EQ(::kill(exec[0], SIGSTOP), 0);
  std::this_thread::sleep_for(1500ms);  // ~30 frames per camera without obstacle detection
  ASSERT_EQ(::kill(exec[0], SIGCONT), 0);
  EXPECT_EQ(run.wait(), 3);
  const auto s = run.summary();
  EXPECT_GE(s["exec_stalls"].get<int>(), 1);
  EXPECT_GT(s["hard_frames_skipped"].get<int>(), 10);
  const auto err = run.text("stderr.txt");
  EXPECT_NE(err.find("the RT executive has not run Avoid_"), std::string::npos) << err;
  EXPECT_NE(err.find("runs again after"), std::string::npos) << err;
}

TEST(FaultsRuntime, ACrashingTrackerIsGivenUpOnAndTheHardTasksRunOn) {
  VisionRun run("giveup", "policy: {max_restarts: 2, restart_window_ms: 60000, restart_backoff_ms: 50}\n");
  const auto cfg = config_of(run);
  run.start({"--duration", "8"});
  ASSERT_TRUE(eventually([&] { return activations(cfg, "Ball_Fr") > 5; })) << run.text("stderr.txt");
  for (int k = 0; k < 3; ++k) {  // three crashes: the third is one more than max_restarts allows
    std::vector<pid_t> p;
    ASSERT_TRUE(eventually([&] { return !(p = reflex::testing::pids_named("rv-Ball_Fr", run.pid)).empty(); }));
    ASSERT_EQ(::kill(p[0], SIGKILL), 0);
    ASSERT_TRUE(eventually([&] { return reflex::testing::pids_named("rv-Ball_Fr", run.pid) != p; }));
  }
  const auto hard_then = activations(cfg, "Avoid_Fr");
  std::this_thread::sleep_for(1s);
  EXPECT_GT(activations(cfg, "Avoid_Fr"), hard_then + 5) << "the hard task runs on";
  EXPECT_TRUE(reflex::testing::pids_named("rv-Ball_Fr", run.pid).empty()) << "given up: not restarted";
  const int rc = run.wait();
  const auto s = run.summary();
  EXPECT_TRUE(rc == 4 || (rc == 3 && s["hard_frames_skipped"].get<int>() + s["hard_misses"].get<int>() > 0)) << rc;
  const auto* ball = VisionRun::process(s, "Ball_Fr");
  ASSERT_NE(ball, nullptr);
  EXPECT_EQ((*ball)["state"], "dead");
  EXPECT_GT(s["rtdb_ball"]["BALL_FR"]["age_ms"].get<double>(), 500.0) << "its RTDB item ages";
  EXPECT_NE(run.text("stderr.txt").find("giving up on it, the rest runs on"), std::string::npos);
}

TEST(FaultsRuntime, ATrackerThatDiesDuringStartUpIsRestarted) {
  VisionRun run("startcrash", "");
  ::setenv("REFLEX_FAULT", "start-crash:Ball_Om:2", 1);
  run.start({"--duration", "3"});
  ::unsetenv("REFLEX_FAULT");
  const int rc = run.wait();
  const auto s = run.summary();
  EXPECT_TRUE(reflex::testing::clean_or_late(rc, s)) << rc << "\n" << run.text("stderr.txt");
  const auto* p = VisionRun::process(s, "Ball_Om");
  ASSERT_NE(p, nullptr);
  EXPECT_EQ((*p)["restarts"], 2);
  EXPECT_GT((*p)["activations"].get<int>(), 10) << "it runs once restarted";
}

TEST(FaultsRuntime, DurationAndSigtermEndAStartUpThatNeverCompletes) {
  VisionRun run("starthang", "");
  ::setenv("REFLEX_FAULT", "start-hang:KGoal", 1);
  run.start({"--duration", "2"});
  ::unsetenv("REFLEX_FAULT");
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(run.wait(), 1);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 15s) << "--duration bounds the start-up too";
  EXPECT_NE(run.summary()["error"].get<std::string>().find("still starting: KGoal"), std::string::npos);
  EXPECT_TRUE(reflex::testing::instance_regions(run.instance).empty());

  VisionRun term("starthang2", "");
  ::setenv("REFLEX_FAULT", "start-hang:KGoal", 1);
  term.start({"--duration", "60"});
  ::unsetenv("REFLEX_FAULT");
  std::this_thread::sleep_for(2s);
  ASSERT_EQ(::kill(term.pid, SIGTERM), 0);
  EXPECT_EQ(term.wait(), 1);
  EXPECT_NE(term.summary()["error"].get<std::string>().find("stopped during start-up"), std::string::npos);
}

TEST(FaultsRuntime, SighupStopsCleanlyWithASummary) {
  VisionRun run("sighup", "");
  const auto cfg = config_of(run);
  run.start({"--duration", "60"});
  ASSERT_TRUE(eventually([&] { return activations(cfg, "Avoid_Om") > 10; })) << run.text("stderr.txt");
  ASSERT_EQ(::kill(run.pid, SIGHUP), 0);
  const int rc = run.wait();
  const auto s = run.summary();
  EXPECT_TRUE(reflex::testing::clean_or_late(rc, s)) << rc;
  EXPECT_EQ(s["stop_signal"], SIGHUP);
  EXPECT_TRUE(reflex::testing::instance_regions(run.instance).empty());
}

TEST(FaultsRuntime, TheNextStartKillsWhatAKilledSupervisorLeftStopped) {
  VisionRun a("orphan", "");
  const auto cfg = config_of(a);
  a.start({"--duration", "60"});
  ASSERT_TRUE(eventually([&] { return activations(cfg, "Line") > 0; })) << a.text("stderr.txt");
  const auto line = reflex::testing::pids_named("rv-Line", a.pid);
  ASSERT_EQ(line.size(), 1u);
  ASSERT_EQ(::kill(line[0], SIGSTOP), 0);  // a stopped child does not act on its parent-death signal
  ASSERT_EQ(::kill(a.pid, SIGKILL), 0);
  (void)a.wait();
  // The orphan is still there (other runs' rv-Line processes may exist beside it under ctest -j).
  auto orphan_alive = [&] {
    const auto all = reflex::testing::pids_named("rv-Line");
    return ::kill(line[0], 0) == 0 && std::find(all.begin(), all.end(), line[0]) != all.end();
  };
  ASSERT_TRUE(eventually(orphan_alive, 2s));
  VisionRun b("orphan", "");  // same instance name
  b.start({"--duration", "2"});
  const int rc = b.wait();
  EXPECT_TRUE(reflex::testing::clean_or_late(rc, b.summary())) << rc << "\n" << b.text("stderr.txt");
  EXPECT_NE(b.text("stderr.txt").find("killed pid " + std::to_string(line[0]) + " (rv-Line)"), std::string::npos)
      << b.text("stderr.txt");
  EXPECT_TRUE(eventually([&] { return ::kill(line[0], 0) != 0; }, 5s)) << "the orphan is gone";
}

TEST(FaultsRuntime, ATruncatedRecordingEndsWhereItEnds) {
  const auto rec = ::testing::TempDir() + "/rec-" + std::to_string(::getpid());
  std::filesystem::create_directories(rec);
  {
    VisionRun r("record", "");
    r.start({"--frames", "20", "--record", rec});
    const int rc = r.wait();
    ASSERT_TRUE(reflex::testing::clean_or_late(rc, r.summary())) << rc << "\n" << r.text("stderr.txt");
  }
  const auto frame = std::filesystem::file_size(rec + "/front.yuyv") / 20;
  std::filesystem::resize_file(rec + "/front.yuyv", frame * 10 + frame / 2);  // 10.5 frames left
  VisionRun play("replay", "cameras:\n  front: {source: raw, path: " + rec + ", loop: false}\n  omni: {source: raw, path: " + rec +
                               ", loop: false}\n");
  play.start({"--duration", "30"});
  const auto t0 = std::chrono::steady_clock::now();
  const int rc = play.wait();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 20s) << "the end of the recording ends the run, no stall";
  const auto s = play.summary();
  EXPECT_TRUE(reflex::testing::clean_or_late(rc, s)) << rc << "\n" << play.text("stderr.txt");
  EXPECT_EQ(VisionRun::frames(s, "front"), 10.0);
  EXPECT_EQ(VisionRun::frames(s, "omni"), 20.0);
  EXPECT_NE(play.text("stderr.txt").find("holds 10 whole frames, its index 20"), std::string::npos) << play.text("stderr.txt");
  std::filesystem::remove_all(rec);
}
