// rtdb.conf parser: a hand-written lexer + recursive descent (the grammar is CAMBADA's own, five
// constructs; no library parses it), then a checking pass that resolves names. Errors are
// "file:line: message" and name the offending token; bytes that are not printable ASCII are shown
// as \xNN, and a file that is not UTF-8 is refused at the first bad byte.
#include "linux_side/rtdb/rtdb_conf.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <fstream>
#include <map>
#include <sstream>

#include "linux_side/rtdb/conf_text.hpp"
#include "linux_side/rtdb/type_registry.hpp"
#include "shared/rtdb_layout.hpp"

namespace reflex::rtdb {

std::string ItemDecl::effective_headerfile() const { return headerfile.empty() ? datatype + ".h" : headerfile; }

int Config::agent_index(std::string_view name) const noexcept {
  for (std::size_t i = 0; i < agents.size(); ++i)
    if (agents[i].name == name) return static_cast<int>(i);
  return -1;
}

int Config::item_index(std::string_view name) const noexcept {
  for (std::size_t i = 0; i < items.size(); ++i)
    if (items[i].name == name) return static_cast<int>(i);
  return -1;
}

bool Config::assigned(int id) const noexcept {
  for (const auto& a : agents)
    if (std::find(a.shared.begin(), a.shared.end(), id) != a.shared.end() ||
        std::find(a.local.begin(), a.local.end(), id) != a.local.end())
      return true;
  return false;
}

namespace {

// C11 and C++20 keywords, C++ alternative tokens, and what the RTDB headers themselves define: a
// generated "#define int 0" or "#define SELF 3" would break every program that includes it.
constexpr std::array<std::string_view, 121> kReserved = {
    "alignas", "alignof", "and", "and_eq", "asm", "auto", "bitand", "bitor", "bool", "break", "case", "catch",
    "char", "char8_t", "char16_t", "char32_t", "class", "compl", "concept", "const", "consteval", "constexpr",
    "constinit", "const_cast", "continue", "co_await", "co_return", "co_yield", "decltype", "default", "delete",
    "do", "double", "dynamic_cast", "else", "enum", "explicit", "export", "extern", "false", "float", "for",
    "friend", "goto", "if", "inline", "int", "long", "mutable", "namespace", "new", "noexcept", "not", "not_eq",
    "nullptr", "operator", "or", "or_eq", "private", "protected", "public", "register", "reinterpret_cast",
    "requires", "restrict", "return", "short", "signed", "sizeof", "static", "static_assert", "static_cast",
    "struct", "switch", "template", "this", "thread_local", "throw", "true", "try", "typedef", "typeid",
    "typename", "union", "unsigned", "using", "virtual", "void", "volatile", "wchar_t", "while", "xor", "xor_eq",
    "_Alignas", "_Alignof", "_Atomic", "_Bool", "_Complex", "_Generic", "_Imaginary", "_Noreturn",
    "_Static_assert", "_Thread_local", "NULL",
    // defined by rtdb_user.h / rtdbdefs.h / rtdb_api.h
    "N_AGENTS", "N_ITEMS", "SELF", "MAX_AGENTS", "MAX_RECS", "CONFIG_FILE", "SHMEM_KEY", "SHMEM_SECOND_TEAM_KEY",
    "RTDBconf_var", "_CAMBADA_RTDB_USER_", "DB_init", "DB_free", "DB_put", "DB_get", "Whoami", "DB_comm_put",
    "DB_error"};

bool is_identifier(std::string_view s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  return std::all_of(s.begin(), s.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
}

}  // namespace

std::string why_not_a_macro_name(std::string_view s) {
  if (!is_identifier(s)) return "is not a C identifier";
  if (std::find(kReserved.begin(), kReserved.end(), s) != kReserved.end())
    return "is a C/C++ keyword or a name the RTDB headers define";
  if (s.size() >= rtdb_layout::kNameLen) return "is longer than " + std::to_string(rtdb_layout::kNameLen - 1) + " characters";
  return {};
}

namespace {

enum class Tok { word, sym, end };

struct Token {
  Tok kind = Tok::end;
  std::string text;  // the word or the symbol
  int line = 0;
  bool quoted = false;
};

bool word_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '/' || c == '-' || c == '+';
}

std::string show(const Token& t) {
  if (t.kind == Tok::end) return "end of file";
  return "'" + printable(t.text) + "'";
}

bool is_keyword(const Token& t) {
  return t.kind == Tok::word && !t.quoted &&
         (t.text == "AGENTS" || t.text == "ITEM" || t.text == "SCHEMA" || t.text == "ASSIGNMENT");
}

struct Ref {
  std::string name;
  int line = 0;
};

struct RawSchema {
  std::string name;
  int line = 0;
  std::vector<Ref> shared, local;
};

struct RawAssignment {
  int line = 0;
  std::optional<Ref> schema;
  std::vector<Ref> agents;
};

class Parser {
 public:
  Parser(std::string_view text, std::string_view file) : src_(text), file_(file) {}

