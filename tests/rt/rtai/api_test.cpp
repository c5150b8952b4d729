// The rest of the LXRT API RTAI programs use, with RTAI's semantics: barriers, condition variables,
// rt_poll, named objects, extended messages (in a process and across processes), suspension,
// heaps and named allocations, rt_printk, RTAI's thread helpers.
#include <sys/syscall.h>

#include <atomic>
#include <cstring>
#include <string>
#include <vector>

#include "rtai_test_env.hpp"
#include "rtai_bits.h"
#include "rtai_mbx.h"
#include "rtai_msg.h"
#include "rtai_sem.h"
#include "rtai_shm.h"
#include "rtai_tbx.h"

namespace {

using rtai_test::eventually;
using rtai_test::in_child;
using rtai_test::ms;
using rtai_test::wait_child;

TEST(RtaiBarrier, GathersTheCountGivenAtInitAndIsReusable) {
  SEM* b = rt_sem_init(0, 3);
  std::atomic<int> passed{0}, minus_one{0}, zero{0};
  for (int round = 0; round < 2; ++round) {
    std::vector<std::thread> ts;
    for (int i = 0; i < 3; ++i)
      ts.emplace_back([&] {
        const int rc = rt_sem_wait_barrier(b);
        (rc == -1 ? minus_one : zero)++;
        ++passed;
      });
    for (auto& t : ts) t.join();
  }
  EXPECT_EQ(passed.load(), 6);
  EXPECT_EQ(zero.load(), 2);       // the last arrival of each round completes it
  EXPECT_EQ(minus_one.load(), 4);  // the others waited
  rt_sem_delete(b);
}

TEST(RtaiCond, SignalWakesOneWaiterHoldingTheMutexAgain) {
  SEM* mtx = rt_typed_sem_init(0, RESEM_RECURS, RES_SEM);
  CND* c = rt_cond_init(0);
  ASSERT_TRUE(mtx && c);
  std::atomic<int> state{0}, rc{-1}, relock{-1};
  std::thread waiter([&] {
    rt_sem_wait(mtx);
    rt_sem_wait(mtx);  // recursive: the cond wait releases both levels and restores them
    state.store(1);
    rc.store(rt_cond_wait(c, mtx));
    relock.store(rt_sem_signal(mtx) == 0 && rt_sem_signal(mtx) == 0);
  });
  ASSERT_TRUE(eventually([&] { return state.load() == 1 && rt_sem_count(mtx) > 0; }));  // it released the mutex
  ASSERT_NE(rt_task_init_schmod(0, 20, 0, 0, SCHED_OTHER, 0xFF), nullptr);
  EXPECT_EQ(rt_cond_wait(c, mtx), RTE_PERM);  // not the owner
  EXPECT_EQ(rt_cond_wait_timed(c, mtx, ms(1)), RTE_PERM);
  EXPECT_EQ(rt_sem_wait(mtx), 1);
  EXPECT_EQ(rt_cond_wait_timed(c, mtx, ms(2)), RTE_TIMOUT);  // mutex released and taken back
  EXPECT_EQ(rt_cond_signal(c), 0);
  EXPECT_EQ(rt_sem_signal(mtx), 0);
  waiter.join();
  EXPECT_EQ(rc.load(), 0);
  EXPECT_EQ(relock.load(), 1);
  rt_task_delete(nullptr);
  rt_cond_delete(c);
  rt_sem_delete(mtx);
}

TEST(RtaiPoll, ReportsWhatIsReadyAndWaitsForTheFirst) {
  MBX* a = rt_mbx_init(0, 16);
  MBX* b = rt_mbx_init(0, 16);
  SEM* s = rt_sem_init(0, 0);
  char x[4] = "xyz";
  struct rt_poll_s p[3] = {{a, RT_POLL_MBX_RECV}, {b, RT_POLL_MBX_SEND}, {s, RT_POLL_SEM_WAIT_ONE}};
  EXPECT_EQ(rt_poll(p, 3, 1), 1);  // only b can be sent to
  EXPECT_EQ(p[1].what, nullptr);
  EXPECT_EQ(p[0].what, a);
  struct rt_poll_s q[2] = {{a, RT_POLL_MBX_RECV}, {s, RT_POLL_SEM_WAIT_ALL}};
  EXPECT_EQ(rt_poll(q, 2, -ms(2)), RTE_TIMOUT);
  std::thread th([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    rt_mbx_send(a, x, 4);
  });
  struct rt_poll_s r[2] = {{a, RT_POLL_MBX_RECV}, {s, RT_POLL_SEM_WAIT_ALL}};
  EXPECT_EQ(rt_poll(r, 2, 0), 1);
  th.join();
  EXPECT_EQ(r[0].what, nullptr);
  EXPECT_EQ(r[1].what, s);
  rt_mbx_delete(b);
  struct rt_poll_s d[1] = {{b, RT_POLL_MBX_RECV}};
  EXPECT_EQ(rt_poll(d, 1, 1), 1);  // deleted: reported, with the error in `what`
  EXPECT_EQ(d[0].what, reinterpret_cast<void*>(static_cast<long>(RTE_OBJREM)));
  rt_mbx_delete(a);
  rt_sem_delete(s);
}

TEST(RtaiNamed, NamedObjectsAreSharedAndFreedWithTheirLastUse) {
  SEM* s1 = rt_named_sem_init("NSHR", 2);
  SEM* s2 = rt_typed_named_sem_init("NSHR", 9, BIN_SEM);  // the existing one, a second use
  ASSERT_NE(s1, nullptr);
  EXPECT_EQ(s1, s2);
  EXPECT_EQ(rt_sem_count(s1), 2);
  const int rc = in_child([] {
    SEM* s = rt_named_sem_init("NSHR", 0);
    const int c = rt_sem_count(s);
    rt_named_sem_delete(s);
    return c == 2 ? 0 : 2;
  });
  EXPECT_EQ(rc, 0);
  EXPECT_EQ(rt_named_sem_delete(s1), 1);  // one use left
  EXPECT_EQ(rt_get_adr(nam2num("NSHR")), static_cast<void*>(s1));
  EXPECT_EQ(rt_named_sem_delete(s2), 0);
  EXPECT_EQ(rt_get_adr(nam2num("NSHR")), nullptr);
  MBX* m1 = rt_named_mbx_init("NMBXA", 32);
  MBX* m2 = rt_typed_named_mbx_init("NMBXA", 64, PRIO_Q);
  EXPECT_EQ(m1, m2);
  EXPECT_EQ(rt_named_mbx_delete(m1), 1);
  EXPECT_EQ(rt_named_mbx_delete(m2), 0);
  EXPECT_EQ(rt_get_adr(nam2num("NMBXA")), nullptr);
}

TEST(RtaiMsgX, RpcxReceivexReturnxAndSendxInOneProcess) {
  RT_TASK* srv = rt_task_init_schmod(nam2num("XSRV1"), 10, 0, 0, SCHED_OTHER, 0xFF);
  ASSERT_NE(srv, nullptr);
  std::string reply_seen, sendx_seen;
  RT_TASK* rpc_rc = nullptr;
  RT_TASK* sendx_rc = nullptr;
  std::thread cli([&] {
    rt_task_init_schmod(nam2num("XCLI1"), 20, 0, 0, SCHED_OTHER, 0xFF);
    char req[] = "question", rep[8] = {};
    rpc_rc = rt_rpcx(srv, req, rep, sizeof req, sizeof rep - 1);  // a reply longer than 7 is truncated
    reply_seen.assign(rep);
    char note[] = "fire and forget";
    sendx_rc = rt_sendx(srv, note, sizeof note);
    rt_task_delete(nullptr);
  });
  char buf[64] = {};
  long len = 0;
  RT_TASK* from = rt_receivex(nullptr, buf, sizeof buf, &len);
  ASSERT_NE(from, nullptr);
  EXPECT_EQ(len, 9);
  EXPECT_STREQ(buf, "question");
  EXPECT_TRUE(rt_isrpcx(from));
  char answer[] = "42, the answer";
  EXPECT_EQ(rt_returnx(from, answer, sizeof answer), from);
  std::memset(buf, 0, sizeof buf);
  ASSERT_TRUE(eventually([&] { return rt_evdrpx(nullptr, buf, 4, &len) != nullptr; }));  // peek: still queued
  EXPECT_EQ(len, 4);
  EXPECT_EQ(rt_receivex(from, buf, sizeof buf, &len), from);
  sendx_seen.assign(buf);
  cli.join();
  EXPECT_EQ(rpc_rc, srv);
  EXPECT_EQ(reply_seen, "42, the");
  EXPECT_EQ(sendx_rc, srv);
  EXPECT_EQ(sendx_seen, "fire and forget");
  rt_task_delete(nullptr);
}

TEST(RtaiMsgX, RpcxBetweenProcesses) {
  SEM* ready = rt_sem_init(nam2num("XRDY"), 0);
  pid_t pid = 0;
  in_child([] {
    if (!rt_task_init(nam2num("XSRV2"), 10, 0, 0)) return 2;
    rt_sem_signal(static_cast<SEM*>(rt_get_adr(nam2num("XRDY"))));
    char buf[32] = {};
    long len = 0;
    RT_TASK* from = rt_receivex(nullptr, buf, sizeof buf, &len);
    if (!from || len != 6 || std::strcmp(buf, "hello") != 0) return 3;
    char out[] = "world!";
    return rt_returnx(from, out, sizeof out) == from ? 0 : 4;
  }, &pid);
  ASSERT_GE(rt_sem_wait_timed(ready, ms(20'000)), 0);
  ASSERT_NE(rt_task_init_schmod(0, 20, 0, 0, SCHED_OTHER, 0xFF), nullptr);
  auto* srv = static_cast<RT_TASK*>(rt_get_adr(nam2num("XSRV2")));
  char req[] = "hello", rep[16] = {};
  EXPECT_EQ(rt_rpcx_timed(srv, req, rep, sizeof req, sizeof rep, ms(20'000)), srv);
  EXPECT_STREQ(rep, "world!");
  EXPECT_EQ(wait_child(pid), 0);
  rt_task_delete(nullptr);
  rt_sem_delete(ready);
}

TEST(RtaiSuspend, DepthCountsAndAResumeBeforeTheSuspendCancelsIt) {
  RT_TASK* me = rt_task_init_schmod(0, 20, 0, 0, SCHED_OTHER, 0xFF);
  ASSERT_NE(me, nullptr);
  EXPECT_EQ(rt_task_resume(me), 0);    // depth -1
  EXPECT_EQ(rt_task_suspend(me), 0);   // cancelled: does not block
  EXPECT_EQ(rt_task_suspend_if(me), 0);
  EXPECT_EQ(rt_task_suspend_timed(me, ms(2)), RTE_TIMOUT);
  EXPECT_EQ(rt_task_suspend_until(me, rt_get_time() - ms(1)), RTE_TMROVRN);
  std::atomic<RT_TASK*> t{nullptr};
  std::atomic<int> rc{-1};
  std::thread th([&] {
    t.store(rt_task_init_schmod(0, 30, 0, 0, SCHED_OTHER, 0xFF));
    rc.store(rt_task_suspend(nullptr));
    rt_task_delete(nullptr);
  });
  ASSERT_TRUE(eventually([&] { return t.load() != nullptr; }));
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_EQ(rc.load(), -1);  // still suspended
  EXPECT_EQ(rt_task_resume(t.load()), 0);
  th.join();
  EXPECT_EQ(rc.load(), 0);  // RTAI: the depth after the resume
  rt_task_delete(nullptr);
}

TEST(RtaiSuspend, SuspendingAnotherTaskStopsItAtItsNextWait) {
  std::atomic<RT_TASK*> t{nullptr};
  std::atomic<int> loops{0};
  std::atomic<bool> stop{false};
  std::thread th([&] {
    t.store(rt_task_init_schmod(0, 30, 0, 0, SCHED_OTHER, 0xFF));
    rt_task_make_periodic(nullptr, rt_get_time(), ms(1));
    while (!stop.load()) {
      rt_task_wait_period();
      ++loops;
    }
    rt_task_delete(nullptr);
  });
  ASSERT_TRUE(eventually([&] { return loops.load() > 3; }));
  EXPECT_EQ(rt_task_suspend(t.load()), 1);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const int frozen = loops.load();
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_LE(loops.load(), frozen + 1);  // at most the wait it was in
  stop.store(true);
  EXPECT_EQ(rt_task_resume(t.load()), 0);
  th.join();
}

TEST(RtaiHeap, GlobalHeapAndNamedBlocksAreSharedByName) {
  void* g = rt_global_heap_open();
  ASSERT_NE(g, nullptr);
  auto* a = static_cast<int*>(rt_named_malloc(nam2num("HBLK"), 256));
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(a[0], 0);  // zero-filled
  a[3] = 33;
  EXPECT_EQ(rt_named_malloc(nam2num("HBLK"), 256), a);  // a second use
  const int rc = in_child([] {
    rt_global_heap_open();
    auto* c = static_cast<int*>(rt_named_malloc(nam2num("HBLK"), 256));
    return c && c[3] == 33 ? 0 : 2;
  });
  EXPECT_EQ(rc, 0);
  void* p = rt_malloc(1000);
  void* q = rt_malloc(1000);
  ASSERT_TRUE(p && q);
  EXPECT_NE(p, q);
  rt_free(p);
  rt_free(q);
  rt_named_free(a);
  rt_named_free(a);
  void* h = rt_heap_open(nam2num("MYHEAP"), 64 * 1024, 0);
  ASSERT_NE(h, nullptr);
  void* x = rt_halloc(100);
  EXPECT_NE(x, nullptr);
  EXPECT_EQ(rt_get_name(x), nam2num("MYHEAP"));  // inside that heap's block
  rt_hfree(x);
  EXPECT_EQ(rt_heap_close(nam2num("MYHEAP"), h), 64 * 1024);
}

TEST(RtaiBits, WaitersAreReleasedWhenTheirTestHoldsAndApplyTheirExitFunction) {
  BITS* b = rt_bits_init(nam2num("BITS1"), 0xF0);
  ASSERT_NE(b, nullptr);
  unsigned long seen = 0;
  EXPECT_EQ(rt_bits_wait_if(b, ALL_SET, 0x30, CLR_BITS, 0x10, &seen), 1);  // holds: exit applied
  EXPECT_EQ(seen, 0xF0ul);
  EXPECT_EQ(rt_get_bits(b), 0xE0ul);
  EXPECT_EQ(rt_bits_wait_if(b, ANY_SET, 0x0F, NOP_BITS, 0, &seen), 0);
  EXPECT_EQ(rt_bits_wait_timed(b, ALL_SET, 0x01, NOP_BITS, 0, ms(2), &seen), BITS_TIMOUT);
  std::atomic<int> rc{-1};
  std::atomic<unsigned long> got{0};
  std::thread th([&] {
    unsigned long m = 0;
    rc.store(rt_bits_wait(b, ALL_SET_AND_ANY_CLR, 0x3ul | (0x100ul << 32), SET_BITS, 0x1000, &m));
    got.store(m);
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_EQ(rt_bits_signal(b, SET_BITS, 0x1), 0xE1ul);  // not yet: 0x2 missing
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_EQ(rc.load(), -1);
  EXPECT_EQ(rt_bits_signal(b, SET_BITS, 0x2), 0xE3ul);
  th.join();
  EXPECT_EQ(rc.load(), 0);
  EXPECT_EQ(got.load(), 0xE3ul);
  EXPECT_EQ(rt_get_bits(b), 0x10E3ul);  // the waiter's exit function
  EXPECT_EQ(rt_bits_reset(b, 0), 0x10E3ul);
  EXPECT_EQ(rt_bits_delete(b), 0);
}

// rt_force_task_soft(pid), as RTAI's makesoft uses it: another task (here another thread) is put
// back to its soft policy at once; a pid without a task gives NULL.
TEST(RtaiForceSoft, AHardTaskIsMadeSoftFromOutside) {
  if (!rtai_test::fifo_permitted())
    GTEST_SKIP() << "SCHED_FIFO is not permitted here (run as root or grant CAP_SYS_NICE / ulimit -r 99)";
  std::atomic<pid_t> tid{0};
  std::atomic<RT_TASK*> task{nullptr};
  std::atomic<bool> done{false};
  std::thread th([&] {
    task.store(rt_task_init_schmod(nam2num("FSOFT"), 10, 0, 0, SCHED_OTHER, 0xFF));
    rt_make_hard_real_time();
    tid.store(static_cast<pid_t>(::syscall(SYS_gettid)));
    while (!done.load()) rt_sleep(ms(1));
    rt_task_delete(nullptr);
  });
  ASSERT_TRUE(eventually([&] { return tid.load() != 0; }));
  ASSERT_EQ(rt_is_hard_real_time(task.load()), 1);
  EXPECT_EQ(::sched_getscheduler(tid.load()), SCHED_FIFO);
  EXPECT_EQ(rt_force_task_soft(tid.load()), task.load());
  EXPECT_EQ(rt_is_hard_real_time(task.load()), 0);
  EXPECT_EQ(::sched_getscheduler(tid.load()), SCHED_OTHER);  // the policy it was given at init
  EXPECT_EQ(rt_force_task_soft(::getppid()), nullptr);       // no task there
  done.store(true);
  th.join();
}

TEST(RtaiThreads, CreateInitJoinAndPrintk) {
  struct Arg {
    std::atomic<int> ran{0};
  } arg;
  const long th = rt_thread_create(reinterpret_cast<void*>(+[](void* p) -> void* {
                                     RT_TASK* t = rt_thread_init(nam2num("THR1"), 5, 0, SCHED_OTHER, 0xFF);
                                     static_cast<Arg*>(p)->ran.store(t ? 1 : 2);
                                     rt_printk("thread %s says %d\n", "THR1", 42);
                                     rt_thread_delete(t);
                                     return nullptr;
                                   }),
                                   &arg, 0);
  ASSERT_NE(th, 0);
  EXPECT_EQ(rt_thread_join(th), 0);
  EXPECT_EQ(arg.ran.load(), 1);
  EXPECT_EQ(rt_get_adr(nam2num("THR1")), nullptr);
  EXPECT_EQ(rt_printk("%s", ""), 0);
  EXPECT_EQ(rt_printk("%d", 12345), 5);
}

// Message queues (rtai_tbx.h): priority order (FIFO among equals), the _if and _timed answers,
// messages larger than a slot (the queue's pool), peeking with rt_msg_evdrp, a blocked receiver
// woken by a send, deletion waking a blocked receiver with RTE_OBJREM.
TEST(RtaiMsgq, PriorityOrderIfTimedAndPool) {
  RT_MSGQ* q = rt_msgq_init(nam2num("MQ1"), 4, 8);
  ASSERT_NE(q, nullptr);
  int prio = -1;
  char buf[64] = {};
  EXPECT_EQ(rt_msg_receive_if(q, buf, 8, &prio), 8);  // empty
  EXPECT_EQ(rt_msg_receive_timed(q, buf, 8, &prio, ms(5)), RTE_TIMOUT);
  EXPECT_EQ(rt_msg_send(q, const_cast<char*>("low"), 4, 5), 0);
  EXPECT_EQ(rt_msg_send(q, const_cast<char*>("hi1"), 4, 1), 0);
  EXPECT_EQ(rt_msg_send(q, const_cast<char*>("hi2"), 4, 1), 0);
  char big[40];
  std::memset(big, 'x', sizeof big);
  big[39] = 0;
  EXPECT_EQ(rt_msg_send(q, big, 40, 3), 0);  // larger than a slot
  EXPECT_EQ(rt_msg_send_if(q, const_cast<char*>("full"), 5, 1), 5);  // all 4 slots used
  EXPECT_EQ(rt_msg_send_timed(q, const_cast<char*>("full"), 5, 1, ms(5)), RTE_TIMOUT);
  EXPECT_EQ(rt_msg_evdrp(q, buf, 8, &prio), 0);
  EXPECT_STREQ(buf, "hi1");
  const char* order[] = {"hi1", "hi2", nullptr, "low"};
  const int prios[] = {1, 1, 3, 5};
  for (int k = 0; k < 4; ++k) {
    std::memset(buf, 0, sizeof buf);
    EXPECT_EQ(rt_msg_receive(q, buf, k == 2 ? 40 : 8, &prio), k == 2 ? 0 : 4);  // bytes not received
    EXPECT_EQ(prio, prios[k]);
    if (order[k]) EXPECT_STREQ(buf, order[k]);
    else EXPECT_EQ(std::memcmp(buf, big, 40), 0);
  }
  EXPECT_EQ(rt_get_adr(nam2num("MQ1")), static_cast<void*>(q));
  EXPECT_EQ(rt_msgq_delete(q), 0);
}

TEST(RtaiMsgq, BlockedReceiverIsWokenBySendAndByDeletion) {
  RT_MSGQ* q = rt_msgq_init(nam2num("MQ2"), 2, 16);
  ASSERT_NE(q, nullptr);
  std::atomic<int> first{-100}, second{-100};
  char got[16] = {};
  std::thread rx([&] {
    int prio = 0;
    first.store(rt_msg_receive(q, got, 16, &prio));
    char again[16];
    second.store(rt_msg_receive(q, again, 16, &prio));
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_EQ(rt_msg_send(q, const_cast<char*>("hello"), 6, 2), 0);
  ASSERT_TRUE(eventually([&] { return first.load() != -100; }));
  EXPECT_EQ(first.load(), 10);  // 16 asked, 6 received
  EXPECT_STREQ(got, "hello");
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_EQ(rt_msgq_delete(q), 0);
  ASSERT_TRUE(eventually([&] { return second.load() != -100; }));
  EXPECT_EQ(second.load(), RTE_OBJREM);
  rx.join();
}

// A broadcast reaches every receiver waiting at that moment (their count is returned); with no
// receiver waiting it reaches none and queues nothing.
TEST(RtaiMsgq, BroadcastReachesEveryWaitingReceiver) {
  RT_MSGQ* q = rt_msgq_init(nam2num("MQ3"), 2, 16);
  ASSERT_NE(q, nullptr);
  EXPECT_EQ(rt_msg_broadcast(q, const_cast<char*>("none"), 5, 1), 0);
  char buf[16];
  EXPECT_EQ(rt_msg_receive_if(q, buf, 16, nullptr), 16);  // nothing was queued
  std::atomic<int> done{0}, ok{0};
  std::vector<std::thread> rx;
  for (int k = 0; k < 3; ++k)
    rx.emplace_back([&] {
      char got[16] = {};
      if (rt_msg_receive_timed(q, got, 16, nullptr, ms(20000)) == 12 && std::strcmp(got, "all") == 0) ++ok;
      ++done;
    });
  SEM* received = static_cast<SEM*>(rt_get_adr((std::uint64_t{0xB0u + 2} << 56) | nam2num("MQ3")));
  SEM* receivers = static_cast<SEM*>(rt_get_adr((std::uint64_t{0xB0u} << 56) | nam2num("MQ3")));
  ASSERT_NE(received, nullptr);
  ASSERT_NE(receivers, nullptr);
  ASSERT_TRUE(eventually([&] { return rt_sem_count(received) + rt_sem_count(receivers) == -3; }));
  EXPECT_EQ(rt_msg_broadcast(q, const_cast<char*>("all"), 4, 1), 3);
  for (auto& t : rx) t.join();
  EXPECT_EQ(done.load(), 3);
  EXPECT_EQ(ok.load(), 3);
  EXPECT_EQ(rt_msg_receive_if(q, buf, 16, nullptr), 16);  // taken by all three, then gone
  EXPECT_EQ(rt_msgq_delete(q), 0);
}

}  // namespace
