// The PMAN C API with real processes: this test is the master (CAMBADA's master tester's role),
// pman_test_slave processes are the slaves (its slave tester's). Observed activation ticks are
// compared with the one release rule; precedences, deadline misses, QoS updates through
// linux_sched_fifo, timing changes now and at the next activation, error codes, several tables
// per process, a crashed master's table, dead slaves, the trace file, garbage indices.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "linux_side/pman/include/pman.h"
#include "linux_side/pman/pman_layout.hpp"
#include "rt/dispatch/precedence.hpp"
#include "rt/dispatch/release_rule.hpp"
#include "shared/shm_region.hpp"

extern char** environ;

namespace fs = std::filesystem;
namespace P = reflex::pman;
using namespace std::chrono_literals;

namespace {

int g_qos_calls = 0;
int count_qos(int) {
  ++g_qos_calls;
  return 0;
}

std::vector<char> name_buf(const std::string& s) { return std::vector<char>(s.c_str(), s.c_str() + s.size() + 1); }

class Pman : public ::testing::Test {
 protected:
  void SetUp() override {
    static int counter = 0;
    prefix_ = "reflex.pman.test" + std::to_string(::getpid()) + ".";
    ::setenv("REFLEX_PMAN_PREFIX", prefix_.c_str(), 1);
    key_ = static_cast<key_t>(0x200000 + (::getpid() & 0xffff) * 64 + counter++);
    dir_ = fs::temp_directory_path() / ("reflex-pman-test-" + std::to_string(::getpid()) + "-" + std::to_string(key_));
    fs::create_directories(dir_);
    g_qos_calls = 0;
  }
  void TearDown() override {
    while (p_table) PMAN_close(PMAN_CLFREE);
    for (pid_t p : slaves_) reap(p);
    std::error_code ec;
    fs::remove_all(dir_, ec);
    ::unsetenv("AGENT");
  }

  // The master: a new table, then back to normal scheduling (PMAN_NEW made us SCHED_FIFO 99).
  int master(void* qos = reinterpret_cast<void*>(&count_qos), int qos_size = sizeof(int), key_t key = 0) {
    const int rc = PMAN_init2(key ? key : key_, key ? key : key_, qos, qos_size, PMAN_NEW);
    sched_param sp{};
    ::sched_setscheduler(0, SCHED_OTHER, &sp);
    return rc;
  }
  int add(const std::string& name, int period, int phase, int deadline_us = 1'000'000, int prio = 10) {
    auto n = name_buf(name);
    return PMAN_procadd(n.data(), PMAN_NOPID, period, phase, deadline_us, &prio, sizeof prio);
  }
  pid_t slave(const std::string& name, int work_ms = 0) {
    char key[32];
    std::snprintf(key, sizeof key, "0x%x", static_cast<unsigned>(key_));
    const std::string out = (dir_ / (name + ".out")).string(), work = std::to_string(work_ms);
    std::vector<char*> argv = {const_cast<char*>(REFLEX_PMAN_SLAVE), key, const_cast<char*>(name.c_str()),
                               const_cast<char*>(work.c_str()), nullptr};
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    pid_t pid = -1;
    EXPECT_EQ(::posix_spawn(&pid, REFLEX_PMAN_SLAVE, &fa, nullptr, argv.data(), environ), 0);
    posix_spawn_file_actions_destroy(&fa);
    slaves_.push_back(pid);
    return pid;
  }
  static void reap(pid_t p) {
    for (int i = 0; i < 300; ++i) {
      if (::waitpid(p, nullptr, WNOHANG) != 0) return;
      std::this_thread::sleep_for(10ms);
    }
    ::kill(p, SIGKILL);
    ::waitpid(p, nullptr, 0);
  }
  int index_of(const std::string& name) const {
    for (int i = 0; i < PROC_TABLE_SIZE; ++i)
      if (name == p_table->proc[i].PROC_name) return i;
    return -1;
  }
  const PROC_TYPE& proc(const std::string& name) const { return p_table->proc[index_of(name)]; }
  const P::ProcExt& ext(const std::string& name) const { return P::layout_of(p_table)->ext.proc[index_of(name)]; }
  bool wait_attached(const std::vector<std::string>& names) {
    for (int i = 0; i < 1000; ++i) {
      bool all = true;
      for (const auto& n : names) all = all && proc(n).PROC_id != PMAN_NOPID;
      if (all) return true;
      std::this_thread::sleep_for(5ms);
    }
    return false;
  }
  // Every released instance finished and nothing is about to be released (a locked snapshot).
  bool settled() const {
    PROC_TYPE p;
    for (int r = PMAN_query(&p, 1); r == 0; r = PMAN_query(&p, 0)) {
      if (p.PROC_id == PMAN_NOPID) continue;
      if (p.PROC_status == PROC_S_READY || p.PROC_status == PROC_S_ACTIV) return false;
      if (p.PROC_status == PROC_S_PEND && reflex::dispatch::precedences_met(p.PROC_pred_mask, p.PROC_pred_met)) return false;
    }
    return true;
  }
  void tick_and_settle(int n = 1) {
    for (int k = 0; k < n; ++k) {
      ASSERT_EQ(PMAN_tick(), 0);
      int i = 0;
      while (!settled() && i++ < 1000) std::this_thread::sleep_for(5ms);
      ASSERT_TRUE(settled()) << "slaves did not finish within 5 s";
    }
  }
  // The ticks each slave reported, after the slaves ended.
  std::map<std::string, std::vector<int>> finish() {
    PMAN_close(PMAN_CLFREE);
    for (pid_t p : slaves_) reap(p);
    slaves_.clear();
    std::map<std::string, std::vector<int>> r;
    for (const auto& e : fs::directory_iterator(dir_)) {
      if (e.path().extension() != ".out") continue;
      std::ifstream f(e.path());
      std::string name, tick;
      while (f >> name >> tick)
        if (name != "attached") r[name].push_back(std::stoi(tick));
    }
    return r;
  }
  static std::vector<int> expected(int ticks, int period, int phase) {
    std::vector<int> v;
    for (int t = 0; t < ticks; ++t)
      if (reflex::dispatch::is_released(static_cast<std::uint64_t>(t), static_cast<std::uint64_t>(period),
                                        static_cast<std::uint64_t>(phase)))
        v.push_back(t);
    return v;
  }