  Result<Config> run() {
    if (auto r = lex(); !r) return Unexpected<Error>{r.error()};
    while (peek().kind != Tok::end) {
      const Token t = next();
      Result<void> r;
      if (t.kind == Tok::sym && t.text == ";") continue;  // "newline- or semicolon-separated"
      if (t.kind == Tok::word && t.text == "AGENTS" && !t.quoted) r = agents(t);
      else if (t.kind == Tok::word && t.text == "ITEM" && !t.quoted) r = item(t);
      else if (t.kind == Tok::word && t.text == "SCHEMA" && !t.quoted) r = schema(t);
      else if (t.kind == Tok::word && t.text == "ASSIGNMENT" && !t.quoted) r = assignment(t);
      else
        return err(t.line, "unexpected " + show(t) + " (expected AGENTS, ITEM, SCHEMA or ASSIGNMENT)");
      if (!r) return Unexpected<Error>{r.error()};
    }
    if (auto r = check(); !r) return Unexpected<Error>{r.error()};
    cfg_.file = std::string(file_);
    cfg_.format = Config::Format::conf;
    return std::move(cfg_);
  }

 private:
  Unexpected<Error> err(int line, const std::string& msg) const {
    return fail(Errc::parse, std::string(file_) + ":" + std::to_string(line) + ": " + msg);
  }

  int line_of(std::size_t offset) const {
    return 1 + static_cast<int>(std::count(src_.begin(), src_.begin() + static_cast<std::ptrdiff_t>(offset), '\n'));
  }

  Result<void> lex() {
    if (const auto bad = first_bad_utf8(src_); bad != std::string_view::npos)
      return err(line_of(bad), "not UTF-8 text (byte " + printable(src_.substr(bad, 1)) + ")");
    int line = 1;
    std::size_t i = 0;
    while (i < src_.size()) {
      const char c = src_[i];
      if (c == '\n') { ++line; ++i; continue; }
      if (std::isspace(static_cast<unsigned char>(c))) { ++i; continue; }
      if (c == '#') {
        while (i < src_.size() && src_[i] != '\n') ++i;
        continue;
      }
      if (c == '=' || c == ';' || c == ',' || c == '{' || c == '}') {
        toks_.push_back({Tok::sym, std::string(1, c), line, false});
        ++i;
        continue;
      }
      if (c == '"') {
        const std::size_t start = ++i;
        while (i < src_.size() && src_[i] != '"' && src_[i] != '\n') ++i;
        if (i >= src_.size() || src_[i] != '"')
          return err(line, "unterminated string starting with '\"" + printable(src_.substr(start, i - start)) + "'");
        toks_.push_back({Tok::word, std::string(src_.substr(start, i - start)), line, true});
        ++i;
        continue;
      }
      if (word_char(c)) {
        const std::size_t start = i;
        while (i < src_.size() && word_char(src_[i])) ++i;
        toks_.push_back({Tok::word, std::string(src_.substr(start, i - start)), line, false});
        continue;
      }
      return err(line, "invalid character '" + printable(src_.substr(i, 1)) + "'");
    }
    toks_.push_back({Tok::end, "", line, false});
    return {};
  }

  const Token& peek() const { return toks_[pos_]; }
  Token next() { return pos_ + 1 < toks_.size() ? toks_[pos_++] : toks_[pos_]; }
  bool is_sym(const Token& t, char c) const { return t.kind == Tok::sym && t.text[0] == c; }

