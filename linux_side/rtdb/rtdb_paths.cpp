// Which RTDB config a program uses when none is named (rtdb_conf.hpp: default_config_path). Never
// the source tree's: an installed program must not read another build's item ids.
#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "linux_side/rtdb/conf_text.hpp"
#include "linux_side/rtdb/rtdb_conf.hpp"

#ifndef REFLEX_RTDB_INSTALLED_CONF  // <sysconfdir>/reflex/rtdb.conf, absolute, as configured
#define REFLEX_RTDB_INSTALLED_CONF ""
#endif
#ifndef REFLEX_RTDB_SYSCONFDIR  // CMAKE_INSTALL_SYSCONFDIR (relative to the prefix, or absolute)
#define REFLEX_RTDB_SYSCONFDIR "etc"
#endif
#ifndef REFLEX_RTDB_LIBDIR  // CMAKE_INSTALL_LIBDIR
#define REFLEX_RTDB_LIBDIR "lib"
#endif

namespace reflex::rtdb {

namespace fs = std::filesystem;

namespace {

// The install prefix of the object this code runs in (libreflex_rtdb.so in <prefix>/<libdir>, or a
// tool in <prefix>/bin), or empty.
fs::path own_prefix() {
  Dl_info info{};
  if (::dladdr(reinterpret_cast<void*>(&own_prefix), &info) == 0 || !info.dli_fname) return {};
  std::error_code ec;
  fs::path dir = fs::weakly_canonical(fs::path(info.dli_fname), ec).parent_path();
  if (ec) return {};
  const fs::path libdir(REFLEX_RTDB_LIBDIR);
  for (const fs::path& sub : {libdir, fs::path("bin")}) {
    fs::path d = dir, s = sub;
    bool match = !s.empty() && !s.is_absolute();
    std::vector<fs::path> parts(s.begin(), s.end());
    for (auto it = parts.rbegin(); match && it != parts.rend(); ++it) {
      if (d.filename() != *it) match = false;
      d = d.parent_path();
    }
    if (match) return d;
  }
  return {};
}

}  // namespace

Result<std::string> default_config_path(std::string_view explicit_path) {
  auto c = find_config(explicit_path);
  if (!c) return Unexpected<Error>{c.error()};
  return c->path;
}

Result<ConfigChoice> find_config(std::string_view explicit_path) {
  std::error_code ec;
  auto named = [&](const std::string& p, const std::string& how, ConfigFrom from) -> Result<ConfigChoice> {
    if (!fs::is_regular_file(p, ec)) return fail(Errc::not_found, how + printable(p) + ": no such file");
    return ConfigChoice{p, from};
  };
  if (!explicit_path.empty()) return named(std::string(explicit_path), "RTDB config ", ConfigFrom::named);
  if (const char* e = std::getenv("REFLEX_RTDB_CONF"); e && *e) return named(e, "REFLEX_RTDB_CONF=", ConfigFrom::env);

  std::vector<std::string> tried = {"../config/rtdb.ini"};  // CAMBADA's CONFIG_FILE, from the working directory
  const auto exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) tried.push_back((exe.parent_path() / "../config/rtdb.ini").lexically_normal().string());
  const std::size_t n_layout = tried.size();
  const fs::path sysconf(REFLEX_RTDB_SYSCONFDIR);
  if (sysconf.is_relative()) {
    if (const auto prefix = own_prefix(); !prefix.empty())
      tried.push_back((prefix / sysconf / "reflex/rtdb.conf").lexically_normal().string());
  }
  if (*REFLEX_RTDB_INSTALLED_CONF && std::find(tried.begin(), tried.end(), std::string(REFLEX_RTDB_INSTALLED_CONF)) == tried.end())
    tried.emplace_back(REFLEX_RTDB_INSTALLED_CONF);
  std::string list;
  for (std::size_t i = 0; i < tried.size(); ++i) {
    if (fs::is_regular_file(tried[i], ec)) return ConfigChoice{tried[i], i < n_layout ? ConfigFrom::cambada_layout : ConfigFrom::installed};
    list += (list.empty() ? "" : ", ") + printable(tried[i]);
  }
  return fail(Errc::not_found, "no RTDB config found (tried " + list +
                                   "); name one: DB_set_config_file(), REFLEX_RTDB_CONF=<rtdb.conf or rtdb.ini>, or "
                                   "generate ../config/rtdb.ini with `reflex-rtdb generate`");
}

}  // namespace reflex::rtdb
