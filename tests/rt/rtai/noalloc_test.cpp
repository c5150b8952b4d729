// The [rt-safe] calls make no heap allocation after init: malloc/calloc/realloc and operator new
// are hooked in this binary and counted while a task thread runs periods, semaphore, mailbox
// and rpc traffic with a partner thread. (Labelled no-asan: ASan replaces malloc itself.)
#include <atomic>
#include <cstdlib>
#include <new>

#include "rtai_test_env.hpp"
#include "rtai_mbx.h"
#include "rtai_msg.h"
#include "rtai_sem.h"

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

TEST(RtaiNoAlloc, HookSeesAllocations) {  // the counter above can fail
  t_counting = true;
  void* p = std::malloc(16);
  t_counting = false;
  std::free(p);
  EXPECT_GE(g_allocs.load(), 1);
}

}  // namespace
