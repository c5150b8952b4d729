// generate --probe (rtdb_probe.hpp): header scan, probe program, compile (posix_spawn, no shell),
// run, sizes back into the Config.
#include "linux_side/rtdb/rtdb_probe.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "linux_side/rtdb/conf_text.hpp"
#include "linux_side/rtdb/type_registry.hpp"

extern char** environ;

namespace reflex::rtdb {

namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// Comments and string literals blanked, so the scan sees code only.
std::string strip(const std::string& s) {
  std::string o;
  o.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s.compare(i, 2, "//") == 0) {
      while (i < s.size() && s[i] != '\n') ++i;
      o += '\n';
    } else if (s.compare(i, 2, "/*") == 0) {
      const auto e = s.find("*/", i + 2);
      i = e == std::string::npos ? s.size() : e + 1;
      o += ' ';
    } else if (s[i] == '"' && (o.empty() || o.back() != '\'')) {
      o += '"';
      for (++i; i < s.size() && s[i] != '"' && s[i] != '\n'; ++i)
        if (s[i] == '\\') ++i;
      o += '"';
    } else {
      o += s[i];
    }
  }
  return o;
}

struct Scan {
  bool cxx = false;
  bool stdbool = false;
  bool uses_bool = false;
  std::vector<std::string> namespaces;
  std::set<std::string> seen;
};

bool cxx_extension(const fs::path& p) {
  const auto e = p.extension().string();
  return e == ".hpp" || e == ".hh" || e == ".hxx" || e == ".h++" || e == ".H" || e == ".hpp.in";
}

std::optional<fs::path> find_header(const std::string& name, const fs::path& from, const std::vector<std::string>& dirs) {
  std::error_code ec;
  if (!from.empty() && fs::is_regular_file(from / name, ec)) return from / name;
  for (const auto& d : dirs)
    if (fs::is_regular_file(fs::path(d) / name, ec)) return fs::path(d) / name;
  return std::nullopt;
}

// What the headers (and what they include, found in the search dirs) say about their language.
void scan(const fs::path& file, const std::vector<std::string>& dirs, Scan& s, int depth) {
  std::error_code ec;
  const auto key = fs::weakly_canonical(file, ec).string();
  if (depth > 32 || s.seen.size() > 500 || !s.seen.insert(key).second) return;
  if (cxx_extension(file)) s.cxx = true;
  const std::string code = strip(slurp(file));
  static const std::regex ns(R"(\bnamespace\s+([A-Za-z_]\w*)\s*\{)");
  static const std::regex cxx(
      R"(\b(class\s+[A-Za-z_]|template\s*<|public\s*:|private\s*:|protected\s*:|extern\s+"C\+\+")|::|#\s*include\s*<(iostream|vector|string|map|list|deque|cmath|cstdio|cstdlib|cstring|algorithm|memory)>)");
  static const std::regex inc(R"(#\s*include\s*[<"]([^>"]+)[>"])");
  static const std::regex boolword(R"(\bbool\b)");
  for (std::sregex_iterator it(code.begin(), code.end(), ns), end; it != end; ++it) {
    s.cxx = true;
    const std::string n = (*it)[1];
    if (n != "std" && std::find(s.namespaces.begin(), s.namespaces.end(), n) == s.namespaces.end()) s.namespaces.push_back(n);
  }
  if (std::regex_search(code, cxx)) s.cxx = true;
  if (std::regex_search(code, boolword)) s.uses_bool = true;
  for (std::sregex_iterator it(code.begin(), code.end(), inc), end; it != end; ++it) {
    const std::string h = (*it)[1];
    if (h == "stdbool.h") s.stdbool = true;
    if (auto p = find_header(h, file.parent_path(), dirs)) scan(*p, dirs, s, depth + 1);
  }
}

bool is_type_name(const std::string& t) {
  static const std::regex re(R"(^[A-Za-z_][A-Za-z0-9_ :<>,*]*(\[[0-9]+\])*$)");
  return std::regex_match(t, re);
}

// Run argv; stdout / stderr into files. Returns the exit status (-1: could not start or a signal).
int run(const std::vector<std::string>& argv, const fs::path& out, const fs::path& err) {
  std::vector<char*> a;
  for (const auto& s : argv) a.push_back(const_cast<char*>(s.c_str()));
  a.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  pid_t pid = 0;
  const int rc = ::posix_spawnp(&pid, a[0], &fa, nullptr, a.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) {
    std::ofstream(err, std::ios::app) << argv[0] << ": " << std::strerror(rc) << "\n";
    return -1;
  }
  int st = 0;
  while (::waitpid(pid, &st, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

// The compiler's first error line (and how much more there was).
std::string first_error(const std::string& log, bool verbose) {
  if (verbose) return log;
  std::istringstream in(log);
  std::string line, first, any;
  int lines = 0;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    ++lines;
    if (any.empty()) any = line;
    if (first.empty() && line.find("error") != std::string::npos) first = line;
  }
  if (first.empty()) first = any;
  if (lines > 1) first += "\n  (" + std::to_string(lines - 1) + " more lines of compiler output: --verbose shows them)";
  return first;
}

std::string env_or(const char* var, const char* dflt) {
  const char* e = std::getenv(var);
  return e && *e ? e : dflt;
}

struct Compiled {
  int rc = -1;
  std::string log;
  std::vector<std::string> command;
};

Compiled compile(bool cxx, const fs::path& dir, const std::vector<std::string>& headers, const std::vector<std::string>& types,
                 const std::vector<std::string>& namespaces, const std::vector<std::string>& incdirs, const ProbeOptions& opts) {
  const fs::path src = dir / (cxx ? "rtdb_probe.cpp" : "rtdb_probe.c");
  {
    std::ofstream c(src);
    c << "/* reflex-rtdb generate --probe: the sizes of the RTDB items' datatypes */\n#include <stdio.h>\n#include <stddef.h>\n";
    for (const auto& h : headers) c << "#include \"" << h << "\"\n";
    if (cxx)
      for (const auto& n : namespaces) c << "namespace " << n << " {}\nusing namespace " << n << ";\n";
    c << "int main(void) {\n";
    for (const auto& t : types) c << "  printf(\"%lu\\n\", (unsigned long)sizeof(" << t << "));\n";
    c << "  return 0;\n}\n";
  }
  Compiled r;
  r.command = {cxx ? (opts.cxx.empty() ? env_or("CXX", "c++") : opts.cxx) : (opts.cc.empty() ? env_or("CC", "cc") : opts.cc), "-w"};
  for (const auto& d : incdirs) r.command.push_back("-I" + d);
  r.command.insert(r.command.end(), {"-o", (dir / "rtdb_probe").string(), src.string()});
  r.rc = run(r.command, dir / "cc.out", dir / "cc.log");
  r.log = slurp(dir / "cc.out") + slurp(dir / "cc.log");
  return r;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : " ") + x;
  return s;
}

}  // namespace

