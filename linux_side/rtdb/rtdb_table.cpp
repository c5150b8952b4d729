// The generated files of the RTDB, in CAMBADA's formats: rtdb_user.h (item and agent macros) and the
// item table rtdb.ini ("# n NAME" agent blocks of "id size period s|l" lines), written and read.
// CAMBADA's own reader reads lines of at most 100 characters and skips "##" lines, so every line
// written here stays shorter and reflex's item names ride in "## item" lines.
#include <algorithm>
#include <charconv>
#include <limits>
#include <sstream>

#include "linux_side/rtdb/conf_text.hpp"
#include "linux_side/rtdb/rtdb_conf.hpp"
#include "shared/rtdb_layout.hpp"

namespace reflex::rtdb {

namespace {

constexpr std::size_t kMaxLine = 99;  // CAMBADA's read_configuration: fscanf("%100[^\n]")

std::string clip(std::string s, std::size_t n) {
  if (s.size() > n) s.resize(n);
  return s;
}

// printf's "%-<w>s": left-aligned in at least w columns.
std::string pad(const std::string& s, std::size_t w) { return s.size() >= w ? s : s + std::string(w - s.size(), ' '); }

}  // namespace

std::string generate_user_header(const Config& cfg) {
  std::ostringstream o;
  o << "/* AUTOGEN FILE : rtdb_user.h (reflex-rtdb generate, from " << printable(cfg.file) << ") */\n\n"
    << "#ifndef _CAMBADA_RTDB_USER_\n#define _CAMBADA_RTDB_USER_\n\n/* agents section */\n\n";
  for (std::size_t i = 0; i < cfg.agents.size(); ++i) o << "#define " << cfg.agents[i].name << "\t" << i << "\n";
  o << "\n#define N_AGENTS\t" << cfg.agents.size() << "\n\n/* items section */\n\n";
  for (std::size_t i = 0; i < cfg.items.size(); ++i) o << "#define " << cfg.items[i].name << "\t" << i << "\n";
  o << "\n#define N_ITEMS\t" << cfg.items.size() << "\n\n#endif\n\n/* EOF : rtdb_user.h */\n";
  return o.str();
}

Result<std::string> generate_table(const Config& cfg, std::string_view basename) {
  std::ostringstream o;
  o << "##\n## " << clip(printable(basename), 40) << " IS AN AUTOGEN FILE, DO NOT EDIT. \n##\n";
  {
    std::string f = printable(cfg.file);
    if (const auto s = f.rfind('/'); s != std::string::npos) f = f.substr(s + 1);
    o << "## reflex-rtdb generate, from " << clip(f, 60) << "\n";
  }
  for (std::size_t i = 0; i < cfg.items.size(); ++i) {
    const auto& it = cfg.items[i];
    o << clip("## item " + std::to_string(i) + " " + it.name + " " + printable(it.datatype), kMaxLine) << "\n";
  }
  o << "\n\n";
  for (std::size_t a = 0; a < cfg.agents.size(); ++a) {
    const auto& ag = cfg.agents[a];
    o << "# " << pad(std::to_string(a), 4) << " " << ag.name << "\n";
    for (const auto* list : {&ag.shared, &ag.local}) {
      for (int id : *list) {
        const auto& it = cfg.items[static_cast<std::size_t>(id)];
        if (it.size_from == SizeFrom::none)
          return fail(Errc::parse, cfg.file + ":" + std::to_string(it.line) + ": ITEM " + it.name + ": size of '" + it.datatype +
                                       "' unknown (give --probe to compile it against " + it.effective_headerfile() + ")");
        o << pad(std::to_string(id), 4) << " " << pad(std::to_string(it.size), 8) << " " << pad(std::to_string(it.period_ms), 2)
          << "  " << (list == &ag.shared ? "s" : "l") << "\n";
      }
    }
    o << "\n";
  }
  return o.str();
}

namespace {

// The table reader: one line at a time, each number range-checked.
class TableParser {
 public:
  TableParser(std::string_view text, std::string_view file) : text_(text), file_(file) {}

