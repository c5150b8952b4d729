// The master's per-frame calls — PMAN_tick (release rule, pending changes, QoS, deadline checks),
// PMAN_release, and the epilogue path — allocate nothing, malloc included: the vision dispatcher
// may call them on every frame. One slave (pman_test_slave) is activated 200 times.
#include <gtest/gtest.h>
#include <sched.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>

#include "linux_side/pman/include/pman.h"
#include "tests/support/malloc_hook.hpp"

extern char** environ;

namespace {
std::atomic<long> g_allocs{0};
thread_local bool t_counting = false;
void on_alloc() noexcept {
  if (t_counting) g_allocs.fetch_add(1, std::memory_order_relaxed);
}
void on_free() noexcept {}
}  // namespace

REFLEX_TEST_HOOK_MALLOC(on_alloc, on_free)

TEST(PmanNoAlloc, TickReleaseAndEpilogueDoNotAllocate) {
  const std::string prefix = "reflex.pman.test-noalloc" + std::to_string(::getpid()) + ".";
  ::setenv("REFLEX_PMAN_PREFIX", prefix.c_str(), 1);
  const key_t key = static_cast<key_t>(0x300000 + (::getpid() & 0xffff));
  ASSERT_EQ(PMAN_init2(key, key, nullptr, sizeof(int), PMAN_NEW), 0);
  sched_param sp{};
  ::sched_setscheduler(0, SCHED_OTHER, &sp);
  int prio = 1;
  char name[] = "worker", local[] = "local";
  ASSERT_EQ(PMAN_procadd(name, PMAN_NOPID, 1, 0, 1'000'000, &prio, sizeof prio), 0);
  ASSERT_EQ(PMAN_procadd(local, PMAN_NOPID, 2, 1, 1'000'000, &prio, sizeof prio), 0);
  ASSERT_EQ(PMAN_attach(local, ::getpid()), 0);  // this process: its epilogue runs here
  ASSERT_EQ(PMAN_prec_add(name, local), 0);
  ASSERT_EQ(PMAN_msgupd(local, 2, 1, 500'000, PMAN_UPD_DEADLINE | PMAN_UPD_ONNEXTACT), 0);
  char key_s[32];
  std::snprintf(key_s, sizeof key_s, "0x%x", static_cast<unsigned>(key));
  char* argv[] = {const_cast<char*>(REFLEX_PMAN_SLAVE), key_s, name, const_cast<char*>("0"), nullptr};
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGCONT);
  ::sigprocmask(SIG_BLOCK, &set, nullptr);  // our own activations are collected, not lost
  pid_t slave = -1;
  ASSERT_EQ(::posix_spawn(&slave, REFLEX_PMAN_SLAVE, nullptr, nullptr, argv, environ), 0);
  for (int i = 0; i < 1000 && p_table->proc[0].PROC_id == PMAN_NOPID; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_NE(p_table->proc[0].PROC_id, PMAN_NOPID);
  PMAN_tick();  // warm-up (first QoS, first pending change)
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  timespec zero{};
  while (::sigtimedwait(&set, nullptr, &zero) > 0) PMAN_epilogue(local);
  t_counting = true;
  for (int t = 0; t < 200; ++t) {
    PMAN_tick();
    for (int i = 0; i < 400 && p_table->proc[0].PROC_status == PROC_S_READY; ++i) ::usleep(500);
    while (::sigtimedwait(&set, nullptr, &zero) > 0) PMAN_epilogue(local);
  }
  t_counting = false;
  EXPECT_EQ(g_allocs.load(), 0) << "heap calls from the master's tick / release / epilogue";
  EXPECT_GE(p_table->proc[0].PROC_nact, 150u);
  PMAN_close(PMAN_CLFREE);
  ::waitpid(slave, nullptr, 0);
  // The hook sees allocations at all (the counter moves):
  t_counting = true;
  std::string* s = new std::string(100, 'x');
  t_counting = false;
  delete s;
  EXPECT_GE(g_allocs.load(), 1);
}