  Result<void> expect_sym(char c, const std::string& where) {
    const Token t = next();
    if (!is_sym(t, c)) {
      if (t.kind == Tok::end) return err(t.line, "unexpected end of file " + where + " (missing '" + std::string(1, c) + "')");
      return err(t.line, "expected '" + std::string(1, c) + "' " + where + ", got " + show(t));
    }
    return {};
  }

  Result<Token> expect_word(const std::string& what, const std::string& where) {
    const Token t = next();
    if (t.kind != Tok::word) {
      if (t.kind == Tok::end) return err(t.line, "unexpected end of file " + where + " (expected " + what + ")");
      return err(t.line, "expected " + what + " " + where + ", got " + show(t));
    }
    return t;
  }

  // NAME, NAME, ... ;   With `optional_end`, the list may also end without ';' where the next
  // construct begins (CAMBADA's "AGENTS = «id» [, «id» , ...] [;]").
  Result<std::vector<Ref>> name_list(const std::string& where, bool optional_end = false) {
    std::vector<Ref> v;
    for (;;) {
      auto w = expect_word("a name", where);
      if (!w) return Unexpected<Error>{w.error()};
      v.push_back({w->text, w->line});
      if (optional_end && (peek().kind == Tok::end || is_keyword(peek()))) return v;
      const Token t = next();
      if (is_sym(t, ';')) return v;
      if (is_sym(t, ',')) continue;
      if (t.kind == Tok::end) return err(t.line, "unexpected end of file " + where + " (missing ';')");
      return err(t.line, "expected ',' or ';' " + where + ", got " + show(t));
    }
  }

  // value words up to ';' (joined by one space: "unsigned int"); a '}' also ends the last value
  Result<Token> value(const std::string& where) {
    auto first = expect_word("a value", where);
    if (!first) return first;
    Token v = *first;
    for (;;) {
      if (is_sym(peek(), '}')) return v;
      const Token t = next();
      if (is_sym(t, ';')) return v;
      if (t.kind == Tok::word) { v.text += " " + t.text; continue; }
      if (t.kind == Tok::end) return err(t.line, "unexpected end of file " + where + " (missing ';')");
      return err(t.line, "expected ';' " + where + ", got " + show(t));
    }
  }

  Result<void> check_name(const Ref& r, const char* what) {
    if (auto why = why_not_a_macro_name(r.name); !why.empty())
      return err(r.line, std::string(what) + " '" + printable(r.name) + "' " + why + " (it becomes #define " +
                             printable(r.name) + " in rtdb_user.h)");
    return {};
  }

  Result<void> agents(const Token& kw) {
    if (agents_line_) return err(kw.line, "AGENTS declared twice (first at line " + std::to_string(agents_line_) + ")");
    agents_line_ = kw.line;
    if (auto r = expect_sym('=', "after AGENTS"); !r) return r;
    auto names = name_list("in AGENTS", true);
    if (!names) return Unexpected<Error>{names.error()};
    for (const auto& n : *names) {
      if (auto r = check_name(n, "agent"); !r) return r;
      if (cfg_.agent_index(n.name) >= 0) return err(n.line, "agent '" + n.name + "' listed twice in AGENTS");
      AgentDecl a;
      a.name = n.name;
      a.line = n.line;
      cfg_.agents.push_back(std::move(a));
    }
    if (cfg_.agents.size() > rtdb_layout::kMaxAgents)
      return err(kw.line, std::to_string(cfg_.agents.size()) + " agents, but this build supports at most " +
                              std::to_string(rtdb_layout::kMaxAgents) + " (cmake -DREFLEX_MAX_AGENTS=...)");
    return {};
  }

