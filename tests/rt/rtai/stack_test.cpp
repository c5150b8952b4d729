// Tasks on small stacks: rt_thread_create gives RTAI's 16 KiB minimum, and rt_make_hard_real_time
// must pre-fault what the stack has (a fixed 64 KiB alloca overran the guard page: SIGSEGV). Each
// case runs in a forked child so that a fault is a failed exit code, not a crashed test binary.
#include <pthread.h>

#include "rtai_test_env.hpp"
#include "rtai_mbx.h"
#include "rtai_sem.h"

namespace {

using rtai_test::in_child;

// What an RTAI task typically does on its stack: init, hard mode, periodic work, IPC, delete.
void* task_body(void*) {
  RT_TASK* t = rt_thread_init(0, 10, 0, SCHED_FIFO, 0x1);
  if (!t) return reinterpret_cast<void*>(2);
  rt_make_hard_real_time();
  SEM* s = rt_typed_sem_init(0, 1, BIN_SEM);
  MBX* m = rt_mbx_init(0, 64);
  char buf[32] = "small stack";
  rt_task_make_periodic(t, rt_get_time() + nano2count(500'000), nano2count(500'000));
  for (int i = 0; i < 5; ++i) {
    rt_task_wait_period();
    rt_sem_wait(s);
    rt_mbx_send_if(m, buf, sizeof buf);
    rt_mbx_receive_if(m, buf, sizeof buf);
    rt_sem_signal(s);
  }
  rt_printk("stack_test: %s task done\n", buf);
  rt_make_soft_real_time();
  rt_mbx_delete(m);
  rt_sem_delete(s);
  rt_thread_delete(t);
  return nullptr;
}

TEST(RtaiStack, HardRealTimeOnRtThreadCreatesMinimumStackDoesNotFault) {
  const int rc = in_child([] {
    const long th = rt_thread_create(reinterpret_cast<void*>(task_body), nullptr, 0);  // 16 KiB
    if (!th) return 2;
    void* r = nullptr;
    pthread_join(static_cast<pthread_t>(th), &r);
    return r ? 3 : 0;
  });
  EXPECT_EQ(rc, 0) << "-1: the child died of a signal (stack overrun?)";
}

TEST(RtaiStack, HardRealTimeOnAPthreadMinimumStackDoesNotFault) {
  const int rc = in_child([] {
    pthread_attr_t a;
    pthread_attr_init(&a);
    pthread_attr_setstacksize(&a, PTHREAD_STACK_MIN);
    pthread_t th{};
    if (pthread_create(&th, &a, task_body, nullptr) != 0) return 2;
    void* r = nullptr;
    pthread_join(th, &r);
    return r ? 3 : 0;
  });
  EXPECT_EQ(rc, 0) << "-1: the child died of a signal (stack overrun?)";
}

TEST(RtaiStack, GrowAndLockStackTouchesWhatItIsAsked) {
  const int rc = in_child([] {
    rt_grow_and_lock_stack(128 * 1024);  // the main thread's stack can grow that far
    return 0;
  });
  EXPECT_EQ(rc, 0);
}

}  // namespace