  Result<Config> run() {
    cfg_.file = std::string(file_);
    cfg_.format = Config::Format::table;
    if (const auto bad = first_bad_utf8(text_); bad != std::string_view::npos) {
      const int l = 1 + static_cast<int>(std::count(text_.begin(), text_.begin() + static_cast<std::ptrdiff_t>(bad), '\n'));
      return err(l, "not UTF-8 text (byte " + printable(text_.substr(bad, 1)) + ")");
    }
    std::size_t pos = 0;
    while (pos <= text_.size()) {
      const auto nl = text_.find('\n', pos);
      std::string_view raw = text_.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos);
      ++line_;
      if (auto r = one_line(raw); !r) return Unexpected<Error>{r.error()};
      if (nl == std::string_view::npos) break;
      pos = nl + 1;
    }
    return finish();
  }

 private:
  Unexpected<Error> err(int line, const std::string& m) const {
    return fail(Errc::parse, std::string(file_) + ":" + std::to_string(line) + ": " + m);
  }


  // A whole word as a number in [lo, hi]; the message names `what`.
  Result<std::uint64_t> number(std::string_view w, const char* what, std::uint64_t lo, std::uint64_t hi) const {
    std::uint64_t v = 0;
    const auto [p, ec] = std::from_chars(w.data(), w.data() + w.size(), v);
    if (ec == std::errc::result_out_of_range || (ec == std::errc() && p == w.data() + w.size() && (v < lo || v > hi)))
      return err(line_, std::string(what) + " " + printable(w) + " is out of range (" + std::to_string(lo) + ".." +
                            std::to_string(hi) + ")");
    if (ec != std::errc() || p != w.data() + w.size())
      return err(line_, "expected " + std::string(what) + " (a number), got '" + printable(w) + "'");
    return v;
  }

  Result<void> reflex_item_line(const std::vector<std::string_view>& w) {
    if (w.size() < 4) return err(line_, "expected '## item <id> <NAME> [datatype]'");
    auto id = number(w[2], "item id", 0, rtdb_layout::kMaxItems - 1);
    if (!id) return Unexpected<Error>{id.error()};
    const std::string name(w[3]);
    if (auto why = why_not_a_macro_name(name); !why.empty()) return err(line_, "item name '" + printable(name) + "' " + why);
    auto& it = item(*id);
    if (!it.name.empty() && it.name != name) return err(line_, "item " + std::to_string(*id) + " named twice");
    it.name = name;
    std::string dt;
    for (std::size_t k = 4; k < w.size(); ++k) dt += (dt.empty() ? "" : " ") + std::string(w[k]);
    it.datatype = dt;
    return {};
  }

  Result<void> agent_line(const std::vector<std::string_view>& w) {
    auto n = number(w[0] == "#" ? w[1] : w[0].substr(1), "agent number", 0, rtdb_layout::kMaxAgents - 1);
    if (!n) return Unexpected<Error>{n.error()};
    if (*n != cfg_.agents.size())
      return err(line_, "agent block " + std::to_string(*n) + " out of order (expected " + std::to_string(cfg_.agents.size()) +
                            "): agent numbers are the order of the blocks");
    AgentDecl a;
    const std::size_t at = w[0] == "#" ? 2 : 1;
    a.name = w.size() > at ? std::string(w[at]) : "AGENT_" + std::to_string(*n);
    if (auto why = why_not_a_macro_name(a.name); !why.empty()) return err(line_, "agent name '" + printable(a.name) + "' " + why);
    if (cfg_.agent_index(a.name) >= 0) return err(line_, "agent " + a.name + " listed twice");
    a.line = line_;
    cfg_.agents.push_back(std::move(a));
    return {};
  }

