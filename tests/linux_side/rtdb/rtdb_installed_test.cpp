// Programs written against CAMBADA's RTDB API, built with nothing but an installed reflex and
// `pkg-config reflex-rtdb`: a program with C++ struct items sized by `reflex-rtdb generate --probe`
// (rtdb_user.h + ../config/rtdb.ini, run from bin/ as CAMBADA's are), a pair of comm-like
// processes exchanging items with DB_comm_put, C++ that includes a team's own declarations and
// reflex's headers, and a program with no config of its own.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "tests/linux_side/rtdb/installed/installed_prefix.hpp"

namespace fs = std::filesystem;
using reflex::test::sh;

namespace {

class RtdbInstalled : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { prefix_ = new reflex::test::InstalledPrefix(REFLEX_BUILD_DIR); }
  static void TearDownTestSuite() {
    delete prefix_;
    prefix_ = nullptr;
  }
  void SetUp() override {
    ASSERT_TRUE(prefix_->ok()) << prefix_->log();
    work_ = prefix_->dir() / ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::create_directories(work_ / "bin");
    fs::copy(REFLEX_INSTALLED_SRC, work_, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
    regions_ = "reflex.rtdb.test.inst" + std::to_string(::getpid()) + ".";
  }
  void TearDown() override {
    (void)sh("for f in /dev/shm/" + regions_ + "*; do rm -f \"$f\"; done");
  }
  // The user's shell in the work directory: the installed prefix only, unique RTDB region names.
  std::string in(const std::string& dir, const std::string& cmd) const {
    return "cd '" + (work_ / dir).string() + "' && " + prefix_->env() + "REFLEX_RTDB_PREFIX=" + regions_ + " " + cmd;
  }
  static inline reflex::test::InstalledPrefix* prefix_ = nullptr;
  fs::path work_;
  std::string regions_;
};

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

}  // namespace

