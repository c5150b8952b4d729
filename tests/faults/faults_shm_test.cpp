// Shared memory is never trusted: a pipeline region with a valid header and garbage inside is
// refused by every opener with a message (never a crash); the regions a dead run left — garbage
// or not — are reclaimed by the next start; a stats cell whose writer died mid-write does not
// hang its readers.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstring>
#include <random>

#include "linux_side/pipeline/config.hpp"
#include "linux_side/pipeline/runtime.hpp"
#include "shared/activation.hpp"
#include "tests/faults/fault_run.hpp"

using namespace reflex;
using reflex::testing::VisionRun;

namespace {

/// In a child that then exits (so the region's creator is dead): a pipeline region of the right
/// kind, version and size for `cfg`, its header plausible and everything else random bytes.
void craft_dead_garbage_region(const pipeline::RobotConfig& cfg) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const auto table = pipeline::runtime_table(cfg);
    auto shm = pipeline::PipelineShm::create(cfg, table);
    if (!shm) ::_exit(1);
    auto* base = static_cast<std::uint8_t*>(const_cast<void*>(shm->region().payload()));
    std::mt19937 rng(7);
    const std::size_t skip = offsetof(pipeline::PipelineHeader, processes);
    for (std::size_t i = skip; i < shm->region().payload_size(); ++i) base[i] = static_cast<std::uint8_t>(rng());
    ::_exit(0);
  }
  int st = 0;
  ::waitpid(pid, &st, 0);
  ASSERT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0);
}

}  // namespace

TEST(FaultsShm, GarbageInAPipelineRegionIsRefusedNotFollowed) {
  VisionRun run("garbage", "");
  auto cfg = pipeline::load_config(run.config);
  ASSERT_TRUE(cfg.has_value());
  craft_dead_garbage_region(*cfg);
  auto opened = pipeline::PipelineShm::open(*cfg);
  ASSERT_FALSE(opened.has_value()) << "garbage offsets must not be followed";
  EXPECT_NE(opened.error().message.find("a corrupt or foreign region"), std::string::npos) << opened.error().message;
  // The next start reclaims the dead run's region and runs.
  run.start({"--duration", "2"});
  const int rc = run.wait();
  EXPECT_TRUE(reflex::testing::clean_or_late(rc, run.summary())) << rc << "\n" << run.text("stderr.txt");
  EXPECT_TRUE(reflex::testing::instance_regions(run.instance).empty());
}

TEST(FaultsShm, AStatsCellWhoseWriterDiedMidWriteDoesNotHangItsReaders) {
  alignas(64) static std::byte mem[ActivationLog::bytes_for(16)];
  auto log = ActivationLog::create(mem, sizeof mem, 16);
  ASSERT_TRUE(log.has_value());
  // A writer killed inside write(): the seqlock word stays odd.
  auto* seq = reinterpret_cast<std::atomic<std::uint64_t>*>(mem);
  seq->fetch_add(1);
  ActivationStats s;
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(log->read_stats(s)) << "no consistent copy, said so";
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(1)) << "bounded";
  auto next = ActivationLog::take_over(mem, sizeof mem);  // the restarted writer
  ASSERT_TRUE(next.has_value());
  ActivationRecord r;
  r.release = r.start = Clock::now();
  r.end = r.start + std::chrono::milliseconds(1);
  next->record(r);
  EXPECT_TRUE(log->read_stats(s));
  EXPECT_EQ(s.activations, 1u);
}

TEST(FaultsShm, ALogWithGarbageSizesIsRefused) {
  alignas(64) static std::byte mem[ActivationLog::bytes_for(16)];
  ASSERT_TRUE(ActivationLog::create(mem, sizeof mem, 16).has_value());
  std::memset(mem + ActivationLog::cell_bytes(), 0xff, 16);  // the ring's capacity and element size
  EXPECT_FALSE(ActivationLog::attach(mem, sizeof mem).has_value());
  std::memset(mem, 0xff, 64);  // the cell's header
  EXPECT_FALSE(ActivationLog::attach(mem, sizeof mem).has_value());
}
