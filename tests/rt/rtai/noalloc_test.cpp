// The [rt-safe] calls make no heap allocation after init: malloc/calloc/realloc and operator new
// are hooked in this binary and counted while a task thread runs periods, semaphore, mailbox
// and rpc traffic with a partner thread. (Labelled no-asan: ASan replaces malloc itself.)
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <new>

#include "rtai_test_env.hpp"
#include "rtai_mbx.h"
#include "rtai_msg.h"
#include "rtai_sem.h"
#include "rtai_shm.h"

extern "C" void* __libc_malloc(size_t);
extern "C" void* __libc_calloc(size_t, size_t);
extern "C" void* __libc_realloc(void*, size_t);
extern "C" void __libc_free(void*);

namespace {
std::atomic<long> g_allocs{0};
thread_local bool t_counting = false;
void note() {
  if (t_counting) g_allocs.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

extern "C" void* malloc(size_t n) {
  note();
  return __libc_malloc(n);
}
extern "C" void* calloc(size_t a, size_t b) {
  note();
  return __libc_calloc(a, b);
}
extern "C" void* realloc(void* p, size_t n) {
  note();
  return __libc_realloc(p, n);
}
extern "C" void free(void* p) { __libc_free(p); }
void* operator new(size_t n) {
  note();
  if (void* p = __libc_malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete(void* p, size_t) noexcept { __libc_free(p); }

namespace {

TEST(RtaiNoAlloc, HotCallsDoNotAllocateAfterInit) {
  SEM* req = rt_sem_init(nam2num("NAREQ"), 0);
  SEM* ack = rt_sem_init(nam2num("NAACK"), 0);
  MBX* mbx = rt_mbx_init(nam2num("NAMBX"), 256);
  ASSERT_TRUE(req && ack && mbx);
  std::atomic<RT_TASK*> server{nullptr};
  constexpr int kRounds = 200;
  std::thread partner([&] {
    server.store(rt_task_init_schmod(0, 20, 0, 0, SCHED_OTHER, 0xFF));
    t_counting = true;
    char buf[32];
    unsigned long v = 0;
    for (int i = 0; i < kRounds; ++i) {
      rt_sem_wait(req);
      rt_mbx_receive(mbx, buf, sizeof buf);
      RT_TASK* from = rt_receive(nullptr, &v);
      rt_return(from, v + 1);
      rt_sem_signal(ack);
    }
    t_counting = false;
    rt_task_delete(rt_whoami());
  });
  while (!server.load()) std::this_thread::yield();
  RT_TASK* me = rt_task_init_schmod(0, 10, 0, 0, SCHED_OTHER, 0xFF);
  ASSERT_NE(me, nullptr);
  ASSERT_EQ(rt_task_make_periodic_relative_ns(me, 0, 200'000), 0);
  t_counting = true;  // init done: from here on nothing may allocate
  char buf[32] = {};
  unsigned long r = 0;
  for (int i = 0; i < kRounds; ++i) {
    rt_task_wait_period();
    rt_sem_signal(req);
    rt_mbx_send(mbx, buf, sizeof buf);
    rt_rpc(server.load(), static_cast<unsigned long>(i), &r);
    rt_sem_wait_timed(ack, nano2count(10'000'000'000LL));
    rt_sem_wait_if(ack);
    rt_mbx_receive_if(mbx, buf, 1);
    (void)rt_get_time();
    (void)rt_get_time_ns();
  }
  t_counting = false;
  partner.join();
  EXPECT_EQ(r, static_cast<unsigned long>(kRounds));
  EXPECT_EQ(g_allocs.load(), 0);
  rt_task_delete(me);
  rt_sem_delete(req);
  rt_sem_delete(ack);
  rt_mbx_delete(mbx);
}

// Reclaiming what a killed process left (its task queued on a semaphore, a semaphore, a mailbox
// and a shm block) is done by blocked waiters (every 200 ms of a wait), so it must not allocate
// either: liveness is read from /proc into a stack buffer. A live foreign process is checked too.
TEST(RtaiNoAlloc, ReclaimingADeadProcessDoesNotAllocate) {
  SEM* ready = rt_sem_init(nam2num("NARDY"), 0);
  ASSERT_NE(ready, nullptr);
  auto child = [](const char* sem, const char* mbx, const char* shm, const char* task) {
    pid_t pid = 0;
    rtai_test::in_child([=] {
      RT_TASK* t = rt_task_init(nam2num(task), 10, 0, 0);
      SEM* s = rt_sem_init(nam2num(sem), 0);
      MBX* m = rt_mbx_init(nam2num(mbx), 128);
      void* z = rt_shm_alloc(nam2num(shm), 4096, USE_VMALLOC);
      if (!t || !s || !m || !z) return 2;
      rt_sem_signal(static_cast<SEM*>(rt_get_adr(nam2num("NARDY"))));
      rt_sem_wait(s);  // queued until killed
      return 3;
    }, &pid);
    return pid;
  };
  const pid_t dead = child("NADSEM", "NADMBX", "NADSHM", "NADTSK");
  const pid_t live = child("NALSEM", "NALMBX", "NALSHM", "NALTSK");
  ASSERT_GE(rt_sem_wait_timed(ready, nano2count(20'000'000'000LL)), 0);
  ASSERT_GE(rt_sem_wait_timed(ready, nano2count(20'000'000'000LL)), 0);
  ::kill(dead, SIGKILL);
  int st = 0;
  ::waitpid(dead, &st, 0);
  SEM* idle = rt_sem_init(nam2num("NAIDLE"), 0);
  RT_TASK* me = rt_task_init_schmod(0, 10, 0, 0, SCHED_OTHER, 0xFF);
  ASSERT_TRUE(idle && me);
  char shm_path[256];
  std::snprintf(shm_path, sizeof shm_path, "/dev/shm/%s.shm.%lu", reflex_rtai_namespace(), nam2num("NADSHM"));
  ASSERT_EQ(::access(shm_path, F_OK), 0) << shm_path;
  t_counting = true;
  // Long enough for a reap pass (every 200 ms of waiting): the dead process's block is unlinked by
  // it (nothing else looked its name up); then the lookups, which reclaim too.
  for (int i = 0; i < 30 && ::access(shm_path, F_OK) == 0; ++i) rt_sem_wait_timed(idle, nano2count(300'000'000));
  const bool reaped = ::access(shm_path, F_OK) != 0;
  void* const dead_sem = rt_get_adr(nam2num("NADSEM"));
  void* const live_sem = rt_get_adr(nam2num("NALSEM"));
  t_counting = false;
  EXPECT_TRUE(reaped) << "the reaper in a blocked wait did not free the dead process's shm block";
  EXPECT_EQ(g_allocs.load(), 0);
  EXPECT_EQ(dead_sem, nullptr);
  EXPECT_NE(live_sem, nullptr);
  EXPECT_EQ(rt_get_adr(nam2num("NADSEM")), nullptr);
  EXPECT_EQ(rt_get_adr(nam2num("NADMBX")), nullptr);
  EXPECT_EQ(rt_get_adr(nam2num("NADSHM")), nullptr);
  EXPECT_EQ(rt_get_adr(nam2num("NADTSK")), nullptr);
  EXPECT_NE(rt_get_adr(nam2num("NALSEM")), nullptr);
  EXPECT_NE(rt_get_adr(nam2num("NALMBX")), nullptr);
  EXPECT_NE(rt_get_adr(nam2num("NALSHM")), nullptr);
  EXPECT_NE(rt_get_adr(nam2num("NALTSK")), nullptr);
  ::kill(live, SIGKILL);
  ::waitpid(live, &st, 0);
  rt_task_delete(me);
  rt_sem_delete(idle);
  rt_sem_delete(ready);
}

TEST(RtaiNoAlloc, HookSeesAllocations) {  // the counter above can fail
  t_counting = true;
  void* p = std::malloc(16);
  t_counting = false;
  std::free(p);
  EXPECT_GE(g_allocs.load(), 1);
}

}  // namespace
