// `cmake --install` into a temporary prefix, then what a robot integrator does with it: an external
// CMake project with find_package(reflex) linking the RTAI-compatible API and the RTDB C API,
// built and run; an RTAI program built with `cc prog.c $(pkg-config --cflags --libs reflex-rtai)`;
// the installed layout (configs, units, pkg-config, tools) checked file by file.
#include <gtest/gtest.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tests/linux_side/rtdb/installed/installed_prefix.hpp"

namespace fs = std::filesystem;

namespace {

using ShResult = reflex::test::Sh;
using reflex::test::sh;

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

class Install : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    char tmpl[] = "/tmp/reflex-install-XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    prefix_ = dir_ / "prefix";
    const auto r = sh("cmake --install " REFLEX_BUILD_DIR " --prefix " + prefix_.string());
    install_ = r;
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  void SetUp() override { ASSERT_EQ(install_.code, 0) << install_.out; }
  // Unique shm names: these programs must not meet another test's RTDB or RTAI registry.
  static std::string env() {
    const auto id = std::to_string(::getpid());
    return "AGENT=robot1 REFLEX_RTDB_NAME=reflex.rtdb.install" + id + " REFLEX_RTAI_NAMESPACE=reflex-rtai-install" + id +
           " ";
  }
  static void cleanup_shm() {
    const auto id = std::to_string(::getpid());
    for (const std::string& n : {"/reflex.rtdb.install" + id, "/reflex-rtai-install" + id}) ::shm_unlink(n.c_str());
  }
  static inline fs::path dir_, prefix_;
  static inline ShResult install_;
};

}  // namespace

TEST_F(Install, LayoutHasToolsLibrariesHeadersConfigsUnitsAndPackageFiles) {
  for (const char* f : {"bin/reflex-vision", "bin/reflex-executive", "bin/reflex-rtcheck", "bin/reflex-latency",
                        "bin/reflex-rtdb", "bin/reflex-bridge", "bin/reflex-report", "lib/libreflex_rtai.so",
                        "lib/libreflex_rtdb.so", "include/reflex-rtai/rtai_lxrt.h", "include/reflex-rtai/rtai_sem.h",
                        "include/reflex/rtdb.h", "include/reflex/reflex_items.h", "etc/reflex/robot.yaml",
                        "etc/reflex/rtdb.conf", "etc/reflex/colours.yaml", "etc/reflex/gpio.yaml",
                        "etc/reflex/cameras/front.yaml", "lib/pkgconfig/reflex-rtai.pc", "lib/pkgconfig/reflex-rtdb.pc",
                        "lib/cmake/reflex/reflexConfig.cmake", "lib/cmake/reflex/reflexTargets.cmake",
                        "lib/systemd/system/reflex-vision.service", "lib/systemd/system/reflex-bridge.service"})
    EXPECT_TRUE(fs::exists(prefix_ / f)) << f;
  EXPECT_FALSE(fs::exists(prefix_ / "etc/reflex/systemd"));
  // The units' working directory links `config` to the installed configuration.
  EXPECT_TRUE(fs::exists(prefix_ / "share/reflex/config/robot.yaml"));
  const auto unit = slurp(prefix_ / "lib/systemd/system/reflex-vision.service");
  for (const char* k : {"CPUSchedulingPolicy=fifo", "LimitRTPRIO=", "LimitMEMLOCK=infinity", "CPUAffinity=",
                        "Restart=on-failure", "ExecStart="})
    EXPECT_NE(unit.find(k), std::string::npos) << k;
  // Only the C APIs are exported from the shared libraries.
  const auto syms = sh("nm -D --defined-only " + (prefix_ / "lib/libreflex_rtdb.so").string());
  EXPECT_NE(syms.out.find(" DB_init"), std::string::npos) << syms.out;
  EXPECT_EQ(syms.out.find("reflex"), std::string::npos) << syms.out;
}

TEST_F(Install, ExternalCMakeProjectFindsReflexAndRunsBothApis) {
  const auto build = dir_ / "consumer-build";
  auto r = sh("cmake -S " REFLEX_CONSUMER_DIR " -B " + build.string() + " -DCMAKE_PREFIX_PATH=" + prefix_.string());
  ASSERT_EQ(r.code, 0) << r.out;
  r = sh("cmake --build " + build.string());
  ASSERT_EQ(r.code, 0) << r.out;
  r = sh(env() + (build / "consumer").string());
  cleanup_shm();
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("consumer ok 5"), std::string::npos) << r.out;
}

TEST_F(Install, RtaiProgramBuildsWithPkgConfig) {
  const std::string pc = "PKG_CONFIG_PATH=" + (prefix_ / "lib/pkgconfig").string() + " ";
  const auto prog = dir_ / "pkgconfig_prog";
  auto r = sh(pc + "sh -c 'cc " REFLEX_PKGCONFIG_PROG " -o " + prog.string() + " $(pkg-config --cflags --libs reflex-rtai)'");
  ASSERT_EQ(r.code, 0) << r.out;
  r = sh(env() + prog.string());
  cleanup_shm();
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("pkg-config ok 42"), std::string::npos) << r.out;

  // Both APIs through pkg-config (the RTDB config found through the .pc file's sysconfdir).
  const auto conf = sh(pc + "pkg-config --variable=sysconfdir reflex-rtdb");
  ASSERT_EQ(conf.code, 0) << conf.out;
  std::string confdir = conf.out.substr(0, conf.out.find('\n'));
  EXPECT_TRUE(fs::exists(fs::path(confdir) / "rtdb.conf")) << confdir;
  const auto both = dir_ / "consumer_pc";
  r = sh(pc + "sh -c 'cc " REFLEX_CONSUMER_DIR "/consumer.c -DREFLEX_CONF_DIR=\\\"" + confdir + "\\\" -o " +
         both.string() + " $(pkg-config --cflags --libs reflex-rtai reflex-rtdb)'");
  ASSERT_EQ(r.code, 0) << r.out;
  r = sh(env() + both.string());
  cleanup_shm();
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("consumer ok 5"), std::string::npos) << r.out;
}

TEST_F(Install, InstalledRtcheckRunsOnTheInstalledConfig) {
  auto r = sh((prefix_ / "bin/reflex-rtcheck").string() + " --json --config " + (prefix_ / "etc/reflex/robot.yaml").string());
  EXPECT_GE(r.code, 0);
  EXPECT_LE(r.code, 2) << r.out;  // 0 ok, 1 warn, 2 fail: a verdict, not a crash or a config error
  EXPECT_NE(r.out.find("\"kernel.preempt_rt\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("gpio.yaml"), std::string::npos) << r.out;  // found beside robot.yaml
}
