// For tests of programs built against an installed reflex: `cmake --install` of this build into a
// temporary prefix (once per test binary), and a shell runner with the environment a user has
// (PATH and PKG_CONFIG_PATH of that prefix, nothing of the build tree).
#pragma once

#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>

namespace reflex::test {

struct Sh {
  int code = -1;
  std::string out;
};

/// [non-rt] Run `cmd` with /bin/sh, stdout and stderr together.
inline Sh sh(const std::string& cmd) {
  Sh r;
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) r.out.append(buf, n);
  const int st = ::pclose(p);
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

class InstalledPrefix {
 public:
  /// Installs `build_dir` under a new temporary directory.
  explicit InstalledPrefix(const std::string& build_dir) {
    char tmpl[] = "/tmp/reflex-installed-XXXXXX";
    if (::mkdtemp(tmpl)) dir_ = tmpl;
    install_ = sh("cmake --install '" + build_dir + "' --prefix '" + prefix().string() + "'");
  }
  ~InstalledPrefix() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  InstalledPrefix(const InstalledPrefix&) = delete;
  InstalledPrefix& operator=(const InstalledPrefix&) = delete;

  bool ok() const { return install_.code == 0; }
  const std::string& log() const { return install_.out; }
  std::filesystem::path dir() const { return dir_; }
  std::filesystem::path prefix() const { return dir_ / "prefix"; }
  /// "env ... " for a command line: the prefix's tools and pkg-config files, no reflex variables
  /// from the caller's environment.
  std::string env() const {
    return "env -u REFLEX_RTDB_CONF -u REFLEX_RTDB_NAME PATH='" + (prefix() / "bin").string() + ":/usr/bin:/bin' PKG_CONFIG_PATH='" +
           (prefix() / "lib/pkgconfig").string() + "' ";
  }

 private:
  std::filesystem::path dir_;
  Sh install_;
};

}  // namespace reflex::test
