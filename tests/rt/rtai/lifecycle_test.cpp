// Task deletion and the end of processes, as RTAI does them: rt_task_delete(NULL) deletes the
// caller, another thread's or process's task is refused with -EPERM, a task that ends never leaves
// a queued waiter behind, and a process killed with kill -9 loses its tasks, its objects and the
// mailbox turn it held (a restarted program finds its names free; the next receiver gets the bytes).
#include <signal.h>
#include <sys/wait.h>

#include <atomic>
#include <cstring>
#include <string>

#include "rtai_test_env.hpp"
#include "rtai_mbx.h"
#include "rtai_msg.h"
#include "rtai_sem.h"
#include "rtai_shm.h"

namespace {

using rtai_test::eventually;
using rtai_test::in_child;
using rtai_test::ms;
using rtai_test::wait_child;

// A child that signals `ready` when set up, then blocks for ever (until killed).
pid_t child_blocking(int (*setup)(), const char* ready_name) {
  pid_t pid = 0;
  in_child([=] {
    if (setup() != 0) return 2;
    if (SEM* r = static_cast<SEM*>(rt_get_adr(nam2num(ready_name)))) rt_sem_signal(r);
    for (;;) ::pause();
    return 0;
  }, &pid);
  return pid;
}

void kill9(pid_t pid) {
  ::kill(pid, SIGKILL);
  int st = 0;
  ::waitpid(pid, &st, 0);
}

TEST(RtaiDelete, NullDeletesTheCallerAndFreesItsName) {
  RT_TASK* t = rt_task_init_schmod(nam2num("DELME"), 10, 0, 0, SCHED_OTHER, 0xFF);
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(rt_task_delete(nullptr), 0);
  EXPECT_EQ(rt_whoami(), nullptr);
  EXPECT_EQ(rt_get_adr(nam2num("DELME")), nullptr);
  EXPECT_EQ(rt_task_delete(nullptr), -EINVAL);  // no task any more
  RT_TASK* again = rt_task_init_schmod(nam2num("DELME"), 10, 0, 0, SCHED_OTHER, 0xFF);
  EXPECT_NE(again, nullptr);  // the name was not leaked
  EXPECT_EQ(rt_thread_delete(nullptr), 0);
}

TEST(RtaiDelete, AnotherThreadsTaskIsRefused) {
  std::atomic<RT_TASK*> other{nullptr};
  std::atomic<bool> done{false};
  std::thread th([&] {
    other.store(rt_task_init_schmod(nam2num("OTHER"), 10, 0, 0, SCHED_OTHER, 0xFF));
    while (!done.load()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    rt_task_delete(nullptr);
  });
  ASSERT_TRUE(eventually([&] { return other.load() != nullptr; }));
  EXPECT_EQ(rt_task_delete(other.load()), -EPERM);  // RTAI LXRT: only its own thread deletes a task
  EXPECT_EQ(rt_get_adr(nam2num("OTHER")), static_cast<void*>(other.load()));
  done.store(true);
  th.join();
  EXPECT_EQ(rt_get_adr(nam2num("OTHER")), nullptr);
}

TEST(RtaiDelete, AnotherProcesssTaskIsRefused) {
  SEM* ready = rt_sem_init(nam2num("RDY1"), 0);
  ASSERT_NE(ready, nullptr);
  const pid_t pid = child_blocking([] { return rt_task_init(nam2num("FOREIG"), 10, 0, 0) ? 0 : 1; }, "RDY1");
  ASSERT_GE(rt_sem_wait_timed(ready, ms(20'000)), 0);
  auto* foreign = static_cast<RT_TASK*>(rt_get_adr(nam2num("FOREIG")));
  ASSERT_NE(foreign, nullptr);
  EXPECT_EQ(rt_task_delete(foreign), -EPERM);
  kill9(pid);
  rt_sem_delete(ready);
}

TEST(RtaiDelete, ATaskEndingWithItsThreadIsDeleted) {
  std::thread([] { rt_task_init_schmod(nam2num("ENDS"), 10, 0, 0, SCHED_OTHER, 0xFF); }).join();  // no delete
  EXPECT_EQ(rt_get_adr(nam2num("ENDS")), nullptr);
  RT_TASK* t = rt_task_init_schmod(nam2num("ENDS"), 10, 0, 0, SCHED_OTHER, 0xFF);
  EXPECT_NE(t, nullptr);
  rt_task_delete(t);
}

// A task killed while queued on a semaphore must not be granted the next signal: the signal goes to
// a live waiter (before, the dead slot stayed queued and a new task reusing it got a phantom wake-up).
TEST(RtaiKill, AKilledWaiterLeavesNoQueuedWaiterBehind) {
  SEM* s = rt_sem_init(nam2num("KQSEM"), 0);
  SEM* ready = rt_sem_init(nam2num("RDY2"), 0);
  ASSERT_TRUE(s && ready);
  pid_t pid = 0;
  in_child([] {
    RT_TASK* t = rt_task_init(nam2num("KQWAIT"), 1, 0, 0);  // more urgent than the parent's waiter
    SEM* cs = static_cast<SEM*>(rt_get_adr(nam2num("KQSEM")));
    if (!t || !cs) return 2;
    rt_sem_signal(static_cast<SEM*>(rt_get_adr(nam2num("RDY2"))));
    rt_sem_wait(cs);  // blocks until killed
    return 3;
  }, &pid);
  ASSERT_GE(rt_sem_wait_timed(ready, ms(20'000)), 0);
  ASSERT_TRUE(eventually([&] { return rt_sem_count(s) == -1; }));  // the child is queued
  kill9(pid);
  // A new task (it may reuse the dead one's slot) waits, then one signal must wake it.
  std::atomic<int> rc{0};
  std::atomic<bool> queued{false};
  std::thread waiter([&] {
    rt_task_init_schmod(nam2num("KQNEW"), 20, 0, 0, SCHED_OTHER, 0xFF);
    queued.store(true);
    rc.store(rt_sem_wait_timed(s, ms(20'000)));
    rt_task_delete(nullptr);
  });
  ASSERT_TRUE(eventually([&] { return queued.load() && rt_sem_count(s) <= -1; }));
  EXPECT_EQ(rt_sem_signal(s), 0);
  waiter.join();
  EXPECT_LT(rc.load(), RTE_LOWERR) << "the signal went to the dead child, the live waiter timed out";
  EXPECT_EQ(rt_get_adr(nam2num("KQWAIT")), nullptr);
  rt_sem_delete(s);
  rt_sem_delete(ready);
}

// kill -9 of a receiver blocked in rt_mbx_receive (it holds the receive turn): the next receiver
// gets the turn and the bytes (it timed out with bytes waiting).
TEST(RtaiKill, AKilledBlockedReceiverReleasesTheReceiveTurn) {
  MBX* m = rt_mbx_init(nam2num("KMBX1"), 64);
  SEM* ready = rt_sem_init(nam2num("RDY3"), 0);
  ASSERT_TRUE(m && ready);
  pid_t pid = 0;
  in_child([] {
    MBX* cm = static_cast<MBX*>(rt_get_adr(nam2num("KMBX1")));
    if (!rt_task_init(nam2num("KRECV"), 5, 0, 0) || !cm) return 2;
    rt_sem_signal(static_cast<SEM*>(rt_get_adr(nam2num("RDY3"))));
    char buf[100];
    rt_mbx_receive(cm, buf, sizeof buf);  // takes the turn, waits for 100 bytes: killed first
    return 3;
  }, &pid);
  ASSERT_GE(rt_sem_wait_timed(ready, ms(20'000)), 0);
  ASSERT_TRUE(eventually([&] { return rtai_test::process_state(pid) == 'S'; }));  // blocked in the receive
  kill9(pid);
  char msg[8] = "1234567";
  ASSERT_EQ(rt_mbx_send(m, msg, 8), 0);
  char got[8] = {};
  EXPECT_EQ(rt_mbx_receive_timed(m, got, 8, ms(20'000)), 0) << "receive turn still held by the dead process";
  EXPECT_STREQ(got, "1234567");
  rt_mbx_delete(m);
  rt_sem_delete(ready);
}

// A process that dies holding objects loses them: names are free again (RTAI's latency test restarts
// after kill -9 instead of "CANNOT CREATE MAILBOX"), and a task blocked on such an object returns
// RTE_OBJREM.
TEST(RtaiKill, AKilledProcesssObjectsAreFreedAndItsWaitersReleased) {
  SEM* ready = rt_sem_init(nam2num("RDY4"), 0);
  ASSERT_NE(ready, nullptr);
  const pid_t pid = child_blocking(
      [] {
        bool ok = rt_task_init(nam2num("KTASK"), 5, 0, 0) && rt_mbx_init(nam2num("KMBX2"), 128) &&
                  rt_sem_init(nam2num("KSEM2"), 0) && rt_named_sem_init("KNSEM", 0) &&
                  rt_shm_alloc(nam2num("KSHM"), 4096, USE_VMALLOC);
        return ok ? 0 : 1;
      },
      "RDY4");
  ASSERT_GE(rt_sem_wait_timed(ready, ms(20'000)), 0);
  auto* ks = static_cast<SEM*>(rt_get_adr(nam2num("KSEM2")));
  ASSERT_NE(ks, nullptr);
  ASSERT_NE(rt_get_adr(nam2num("KMBX2")), nullptr);
  ASSERT_NE(rt_get_adr(nam2num("KSHM")), nullptr);
  std::atomic<int> rc{0};
  std::thread waiter([&] { rc.store(rt_sem_wait_timed(ks, ms(20'000))); });
  ASSERT_TRUE(eventually([&] { return rt_sem_count(ks) == -1; }));
  kill9(pid);
  waiter.join();  // released by the periodic check of blocked waiters (every 200 ms)
  EXPECT_EQ(rc.load(), RTE_OBJREM);
  EXPECT_EQ(rt_get_adr(nam2num("KTASK")), nullptr);
  EXPECT_EQ(rt_get_adr(nam2num("KMBX2")), nullptr);
  EXPECT_EQ(rt_get_adr(nam2num("KNSEM")), nullptr);
  EXPECT_EQ(rt_get_adr(nam2num("KSHM")), nullptr);
  MBX* again = rt_mbx_init(nam2num("KMBX2"), 128);  // the restarted program creates it again
  EXPECT_NE(again, nullptr);
  rt_mbx_delete(again);
  rt_sem_delete(ready);
}

// A resource semaphore owned by a killed task passes to the next waiter.
TEST(RtaiKill, AResourceOwnedByAKilledTaskPassesToTheNextWaiter) {
  SEM* res = rt_typed_sem_init(nam2num("KRES"), RESEM_RECURS, RES_SEM);
  SEM* ready = rt_sem_init(nam2num("RDY5"), 0);
  ASSERT_TRUE(res && ready);
  const pid_t pid = child_blocking(
      [] {
        if (!rt_task_init(nam2num("KOWNER"), 5, 0, 0)) return 1;
        return rt_sem_wait(static_cast<SEM*>(rt_get_adr(nam2num("KRES")))) < RTE_LOWERR ? 0 : 2;
      },
      "RDY5");
  ASSERT_GE(rt_sem_wait_timed(ready, ms(20'000)), 0);
  ASSERT_NE(rt_task_init_schmod(nam2num("KWAITR"), 10, 0, 0, SCHED_OTHER, 0xFF), nullptr);
  EXPECT_EQ(rt_sem_wait_if(res), 0);  // owned by the child
  kill9(pid);
  const int rc = rt_sem_wait_timed(res, ms(20'000));
  EXPECT_LT(rc, RTE_LOWERR) << rc;
  EXPECT_EQ(rt_sem_signal(res), 0);  // and we own it now
  rt_task_delete(nullptr);
  rt_sem_delete(res);
  rt_sem_delete(ready);
}

// rt_rpc to a task whose process is killed before it returns: RTE_OBJREM, not a hang.
TEST(RtaiKill, AnRpcToAKilledServerReturnsObjRem) {
  SEM* ready = rt_sem_init(nam2num("RDY6"), 0);
  ASSERT_NE(ready, nullptr);
  pid_t pid = 0;
  in_child([] {
    if (!rt_task_init(nam2num("KSRV"), 5, 0, 0)) return 2;
    rt_sem_signal(static_cast<SEM*>(rt_get_adr(nam2num("RDY6"))));
    unsigned long v = 0;
    rt_receive(nullptr, &v);  // takes the rpc, never returns
    for (;;) ::pause();
    return 0;
  }, &pid);
  ASSERT_GE(rt_sem_wait_timed(ready, ms(20'000)), 0);
  auto* srv = static_cast<RT_TASK*>(rt_get_adr(nam2num("KSRV")));
  ASSERT_NE(srv, nullptr);
  ASSERT_NE(rt_task_init_schmod(nam2num("KCLI"), 10, 0, 0, SCHED_OTHER, 0xFF), nullptr);
  std::atomic<RT_TASK*> rc{nullptr};
  std::thread killer([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    kill9(pid);
  });
  unsigned long reply = 0;
  rc.store(rt_rpc_timed(srv, 1, &reply, ms(20'000)));
  killer.join();
  EXPECT_EQ(rc.load(), reinterpret_cast<RT_TASK*>(RTE_OBJREM));
  rt_task_delete(nullptr);
  rt_sem_delete(ready);
}

}  // namespace
