// A PMAN master and its slaves written against CAMBADA's pman.h (in the manner of CAMBADA's master
// and slave testers), built with nothing but an installed reflex and `pkg-config reflex-pman`: the
// master loads pman.conf, slave1 precedes slave2, and every activation, precedence and count is
// checked; then the same slaves under `reflex-pman master`.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "tests/linux_side/rtdb/installed/installed_prefix.hpp"

namespace fs = std::filesystem;
using reflex::test::sh;

namespace {

class PmanInstalled : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { prefix_ = new reflex::test::InstalledPrefix(REFLEX_BUILD_DIR); }
  static void TearDownTestSuite() {
    delete prefix_;
    prefix_ = nullptr;
  }
  void SetUp() override {
    ASSERT_TRUE(prefix_->ok()) << prefix_->log();
    work_ = prefix_->dir() / "pman";
    fs::create_directories(work_);
    fs::copy(REFLEX_INSTALLED_SRC, work_, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
    // Unique table names: other suites may run PMAN tables with the same keys at the same time.
    env_ = prefix_->env() + "REFLEX_PMAN_PREFIX=reflex.pman.test-inst" + std::to_string(::getpid()) + ". AGENT=1 ";
  }
  std::string in(const std::string& cmd) const { return "cd '" + work_.string() + "' && " + env_ + cmd; }
  // Runs the two slaves in the background and then `master`; returns master's output and the
  // activation ticks each slave printed.
  std::pair<reflex::test::Sh, std::map<std::string, std::vector<int>>> run(const std::string& master) {
    for (const char* s : {"slave1 15", "slave2 0", "every3 0"}) {
      const std::string name = std::string(s).substr(0, 6);
      auto r = sh(in("./slave " + std::string(s) + " > " + name + ".out 2> " + name + ".err & echo $!"));
      EXPECT_EQ(r.code, 0) << r.out;
      slaves_.push_back(static_cast<pid_t>(std::stol(r.out)));
    }
    auto m = sh(in(master));
    for (pid_t p : slaves_) {  // PMAN_close(PMAN_CLFREE) SIGINTs them; never leave one behind
      for (int i = 0; i < 300 && ::kill(p, 0) == 0; ++i) ::usleep(10000);
      ::kill(p, SIGKILL);
    }
    slaves_.clear();
    std::map<std::string, std::vector<int>> ticks;
    for (const char* name : {"slave1", "slave2", "every3"}) {
      std::istringstream f(sh("cat '" + (work_ / (std::string(name) + ".out")).string() + "'").out);
      std::string n;
      int t = 0;
      while (f >> n >> t) ticks[n].push_back(t);
    }
    return {m, ticks};
  }
  static inline reflex::test::InstalledPrefix* prefix_ = nullptr;
  fs::path work_;
  std::string env_;
  std::vector<pid_t> slaves_;
};

std::vector<int> upto(int n, int period, int phase) {
  std::vector<int> v;
  for (int t = phase; t < n; t += period) v.push_back(t);
  return v;
}

// A slave prints the table's tick when it runs, not the tick that released it: on a loaded
// machine a release (a successor's above all) may run after the next tick, and a VM stall of a few
// ticks runs once for them (PMAN does not queue releases). So: in order, each at or after its
// due tick, none before the first due, at most two missing.
::testing::AssertionResult once_per_due_tick(const std::vector<int>& got, int n, int period, int phase) {
  const auto due = upto(n, period, phase);
  if (got.size() > due.size() || got.size() + 2 < due.size())
    return ::testing::AssertionFailure() << got.size() << " activations, " << due.size() << " due";
  for (std::size_t k = 0; k < got.size(); ++k)
    if (got[k] < due[k] || got[k] > n || (k > 0 && got[k] < got[k - 1]))
      return ::testing::AssertionFailure() << "activation " << k << " ran at tick " << got[k] << ", due at " << due[k];
  return ::testing::AssertionSuccess();
}

// The master's own count of a process's activations ("proc NAME nact N ndm 0"): all due ones,
// at most two fewer on a loaded machine (see once_per_due_tick), no deadline missed.
::testing::AssertionResult master_counted(const std::string& out, const std::string& name, int due) {
  const auto at = out.find("proc " + name + " nact ");
  if (at == std::string::npos) return ::testing::AssertionFailure() << "no line for " << name;
  int nact = -1, ndm = -1;
  if (std::sscanf(out.c_str() + at + 5 + name.size(), " nact %d ndm %d", &nact, &ndm) != 2)
    return ::testing::AssertionFailure() << "unreadable line for " << name;
  if (nact > due || nact + 2 < due || ndm != 0)
    return ::testing::AssertionFailure() << name << ": nact " << nact << " ndm " << ndm << ", " << due << " due";
  return ::testing::AssertionSuccess();
}

}  // namespace

TEST_F(PmanInstalled, MasterAndSlavesInTheMannerOfCambadasTesters) {
  for (const char* p : {"master", "slave"}) {
    auto r = sh(in("sh -c 'c++ -Wall -Wextra -Werror " + std::string(p) + ".cpp -o " + p + " $(pkg-config --cflags --libs reflex-pman)'"));
    ASSERT_EQ(r.code, 0) << r.out;
  }
  auto [m, ticks] = run("./master pman.conf 12 40");
  ASSERT_EQ(m.code, 0) << m.out;
  EXPECT_NE(m.out.find("master: ticks 12, precedence violations 0"), std::string::npos) << m.out;
  EXPECT_TRUE(master_counted(m.out, "slave1", 12)) << m.out;
  EXPECT_TRUE(master_counted(m.out, "slave2", 12)) << m.out;
  EXPECT_TRUE(master_counted(m.out, "every3", 4)) << m.out;
  EXPECT_TRUE(once_per_due_tick(ticks["slave1"], 12, 1, 0));
  EXPECT_TRUE(once_per_due_tick(ticks["slave2"], 12, 1, 0));
  EXPECT_TRUE(once_per_due_tick(ticks["every3"], 12, 3, 1));
}

TEST_F(PmanInstalled, TheSameSlavesUnderReflexPmanMaster) {
  auto r = sh(in("sh -c 'c++ slave.cpp -o slave $(pkg-config --cflags --libs reflex-pman)'"));
  ASSERT_EQ(r.code, 0) << r.out;
  r = sh(in("reflex-pman check pman.conf"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("3 processes"), std::string::npos) << r.out;
  // SHMEM_OCAM_PMAN_KEY + 2 * AGENT, as the slaves' PMAN_init computes it.
  // --wait-attached: the slaves start with the master; on a loaded machine one may attach a few
  // ticks late, and would then (rightly) not see them.
  auto [m, ticks] = run("reflex-pman master pman.conf --key 0x9011 --agent 1 --period-ms 40 --wait-attached 10 --ticks 9 --prec slave1:slave2");
  ASSERT_EQ(m.code, 0) << m.out;
  EXPECT_TRUE(once_per_due_tick(ticks["slave1"], 9, 1, 0));
  EXPECT_TRUE(once_per_due_tick(ticks["slave2"], 9, 1, 0));
  EXPECT_TRUE(once_per_due_tick(ticks["every3"], 9, 3, 1));
  // slave2 waited for slave1 at every release it got (7-9 of 9: see once_per_due_tick).
  const auto pw = m.out.find("\"precedence_waits\": ", m.out.find("\"name\": \"slave2\""));  // keys sorted: after its name
  ASSERT_NE(pw, std::string::npos) << m.out;
  const int waits = std::atoi(m.out.c_str() + pw + 20);
  EXPECT_TRUE(waits >= 7 && waits <= 9) << m.out;
}