Result<ProbeReport> probe_sizes(Config& cfg, const ProbeOptions& opts) {
  ProbeReport rep;
  std::vector<std::string> headers;
  for (std::size_t i = 0; i < cfg.items.size(); ++i) {
    auto& it = cfg.items[i];
    if (it.size_from != SizeFrom::none) continue;
    if (auto s = TypeRegistry::builtin().size_of(it.datatype)) {
      it.size = *s;
      it.size_from = SizeFrom::builtin;
      continue;
    }
    if (!cfg.assigned(static_cast<int>(i))) continue;  // never stored: not probed (its header may not even exist)
    if (!is_type_name(it.datatype))
      return fail(Errc::parse, cfg.file + ":" + std::to_string(it.line) + ": ITEM " + it.name + ": datatype '" +
                                   printable(it.datatype) + "' is not a type name");
    if (std::find(rep.datatypes.begin(), rep.datatypes.end(), it.datatype) == rep.datatypes.end()) rep.datatypes.push_back(it.datatype);
    const auto h = it.effective_headerfile();
    if (std::find(headers.begin(), headers.end(), h) == headers.end()) headers.push_back(h);
  }
  if (rep.datatypes.empty()) return rep;

  std::vector<std::string> dirs = opts.include_dirs;  // the user's first, then the config's, then reflex's
  std::error_code ec;
  dirs.push_back(fs::absolute(cfg.file, ec).parent_path().string());
  for (const auto& d : opts.reflex_include_dirs) dirs.push_back(d);
  Scan scanned;
  for (const auto& h : headers)
    if (auto p = find_header(h, {}, dirs)) scan(*p, dirs, scanned, 0);
  const bool detected_cxx = scanned.cxx || (scanned.uses_bool && !scanned.stdbool);
  bool cxx = opts.language == ProbeOptions::Language::cxx ||
             (opts.language == ProbeOptions::Language::automatic && detected_cxx);

  char tmpl[] = "/tmp/reflex-rtdb-probe-XXXXXX";
  if (!::mkdtemp(tmpl)) return Unexpected<Error>{errno_error(Errc::io, "mkdtemp")};
  const fs::path dir(tmpl);
  struct Cleanup {
    fs::path d;
    ~Cleanup() { std::error_code e; fs::remove_all(d, e); }
  } cleanup{dir};

  Compiled c = compile(cxx, dir, headers, rep.datatypes, scanned.namespaces, dirs, opts);
  if (c.rc != 0 && !cxx && opts.language == ProbeOptions::Language::automatic) {
    Compiled again = compile(true, dir, headers, rep.datatypes, scanned.namespaces, dirs, opts);
    if (again.rc == 0) {
      c = std::move(again);
      cxx = true;
    }
  }
  if (c.rc != 0)
    return fail(Errc::parse, cfg.file + ": cannot size " + joined(rep.datatypes) + " with " + (cxx ? "the C++" : "the C") +
                                 " compiler (" + c.command[0] + "; -I " + joined(dirs) + "):\n  " + first_error(c.log, opts.verbose));
  rep.language = cxx ? "C++" : "C";
  rep.command = joined(c.command);
  rep.namespaces = cxx ? scanned.namespaces : std::vector<std::string>{};
  if (run({(dir / "rtdb_probe").string()}, dir / "sizes", dir / "run.log") != 0)
    return fail(Errc::parse, cfg.file + ": the size probe failed to run: " + slurp(dir / "run.log"));
  std::istringstream out(slurp(dir / "sizes"));
  std::map<std::string, std::uint64_t> sizes;
  for (const auto& t : rep.datatypes) {
    std::uint64_t n = 0;
    if (!(out >> n)) return fail(Errc::parse, cfg.file + ": the size probe printed no size for " + t);
    sizes[t] = n;
  }
  for (std::size_t i = 0; i < cfg.items.size(); ++i) {
    auto& it = cfg.items[i];
    const auto s = sizes.find(it.datatype);
    if (it.size_from != SizeFrom::none || s == sizes.end()) continue;
    if (auto r = check_item_size(s->second, cfg.file + ":" + std::to_string(it.line) + ": ITEM " + it.name + " (" + it.datatype + ")"); !r)
      return Unexpected<Error>{r.error()};
    it.size = static_cast<std::size_t>(s->second);
    it.size_from = SizeFrom::probe;
  }
  return rep;
}

}  // namespace reflex::rtdb