  Result<void> item_key(ItemDecl& it, const Token& k, bool& has_dt, bool& has_hf, bool& has_p) {
    const std::string where = "in ITEM " + it.name;
    bool* seen = k.text == "datatype" ? &has_dt : k.text == "headerfile" ? &has_hf : k.text == "period" ? &has_p : nullptr;
    if (!seen) return err(k.line, "ITEM " + it.name + ": unknown key " + show(k) + " (expected datatype, headerfile or period)");
    if (*seen) return err(k.line, "ITEM " + it.name + ": " + k.text + " given twice");
    *seen = true;
    if (auto r = expect_sym('=', "after " + k.text + " " + where); !r) return r;
    auto v = value(where);
    if (!v) return Unexpected<Error>{v.error()};
    if (k.text == "datatype") {
      it.datatype = normalise_datatype(v->text);
    } else if (k.text == "headerfile") {
      it.headerfile = v->text;
    } else {
      const std::string& s = v->text;
      const bool digits = !s.empty() && s.size() < 9 && std::all_of(s.begin(), s.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); });
      if (!digits || std::stoi(s) <= 0)
        return err(v->line, "ITEM " + it.name + ": period = '" + printable(s) + "' is not a positive integer (milliseconds)");
      it.period_ms = std::stoi(s);
    }
    return {};
  }

  Result<void> item(const Token& kw) {
    auto name = expect_word("an item name", "after ITEM");
    if (!name) return Unexpected<Error>{name.error()};
    if (auto r = check_name({name->text, name->line}, "ITEM"); !r) return r;
    if (int i = cfg_.item_index(name->text); i >= 0)
      return err(name->line, "duplicate ITEM " + name->text + " (first declared at line " + std::to_string(cfg_.items[static_cast<std::size_t>(i)].line) + ")");
    if (auto r = expect_sym('{', "after ITEM " + name->text); !r) return r;
    ItemDecl it;
    it.name = name->text;
    it.line = kw.line;
    bool has_dt = false, has_hf = false, has_p = false;
    for (;;) {
      const Token k = next();
      if (is_sym(k, '}')) break;
      if (k.kind == Tok::end) return err(k.line, "unexpected end of file in ITEM " + it.name + " (missing '}')");
      if (k.kind != Tok::word) return err(k.line, "expected a key or '}' in ITEM " + it.name + ", got " + show(k));
      if (auto r = item_key(it, k, has_dt, has_hf, has_p); !r) return r;
    }
    if (!has_dt) return err(kw.line, "ITEM " + it.name + ": missing datatype");
    cfg_.items.push_back(std::move(it));
    if (cfg_.items.size() > rtdb_layout::kMaxItems)
      return err(kw.line, "more than " + std::to_string(rtdb_layout::kMaxItems) + " items; this build supports at most " +
                              std::to_string(rtdb_layout::kMaxItems) + " (cmake -DREFLEX_MAX_ITEMS=...)");
    return {};
  }

  Result<void> schema(const Token& kw) {
    auto name = expect_word("a schema name", "after SCHEMA");
    if (!name) return Unexpected<Error>{name.error()};
    const std::string where = "in SCHEMA " + printable(name->text);
    for (const auto& s : schemas_)
      if (s.name == name->text)
        return err(name->line, "duplicate SCHEMA " + s.name + " (first declared at line " + std::to_string(s.line) + ")");
    if (auto r = expect_sym('{', "after SCHEMA " + printable(name->text)); !r) return r;
    RawSchema s;
    s.name = name->text;
    s.line = kw.line;
    bool has_s = false, has_l = false;
    for (;;) {
      const Token k = next();
      if (is_sym(k, '}')) break;
      if (k.kind == Tok::end) return err(k.line, "unexpected end of file " + where + " (missing '}')");
      if (k.kind != Tok::word) return err(k.line, "expected shared, local or '}' " + where + ", got " + show(k));
      bool* seen = k.text == "shared" ? &has_s : k.text == "local" ? &has_l : nullptr;
      if (!seen) return err(k.line, "SCHEMA " + printable(s.name) + ": unknown key " + show(k) + " (expected shared or local)");
      if (*seen) return err(k.line, "SCHEMA " + printable(s.name) + ": " + k.text + " given twice");
      *seen = true;
      if (auto r = expect_sym('=', "after " + k.text + " " + where); !r) return r;
      auto l = name_list(where);
      if (!l) return Unexpected<Error>{l.error()};
      (k.text == "shared" ? s.shared : s.local) = std::move(*l);
    }
    schemas_.push_back(std::move(s));
    return {};
  }

