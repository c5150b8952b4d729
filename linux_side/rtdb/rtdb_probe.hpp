// generate --probe: the sizes of datatypes only a compiler knows (CAMBADA's C++ structs named with
// `headerfile`), learned the way CAMBADA's xrtdb learns them: compile a small program that includes
// the items' headerfiles and prints sizeof of each datatype, then run it. Only items assigned to
// some agent are probed (nothing else is ever stored). The headers decide the language: C++ when a
// header is a C++ header (.hpp/.hh/.hxx, or namespace/class/template/... in it or in what it
// includes), else C, with C++ as the fallback when the C compile fails. Namespaces the headers
// declare are opened in the probe, as xrtdb's `using namespace cambada;` did. Include order: the
// user's -I directories first, then the config's directory, then reflex's own headers.
#pragma once

#include <string>
#include <vector>

#include "linux_side/rtdb/rtdb_conf.hpp"
#include "shared/error.hpp"

namespace reflex::rtdb {

struct ProbeOptions {
  std::vector<std::string> include_dirs;         // the user's -I, searched first
  std::vector<std::string> reflex_include_dirs;  // reflex's own headers, searched last
  std::string cc;                                // C compiler; empty: $CC or cc
  std::string cxx;                               // C++ compiler; empty: $CXX or c++
  enum class Language { automatic, c, cxx } language = Language::automatic;
  bool verbose = false;                          // keep the compiler's whole output in errors
};

struct ProbeReport {
  std::string language;                 // "C" or "C++" (empty: nothing needed probing)
  std::string command;                  // the compile command that succeeded
  std::vector<std::string> datatypes;   // what was probed
  std::vector<std::string> namespaces;  // opened in the probe
};

/// [non-rt] Size every assigned item of unknown size (builtin types first, from the registry). On
/// a compile error, the message holds the compiler's first error only (all of it with verbose).
Result<ProbeReport> probe_sizes(Config& cfg, const ProbeOptions& opts);

}  // namespace reflex::rtdb
