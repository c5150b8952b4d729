// Proof that the hard path of the executive's camera module (reflex_camera: attach the newest
// frame, dispatch the soft processes, obstacle scan, RTDB write, trace, detach) makes no heap
// call after init. This binary replaces malloc/calloc/realloc/free and operator new/delete
// (forwarding to glibc's __libc_* entry points, as tests/rt/executive/noalloc_test.cpp does) and
// counts the calls of every thread that is not one of the test's own: those are the executive's
// RT task threads. The test hosts the RT executive role in-process (run_executive_role() in a thread,
// over the shm a supervisor would create), plays the capture process and the soft processes,
// warms up, then counts over hundreds of frames: 0. A thread that allocates is counted (the hook
// works).
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <new>
#include <thread>

#include "linux_side/pipeline/config.hpp"
#include "linux_side/pipeline/role.hpp"
#include "linux_side/pipeline/runtime.hpp"
#include "linux_side/pipeline/sources.hpp"
#include "linux_side/rtdb/include/reflex_items.h"
#include "rt/tasks/camera_task.hpp"
#include "shared/frame_pool.hpp"
#include "tests/support/malloc_hook.hpp"


namespace {
thread_local bool t_ours = false;  // the test's own threads (initial-exec TLS: no allocation)
std::atomic<bool> g_counting{false};
std::atomic<std::uint64_t> g_calls{0};
inline void note() {
  if (!t_ours && g_counting.load(std::memory_order_relaxed)) g_calls.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

REFLEX_TEST_HOOK_MALLOC(note, note)

using namespace reflex;
using namespace reflex::pipeline;

TEST(PipelineExecNoAlloc, HookCountsAnotherThreadsAllocation) {
  t_ours = true;
  g_calls = 0;
  g_counting = true;
  std::thread([] {
    auto* p = new std::uint64_t[4];
    p[0] = 1;
    delete[] p;
  }).join();
  g_counting = false;
  EXPECT_GE(g_calls.load(), 2u);
}

TEST(PipelineExecNoAlloc, CameraModuleHardPathMakesNoHeapCallsAfterInit) {
  t_ours = true;
  std::filesystem::current_path(REFLEX_SOURCE_DIR);
  const std::string dir = ::testing::TempDir() + "/exec-noalloc-" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  const std::string file = dir + "/robot.yaml";
  std::ofstream(file) << "base: " << REFLEX_SOURCE_DIR << "/config/robot.yaml\ninstance: noalloc-" << ::getpid() << "\n";
  auto cfg = load_config(file);
  ASSERT_TRUE(cfg.has_value()) << cfg.error().message;
  const auto table = runtime_table(*cfg);
  const auto names = shm_names(*cfg);

  // What the supervisor creates.
  auto shm = PipelineShm::create(*cfg, table);
  ASSERT_TRUE(shm.has_value()) << shm.error().message;
  std::vector<std::unique_ptr<FramePool>> pools;
  std::vector<std::unique_ptr<capture::FrameSource>> sources;
  for (std::size_t c = 0; c < cfg->cameras.size(); ++c) {
    const auto& cc = cfg->cameras[c];
    FramePoolConfig pc;
    pc.max_readers = pool_readers(*cfg, static_cast<int>(c));
    pc.slots = pc.max_readers + 2;
    pc.width = static_cast<std::uint32_t>(cc.width);
    pc.height = static_cast<std::uint32_t>(cc.height);
    pc.stride = static_cast<std::uint32_t>(cc.width * 2);
    pc.fourcc = static_cast<std::uint32_t>(vision::PixelFormat::yuyv);
    auto p = FramePool::create(names.pools[c], pc);
    ASSERT_TRUE(p.has_value()) << p.error().message;
    pools.push_back(std::make_unique<FramePool>(std::move(*p)));
    ASSERT_TRUE(pools.back()->become_writer().has_value());
    auto s = make_source(*cfg, static_cast<int>(c));  // the synthetic field, as capture uses it
    ASSERT_TRUE(s.has_value()) << s.error().message;
    ASSERT_TRUE((*s)->start().has_value());
    sources.push_back(std::move(*s));
  }
  auto db = open_rtdb(*cfg, true);
  ASSERT_TRUE(db.has_value()) << db.error().message;
  auto cleanup = [&] {
    pools.clear();
    for (const auto& p : names.pools) (void)shm::Region::unlink(p);
    (void)shm::Region::unlink(names.pipeline);
    (void)shm::Region::unlink(names.exec);
    (void)rtdb::Rtdb::remove(db->region_name());
  };

  // The RT executive role, in-process.
  std::atomic<int> exec_rc{-1};
  std::thread exec_thread([&] {
    t_ours = true;  // its init allocates; its RT task threads are not ours
    RoleArgs ra{*cfg, "", "", "", nullptr};
    exec_rc = tasks::run_executive_role(ra);
  });
  std::vector<std::size_t> hard, soft;
  for (std::size_t i = 0; i < table.size(); ++i) (table[i].kind == RuntimeKind::hard ? hard : soft).push_back(i);
  ASSERT_FALSE(hard.empty());
  bool ready = false;
  for (int i = 0; i < 3000 && !ready && exec_rc.load() < 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    ready = true;
    for (auto b : hard) ready &= shm->process(b).ready.load() != 0;
  }
  if (!ready) {
    shm->header().stop.store(1);
    exec_thread.join();
    cleanup();
    FAIL() << "the executive did not get ready (rc " << exec_rc.load() << ")";
  }

  // The soft processes' side of the rings: take each release and report it done at once; the
  // supervisor's side of the logs: collect every record.
  std::vector<SpscRing<Release>> rings;
  for (auto b : soft) rings.push_back(shm->release_ring(b));
  std::vector<ActivationLog> logs;
  for (std::size_t i = 0; i < table.size(); ++i) logs.push_back(shm->log(i));
  std::uint64_t traced = 0;
  auto play_soft = [&] {
    Release r;
    for (std::size_t k = 0; k < soft.size(); ++k)
      while (rings[k].try_pop(r)) shm->process(soft[k]).dispatch.done_seq.store(r.seq, std::memory_order_release);
    ActivationRecord t;
    for (auto& log : logs)
      while (log.try_pop(t)) ++traced;
  };
  // The capture side: one frame per camera, then wait (bounded) until each hard task took it.
  auto hard_activations = [&] {
    std::uint64_t n = 0;
    for (auto b : hard) {
      ActivationStats st;
      if (logs[b].read_stats(st)) n += st.activations;
    }
    return n;
  };
  std::uint64_t seq = 0;
  auto one_frame_per_camera = [&] {
    const auto before = hard_activations();
    for (std::size_t c = 0; c < pools.size(); ++c) {
      auto slot = pools[c]->try_acquire();
      ASSERT_TRUE(slot.has_value());
      auto meta = sources[c]->next(slot->data, cfg->cameras[c].period());
      ASSERT_TRUE(meta.has_value());
      FrameInfo info;
      info.source_sequence = seq;
      info.capture_time = Clock::now();
      info.bytes_used = meta->bytes_used;
      ASSERT_TRUE(pools[c]->publish(slot->index, info).has_value());
    }
    ++seq;
    for (int i = 0; i < 5000 && hard_activations() < before + hard.size(); ++i) {
      play_soft();
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    play_soft();
  };

  shm->header().go.store(1, std::memory_order_release);
  for (int i = 0; i < 40; ++i) one_frame_per_camera();  // warm-up (first activations, lazy init)
  const auto act0 = hard_activations();
  std::uint64_t released0 = 0;
  for (auto b : soft) released0 += shm->process(b).dispatch.released.load();
  const int obst = db->item_id("OBSTACLES_FR");
  auto v0 = db->get<ReflexObstacles>(db->self(), obst);
  g_calls = 0;
  g_counting = true;
  for (int i = 0; i < 300; ++i) one_frame_per_camera();
  g_counting = false;
  const auto calls = g_calls.load();
  const auto act1 = hard_activations();
  std::uint64_t released1 = 0;
  for (auto b : soft) released1 += shm->process(b).dispatch.released.load();
  auto v1 = db->get<ReflexObstacles>(db->self(), obst);

  shm->header().stop.store(1, std::memory_order_release);
  for (std::size_t i = 0; i < table.size(); ++i) shm->process(i).dispatch.wake.signal();
  for (auto& p : pools) p->frame_event().signal();
  exec_thread.join();
  EXPECT_EQ(exec_rc.load(), 0);

  EXPECT_EQ(calls, 0u) << "heap calls from the executive's RT threads over 300 frames per camera";
  // It did the work being counted: every frame scanned, soft processes released, RTDB and trace fed.
  EXPECT_GE(act1 - act0, 300u * hard.size() - 5);
  EXPECT_GT(released1, released0);
  ASSERT_TRUE(v1.has_value());
  EXPECT_GE(v1->version, (v0 ? v0->version : 0) + 290);
  EXPECT_GT(traced, 300u);
  cleanup();
}
