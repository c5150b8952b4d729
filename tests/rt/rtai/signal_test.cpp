// A Linux signal handled by a task blocked in an RTAI call ends the call with RTE_UNBLKD (or
// (RT_TASK *)RTE_UNBLKD), as in RTAI — also with a handler installed by signal(), which sets
// SA_RESTART — so Ctrl-C can stop a program blocked on a producer that never comes. One test per
// blocking call; rt_task_masked_unblock does the same from another task.
#include <pthread.h>
#include <signal.h>
#include <sys/syscall.h>

#include <atomic>
#include <functional>

#include "rtai_test_env.hpp"
#include "rtai_mbx.h"
#include "rtai_msg.h"
#include "rtai_sem.h"

namespace {

using rtai_test::eventually;
using rtai_test::ms;

volatile sig_atomic_t g_hits = 0;
void on_usr1(int) { g_hits = g_hits + 1; }

const long kUnblkd = RTE_UNBLKD;
const long kUnblkdPtr = reinterpret_cast<long>(reinterpret_cast<RT_TASK*>(RTE_UNBLKD));

class RtaiSignal : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { ::signal(SIGUSR1, on_usr1); }  // BSD semantics: SA_RESTART
  void SetUp() override {
    me_ = rt_task_init_schmod(0, 50, 0, 0, SCHED_OTHER, 0xFF);
    ASSERT_NE(me_, nullptr);
  }
  void TearDown() override { rt_task_delete(nullptr); }

  // Runs `call` in a task thread and signals that thread (SIGUSR1) while it sleeps, until the call
  // returns. Returns what the call returned.
  static long interrupted(const std::function<long()>& call, const std::function<void()>& before = {}) {
    std::atomic<pid_t> tid{0};
    std::atomic<bool> done{false};
    long rc = 0;
    std::thread th([&] {
      rt_task_init_schmod(0, 30, 0, 0, SCHED_OTHER, 0xFF);
      if (before) before();
      tid.store(static_cast<pid_t>(::syscall(SYS_gettid)));
      rc = call();
      done.store(true);
      rt_task_delete(nullptr);
    });
    EXPECT_TRUE(eventually([&] { return tid.load() != 0; }));
    const bool ended = eventually([&] {
      if (done.load()) return true;
      if (rtai_test::thread_state(tid.load()) == 'S') pthread_kill(th.native_handle(), SIGUSR1);
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      return done.load();
    });
    EXPECT_TRUE(ended) << "the call did not return after signals";
    if (!ended) {  // do not hang the binary: let the call finish some other way
      std::abort();
    }
    th.join();
    return rc;
  }

  RT_TASK* me_ = nullptr;
};

TEST_F(RtaiSignal, SemWait) {
  SEM* s = rt_sem_init(0, 0);
  EXPECT_EQ(interrupted([&] { return long{rt_sem_wait(s)}; }), kUnblkd);
  EXPECT_EQ(rt_sem_count(s), 0);  // the waiter left the queue
  rt_sem_delete(s);
}

