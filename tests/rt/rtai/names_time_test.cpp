// nam2num/num2nam (RTAI's base-40 six-character names), counts <-> ns, registry lookups in one process.
#include <cctype>
#include <cstdlib>
#include <cstring>

#include "rtai_test_env.hpp"
#include "rtai_fifos.h"
#include "rtai_mbx.h"
#include "rtai_sem.h"
#include "rtai_shm.h"

namespace {

TEST(RtaiNames, KnownValuesFollowRtaiEncoding) {
  EXPECT_EQ(nam2num("A"), 10ul + 2);             // letters start at 10, plus RTAI's offset 2
  EXPECT_EQ(nam2num("a"), nam2num("A"));         // case-insensitive
  EXPECT_EQ(nam2num("10"), 1ul * 40 + 0 + 2);    // base 40
  EXPECT_EQ(nam2num("_@."), ((36ul * 40) + 37) * 40 + 38 + 2);
  EXPECT_EQ(nam2num(""), 0xFFFFFFFFul);
  EXPECT_EQ(nam2num("ABCDEFGH"), nam2num("ABCDEF"));  // six characters at most
  EXPECT_EQ(nam2num("$$$$$$") + 2, MAX_NAM2NUM);
}

TEST(RtaiNames, RoundTrip) {
  const char* names[] = {"TASK1", "SEM", "MBX_A", "Z", "A.B@C", "ZZZZZZ", "$$$$$$", "9X"};
  for (const char* n : names) {
    char back[7];
    num2nam(nam2num(n), back);
    std::string up(n);
    for (auto& c : up) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    EXPECT_EQ(std::string(back), up) << n;
  }
  char lower[7];
  num2nam(nam2num("abc"), lower);
  EXPECT_STREQ(lower, "ABC");  // RTAI always converts back to upper case
  char bad[7];
  num2nam(MAX_NAM2NUM, bad);
  EXPECT_STREQ(bad, "|null|");
}

TEST(RtaiTime, CountsAndNanosecondsConvertBothWays) {
  for (RTIME ns : {RTIME{1'000}, RTIME{1'000'000}, RTIME{50'000'000}, RTIME{3'000'000'000}}) {
    const RTIME c = nano2count(ns);
    EXPECT_GT(c, 0);
    const RTIME back = count2nano(c);
    EXPECT_LE(std::llabs(back - ns), 2 + ns / 1'000'000) << ns;  // rounding of the fixed-point scale only
  }
  const RTIME t0 = rt_get_time(), n0 = rt_get_time_ns();
  const RTIME t1 = rt_get_time(), n1 = rt_get_time_ns();
  EXPECT_LE(t0, t1);
  EXPECT_LE(n0, n1);
  EXPECT_EQ(start_rt_timer(0), 0);  // oneshot: the argument is returned
  rt_set_periodic_mode();
  EXPECT_EQ(start_rt_timer(static_cast<int>(nano2count(1'000'000))), nano2count(1'000'000));
  rt_set_oneshot_mode();
  stop_rt_timer();
}

TEST(RtaiRegistry, NamedObjectsAreFoundByNameAndNamesAreUnique) {
  SEM* s = rt_sem_init(nam2num("NSEM"), 0);
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(rt_get_adr(nam2num("NSEM")), static_cast<void*>(s));
  EXPECT_EQ(rt_get_name(s), nam2num("NSEM"));
  EXPECT_EQ(rt_sem_init(nam2num("NSEM"), 0), nullptr);  // taken
  EXPECT_EQ(rt_mbx_init(nam2num("NSEM"), 64), nullptr);  // unique across kinds
  MBX* m = rt_mbx_init(nam2num("NMBX"), 64);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(rt_get_adr(nam2num("NMBX")), static_cast<void*>(m));
  EXPECT_EQ(rt_get_adr(nam2num("NONE")), nullptr);
  EXPECT_NE(rt_get_name(nullptr), rt_get_name(nullptr));  // made-up names are unique
  EXPECT_EQ(rt_sem_delete(s), 0);
  EXPECT_EQ(rt_get_adr(nam2num("NSEM")), nullptr);
  EXPECT_EQ(rt_sem_delete(s), -EFAULT);  // RTAI LXRT: no semaphore any more
  EXPECT_EQ(rt_mbx_delete(m), 0);
}

TEST(RtaiRegistry, TaskHandleIsPerThread) {
  RT_TASK* t = rt_task_init_schmod(nam2num("MAIN"), 10, 0, 0, SCHED_OTHER, 0xFF);
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(rt_whoami(), t);
  EXPECT_EQ(rt_get_adr(nam2num("MAIN")), static_cast<void*>(t));
  EXPECT_EQ(rt_get_prio(t), 10);
  EXPECT_EQ(rt_task_init(nam2num("MAIN2"), 1, 0, 0), t);  // RTAI: a thread that is a task gets it back
  RT_TASK* other = nullptr;
  std::thread([&] { other = rt_task_init_schmod(nam2num("MAIN"), 1, 0, 0, SCHED_OTHER, 0xFF); }).join();
  EXPECT_EQ(other, nullptr);  // name taken
  EXPECT_EQ(rt_task_delete(t), 0);
  EXPECT_EQ(rt_whoami(), nullptr);
  EXPECT_EQ(rt_get_adr(nam2num("MAIN")), nullptr);
}

TEST(RtaiShm, SameNameSameMemoryZeroFilled) {
  auto* a = static_cast<int*>(rtai_malloc(nam2num("SHM1"), 4096));
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(a[0], 0);
  a[10] = 1234;
  auto* b = static_cast<int*>(rt_shm_alloc(nam2num("SHM1"), 4096, USE_VMALLOC));
  EXPECT_EQ(a, b);
  EXPECT_EQ(rt_get_adr(nam2num("SHM1")), static_cast<void*>(a));
  EXPECT_EQ(rt_get_name(a + 5), nam2num("SHM1"));
  EXPECT_EQ(rt_shm_free(nam2num("SHM1")), 4096);
  EXPECT_EQ(a[10], 1234);  // still mapped: one user left
  EXPECT_EQ(rtai_free(nam2num("SHM1"), a), 4096);
  EXPECT_EQ(rt_shm_free(nam2num("SHM1")), 0);  // no longer mapped here
}

TEST(RtaiKernelOnly, InterruptHandlersSaySoWithAnError) {
  EXPECT_EQ(rt_request_irq(5, nullptr, nullptr, 0), REFLEX_RTAI_ENOSYS);
  EXPECT_EQ(rt_release_irq(5), REFLEX_RTAI_ENOSYS);
  EXPECT_EQ(rt_irq_wait(5), -ENOSYS);
  EXPECT_EQ(rt_request_irq_task(5, nullptr, RT_IRQ_TASK, 0), -ENOSYS);
  EXPECT_EQ(rtai_lxrt(BIDX, 8, GET_TIME, nullptr).i[LOW], -ENOSYS);
  EXPECT_LT(REFLEX_RTAI_ENOSYS, 0);
}

TEST(RtaiKernelOnly, FifosSaySoWithAnError) {
  char buf[8] = {};
  EXPECT_EQ(rtf_create(3, 1000), -ENOSYS);
  EXPECT_EQ(rtf_put(3, buf, 8), -ENOSYS);
  EXPECT_EQ(rtf_get(3, buf, 8), -ENOSYS);
  EXPECT_EQ(rtf_destroy(3), -ENOSYS);
}

}  // namespace
