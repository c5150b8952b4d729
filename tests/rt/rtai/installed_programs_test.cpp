// What an RTAI user does: install reflex, then build LXRT programs with nothing but
// `cc prog.c $(pkg-config --cflags --libs reflex-rtai)` — with gcc and clang, -Wall -Werror and the
// errors GCC 14 makes default (incompatible pointer types, implicit declarations) — and run them.
// The programs (tests/rt/rtai/programs, the RTAI-style latency/display pair of tests/bench/rtai and
// the example) rely on what RTAI's headers include, as RTAI programs do.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "tests/linux_side/rtdb/installed/installed_prefix.hpp"

namespace fs = std::filesystem;

namespace {

using ShResult = reflex::test::Sh;
using reflex::test::sh;

bool have(const std::string& tool) { return sh("command -v " + tool + " >/dev/null").code == 0; }

class InstalledRtai : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    char tmpl[] = "/tmp/reflex-rtai-installed-XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    prefix_ = dir_ / "prefix";
    install_ = sh("cmake --install " REFLEX_BUILD_DIR " --prefix " + prefix_.string());
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  void SetUp() override { ASSERT_EQ(install_.code, 0) << install_.out; }

  // Builds `src` with `cc` against the installed package only; returns the binary's path.
  static ShResult build(const std::string& cc, const fs::path& src, const fs::path& bin) {
    const std::string pc = "PKG_CONFIG_PATH=" + (prefix_ / "lib/pkgconfig").string();
    return sh(pc + " sh -c '" + cc + " -std=gnu11 -Wall -Werror -Werror=incompatible-pointer-types " +
              "-Werror=implicit-function-declaration -Werror=int-conversion " + src.string() + " -o " + bin.string() +
              " $(pkg-config --cflags --libs reflex-rtai)'");
  }
  // Runs a program in its own registry namespace (removed afterwards).
  static ShResult run(const std::string& cmd, const std::string& tag) {
    const std::string ns = "reflex-rtai-inst-" + std::to_string(::getpid()) + "-" + tag;
    const ShResult r = sh("REFLEX_RTAI_NAMESPACE=" + ns + " timeout 60 " + cmd);
    sh("rm -f /dev/shm/" + ns + " /dev/shm/" + ns + ".*");
    return r;
  }
  static std::vector<std::string> compilers() {
    std::vector<std::string> v;
    for (const char* cc : {"gcc", "clang"})
      if (have(cc)) v.push_back(cc);
    return v;
  }

  static inline fs::path dir_, prefix_;
  static inline ShResult install_;
};

TEST_F(InstalledRtai, ProgramsBuildWithPkgConfigUnderGccAndClangAndRun) {
  const auto ccs = compilers();
  ASSERT_FALSE(ccs.empty()) << "no C compiler";
  for (const std::string prog : {"periodic", "threads", "messages", "ipc", "shm", "headers"}) {
    for (const auto& cc : ccs) {
      const fs::path bin = dir_ / (prog + "-" + cc);
      const auto b = build(cc, fs::path(REFLEX_RTAI_PROGRAMS) / (prog + ".c"), bin);
      ASSERT_EQ(b.code, 0) << cc << " " << prog << ":\n" << b.out;
      const auto r = run(bin.string(), prog + cc);
      EXPECT_EQ(r.code, 0) << cc << " " << prog << ":\n" << r.out;
      EXPECT_NE(r.out.find(prog + " ok"), std::string::npos) << r.out;
    }
  }
}

TEST_F(InstalledRtai, HeadersAreCleanCxx) {
  if (!have("g++")) GTEST_SKIP() << "no g++";
  const std::string pc = "PKG_CONFIG_PATH=" + (prefix_ / "lib/pkgconfig").string();
  const auto r = sh(pc + " sh -c 'g++ -x c++ -std=c++17 -Wall -Wextra -Werror -fsyntax-only " REFLEX_RTAI_PROGRAMS
                         "/headers.c $(pkg-config --cflags reflex-rtai)'");
  EXPECT_EQ(r.code, 0) << r.out;
}

TEST_F(InstalledRtai, TheRtaiStyleLatencyAndDisplayPairReportsNonNegativeLatencies) {
  const fs::path lat = dir_ / "rtai_latency", disp = dir_ / "rtai_display";
  ASSERT_EQ(build("cc", fs::path(REFLEX_RTAI_BENCH) / "rtai_latency.c", lat).code, 0);
  ASSERT_EQ(build("cc", fs::path(REFLEX_RTAI_BENCH) / "rtai_display.c", disp).code, 0);
  // Both in one shell: the latency task in the background, the display stops it after 2 s.
  const auto r = run("sh -c '" + lat.string() + " -p 1000 > " + (dir_ / "hist.txt").string() + " & " + disp.string() +
                         " 2; wait'",
                     "pair");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("RTD|"), std::string::npos) << r.out;
  const auto h = sh("cat " + (dir_ / "hist.txt").string());
  EXPECT_NE(h.out.find("# rtai_latency:"), std::string::npos) << h.out;
  // Every RTD line's "lat min" column is >= 0: no release came before the time it was expected.
  std::size_t pos = 0;
  int lines = 0;
  while ((pos = r.out.find("RTD|", pos)) != std::string::npos) {
    const long long min = std::stoll(r.out.substr(pos + 4, 11));
    EXPECT_GE(min, 0) << r.out;
    ++lines;
    pos += 4;
  }
  EXPECT_GE(lines, 1);
}

TEST_F(InstalledRtai, TheExampleBuildsAndRuns) {
  const fs::path bin = dir_ / "example";
  const auto b = build("cc", REFLEX_RTAI_EXAMPLE_SRC, bin);
  ASSERT_EQ(b.code, 0) << b.out;
  const auto r = run(bin.string(), "example");
  EXPECT_EQ(r.code, 0) << r.out;
}

}  // namespace