  Result<void> item_line(const std::vector<std::string_view>& w) {
    if (cfg_.agents.empty()) return err(line_, "item line before the first agent block ('# 0 NAME')");
    if (w.size() < 4 || (w.size() > 4 && w[4][0] != '#') || (w[3] != "s" && w[3] != "l")) {
      std::string got;
      for (auto x : w) got += (got.empty() ? "" : " ") + printable(x);
      return err(line_, "expected 'id size period s|l', got '" + got + "'");
    }
    auto id = number(w[0], "item id", 0, rtdb_layout::kMaxItems - 1);
    if (!id) return Unexpected<Error>{id.error()};
    auto size = number(w[1], "size", 1, std::numeric_limits<std::uint64_t>::max());
    if (!size) return Unexpected<Error>{size.error()};
    if (auto r = check_item_size(*size, std::string(file_) + ":" + std::to_string(line_) + ": item " + std::to_string(*id)); !r)
      return r;
    auto period = number(w[2], "period", 0, std::numeric_limits<int>::max());
    if (!period) return Unexpected<Error>{period.error()};
    auto& it = item(*id);
    if (it.size_from == SizeFrom::table && (it.size != *size || it.period_ms != static_cast<int>(*period)))
      return err(line_, "item " + std::to_string(*id) + " has size " + std::to_string(*size) + " period " + std::to_string(*period) +
                            " here but size " + std::to_string(it.size) + " period " + std::to_string(it.period_ms) + " at line " +
                            std::to_string(it.line));
    if (it.size_from != SizeFrom::table) it.line = line_;
    it.size = static_cast<std::size_t>(*size);
    it.period_ms = static_cast<int>(*period);
    it.size_from = SizeFrom::table;
    auto& ag = cfg_.agents.back();
    const int iid = static_cast<int>(*id);
    if (std::find(ag.shared.begin(), ag.shared.end(), iid) != ag.shared.end() ||
        std::find(ag.local.begin(), ag.local.end(), iid) != ag.local.end())
      return err(line_, "item " + std::to_string(*id) + " listed twice for agent " + ag.name);
    (w[3] == "s" ? ag.shared : ag.local).push_back(iid);
    return {};
  }

  Result<void> one_line(std::string_view raw) {
    const auto w = words(raw);
    if (w.empty()) return {};
    if (w[0].substr(0, 2) == "##") {
      if (w[0] == "##" && w.size() >= 2 && w[1] == "item") return reflex_item_line(w);
      return {};
    }
    if (w[0][0] == '#') {
      if (w[0] == "#" && w.size() == 1) return {};
      const std::string_view num = w[0] == "#" ? w[1] : w[0].substr(1);
      if (num.empty() || !std::isdigit(static_cast<unsigned char>(num[0]))) return {};  // a comment
      return agent_line(w);
    }
    return item_line(w);
  }

  ItemDecl& item(std::uint64_t id) {
    if (cfg_.items.size() <= id) cfg_.items.resize(id + 1);
    return cfg_.items[id];
  }

  Result<Config> finish() {
    if (cfg_.agents.empty()) return err(line_, "no agent blocks ('# 0 NAME' followed by 'id size period s|l' lines)");
    for (std::size_t i = 0; i < cfg_.items.size(); ++i) {
      auto& it = cfg_.items[i];
      if (it.name.empty()) it.name = "ITEM_" + std::to_string(i);  // CAMBADA's tables carry no names
      if (const int a = cfg_.agent_index(it.name); a >= 0)
        return err(it.line, "item " + std::to_string(i) + " has the name of agent " + it.name);
      if (const int j = cfg_.item_index(it.name); j >= 0 && static_cast<std::size_t>(j) != i)
        return err(it.line, "items " + std::to_string(j) + " and " + std::to_string(i) + " are both named " + it.name);
    }
    return std::move(cfg_);
  }

  std::string_view text_;
  std::string_view file_;
  int line_ = 0;
  Config cfg_;
};

}  // namespace

Result<Config> parse_table(std::string_view text, std::string_view file) { return TableParser(text, file).run(); }

}  // namespace reflex::rtdb