  std::string prefix_;
  key_t key_ = 0;
  fs::path dir_;
  std::vector<pid_t> slaves_;
};

}  // namespace

TEST_F(Pman, ActivationsFollowTheOneReleaseRule) {
  ASSERT_EQ(master(), 0);
  const struct {
    const char* name;
    int period, phase;
  } ps[] = {{"a", 1, 0}, {"b", 2, 1}, {"c", 4, 3}, {"d", 3, 5}};
  for (const auto& p : ps) ASSERT_EQ(add(p.name, p.period, p.phase), 0);
  for (const auto& p : ps) slave(p.name);
  ASSERT_TRUE(wait_attached({"a", "b", "c", "d"}));
  tick_and_settle(16);
  EXPECT_EQ(P::layout_of(p_table)->ext.ticks, 16u);
  EXPECT_EQ(proc("d").PROC_nact, expected(16, 3, 5).size());
  EXPECT_EQ(g_qos_calls, 4) << "the QoS function runs once per process, at its first activation";
  auto got = finish();
  for (const auto& p : ps) EXPECT_EQ(got[p.name], expected(16, p.period, p.phase)) << p.name;
  EXPECT_EQ(got["d"].front(), 5) << "not released before its phase (CAMBADA's % would release tick 2)";
}

TEST_F(Pman, APredecessorsEpilogueReleasesItsSuccessor) {
  ASSERT_EQ(master(), 0);
  ASSERT_EQ(add("slave1", 1, 0), 0);
  ASSERT_EQ(add("slave2", 1, 0), 0);
  ASSERT_EQ(add("every2", 2, 0), 0);
  ASSERT_EQ(add("after2", 1, 0), 0);
  char s1[] = "slave1", s2[] = "slave2", e2[] = "every2", a2[] = "after2";
  ASSERT_EQ(PMAN_prec_add(s1, s2), 0);
  ASSERT_EQ(PMAN_prec_add(e2, a2), 0);
  slave("slave1", 20);
  slave("slave2");
  slave("every2");
  slave("after2");
  ASSERT_TRUE(wait_attached({"slave1", "slave2", "every2", "after2"}));
  tick_and_settle(6);
  // slave2 is due every tick but always released after slave1's epilogue of that tick.
  std::vector<char> order;
  const int i1 = index_of("slave1"), i2 = index_of("slave2");
  for (int k = p_table->evt_firstindex; k != p_table->evt_lastindex; k = (k + 1) % PMAN_TRACE_SIZE) {
    const auto& ev = p_table->evt_trace[k];
    if (ev.pindex == i1) order.push_back(ev.etype == 'R' ? 'r' : 'e');
    if (ev.pindex == i2) order.push_back(static_cast<char>(ev.etype));
  }
  EXPECT_EQ(std::string(order.begin(), order.end()), "reREreREreREreREreREreRE");
  EXPECT_EQ(ext("slave2").precedence_waits, 6u);
  // after2 is due every tick, but its predecessor runs every other tick: it runs with it.
  EXPECT_EQ(ext("after2").overruns, 2u);  // due again at ticks 2 and 4 while still waiting
  auto got = finish();
  EXPECT_EQ(got["slave2"], expected(6, 1, 0));
  EXPECT_EQ(got["after2"], expected(6, 2, 0));
}

