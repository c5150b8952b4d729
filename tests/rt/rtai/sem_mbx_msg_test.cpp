// Semaphores, mailboxes and intertask messages between threads of one process: return codes of
// the _if/_timed/_until variants, binary and resource semantics, deletion while waiting, and
// priority-ordered wake-ups (checked as a sequence).
#include <atomic>
#include <cstring>
#include <vector>

#include "rtai_test_env.hpp"
#include "rtai_mbx.h"
#include "rtai_msg.h"
#include "rtai_sem.h"

namespace {

using rtai_test::eventually;
using rtai_test::ms;

TEST(RtaiSem, WaitIfAndTimedReturnCodes) {
  SEM* s = rt_sem_init(nam2num("S1"), 2);
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(rt_sem_wait_if(s), 2);   // count before the take
  EXPECT_EQ(rt_sem_wait(s), 1);
  EXPECT_EQ(rt_sem_wait_if(s), 0);   // not available: <= 0, unchanged
  EXPECT_EQ(rt_sem_count(s), 0);
  EXPECT_EQ(rt_sem_wait_timed(s, ms(5)), RTE_TIMOUT);
  EXPECT_EQ(rt_sem_count(s), 0);     // restored after the timeout
  EXPECT_EQ(rt_sem_wait_until(s, rt_get_time() - ms(1)), RTE_TIMOUT);  // deadline already passed
  EXPECT_EQ(rt_sem_signal(s), 0);
  EXPECT_EQ(rt_sem_wait_timed(s, ms(1000)), 1);
  EXPECT_TRUE(rt_is_reterr(RTE_TIMOUT));
  EXPECT_FALSE(rt_is_reterr(rt_sem_count(s)));
  EXPECT_EQ(rt_sem_delete(s), 0);
}

TEST(RtaiSem, BinaryNeverCountsAboveOne) {
  SEM* s = rt_typed_sem_init(nam2num("B1"), 5, BIN_SEM);
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(rt_sem_count(s), 1);
  rt_sem_signal(s);
  rt_sem_signal(s);
  EXPECT_EQ(rt_sem_count(s), 1);
  EXPECT_EQ(rt_sem_wait_if(s), 1);
  EXPECT_LE(rt_sem_wait_if(s), 0);
  rt_sem_delete(s);
}

TEST(RtaiSem, ResourceIsOwnedAndRecursive) {
  SEM* s = rt_typed_sem_init(nam2num("R1"), 1, RES_SEM);
  ASSERT_NE(s, nullptr);
  ASSERT_NE(rt_task_init_schmod(0, 20, 0, 0, SCHED_OTHER, 0xFF), nullptr);
  EXPECT_EQ(rt_sem_wait(s), 1);
  EXPECT_EQ(rt_sem_wait(s), 2);  // recursion depth
  int other_signal = 0, other_if = 1;
  std::thread([&] {
    other_signal = rt_sem_signal(s);  // not the owner
    other_if = rt_sem_wait_if(s);
  }).join();
  EXPECT_EQ(other_signal, RTE_PERM);
  EXPECT_LE(other_if, 0);
  EXPECT_EQ(rt_sem_signal(s), 0);
  EXPECT_EQ(rt_sem_signal(s), 0);  // released
  std::thread([&] { other_if = rt_sem_wait_if(s); }).join();
  EXPECT_EQ(other_if, 1);
  rt_task_delete(rt_whoami());
  rt_sem_delete(s);
}

TEST(RtaiSem, DeleteWakesWaitersWithObjRem) {
  SEM* s = rt_sem_init(nam2num("D1"), 0);
  ASSERT_NE(s, nullptr);
  int rc = 0;
  std::thread waiter([&] { rc = rt_sem_wait(s); });
  ASSERT_TRUE(eventually([&] { return rt_sem_count(s) == -1; }));  // blocked: RTAI counts waiters negatively
  EXPECT_EQ(rt_sem_delete(s), 0);
  waiter.join();
  EXPECT_EQ(rc, RTE_OBJREM);
}

TEST(RtaiSem, WaitersWakeInPriorityOrderFifoAmongEquals) {
  SEM* s = rt_sem_init(nam2num("P1"), 0);
  ASSERT_NE(s, nullptr);
  const int prios[] = {30, 10, 20, 10};  // RTAI: lower is more urgent
  std::atomic<int> woke{-1};
  std::vector<std::thread> ts;
  for (int i = 0; i < 4; ++i) {
    ts.emplace_back([&, i] {
      ASSERT_NE(rt_task_init_schmod(0, prios[i], 0, 0, SCHED_OTHER, 0xFF), nullptr);
      rt_sem_wait(s);
      woke.store(i);
      rt_task_delete(rt_whoami());
    });
    ASSERT_TRUE(eventually([&] { return rt_sem_count(s) == -(i + 1); }));  // queue in a known order
  }
  std::vector<int> order;
  for (int k = 0; k < 4; ++k) {
    woke.store(-1);
    rt_sem_signal(s);
    ASSERT_TRUE(eventually([&] { return woke.load() >= 0; }));
    order.push_back(woke.load());
  }
  for (auto& t : ts) t.join();
  EXPECT_EQ(order, (std::vector<int>{1, 3, 2, 0}));
  rt_sem_delete(s);
}

TEST(RtaiMbx, SendReceiveIfTimedAndOverwrite) {
  MBX* m = rt_mbx_init(nam2num("M1"), 8);
  ASSERT_NE(m, nullptr);
  char buf[16] = {};
  EXPECT_EQ(rt_mbx_send(m, const_cast<char*>("abcd"), 4), 0);
  EXPECT_EQ(rt_mbx_send_if(m, const_cast<char*>("efghi"), 5), 5);  // does not fit: nothing sent
  EXPECT_EQ(rt_mbx_send_wp(m, const_cast<char*>("efghi"), 5), 1);  // what fits: 1 byte not sent
  EXPECT_EQ(rt_mbx_send_timed(m, const_cast<char*>("xy"), 2, ms(5)), RTE_TIMOUT);  // full until the timeout
  EXPECT_EQ(rt_mbx_receive_if(m, buf, 9), 9);  // only 8 there: nothing received
  EXPECT_EQ(rt_mbx_receive(m, buf, 8), 0);
  EXPECT_EQ(std::string(buf, 8), "abcdefgh");
  EXPECT_EQ(rt_mbx_receive_timed(m, buf, 1, ms(5)), RTE_TIMOUT);  // empty until the timeout
  EXPECT_EQ(rt_mbx_receive_wp(m, buf, 4), 4);
  EXPECT_EQ(rt_mbx_ovrwr_send(m, const_cast<char*>("12345678"), 8), 0);
  EXPECT_EQ(rt_mbx_ovrwr_send(m, const_cast<char*>("AB"), 2), 0);  // drops the 2 oldest bytes
  std::memset(buf, 0, sizeof buf);
  EXPECT_EQ(rt_mbx_receive_wp(m, buf, 16), 8);
  EXPECT_STREQ(buf, "345678AB");
  EXPECT_EQ(rt_mbx_send(nullptr, buf, 1), RTE_OBJINV);
  EXPECT_EQ(rt_mbx_delete(m), 0);
}

TEST(RtaiMbx, BlockingSendLargerThanTheBufferStreamsThrough) {
  MBX* m = rt_mbx_init(nam2num("M2"), 16);
  ASSERT_NE(m, nullptr);
  std::vector<char> out(1000), in(1000);
  for (size_t i = 0; i < out.size(); ++i) out[i] = static_cast<char>(i * 7);
  int sent = -1;
  std::thread tx([&] { sent = rt_mbx_send(m, out.data(), 1000); });
  EXPECT_EQ(rt_mbx_receive(m, in.data(), 1000), 0);
  tx.join();
  EXPECT_EQ(sent, 0);
  EXPECT_EQ(in, out);
  rt_mbx_delete(m);
}

TEST(RtaiMbx, DeleteReleasesABlockedReceiverWithObjRem) {
  MBX* m = rt_mbx_init(nam2num("M3"), 4);
  ASSERT_NE(m, nullptr);
  ASSERT_EQ(rt_mbx_send(m, const_cast<char*>("abc"), 3), 0);
  int rc = 0;
  char buf[8] = {};
  std::thread rx([&] { rc = rt_mbx_receive(m, buf, 8); });  // takes "abc", then waits for 5 more
  // 4 more bytes fit only once the receiver has taken "abc" (so it is blocked for 5 more).
  ASSERT_TRUE(eventually([&] { return rt_mbx_send_if(m, const_cast<char*>("wxyz"), 4) == 0; }));
  EXPECT_EQ(rt_mbx_delete(m), 0);  // before or after the receiver took "wxyz": it must return either way
  rx.join();
  EXPECT_EQ(rc, RTE_OBJREM);  // RTAI NEWERR: deleted while waiting, whatever part had arrived
  EXPECT_EQ(std::string(buf, 3), "abc");
  EXPECT_EQ(rt_mbx_send(m, buf, 1), RTE_OBJINV);
}

TEST(RtaiMsg, SendReceiveRpcReturnBetweenThreads) {
  RT_TASK* me = rt_task_init_schmod(nam2num("SRV"), 10, 0, 0, SCHED_OTHER, 0xFF);
  ASSERT_NE(me, nullptr);
  unsigned long msg = 0;
  EXPECT_EQ(rt_receive_if(nullptr, &msg), nullptr);  // nobody sending
  EXPECT_EQ(rt_receive_timed(nullptr, &msg, ms(5)), reinterpret_cast<RT_TASK*>(RTE_TIMOUT));
  RT_TASK* client = nullptr;
  unsigned long reply = 0;
  RT_TASK* rpc_ret = nullptr;
  RT_TASK* send_if_ret = me;
  std::atomic<int> step{0};
  std::thread c([&] {
    client = rt_task_init_schmod(nam2num("CLI"), 20, 0, 0, SCHED_OTHER, 0xFF);
    send_if_ret = rt_send_if(me, 1);  // server is not receiving yet
    step.store(1);
    EXPECT_EQ(rt_send(me, 7), me);
    rpc_ret = rt_rpc(me, 21, &reply);
    rt_task_delete(client);
  });
  ASSERT_TRUE(eventually([&] { return step.load() == 1; }));
  RT_TASK* from = rt_receive(nullptr, &msg);
  EXPECT_EQ(msg, 7ul);
  EXPECT_EQ(from, rt_get_adr(nam2num("CLI")));
  from = rt_receive(from, &msg);
  EXPECT_EQ(msg, 21ul);
  EXPECT_TRUE(rt_isrpc(from));
  EXPECT_EQ(rt_return(from, msg * 2), from);
  c.join();
  EXPECT_EQ(send_if_ret, nullptr);
  EXPECT_EQ(rpc_ret, me);
  EXPECT_EQ(reply, 42ul);
  EXPECT_EQ(rt_send_timed(me, 1, ms(1)), MSG_ERR);  // to itself: refused
  rt_task_delete(me);
}

}  // namespace
