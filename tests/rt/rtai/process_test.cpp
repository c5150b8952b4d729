// Named objects across processes (fork): a semaphore created here is found by name and signalled
// from a child, mailbox bytes and intertask messages (rpc/return) cross the process boundary,
// named shm maps the same memory, and unprivileged children degrade best-effort (or refuse when
// REFLEX_RT_STRICT=1) with a message instead of failing silently.
#include <sys/resource.h>
#include <sys/wait.h>

#include <cstring>

#include "rtai_test_env.hpp"
#include "rtai_mbx.h"
#include "rtai_msg.h"
#include "rtai_sem.h"
#include "rtai_shm.h"

namespace {

using rtai_test::in_child;
using rtai_test::ms;
using rtai_test::wait_child;

TEST(RtaiProcess, ChildFindsAndSignalsSemaphoreAndSendsThroughMailbox) {
  SEM* s = rt_sem_init(nam2num("XSEM"), 0);
  MBX* m = rt_mbx_init(nam2num("XMBX"), 32);
  ASSERT_NE(s, nullptr);
  ASSERT_NE(m, nullptr);
  pid_t pid = 0;
  in_child([] {
    SEM* cs = static_cast<SEM*>(rt_get_adr(nam2num("XSEM")));
    MBX* cm = static_cast<MBX*>(rt_get_adr(nam2num("XMBX")));
    if (!cs || !cm) return 2;
    if (rt_get_name(cs) != nam2num("XSEM")) return 3;
    char msg[64];
    for (int i = 0; i < 64; ++i) msg[i] = static_cast<char>('a' + i % 26);
    if (rt_mbx_send(cm, msg, 64) != 0) return 4;  // twice the buffer: blocks on the parent's receive
    return rt_sem_signal(cs) == 0 ? 0 : 5;
  }, &pid);
  char got[64] = {};
  EXPECT_EQ(rt_mbx_receive_timed(m, got, 64, ms(20'000)), 0);
  EXPECT_EQ(got[0], 'a');
  EXPECT_EQ(got[63], static_cast<char>('a' + 63 % 26));
  const int rc = rt_sem_wait_timed(s, ms(20'000));
  EXPECT_GE(rc, 0);
  EXPECT_LT(rc, RTE_LOWERR);
  EXPECT_EQ(wait_child(pid), 0);
  rt_sem_delete(s);
  rt_mbx_delete(m);
}

TEST(RtaiProcess, WaitTimesOutWhenTheOtherProcessDoesNotSignal) {
  SEM* s = rt_typed_sem_init(nam2num("XSEM2"), 0, BIN_SEM);
  ASSERT_NE(s, nullptr);
  const int rc = in_child([] {
    SEM* cs = static_cast<SEM*>(rt_get_adr(nam2num("XSEM2")));
    if (!cs) return 2;
    if (rt_sem_wait_if(cs) > 0) return 3;
    if (rt_sem_wait_timed(cs, ms(5)) != RTE_TIMOUT) return 4;
    return 0;
  });
  EXPECT_EQ(rc, 0);
  EXPECT_EQ(rt_sem_count(s), 0);  // the child's timed-out wait restored the count
  rt_sem_delete(s);
}

TEST(RtaiProcess, RpcToATaskOfAnotherProcess) {
  SEM* ready = rt_sem_init(nam2num("READY"), 0);
  ASSERT_NE(ready, nullptr);
  pid_t pid = 0;
  in_child([] {
    RT_TASK* srv = rt_task_init_schmod(nam2num("XSRV"), 5, 0, 0, SCHED_OTHER, 0xFF);
    if (!srv) return 2;
    rt_sem_signal(static_cast<SEM*>(rt_get_adr(nam2num("READY"))));
    unsigned long v = 0;
    RT_TASK* from = rt_receive(nullptr, &v);  // plain send first
    if (!from || v != 5) return 3;
    from = rt_receive(nullptr, &v);
    if (!from || !rt_isrpc(from)) return 4;
    if (rt_return(from, v * 2) != from) return 5;
    rt_task_delete(srv);
    return 0;
  }, &pid);
  ASSERT_GE(rt_sem_wait_timed(ready, ms(20'000)), 0);
  auto* srv = static_cast<RT_TASK*>(rt_get_adr(nam2num("XSRV")));
  ASSERT_NE(srv, nullptr);
  ASSERT_NE(rt_task_init_schmod(nam2num("XCLI"), 6, 0, 0, SCHED_OTHER, 0xFF), nullptr);
  EXPECT_EQ(rt_send(srv, 5), srv);
  unsigned long reply = 0;
  EXPECT_EQ(rt_rpc(srv, 21, &reply), srv);
  EXPECT_EQ(reply, 42ul);
  EXPECT_EQ(wait_child(pid), 0);
  rt_task_delete(rt_whoami());
  rt_sem_delete(ready);
}

TEST(RtaiProcess, NamedShmIsTheSameMemoryInBothProcesses) {
  auto* p = static_cast<volatile int*>(rtai_malloc(nam2num("XSHM"), 8192));
  ASSERT_NE(p, nullptr);
  p[100] = 17;
  const int rc = in_child([] {
    auto* c = static_cast<volatile int*>(rtai_malloc(nam2num("XSHM"), 8192));
    if (!c || c[100] != 17) return 2;
    c[101] = 99;
    rtai_free(nam2num("XSHM"), c);
    return 0;
  });
  EXPECT_EQ(rc, 0);
  EXPECT_EQ(p[101], 99);
  EXPECT_EQ(rtai_free(nam2num("XSHM"), p), 8192);
  EXPECT_EQ(rt_get_adr(nam2num("XSHM")), nullptr);  // last user gone: removed
}

TEST(RtaiProcess, TasksOfDeadProcessesDisappearFromTheRegistry) {
  const int rc = in_child([] { return rt_task_init(nam2num("GHOST"), 1, 0, 0) ? 0 : 2; });  // exits without delete
  ASSERT_EQ(rc, 0);
  EXPECT_EQ(rt_get_adr(nam2num("GHOST")), nullptr);
  RT_TASK* t = nullptr;
  std::thread([&] { t = rt_task_init_schmod(nam2num("GHOST"), 1, 0, 0, SCHED_OTHER, 0xFF); }).join();
  EXPECT_NE(t, nullptr);  // the name is free again
  EXPECT_EQ(rt_get_adr(nam2num("GHOST")), nullptr);  // and that task ended with its thread
}

TEST(RtaiProcess, UnprivilegedChildIsBestEffortOrRefusedWhenStrict) {
  if (::geteuid() != 0) GTEST_SKIP() << "needs root to drop privileges in a child (setuid to nobody)";
  const int rc = in_child([] {
    const rlimit none{0, 0};
    ::setrlimit(RLIMIT_RTPRIO, &none);  // rlimits survive setuid: make sure FIFO is really refused
    if (::setgid(65534) != 0 || ::setuid(65534) != 0) return 2;  // nobody: no CAP_SYS_NICE, RLIMIT_RTPRIO 0
    ::unsetenv("REFLEX_RT_STRICT");
    RT_TASK* t = rt_task_init_schmod(nam2num("UNPRIV"), 1, 0, 0, SCHED_FIFO, 0x1);
    if (!t) return 3;                 // best-effort: continues
    rt_make_hard_real_time();
    if (rt_is_hard_real_time(t)) return 4;  // and says it is not hard
    rt_task_delete(t);
    ::setenv("REFLEX_RT_STRICT", "1", 1);
    if (rt_task_init_schmod(nam2num("UNPRV2"), 1, 0, 0, SCHED_FIFO, 0x1) != nullptr) return 5;  // strict: refused
    return 0;
  });
  EXPECT_EQ(rc, 0);
}

}  // namespace
