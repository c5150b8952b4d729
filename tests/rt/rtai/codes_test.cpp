// RTAI's return codes (new error scheme, the x86 default) and the smaller semantics the issue
// lists: one time base for counts and the _ns calls, rt_shm_alloc of an existing name with size 0,
// rt_get_adr on shm taking no reference, rt_task_yield returning int, iopl in rt_task_init_schmod,
// configurable limits, replacing an unused registry of another reflex version.
#include <sys/io.h>

#include <atomic>
#include <cstdlib>
#include <string>
#include <vector>

#include "rtai_test_env.hpp"
#include "rtai_mbx.h"
#include "rtai_msg.h"
#include "rtai_sem.h"
#include "rtai_shm.h"
#include "shared/shm_region.hpp"

namespace {

using rtai_test::eventually;
using rtai_test::in_child;
using rtai_test::ms;

RT_TASK* as_task(int code) { return reinterpret_cast<RT_TASK*>(static_cast<long>(code)); }

TEST(RtaiTimeBase, NanosecondCallsAreTheCountsInNanoseconds) {
  for (int i = 0; i < 5; ++i) {
    const RTIME c0 = rt_get_time();
    const RTIME ns = rt_get_time_ns();
    const RTIME cpu = rt_get_cpu_time_ns();
    const RTIME c1 = rt_get_time();
    EXPECT_GE(ns, count2nano(c0));
    EXPECT_LE(ns, count2nano(c1));
    EXPECT_GE(cpu, ns);
    EXPECT_LE(cpu, count2nano(c1));
  }
  EXPECT_EQ(rt_get_tscnt() <= rt_get_time(), true);
}

TEST(RtaiTimeBase, SleepUntilANanosecondTargetSleepsThatLong) {
  ASSERT_NE(rt_task_init_schmod(0, 20, 0, 0, SCHED_OTHER, 0xFF), nullptr);
  constexpr RTIME kNs = 30'000'000;
  const RTIME target = rt_get_time_ns() + kNs;
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(rt_sleep_until(nano2count(target)), 0);
  const auto slept = std::chrono::steady_clock::now() - t0;
  EXPECT_GE(rt_get_time_ns(), target);
  EXPECT_GE(slept, std::chrono::nanoseconds(kNs) - std::chrono::microseconds(50));  // the same clock, not 100 ms off
  EXPECT_LT(slept, std::chrono::seconds(5));
  EXPECT_EQ(rt_sleep_until(rt_get_time() - ms(1)), RTE_TMROVRN);  // already passed
  EXPECT_EQ(rt_sleep(-ms(1)), RTE_TMROVRN);
  rt_task_delete(nullptr);
}

TEST(RtaiCodes, MailboxTimeoutsAndInvalidHandles) {
  MBX* m = rt_mbx_init(0, 4);
  ASSERT_NE(m, nullptr);
  char buf[8] = "abcd";
  EXPECT_EQ(rt_mbx_receive_timed(m, buf, 1, ms(2)), RTE_TIMOUT);
  EXPECT_EQ(rt_mbx_receive_until(m, buf, 1, rt_get_time() + ms(2)), RTE_TIMOUT);
  EXPECT_EQ(rt_mbx_send(m, buf, 4), 0);
  EXPECT_EQ(rt_mbx_send_timed(m, buf, 1, ms(2)), RTE_TIMOUT);
  EXPECT_EQ(rt_mbx_send_if(m, buf, 1), 1);   // bytes not sent
  EXPECT_EQ(rt_mbx_evdrp(m, buf, 8), 4);     // peeks 4, leaves them
  EXPECT_EQ(rt_mbx_receive_wp(m, buf, 8), 4);  // takes 4: 4 not received
  EXPECT_EQ(rt_mbx_receive(nullptr, buf, 1), RTE_OBJINV);
  EXPECT_EQ(rt_mbx_delete(m), 0);
  EXPECT_EQ(rt_mbx_send(m, buf, 1), RTE_OBJINV);
  EXPECT_EQ(rt_mbx_delete(m), -EFAULT);
}

TEST(RtaiCodes, MailboxDeletionWhileWaiting) {
  MBX* m = rt_mbx_init(0, 4);
  std::atomic<int> rc{0};
  std::atomic<bool> started{false};
  std::thread th([&] {
    char buf[4];
    started.store(true);
    rc.store(rt_mbx_receive(m, buf, 4));
  });
  ASSERT_TRUE(eventually([&] { return started.load(); }));
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  rt_mbx_delete(m);
  th.join();
  EXPECT_EQ(rc.load(), RTE_OBJREM);
}

TEST(RtaiCodes, MessagesReturnErrorsCastToTasks) {
  RT_TASK* me = rt_task_init_schmod(0, 20, 0, 0, SCHED_OTHER, 0xFF);
  ASSERT_NE(me, nullptr);
  unsigned long v = 0;
  EXPECT_EQ(rt_receive_timed(nullptr, &v, ms(2)), as_task(RTE_TIMOUT));
  EXPECT_EQ(rt_receive_until(nullptr, &v, rt_get_time() + ms(2)), as_task(RTE_TIMOUT));
  EXPECT_EQ(rt_receive_if(nullptr, &v), nullptr);
  EXPECT_EQ(rt_evdrp(nullptr, &v), nullptr);
  EXPECT_EQ(rt_send(reinterpret_cast<RT_TASK*>(&v), 1), MSG_ERR);  // not a task
  EXPECT_EQ(rt_return(reinterpret_cast<RT_TASK*>(&v), 1), MSG_ERR);
  std::atomic<RT_TASK*> peer{nullptr};
  std::atomic<bool> stop{false};
  std::thread th([&] {
    peer.store(rt_task_init_schmod(0, 30, 0, 0, SCHED_OTHER, 0xFF));
    while (!stop.load()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    rt_task_delete(nullptr);
  });
  ASSERT_TRUE(eventually([&] { return peer.load() != nullptr; }));
  EXPECT_EQ(rt_send_if(peer.load(), 1), nullptr);  // not receiving
  EXPECT_EQ(rt_send_timed(peer.load(), 1, ms(2)), as_task(RTE_TIMOUT));
  EXPECT_EQ(rt_rpc_timed(peer.load(), 1, &v, ms(2)), as_task(RTE_TIMOUT));
  EXPECT_EQ(rt_rpc_until(peer.load(), 1, &v, rt_get_time() + ms(2)), as_task(RTE_TIMOUT));
  EXPECT_EQ(rt_rpc_if(peer.load(), 1, &v), nullptr);
  EXPECT_EQ(rt_return(peer.load(), 1), nullptr);  // it waits for no return from us
  EXPECT_EQ(rt_isrpc(peer.load()), 0);
  stop.store(true);
  th.join();
  rt_task_delete(nullptr);
}

TEST(RtaiCodes, SemaphoreCodes) {
  SEM* s = rt_sem_init(0, 0);
  EXPECT_EQ(rt_sem_wait_timed(s, ms(2)), RTE_TIMOUT);
  EXPECT_EQ(rt_sem_wait(nullptr), SEM_ERR);
  EXPECT_EQ(rt_sem_signal(nullptr), RTE_OBJINV);
  SEM* chk = rt_typed_sem_init(0, RESEM_CHEKWT, RES_SEM);
  ASSERT_NE(rt_task_init_schmod(0, 20, 0, 0, SCHED_OTHER, 0xFF), nullptr);
  EXPECT_EQ(rt_sem_wait(chk), 1);
  EXPECT_EQ(rt_sem_wait(chk), RTE_DEADLOK);  // RESEM_CHEKWT: a nested wait is refused
  EXPECT_EQ(rt_sem_signal(chk), 0);
  SEM* bin = rt_typed_sem_init(0, RESEM_BINSEM, RES_SEM);
  EXPECT_EQ(rt_sem_wait(bin), 1);
  int other = -1;
  std::thread([&] { other = rt_sem_signal(bin); }).join();
  EXPECT_EQ(other, 0);  // RESEM_BINSEM: anybody may signal
  rt_task_delete(nullptr);
  rt_sem_delete(s);
  rt_sem_delete(chk);
  rt_sem_delete(bin);
}

TEST(RtaiCodes, TaskCallsOnWhatIsNoTask) {
  int not_a_task = 0;
  auto* bad = reinterpret_cast<RT_TASK*>(&not_a_task);
  EXPECT_EQ(rt_task_delete(bad), -EINVAL);
  EXPECT_EQ(rt_task_resume(bad), -EINVAL);
  EXPECT_EQ(rt_get_prio(bad), -EINVAL);
  EXPECT_EQ(rt_change_prio(bad, 1), -EINVAL);
  EXPECT_EQ(rt_task_yield(), 0);  // int, as in RTAI
}

TEST(RtaiShmSemantics, AllocOfAnExistingNameWithSizeZeroReturnsIt) {
  void* a = rt_shm_alloc(nam2num("SZERO"), 8192, USE_VMALLOC);
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(rt_shm_alloc(nam2num("SZERO"), 0, USE_VMALLOC), a);
  EXPECT_EQ(rt_shm_alloc(nam2num("SNONE"), 0, USE_VMALLOC), nullptr);  // nothing to return
  const int rc = in_child([] {
    void* c = rt_shm_alloc(nam2num("SZERO"), 0, USE_VMALLOC);  // another process, size unknown to it
    return c ? 0 : 2;
  });
  EXPECT_EQ(rc, 0);
  EXPECT_EQ(rt_shm_free(nam2num("SZERO")), 8192);
  EXPECT_EQ(rt_shm_free(nam2num("SZERO")), 8192);
}

TEST(RtaiShmSemantics, GetAdrTakesNoReference) {
  void* a = rt_shm_alloc(nam2num("SREF"), 4096, USE_VMALLOC);
  ASSERT_NE(a, nullptr);
  const int rc = in_child([] {
    void* seen = rt_get_adr(nam2num("SREF"));  // look, but take nothing
    return seen ? 0 : 2;
  });
  EXPECT_EQ(rc, 0);
  EXPECT_EQ(rt_get_adr(nam2num("SREF")), a);
  EXPECT_EQ(rt_shm_free(nam2num("SREF")), 4096);  // the only allocation: the block goes
  EXPECT_EQ(rt_get_adr(nam2num("SREF")), nullptr);
}

TEST(RtaiIopl, InitSchmodGivesPortIo) {
  const int rc = in_child([] {
    if (!rt_task_init_schmod(0, 20, 0, 0, SCHED_OTHER, 0xFF)) return 2;
    if (::iopl(3) != 0) return 77;  // the kernel refuses port I/O here: skip
    (void)inb(0x80);               // the POST diagnostic port: reading it is harmless
    return 0;
  });
  if (rc == 77) GTEST_SKIP() << "iopl(3) is refused on this machine (no CAP_SYS_RAWIO or no CONFIG_X86_IOPL_IOPERM)";
  EXPECT_EQ(rc, 0);
}

// Runs only in the fresh process RtaiLimits starts (the limits are read when a namespace is created).
TEST(RtaiLimitsChild, ATinyTaskTableAndAHugeSemaphoreTable) {
  const char* t = std::getenv("REFLEX_RTAI_MAX_TASKS");
  if (!t || std::string(t) != "3") GTEST_SKIP() << "started by RtaiLimits only";
  std::atomic<int> ok{0};
  std::atomic<int> arrived{0};
  std::vector<std::thread> ts;
  for (int i = 0; i < 5; ++i)
    ts.emplace_back([&] {
      if (rt_task_init_schmod(0, 20, 0, 0, SCHED_OTHER, 0xFF)) ++ok;
      ++arrived;
      while (arrived.load() < 5) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      rt_task_delete(nullptr);
    });
  for (auto& th : ts) th.join();
  EXPECT_EQ(ok.load(), 3);
  int made = 0;
  for (int i = 0; i < 4000; ++i) made += rt_sem_init(0, 0) != nullptr;
  EXPECT_EQ(made, 4000);
}

TEST(RtaiLimits, DefaultsAreRaisedAndConfigurable) {
  const std::string cmd = "REFLEX_RTAI_MAX_TASKS=3 REFLEX_RTAI_MAX_SEMS=5000 /proc/" + std::to_string(::getpid()) +
                          "/exe --gtest_filter=RtaiLimitsChild.* 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  char buf[256];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  EXPECT_EQ(::pclose(p), 0) << out;
  EXPECT_NE(out.find("[  PASSED  ] 1 test"), std::string::npos) << out;
  std::vector<SEM*> sems;  // the default: far more than the old 256
  for (int i = 0; i < 1000; ++i) sems.push_back(rt_sem_init(0, 0));
  for (SEM* s : sems) EXPECT_NE(s, nullptr);
  for (SEM* s : sems) rt_sem_delete(s);
}

// Runs only in the fresh process RtaiRegistry starts, in the namespace it names.
TEST(RtaiRegistryChild, MakesATaskInTheGivenNamespace) {
  if (!std::getenv("REFLEX_RTAI_TEST_NAMESPACE")) GTEST_SKIP() << "started by RtaiRegistry only";
  RT_TASK* t = rt_task_init_schmod(nam2num("NEWREG"), 20, 0, 0, SCHED_OTHER, 0xFF);
  ASSERT_NE(t, nullptr);
  rt_task_delete(t);
}

// Starts this binary in namespace `ns`; returns its exit status and output.
int run_child_in(const std::string& ns, std::string& out) {
  const std::string cmd = "REFLEX_RTAI_TEST_NAMESPACE=" + ns + " /proc/" + std::to_string(::getpid()) +
                          "/exe --gtest_filter=RtaiRegistryChild.* 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return -1;
  char buf[256];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  return ::pclose(p);
}

// A registry another reflex version left (layout version 1, its creator dead) would make every call
// fail until someone removed /dev/shm by hand: when no process maps it, it is replaced. One that a
// live process still maps is left alone (that process uses it) and the error says why.
TEST(RtaiRegistry, AnUnusedRegistryOfAnotherLayoutIsReplaced) {
  namespace shm = reflex::shm;
  const std::string ns = "reflex-rtai-test-old-" + std::to_string(::getpid());
  auto leave_old_registry = [&] {  // created by a process that then dies (_exit: no destructor unlinks)
    return in_child([&] {
      auto r = shm::Region::create(ns, "reflex.rtai", 1, 4096, shm::CreateOptions{});
      if (!r) return 1;
      new shm::Region(std::move(*r));
      return 0;
    });
  };
  ASSERT_EQ(leave_old_registry(), 0);
  ASSERT_TRUE(shm::Region::inspect(ns).stale);
  std::string out;
  EXPECT_EQ(run_child_in(ns, out), 0) << out;
  EXPECT_NE(out.find("replaced the unused registry"), std::string::npos) << out;
  EXPECT_NE(out.find("[  PASSED  ] 1 test"), std::string::npos) << out;
  EXPECT_GT(shm::Region::inspect(ns).layout_version, 1u);  // this version's registry now
  EXPECT_TRUE(shm::Region::unlink(ns));

  ASSERT_EQ(leave_old_registry(), 0);
  pid_t user = 0;
  SEM* ready = rt_sem_init(nam2num("OLDRDY"), 0);
  ASSERT_NE(ready, nullptr);
  in_child([&] {  // a live process of the old version that still has it mapped
    auto o = shm::Region::open(ns, "reflex.rtai", 1, 4096);
    rt_sem_signal(ready);
    if (!o) return 1;
    for (;;) ::pause();
  }, &user);
  ASSERT_GE(rt_sem_wait_timed(ready, ms(20'000)), 0);
  out.clear();
  EXPECT_NE(run_child_in(ns, out), 0) << out;
  EXPECT_NE(out.find("layout version 1"), std::string::npos) << out;
  EXPECT_EQ(shm::Region::inspect(ns).layout_version, 1u);  // not replaced under its user
  ::kill(user, SIGKILL);
  ::waitpid(user, nullptr, 0);
  rt_sem_delete(ready);
  EXPECT_TRUE(shm::Region::unlink(ns));
}

}  // namespace
