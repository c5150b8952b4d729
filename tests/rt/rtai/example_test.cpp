// Runs the C example program (rtai_example.c, linked against the shared libreflex_rtai) in its own
// registry namespace and checks its exit code and report line.
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <string>

#include "rtai_test_env.hpp"

namespace {

TEST(RtaiExample, CProgramRunsAllPeriodsAndCleansUp) {
  const std::string ns = std::string(reflex_rtai_namespace()) + "-example";
  const std::string cmd = "REFLEX_RTAI_NAMESPACE=" + ns + " " REFLEX_RTAI_EXAMPLE " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  std::array<char, 256> buf{};
  while (std::fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int st = ::pclose(p);
  ::unlink(("/dev/shm/" + ns).c_str());
  ASSERT_TRUE(WIFEXITED(st)) << out;
  EXPECT_EQ(WEXITSTATUS(st), 0) << out;
  EXPECT_NE(out.find("EXMPL: 25 periods of "), std::string::npos) << out;
  EXPECT_NE(out.find("25 messages"), std::string::npos) << out;
}

}  // namespace