  Result<void> assignment(const Token& kw) {
    if (auto r = expect_sym('{', "after ASSIGNMENT"); !r) return r;
    RawAssignment a;
    a.line = kw.line;
    bool has_a = false;
    for (;;) {
      const Token k = next();
      if (is_sym(k, '}')) break;
      if (k.kind == Tok::end) return err(k.line, "unexpected end of file in ASSIGNMENT (missing '}')");
      if (k.kind != Tok::word) return err(k.line, "expected schema, agents or '}' in ASSIGNMENT, got " + show(k));
      if (k.text == "schema") {
        if (a.schema) return err(k.line, "ASSIGNMENT: schema given twice");
        if (auto r = expect_sym('=', "after schema in ASSIGNMENT"); !r) return r;
        auto w = expect_word("a schema name", "in ASSIGNMENT");
        if (!w) return Unexpected<Error>{w.error()};
        a.schema = Ref{w->text, w->line};
        if (!is_sym(peek(), '}'))
          if (auto r = expect_sym(';', "after schema = " + printable(w->text)); !r) return r;
      } else if (k.text == "agents") {
        if (has_a) return err(k.line, "ASSIGNMENT: agents given twice");
        has_a = true;
        if (auto r = expect_sym('=', "after agents in ASSIGNMENT"); !r) return r;
        auto l = name_list("in ASSIGNMENT");
        if (!l) return Unexpected<Error>{l.error()};
        a.agents = std::move(*l);
      } else {
        return err(k.line, "ASSIGNMENT: unknown key " + show(k) + " (expected schema or agents)");
      }
    }
    if (!a.schema) return err(kw.line, "ASSIGNMENT: missing schema");
    if (!has_a) return err(kw.line, "ASSIGNMENT: missing agents");
    assignments_.push_back(std::move(a));
    return {};
  }

  Result<void> check_schemas() {
    for (const auto& rs : schemas_) {
      SchemaDecl s;
      s.name = rs.name;
      s.line = rs.line;
      std::map<int, const char*> seen;  // item -> shared|local
      for (const auto* list : {&rs.shared, &rs.local}) {
        const char* kind = list == &rs.shared ? "shared" : "local";
        for (const auto& r : *list) {
          const int id = cfg_.item_index(r.name);
          if (id < 0) return err(r.line, "SCHEMA " + printable(s.name) + ": unknown item '" + printable(r.name) + "'");
          if (auto it = seen.find(id); it != seen.end()) {
            if (std::string(it->second) != kind)
              return err(r.line, "SCHEMA " + s.name + ": item " + r.name + " is both shared and local");
            return err(r.line, "SCHEMA " + s.name + ": item " + r.name + " listed twice in " + kind);
          }
          seen[id] = kind;
          (list == &rs.shared ? s.shared : s.local).push_back(id);
        }
      }
      cfg_.schemas.push_back(std::move(s));
    }
    return {};
  }

  Result<void> check_assignments() {
    std::vector<int> assigned_at(cfg_.agents.size(), 0);
    for (const auto& a : assignments_) {
      int si = -1;
      for (std::size_t i = 0; i < cfg_.schemas.size(); ++i)
        if (cfg_.schemas[i].name == a.schema->name) si = static_cast<int>(i);
      if (si < 0) return err(a.schema->line, "ASSIGNMENT: unknown schema '" + printable(a.schema->name) + "'");
      for (const auto& r : a.agents) {
        const int ai = cfg_.agent_index(r.name);
        if (ai < 0) return err(r.line, "ASSIGNMENT: unknown agent '" + printable(r.name) + "' (not in AGENTS)");
        auto& ag = cfg_.agents[static_cast<std::size_t>(ai)];
        if (ag.schema >= 0)
          return err(r.line, "agent " + r.name + " is assigned twice (schema " + cfg_.schemas[static_cast<std::size_t>(ag.schema)].name +
                                 " at line " + std::to_string(assigned_at[static_cast<std::size_t>(ai)]) + ", then " + a.schema->name + ")");
        ag.schema = si;
        assigned_at[static_cast<std::size_t>(ai)] = r.line;
        ag.shared = cfg_.schemas[static_cast<std::size_t>(si)].shared;
        ag.local = cfg_.schemas[static_cast<std::size_t>(si)].local;
      }
    }
    for (const auto& ag : cfg_.agents)
      if (ag.schema < 0) return err(ag.line, "agent " + ag.name + " has no ASSIGNMENT (add it to the agents of one)");
    return {};
  }