TEST_F(RtdbInstalled, CxxStructItemsSizedByProbeAndUsedByACambadaStyleProgram) {
  auto r = sh(in(".", "reflex-rtdb check config/rtdb.conf"));
  ASSERT_EQ(r.code, 0) << r.out;  // headerfile sizes: known at build time only
  EXPECT_NE(r.out.find("header"), std::string::npos) << r.out;
  r = sh(in(".", "reflex-rtdb generate --probe config/rtdb.conf -I include --header include/rtdb_user.h --table config/rtdb.ini"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("as C++"), std::string::npos) << r.out;
  const std::string user = slurp(work_ / "include/rtdb_user.h");
  EXPECT_NE(user.find("#define CAMBADA_1\t1\n"), std::string::npos) << user;
  EXPECT_NE(user.find("#define ROBOT_WS\t0\n"), std::string::npos) << user;
  r = sh(in(".", "sh -c 'c++ -Wall -Wextra -Werror agent.cpp -Iinclude -o bin/agent $(pkg-config --cflags --libs reflex-rtdb)'"));
  ASSERT_EQ(r.code, 0) << r.out;
  for (const char* agent : {"1", "2"}) {
    r = sh(in("bin", std::string("AGENT=") + agent + " ./agent"));
    ASSERT_EQ(r.code, 0) << r.out;
    ASSERT_NE(r.out.find(std::string("agent ") + agent + " ok "), std::string::npos) << r.out;
  }
  // The size the program was compiled with is the size the probe wrote into rtdb.ini.
  std::istringstream ok(r.out.substr(r.out.find(" ok ") + 4));
  std::size_t robot = 0, vel = 0;
  ok >> robot >> vel;
  const std::string ini = slurp(work_ / "config/rtdb.ini");
  std::string robot_line = "\n0    " + std::to_string(robot);
  robot_line += std::string(9 - std::to_string(robot).size(), ' ') + "1   s\n";
  EXPECT_NE(ini.find(robot_line), std::string::npos) << robot << "\n" << ini;
  EXPECT_NE(ini.find("\n1    " + std::to_string(vel)), std::string::npos) << vel << "\n" << ini;
  EXPECT_EQ(ini.find("\n4 "), std::string::npos) << "REMOTE_CMD is stored by nobody: not in the table";
}

TEST_F(RtdbInstalled, CommLikeProcessesExchangeItemsThroughDbCommPut) {
  auto r = sh(in(".", "reflex-rtdb generate --probe config/rtdb.conf -I include --table config/rtdb.ini"));
  ASSERT_EQ(r.code, 0) << r.out;
  r = sh(in(".", "sh -c 'cc -Wall -Wextra -Werror comm_like.c -o bin/comm_like $(pkg-config --cflags --libs reflex-rtdb)'"));
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string port = std::to_string(20000 + ::getpid() % 20000);
  const auto recv_out = work_ / "recv.txt";
  const std::string recv = in("bin", "AGENT=2 ./comm_like recv " + port + " 5 > '" + recv_out.string() + "' 2>&1 & echo $!");
  auto started = sh(recv);
  ASSERT_EQ(started.code, 0) << started.out;
  const pid_t rpid = static_cast<pid_t>(std::stol(started.out));
  for (int i = 0; i < 500 && slurp(recv_out).find("listening") == std::string::npos; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_NE(slurp(recv_out).find("listening"), std::string::npos) << slurp(recv_out);
  r = sh(in("bin", "AGENT=1 ./comm_like send " + port + " 5"));
  EXPECT_EQ(r.code, 0) << r.out;
  std::string got;
  for (int i = 0; i < 500 && (got = slurp(recv_out)).find("comm ok") == std::string::npos && ::kill(rpid, 0) == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  (void)::kill(rpid, SIGKILL);
  EXPECT_NE(got.find("comm ok 5 5"), std::string::npos) << got;
  EXPECT_EQ(got.find("Error in frame/rtdb"), std::string::npos) << got;
}

TEST_F(RtdbInstalled, CxxIncludingATeamsOwnDeclarationsAndReflexHeadersCompiles) {
  auto r = sh(in(".", "sh -c 'c++ -Wall -Wextra -Werror -pedantic both_headers.cpp -o bin/both $(pkg-config --cflags --libs reflex-rtdb)'"));
  ASSERT_EQ(r.code, 0) << r.out;
  r = sh(in("bin", "./both"));
  EXPECT_EQ(r.code, 0) << r.out;
}

TEST_F(RtdbInstalled, AProgramWithoutItsOwnConfigIsToldWhichOneItGetsNeverASourceTrees) {
  auto r = sh(in(".", "reflex-rtdb generate --probe config/rtdb.conf -I include --header include/rtdb_user.h"));
  ASSERT_EQ(r.code, 0) << r.out;
  r = sh(in(".", "sh -c 'c++ agent.cpp -Iinclude -o bin/agent $(pkg-config --cflags --libs reflex-rtdb)'"));
  ASSERT_EQ(r.code, 0) << r.out;
  fs::remove(work_ / "config/rtdb.ini");  // no CAMBADA table where CAMBADA keeps it
  r = sh(in("bin", "AGENT=1 ./agent"));
  EXPECT_NE(r.code, 0) << r.out;  // reflex's own items are not this program's
  EXPECT_NE(r.out.find("using the installed " + (prefix_->prefix() / "etc/reflex/rtdb.conf").string()), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find(REFLEX_SOURCE_DIR), std::string::npos) << r.out;
  fs::rename(prefix_->prefix() / "etc/reflex/rtdb.conf", prefix_->dir() / "rtdb.conf.away");
  r = sh(in("bin", "AGENT=1 ./agent"));
  fs::rename(prefix_->dir() / "rtdb.conf.away", prefix_->prefix() / "etc/reflex/rtdb.conf");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("DB_init: no RTDB config found (tried ../config/rtdb.ini, "), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find(REFLEX_SOURCE_DIR), std::string::npos) << r.out;
}