TEST_F(RtaiSignal, SemWaitTimedAndUntil) {
  SEM* s = rt_sem_init(0, 0);
  EXPECT_EQ(interrupted([&] { return long{rt_sem_wait_timed(s, ms(60'000))}; }), kUnblkd);
  EXPECT_EQ(interrupted([&] { return long{rt_sem_wait_until(s, rt_get_time() + ms(60'000))}; }), kUnblkd);
  rt_sem_delete(s);
}

TEST_F(RtaiSignal, SemWaitBarrier) {
  SEM* b = rt_sem_init(0, 2);
  EXPECT_EQ(interrupted([&] { return long{rt_sem_wait_barrier(b)}; }), kUnblkd);
  rt_sem_delete(b);
}

TEST_F(RtaiSignal, CondWait) {
  SEM* mtx = rt_typed_sem_init(0, RESEM_RECURS, RES_SEM);
  CND* c = rt_cond_init(0);
  long after = 0;
  EXPECT_EQ(interrupted([&] {
              rt_sem_wait(mtx);
              const long rc = rt_cond_wait(c, mtx);
              after = rt_sem_signal(mtx);  // it holds the mutex again
              return rc;
            }),
            kUnblkd);
  EXPECT_EQ(after, 0);
  rt_cond_delete(c);
  rt_sem_delete(mtx);
}

TEST_F(RtaiSignal, MbxReceiveAndSend) {
  MBX* m = rt_mbx_init(0, 8);
  char buf[16] = {};
  EXPECT_EQ(interrupted([&] { return long{rt_mbx_receive(m, buf, 4)}; }), kUnblkd);
  EXPECT_EQ(interrupted([&] { return long{rt_mbx_receive_timed(m, buf, 4, ms(60'000))}; }), kUnblkd);
  ASSERT_EQ(rt_mbx_send(m, buf, 8), 0);  // full
  EXPECT_EQ(interrupted([&] { return long{rt_mbx_send(m, buf, 4)}; }), kUnblkd);
  EXPECT_EQ(interrupted([&] { return long{rt_mbx_send_until(m, buf, 4, rt_get_time() + ms(60'000))}; }), kUnblkd);
  EXPECT_EQ(rt_mbx_receive_if(m, buf, 8), 0);  // the interrupted senders added nothing
  rt_mbx_delete(m);
}

TEST_F(RtaiSignal, MessageReceiveSendRpc) {
  unsigned long v = 0;
  long len = 0;
  char buf[8];
  EXPECT_EQ(interrupted([&] { return reinterpret_cast<long>(rt_receive(nullptr, &v)); }), kUnblkdPtr);
  EXPECT_EQ(interrupted([&] { return reinterpret_cast<long>(rt_receive_timed(nullptr, &v, ms(60'000))); }), kUnblkdPtr);
  EXPECT_EQ(interrupted([&] { return reinterpret_cast<long>(rt_receivex(nullptr, buf, 8, &len)); }), kUnblkdPtr);
  RT_TASK* peer = me_;  // never receives
  EXPECT_EQ(interrupted([&] { return reinterpret_cast<long>(rt_send(peer, 1)); }), kUnblkdPtr);
  EXPECT_EQ(interrupted([&] { return reinterpret_cast<long>(rt_rpc(peer, 1, &v)); }), kUnblkdPtr);
  EXPECT_EQ(interrupted([&] { return reinterpret_cast<long>(rt_rpcx(peer, buf, buf, 8, 8)); }), kUnblkdPtr);
  EXPECT_EQ(rt_receive_if(nullptr, &v), nullptr);  // no sender left queued
}

TEST_F(RtaiSignal, SleepsPeriodAndSuspend) {
  EXPECT_EQ(interrupted([] { return long{rt_sleep(ms(60'000))}; }), kUnblkd);
  EXPECT_EQ(interrupted([] { return long{rt_sleep_until(rt_get_time() + ms(60'000))}; }), kUnblkd);
  EXPECT_EQ(interrupted([] { return long{rt_task_wait_period()}; },
                        [] { rt_task_make_periodic(nullptr, rt_get_time(), ms(60'000)); }),
            kUnblkd);
  EXPECT_EQ(interrupted([] { return long{rt_task_suspend(nullptr)}; }), kUnblkd);
}

TEST_F(RtaiSignal, Poll) {
  MBX* m = rt_mbx_init(0, 8);
  struct rt_poll_s p[1] = {{m, RT_POLL_MBX_RECV}};
  EXPECT_EQ(interrupted([&] { return long{rt_poll(p, 1, 0)}; }), kUnblkd);
  rt_mbx_delete(m);
}

TEST_F(RtaiSignal, MaskedUnblockFromAnotherTask) {
  SEM* s = rt_sem_init(0, 0);
  std::atomic<RT_TASK*> t{nullptr};
  std::atomic<int> rc{0};
  std::thread th([&] {
    t.store(rt_task_init_schmod(0, 30, 0, 0, SCHED_OTHER, 0xFF));
    rc.store(rt_sem_wait(s));
    rt_task_delete(nullptr);
  });
  ASSERT_TRUE(eventually([&] { return rt_sem_count(s) == -1; }));
  EXPECT_EQ(rt_task_masked_unblock(t.load(), ~0ul), 0);
  th.join();
  EXPECT_EQ(rc.load(), RTE_UNBLKD);
  rt_sem_delete(s);
}

// A program like RTAI's display: SIGINT handler with signal(), blocked in rt_mbx_receive on a
// producer that never sends; Ctrl-C must end it.
TEST(RtaiSignalProcess, CtrlCStopsADisplayBlockedOnAQuietProducer) {
  MBX* m = rt_mbx_init(nam2num("QUIET"), 64);
  ASSERT_NE(m, nullptr);
  pid_t pid = 0;
  rtai_test::in_child([] {
    static volatile sig_atomic_t end = 0;
    ::signal(SIGINT, [](int) { end = 1; });
    if (!rt_task_init(nam2num("DISPL"), 20, 0, 0)) return 2;
    MBX* cm = static_cast<MBX*>(rt_get_adr(nam2num("QUIET")));
    char buf[16];
    int rc = 0;
    while (!end) rc = rt_mbx_receive(cm, buf, sizeof buf);
    rt_task_delete(nullptr);
    return rc == RTE_UNBLKD ? 0 : 3;
  }, &pid);
  ASSERT_TRUE(eventually([&] { return rtai_test::process_state(pid) == 'S' && rt_get_adr(nam2num("DISPL")); }));
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ::kill(pid, SIGINT);
  EXPECT_EQ(rtai_test::wait_child(pid), 0);
  rt_mbx_delete(m);
}

}  // namespace