  Result<void> check() {
    const int last = toks_.back().line;
    if (!agents_line_) return err(last, "no AGENTS declaration (AGENTS = A, B, ...;)");
    for (const auto& it : cfg_.items)  // both become macros of rtdb_user.h
      if (int a = cfg_.agent_index(it.name); a >= 0)
        return err(it.line, "ITEM " + it.name + " has the name of agent " + it.name + " (line " +
                                std::to_string(cfg_.agents[static_cast<std::size_t>(a)].line) + "): both become #define " + it.name);
    if (auto r = check_schemas(); !r) return r;
    return check_assignments();
  }

  std::string_view src_;
  std::string_view file_;
  std::vector<Token> toks_;
  std::size_t pos_ = 0;
  int agents_line_ = 0;
  std::vector<RawSchema> schemas_;
  std::vector<RawAssignment> assignments_;
  Config cfg_;
};

bool ends_with(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}

// A table's first significant line is "# <number> ..." (an agent block) or starts with a digit.
bool looks_like_table(std::string_view text) {
  std::istringstream in{std::string(text)};
  std::string line;
  while (std::getline(in, line)) {
    const auto b = line.find_first_not_of(" \t\r");
    if (b == std::string::npos) continue;
    if (line.compare(b, 2, "##") == 0) continue;
    if (line[b] == '#') {
      const auto d = line.find_first_not_of(" \t", b + 1);
      if (d != std::string::npos && std::isdigit(static_cast<unsigned char>(line[d]))) return true;
      continue;  // an ordinary comment
    }
    return std::isdigit(static_cast<unsigned char>(line[b])) != 0;
  }
  return false;
}

}  // namespace

Result<Config> parse_config(std::string_view text, std::string_view file) { return Parser(text, file).run(); }

Result<void> check_item_size(std::uint64_t size, std::string_view where) {
  if (size == 0) return fail(Errc::parse, std::string(where) + ": size 0 (an item has at least one byte)");
  if (size > rtdb_layout::kMaxItemBytes)
    return fail(Errc::parse, std::string(where) + ": size " + std::to_string(size) + " is more than the " +
                                 std::to_string(rtdb_layout::kMaxItemBytes) + " bytes an item may have in this build");
  return {};
}

Result<void> resolve_sizes(Config& cfg, const TypeRegistry& types) {
  for (std::size_t i = 0; i < cfg.items.size(); ++i) {
    auto& it = cfg.items[i];
    if (it.size_from != SizeFrom::none) continue;
    if (auto s = types.size_of(it.datatype)) {
      it.size = *s;
      it.size_from = SizeFrom::builtin;
      continue;
    }
    if (!cfg.assigned(static_cast<int>(i))) continue;  // never stored: needs no size
    return fail(Errc::parse, cfg.file + ":" + std::to_string(it.line) + ": ITEM " + it.name + ": the size of datatype '" +
                                 it.datatype + "' comes from its headerfile " + it.effective_headerfile() +
                                 " at build time; size it with `reflex-rtdb generate --probe " + cfg.file +
                                 " --table rtdb.ini -I <include dirs>` and load the table (REFLEX_RTDB_CONF=rtdb.ini, "
                                 "or ../config/rtdb.ini as CAMBADA does)");
  }
  return {};
}

Result<Config> read_config(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return Unexpected<Error>{errno_error(Errc::not_found, "cannot read RTDB config " + printable(path))};
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string text = ss.str();
  const bool table = ends_with(path, ".ini") || (!ends_with(path, ".conf") && looks_like_table(text));
  return table ? parse_table(text, path) : parse_config(text, path);
}

Result<Config> load_config(const std::string& path, const TypeRegistry& types) {
  auto cfg = read_config(path);
  if (!cfg) return cfg;
  if (auto r = resolve_sizes(*cfg, types); !r) return Unexpected<Error>{r.error()};
  return cfg;
}

}  // namespace reflex::rtdb
