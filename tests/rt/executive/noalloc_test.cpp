// Proof that a hard task's activation path makes no heap allocation after init: this binary
// replaces malloc/calloc/realloc/free (forwarding to glibc's __libc_* entry points) and operator
// new/delete, and counts the calls made by threads flagged as RT (thread-local flag set by the
// executive's enter hook, cleared by its leave hook). Hundreds of periods must count 0; a task that
// allocates on purpose must be counted (the hook works).
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <thread>

#include "rt/executive/executive.hpp"
#include "tests/support/malloc_hook.hpp"

namespace {
thread_local bool t_rt = false;                 // initial-exec TLS in the executable: no allocation
std::atomic<std::uint64_t> g_rt_allocs{0}, g_rt_frees{0};
inline void note_alloc() { if (t_rt) g_rt_allocs.fetch_add(1, std::memory_order_relaxed); }
inline void note_free() { if (t_rt) g_rt_frees.fetch_add(1, std::memory_order_relaxed); }
}  // namespace

REFLEX_TEST_HOOK_MALLOC(note_alloc, note_free)

using namespace reflex;
using namespace reflex::exec;
using namespace std::chrono_literals;

namespace {
void quiet_body(TaskContext& ctx, const Activation& a) {
  // Touch the preallocated scratch like a real task would.
  ctx.scratch[a.index % ctx.scratch.size()] = std::byte{1};
  ctx.record->frame_seq = a.index;
}
void allocating_body(TaskContext& ctx, const Activation& a) {
  auto* p = new std::uint64_t[4];  // deliberately wrong for a hard task
  p[0] = a.index;
  ctx.record->frame_seq = p[0];
  delete[] p;
}
void on_enter(const char*) { t_rt = true; }
void on_leave(const char*) { t_rt = false; }

std::uint64_t run_tasks(const char* module, std::uint64_t periods, LocalEvent* ev) {
  ExecutiveConfig cfg;
  cfg.shm_name = std::string("reflex.test.noalloc.") + module + "." + std::to_string(getpid());
  cfg.lock_memory = true;  // as in production: mlockall + pre-faulted heap
  cfg.hold_dma_latency = false;
  cfg.hooks = {on_enter, on_leave};
  TaskConfig t;
  t.name = "periodic";
  t.module = module;
  t.period = 1ms;
  t.priority = 40;
  t.scratch_bytes = 256;
  cfg.tasks.push_back(t);
  TaskConfig e = t;
  e.name = "event";
  e.release = ReleaseKind::event;
  e.event = "frames";
  e.watchdog = 2ms;  // with no frame it runs on the watchdog path too
  cfg.tasks.push_back(e);
  auto ex = Executive::create(cfg, {{"frames", ev}});
  EXPECT_TRUE(ex) << ex.error().message;
  if (!ex) return 0;
  g_rt_allocs = 0;
  g_rt_frees = 0;
  EXPECT_TRUE((*ex)->start());
  const auto t0 = std::chrono::steady_clock::now();
  while ((*ex)->stats(0).activations < periods && std::chrono::steady_clock::now() - t0 < 30s) {
    ev->signal();
    std::this_thread::sleep_for(1ms);
  }
  (*ex)->stop();
  EXPECT_GE((*ex)->stats(0).activations, periods);
  EXPECT_GT((*ex)->stats(1).activations, 0u);
  return g_rt_allocs.load() + g_rt_frees.load();
}
}  // namespace

REFLEX_RT_MODULE(noalloc_quiet, nullptr, nullptr, quiet_body);
REFLEX_RT_MODULE(noalloc_allocating, nullptr, nullptr, allocating_body);

TEST(ExecutiveNoAlloc, HardTasksMakeNoHeapCallsAfterInit) {
  LocalEvent ev;
  EXPECT_EQ(run_tasks("noalloc_quiet", 500, &ev), 0u);
}

TEST(ExecutiveNoAlloc, TheHookCountsADeliberateAllocation) {
  LocalEvent ev;
  // 2 heap calls (new[] + delete[]) per activation of either task.
  EXPECT_GE(run_tasks("noalloc_allocating", 100, &ev), 200u);
}
