// pman.conf reader (pman_conf.hpp). Hand-written: five whitespace-separated columns per line.
#include "linux_side/pman/pman_conf.hpp"

#include <charconv>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "linux_side/pman/include/pman.h"
#include "linux_side/rtdb/conf_text.hpp"  // printable(), words(): shared with the rtdb.conf / table parsers

namespace reflex::pman {

namespace {

using reflex::rtdb::printable;
using reflex::rtdb::words;

}  // namespace

Result<std::vector<ProcessEntry>> parse_pman_conf(std::string_view text, std::string_view file) {
  std::vector<ProcessEntry> v;
  int line = 0;
  std::size_t pos = 0;
  auto err = [&](const std::string& m) { return fail(Errc::parse, std::string(file) + ":" + std::to_string(line) + ": " + m); };
  while (pos <= text.size()) {
    const auto nl = text.find('\n', pos);
    std::string_view raw = text.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos);
    pos = nl == std::string_view::npos ? text.size() + 1 : nl + 1;
    ++line;
    if (const auto h = raw.find('#'); h != std::string_view::npos) raw = raw.substr(0, h);
    const auto w = words(raw);
    if (w.empty()) continue;
    if (w.size() != 5)
      return err("expected 'name period phase deadline priority', got " + std::to_string(w.size()) + " column" +
                 (w.size() == 1 ? "" : "s") + " ('" + printable(raw) + "')");
    ProcessEntry e;
    e.name = std::string(w[0]);
    e.line = line;
    for (unsigned char c : e.name)
      if (c < 0x21 || c >= 0x7f) return err("process name '" + printable(e.name) + "' is not printable ASCII");
    if (e.name.size() > PNAME_LEN) return err("process name '" + e.name + "' is longer than " + std::to_string(PNAME_LEN) + " characters");
    struct Field {
      const char* what;
      int* out;
      int lo, hi;
    } fields[4] = {{"period", &e.period, 1, 1 << 30}, {"phase", &e.phase, 0, 1 << 30},
                   {"deadline", &e.deadline_us, 1, 1 << 30}, {"priority", &e.priority, 0, 99}};
    for (int k = 0; k < 4; ++k) {
      const auto s = w[static_cast<std::size_t>(k + 1)];
      long long n = 0;
      const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), n);
      if (ec != std::errc() || p != s.data() + s.size())
        return err(e.name + ": " + fields[k].what + " '" + printable(s) + "' is not a number");
      if (n < fields[k].lo || n > fields[k].hi)
        return err(e.name + ": " + fields[k].what + " " + std::string(s) + " is out of range (" + std::to_string(fields[k].lo) +
                   ".." + std::to_string(fields[k].hi) + ")");
      *fields[k].out = static_cast<int>(n);
    }
    for (const auto& o : v)
      if (o.name == e.name) return err("process " + e.name + " listed twice (first at line " + std::to_string(o.line) + ")");
    if (v.size() == PROC_TABLE_SIZE) return err("more than " + std::to_string(PROC_TABLE_SIZE) + " processes (PMAN's PROC_TABLE_SIZE)");
    v.push_back(std::move(e));
  }
  return v;
}

Result<std::vector<ProcessEntry>> read_pman_conf(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return Unexpected<Error>{errno_error(Errc::not_found, "cannot read " + printable(path))};
  std::stringstream ss;
  ss << f.rdbuf();
  return parse_pman_conf(ss.str(), path);
}

}  // namespace reflex::pman