TEST_F(Pman, DeadlineMissesAreCountedOncePerInstance) {
  ASSERT_EQ(master(), 0);
  ASSERT_EQ(add("slow", 1, 0, 5'000), 0);
  ASSERT_EQ(add("fast", 1, 0, 10'000'000), 0);
  slave("slow", 40);
  slave("fast");
  ASSERT_TRUE(wait_attached({"slow", "fast"}));
  tick_and_settle(4);
  EXPECT_EQ(proc("slow").PROC_ndm, 4u);
  EXPECT_EQ(proc("fast").PROC_ndm, 0u);
  EXPECT_EQ(proc("slow").PROC_nact, 4u);
  // Still running at a tick that does not release it: the miss is seen then (while it runs), and
  // its late epilogue does not count it again.
  char slow[] = "slow";
  ASSERT_EQ(PMAN_msgupd(slow, 2, 0, 1'000, PMAN_UPD_PERIOD | PMAN_UPD_DEADLINE), 0);
  ASSERT_EQ(PMAN_tick(), 0);  // tick 4: released
  std::this_thread::sleep_for(10ms);
  ASSERT_EQ(PMAN_tick(), 0);  // tick 5: not due, still running, 1 ms deadline long gone
  EXPECT_EQ(proc("slow").PROC_ndm, 5u);
  for (int i = 0; i < 200 && !settled(); ++i) std::this_thread::sleep_for(5ms);
  ASSERT_TRUE(settled());
  EXPECT_EQ(proc("slow").PROC_ndm, 5u);
  EXPECT_EQ(ext("slow").overruns, 0u);
}

TEST_F(Pman, QosFunctionRunsInTheMasterAtActivationAndOnUpdates) {
  ASSERT_EQ(master(reinterpret_cast<void*>(&linux_sched_fifo)), 0);
  ASSERT_EQ(add("rt", 1, 0, 1'000'000, 10), 0);
  const pid_t pid = slave("rt");
  ASSERT_TRUE(wait_attached({"rt"}));
  sched_param sp{};
  EXPECT_EQ(::sched_getscheduler(pid), SCHED_OTHER) << "not before its first activation";
  tick_and_settle();
  ASSERT_EQ(::sched_getscheduler(pid), SCHED_FIFO);
  ASSERT_EQ(::sched_getparam(pid, &sp), 0);
  EXPECT_EQ(sp.sched_priority, 10);
  char rt[] = "rt";
  int prio = 12;
  ASSERT_EQ(PMAN_QoSupd(rt, &prio, sizeof prio, PMAN_UPD_IMEDIATE), 0);
  ::sched_getparam(pid, &sp);
  EXPECT_EQ(sp.sched_priority, 12) << "immediate in the master's process";
  prio = 14;
  ASSERT_EQ(PMAN_QoSupd(rt, &prio, sizeof prio, PMAN_UPD_ONNEXTACT), 0);
  ::sched_getparam(pid, &sp);
  EXPECT_EQ(sp.sched_priority, 12);
  tick_and_settle();
  ::sched_getparam(pid, &sp);
  EXPECT_EQ(sp.sched_priority, 14);
  EXPECT_EQ(ext("rt").qos_updates, 3u);
  EXPECT_EQ(PMAN_QoSupd(rt, &prio, sizeof prio, 7), -3);
  EXPECT_EQ(PMAN_QoSupd(rt, &prio, 1000, PMAN_UPD_IMEDIATE), -5);
}

TEST_F(Pman, TimingChangesApplyNowOrAtTheNextActivation) {
  ASSERT_EQ(master(), 0);
  ASSERT_EQ(add("next", 4, 1), 0);
  ASSERT_EQ(add("now", 2, 0), 0);
  slave("next");
  slave("now");
  ASSERT_TRUE(wait_attached({"next", "now"}));
  char next[] = "next", now[] = "now";
  tick_and_settle(2);                                                           // ticks 0, 1
  ASSERT_EQ(PMAN_msgupd(next, 3, 0, 0, PMAN_UPD_PERIOD | PMAN_UPD_PHASE | PMAN_UPD_ONNEXTACT), 0);
  tick_and_settle(2);                                                           // ticks 2, 3
  EXPECT_EQ(proc("next").PROC_period, 4) << "held until its next activation (tick 5)";
  ASSERT_EQ(PMAN_msgupd(now, 5, 0, 0, PMAN_UPD_PERIOD), 0);                     // now: before tick 4
  EXPECT_EQ(proc("now").PROC_period, 5);
  tick_and_settle(10);                                                          // ticks 4..13
  EXPECT_EQ(proc("next").PROC_period, 3);
  EXPECT_EQ(proc("next").PROC_phase, 0);
  EXPECT_EQ(ext("next").timing_changes, 1u);
  EXPECT_EQ(ext("now").timing_changes, 1u);
  int updates = 0;
  for (int k = p_table->evt_firstindex; k != p_table->evt_lastindex; k = (k + 1) % PMAN_TRACE_SIZE)
    updates += p_table->evt_trace[k].etype == 'U';
  EXPECT_EQ(updates, 2) << "changes are traced";
  EXPECT_EQ(PMAN_msgupd(now, 1, 0, 0, PMAN_UPD_PERIOD | PMAN_UPD_IMEDIATE | PMAN_UPD_ONNEXTACT), -3);
  EXPECT_EQ(PMAN_msgupd(now, 0, 0, 0, PMAN_UPD_PERIOD), -3);
  EXPECT_EQ(PMAN_msgupd(now, 1, -1, 0, PMAN_UPD_PHASE), -3);
  EXPECT_EQ(PMAN_msgupd(now, 1, 0, 0, 0), -3) << "no attribute";
  char nobody[] = "nobody";
  EXPECT_EQ(PMAN_msgupd(nobody, 1, 0, 0, PMAN_UPD_PERIOD), -2);
  auto got = finish();
  EXPECT_EQ(got["next"], (std::vector<int>{1, 5, 6, 9, 12}));
  EXPECT_EQ(got["now"], (std::vector<int>{0, 2, 5, 10}));
}

TEST_F(Pman, ErrorCodesAndLimits) {
  PROC_TYPE q{};
  char a[] = "a", b[] = "b", x[] = "x";
  EXPECT_EQ(PMAN_procadd(a, 0, 1, 0, 1, nullptr, 0), -1);  // no table
  EXPECT_EQ(PMAN_tick(), -1);
  EXPECT_EQ(PMAN_release(), -1);
  EXPECT_EQ(PMAN_epilogue(a), -1);
  EXPECT_EQ(PMAN_print(), -1);
  EXPECT_EQ(PMAN_close(PMAN_CLLEAVE), -1);
  EXPECT_EQ(PMAN_query(nullptr, 1), -2);
  EXPECT_EQ(PMAN_query(&q, 1), -1);
  EXPECT_EQ(master(nullptr, 1000), -4);
  ASSERT_EQ(master(), 0);
  EXPECT_EQ(master(), -1) << "the table's master is running (this process)";
  EXPECT_EQ(add("a", 1, 0), 0);
  EXPECT_EQ(add("a", 1, 0), -3);
  EXPECT_EQ(add("p0", 0, 0), -6);
  EXPECT_EQ(add("p0", 1, -1), -6);
  EXPECT_EQ(add("p0", 1, 0, 0), -6);
  EXPECT_EQ(add(std::string(40, 'n'), 1, 0), -6);
  std::vector<char> big(300, 1);
  EXPECT_EQ(PMAN_procadd(b, 0, 1, 0, 1, big.data(), 300), -5);
  EXPECT_EQ(add("b", 1, 0), 0);
  EXPECT_EQ(PMAN_prec_add(x, b), -2);
  EXPECT_EQ(PMAN_prec_add(a, x), -3);
  EXPECT_EQ(PMAN_prec_add(a, b), 0);
  EXPECT_EQ(PMAN_prec_add(b, a), -5) << "a cycle would never release";
  EXPECT_EQ(PMAN_prec_add(a, a), -5);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(add("s" + std::to_string(i), 1, 0), 0);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(PMAN_prec_add(a, name_buf("s" + std::to_string(i)).data()), 0);
  EXPECT_EQ(PMAN_prec_add(a, name_buf("s4").data()), -4) << "a has 5 successors already";
  for (int i = 7; i < PROC_TABLE_SIZE; ++i) EXPECT_EQ(add("f" + std::to_string(i), 1, 0), 0);
  EXPECT_EQ(add("one-too-many", 1, 0), -2);
  EXPECT_EQ(p_table->nprocs, PROC_TABLE_SIZE);
  int n = 0;
  for (int r = PMAN_query(&q, 1); r == 0; r = PMAN_query(&q, 0)) ++n;
  EXPECT_EQ(n, PROC_TABLE_SIZE);
  EXPECT_EQ(PMAN_procdel(b), 0);
  EXPECT_EQ(proc("a").PROC_succ_index[0], PMAN_NOINDEX) << "a deleted process leaves no precedence behind";
  EXPECT_EQ(PMAN_procdel(b), -2);
  EXPECT_EQ(PMAN_attach(b, 1), -2);
  EXPECT_EQ(PMAN_deattach(b), -2);
  EXPECT_EQ(PMAN_epilogue(b), -2);
  EXPECT_EQ(PMAN_close(9), -4);
  EXPECT_EQ(PMAN_close(PMAN_CLFREE), 0);
  EXPECT_EQ(p_table, nullptr);
  EXPECT_FALSE(reflex::shm::Region::inspect(prefix_ + [&] {
                 char k[32];
                 std::snprintf(k, sizeof k, "0x%x", static_cast<unsigned>(key_));
                 return std::string(k);
               }()).exists);
}

TEST_F(Pman, AttachWithoutATableFailsAndLeavesNoTable) {
  EXPECT_EQ(PMAN_init2(key_, key_, nullptr, 0, PMAN_ATTACH), -1);
  EXPECT_EQ(p_table, nullptr);
  EXPECT_EQ(PMAN_close(PMAN_CLFREE), -1) << "CAMBADA's slaves call this after a failed attach";
  EXPECT_EQ(PMAN_init2(key_, key_, nullptr, 0, 7), -1);
}

TEST_F(Pman, InitOffsetsTheKeysByTheAgentNumber) {
  ::setenv("AGENT", "3", 1);
  ASSERT_EQ(PMAN_init(key_, key_, reinterpret_cast<void*>(&count_qos), sizeof(int), PMAN_NEW), 0);
  sched_param sp{};
  ::sched_setscheduler(0, SCHED_OTHER, &sp);
  char k[32];
  std::snprintf(k, sizeof k, "0x%x", static_cast<unsigned>(key_ + 6));
  EXPECT_TRUE(reflex::shm::Region::inspect(prefix_ + k).exists);
  EXPECT_EQ(P::layout_of(p_table)->ext.shm_key, key_ + 6);
  PMAN_close(PMAN_CLFREE);
  ::setenv("AGENT", "CAMBADA_3", 1);
  EXPECT_EQ(PMAN_init(key_, key_, nullptr, 0, PMAN_ATTACH), -1);
  ::unsetenv("AGENT");
  EXPECT_EQ(PMAN_init(key_, key_, nullptr, 0, PMAN_ATTACH), -1) << "no abort without $AGENT";
}

TEST_F(Pman, SeveralTablesInOneProcessWithSaveAndSwitch) {
  ASSERT_EQ(master(), 0);
  pman_save_ids(1);
  ASSERT_EQ(master(reinterpret_cast<void*>(&count_qos), sizeof(int), key_ + 1000), 0);
  pman_save_ids(2);
  pman_switch_id(1);
  ASSERT_EQ(add("one", 1, 0), 0);
  pman_switch_id(2);
  ASSERT_EQ(add("two", 1, 0), 0);
  pman_switch_id(1);
  PROC_TYPE q{};
  ASSERT_EQ(PMAN_query(&q, 1), 0);
  EXPECT_STREQ(q.PROC_name, "one");
  EXPECT_EQ(PMAN_query(&q, 0), 1);
  EXPECT_EQ(PMAN_close(PMAN_CLFREE), 0);
  pman_switch_id(2);
  ASSERT_EQ(PMAN_query(&q, 1), 0);
  EXPECT_STREQ(q.PROC_name, "two");
  EXPECT_EQ(PMAN_close(PMAN_CLFREE), 0);
}

TEST_F(Pman, ACrashedMastersTableIsReplacedAndDeadSlavesDetached) {
  const pid_t m = ::fork();
  ASSERT_GE(m, 0);
  if (m == 0) {  // a master that dies with its table
    if (PMAN_init2(key_, key_, nullptr, sizeof(int), PMAN_NEW) < -3) ::_exit(1);
    int prio = 1;
    char a[] = "ghost";
    PMAN_procadd(a, PMAN_NOPID, 1, 0, 100, &prio, sizeof prio);
    ::_exit(0);
  }
  ::waitpid(m, nullptr, 0);
  ASSERT_EQ(master(), 0);
  EXPECT_EQ(p_table->nprocs, 0);
  ASSERT_EQ(add("victim", 1, 0), 0);
  ASSERT_EQ(add("quitter", 1, 0), 0);
  const pid_t v = slave("victim");
  const pid_t q = slave("quitter");
  ASSERT_TRUE(wait_attached({"victim", "quitter"}));
  ::kill(v, SIGKILL);
  ::waitpid(v, nullptr, 0);
  tick_and_settle();  // the quitter's instance finishes before it is deleted
  EXPECT_EQ(proc("victim").PROC_id, PMAN_NOPID) << "a slave that no longer exists is detached";
  char quitter[] = "quitter";
  ASSERT_EQ(PMAN_procdel(quitter), 0);  // SIGINTs it
  int st = 0;
  ASSERT_EQ(::waitpid(q, &st, 0), q);
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0);
}

TEST_F(Pman, TraceSaveWritesCambadasFormatAndGarbageIndicesAreIgnored) {
  ASSERT_EQ(master(), 0);
  ASSERT_EQ(add("slave1", 1, 0), 0);
  slave("slave1");
  ASSERT_TRUE(wait_attached({"slave1"}));
  tick_and_settle(3);
  const auto cwd = fs::current_path();
  fs::current_path(dir_);
  EXPECT_EQ(PMAN_trace_save(), 0);
  EXPECT_EQ(PMAN_trace_save(), -2) << "emptied";
  fs::current_path(cwd);
  std::string text;
  for (const auto& e : fs::directory_iterator(dir_))
    if (e.path().string().find("-trace.txt") != std::string::npos) {
      std::stringstream ss;
      ss << std::ifstream(e.path()).rdbuf();
      text = ss.str();
    }
  EXPECT_NE(text.find("    PName , PInd,EVT,      Instant\n"), std::string::npos) << text;
  EXPECT_NE(text.find("    slave1,    0, R ,"), std::string::npos) << text;
  EXPECT_NE(text.find("    slave1,    0, E ,"), std::string::npos) << text;
  // Indices in the table are never trusted.
  p_table->evt_lastindex = 123456789;
  p_table->evt_firstindex = -5;
  p_table->proc[0].PROC_succ_index[0] = 999;
  p_table->proc[0].PROC_succ_index[1] = -77;
  tick_and_settle(2);
  EXPECT_EQ(PMAN_print_prec(), 0);
  EXPECT_EQ(proc("slave1").PROC_nact, 5u);
}

TEST_F(Pman, PrintFitsEightyColumns) {
  ASSERT_EQ(master(), 0);
  ASSERT_EQ(add("a_rather_long_process_name_here", 800, 200, 99999, 15), 0);
  std::fflush(stdout);
  const auto path = dir_ / "print.txt";
  const int saved = ::dup(1);
  FILE* f = std::fopen(path.c_str(), "w");
  ::dup2(::fileno(f), 1);
  PMAN_print();
  PMAN_print_prec();
  std::fflush(stdout);
  ::dup2(saved, 1);
  ::close(saved);
  std::fclose(f);
  std::ifstream in(path);
  int lines = 0;
  for (std::string l; std::getline(in, l); ++lines) EXPECT_LE(l.size(), 80u) << l;
  EXPECT_GE(lines, 5);
}
