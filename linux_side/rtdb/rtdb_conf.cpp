// rtdb.conf parser: a hand-written lexer + recursive descent (the grammar is CAMBADA's own, five
// constructs; no library parses it), then a checking pass that resolves names. Errors are
// "file:line: message" and name the offending token.
#include "linux_side/rtdb/rtdb_conf.hpp"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "linux_side/rtdb/type_registry.hpp"
#include "shared/rtdb_layout.hpp"

#ifndef REFLEX_RTDB_INSTALLED_CONF
#define REFLEX_RTDB_INSTALLED_CONF ""
#endif
#ifndef REFLEX_RTDB_SOURCE_CONF
#define REFLEX_RTDB_SOURCE_CONF ""
#endif

namespace reflex::rtdb {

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

bool is_identifier(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  return std::all_of(s.begin(), s.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
}

std::string show(const Token& t) {
  if (t.kind == Tok::end) return "end of file";
  return "'" + t.text + "'";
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
    return std::move(cfg_);
  }

 private:
  Unexpected<Error> err(int line, const std::string& msg) const {
    return fail(Errc::parse, std::string(file_) + ":" + std::to_string(line) + ": " + msg);
  }

  Result<void> lex() {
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
        if (i >= src_.size() || src_[i] != '"') return err(line, "unterminated string starting with '\"" +
                                                                     std::string(src_.substr(start, i - start)) + "'");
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
      return err(line, std::string("invalid character '") + c + "'");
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

  // NAME, NAME, ... ;
  Result<std::vector<Ref>> name_list(const std::string& where) {
    std::vector<Ref> v;
    for (;;) {
      auto w = expect_word("a name", where);
      if (!w) return Unexpected<Error>{w.error()};
      v.push_back({w->text, w->line});
      const Token t = next();
      if (is_sym(t, ';')) return v;
      if (is_sym(t, ',')) continue;
      if (t.kind == Tok::end) return err(t.line, "unexpected end of file " + where + " (missing ';')");
      return err(t.line, "expected ',' or ';' " + where + ", got " + show(t));
    }
  }

  // value words up to ';' (joined by one space: "unsigned int")
  Result<Token> value(const std::string& where) {
    auto first = expect_word("a value", where);
    if (!first) return first;
    Token v = *first;
    for (;;) {
      const Token t = next();
      if (is_sym(t, ';')) return v;
      if (t.kind == Tok::word) { v.text += " " + t.text; continue; }
      if (t.kind == Tok::end) return err(t.line, "unexpected end of file " + where + " (missing ';')");
      return err(t.line, "expected ';' " + where + ", got " + show(t));
    }
  }

  Result<void> agents(const Token& kw) {
    if (agents_line_) return err(kw.line, "AGENTS declared twice (first at line " + std::to_string(agents_line_) + ")");
    agents_line_ = kw.line;
    if (auto r = expect_sym('=', "after AGENTS"); !r) return r;
    auto names = name_list("in AGENTS");
    if (!names) return Unexpected<Error>{names.error()};
    for (const auto& n : *names) {
      if (n.name.size() >= rtdb_layout::kNameLen)
        return err(n.line, "agent name '" + n.name + "' is longer than " + std::to_string(rtdb_layout::kNameLen - 1) + " characters");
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

  Result<void> item(const Token& kw) {
    auto name = expect_word("an item name", "after ITEM");
    if (!name) return Unexpected<Error>{name.error()};
    const std::string where = "in ITEM " + name->text;
    if (!is_identifier(name->text)) return err(name->line, "ITEM '" + name->text + "' is not a C identifier (it becomes #define " + name->text + ")");
    if (name->text.size() >= rtdb_layout::kNameLen)
      return err(name->line, "ITEM name '" + name->text + "' is longer than " + std::to_string(rtdb_layout::kNameLen - 1) + " characters");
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
      if (k.kind == Tok::end) return err(k.line, "unexpected end of file " + where + " (missing '}')");
      if (k.kind != Tok::word) return err(k.line, "expected a key or '}' " + where + ", got " + show(k));
      bool* seen = k.text == "datatype" ? &has_dt : k.text == "headerfile" ? &has_hf : k.text == "period" ? &has_p : nullptr;
      if (!seen) return err(k.line, "ITEM " + it.name + ": unknown key '" + k.text + "' (expected datatype, headerfile or period)");
      if (*seen) return err(k.line, "ITEM " + it.name + ": " + k.text + " given twice");
      *seen = true;
      if (auto r = expect_sym('=', "after " + k.text + " " + where); !r) return r;
      auto v = value(where);
      if (!v) return Unexpected<Error>{v.error()};
      if (k.text == "datatype") it.datatype = normalise_datatype(v->text);
      else if (k.text == "headerfile") it.headerfile = v->text;
      else {
        const std::string& s = v->text;
        const bool digits = !s.empty() && s.size() < 9 && std::all_of(s.begin(), s.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); });
        if (!digits || std::stoi(s) <= 0)
          return err(v->line, "ITEM " + it.name + ": period = '" + s + "' is not a positive integer (milliseconds)");
        it.period_ms = std::stoi(s);
      }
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
    const std::string where = "in SCHEMA " + name->text;
    for (const auto& s : schemas_)
      if (s.name == name->text)
        return err(name->line, "duplicate SCHEMA " + name->text + " (first declared at line " + std::to_string(s.line) + ")");
    if (auto r = expect_sym('{', "after SCHEMA " + name->text); !r) return r;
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
      if (!seen) return err(k.line, "SCHEMA " + s.name + ": unknown key '" + k.text + "' (expected shared or local)");
      if (*seen) return err(k.line, "SCHEMA " + s.name + ": " + k.text + " given twice");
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
        if (auto r = expect_sym(';', "after schema = " + w->text); !r) return r;
      } else if (k.text == "agents") {
        if (has_a) return err(k.line, "ASSIGNMENT: agents given twice");
        has_a = true;
        if (auto r = expect_sym('=', "after agents in ASSIGNMENT"); !r) return r;
        auto l = name_list("in ASSIGNMENT");
        if (!l) return Unexpected<Error>{l.error()};
        a.agents = std::move(*l);
      } else {
        return err(k.line, "ASSIGNMENT: unknown key '" + k.text + "' (expected schema or agents)");
      }
    }
    if (!a.schema) return err(kw.line, "ASSIGNMENT: missing schema");
    if (!has_a) return err(kw.line, "ASSIGNMENT: missing agents");
    assignments_.push_back(std::move(a));
    return {};
  }

  Result<void> check() {
    const int last = toks_.back().line;
    if (!agents_line_) return err(last, "no AGENTS declaration (AGENTS = A, B, ...;)");
    for (const auto& rs : schemas_) {
      SchemaDecl s;
      s.name = rs.name;
      s.line = rs.line;
      std::map<int, std::pair<const char*, int>> seen;  // item -> (shared|local, line)
      for (const auto* list : {&rs.shared, &rs.local}) {
        const char* kind = list == &rs.shared ? "shared" : "local";
        for (const auto& r : *list) {
          const int id = cfg_.item_index(r.name);
          if (id < 0) return err(r.line, "SCHEMA " + s.name + ": unknown item '" + r.name + "'");
          if (auto it = seen.find(id); it != seen.end()) {
            if (std::string(it->second.first) != kind)
              return err(r.line, "SCHEMA " + s.name + ": item " + r.name + " is both shared and local");
            return err(r.line, "SCHEMA " + s.name + ": item " + r.name + " listed twice in " + kind);
          }
          seen[id] = {kind, r.line};
          (list == &rs.shared ? s.shared : s.local).push_back(id);
        }
      }
      cfg_.schemas.push_back(std::move(s));
    }
    std::vector<int> assigned_at(cfg_.agents.size(), 0);
    for (const auto& a : assignments_) {
      int si = -1;
      for (std::size_t i = 0; i < cfg_.schemas.size(); ++i)
        if (cfg_.schemas[i].name == a.schema->name) si = static_cast<int>(i);
      if (si < 0) return err(a.schema->line, "ASSIGNMENT: unknown schema '" + a.schema->name + "'");
      for (const auto& r : a.agents) {
        const int ai = cfg_.agent_index(r.name);
        if (ai < 0) return err(r.line, "ASSIGNMENT: unknown agent '" + r.name + "' (not in AGENTS)");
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

}  // namespace

Result<Config> parse_config(std::string_view text, std::string_view file) { return Parser(text, file).run(); }

Result<void> resolve_sizes(Config& cfg, const TypeRegistry& types) {
  for (auto& it : cfg.items) {
    if (it.size != 0) continue;
    auto s = types.size_of(it.datatype);
    if (!s)
      return fail(Errc::parse, cfg.file + ":" + std::to_string(it.line) + ": ITEM " + it.name + ": unknown datatype '" +
                                   it.datatype + "' (not a C scalar or Reflex* item; for other types run `reflex-rtdb generate --probe` "
                                   "and load the generated table)");
    it.size = *s;
  }
  return {};
}

Result<Config> load_config(const std::string& path, const TypeRegistry& types) {
  std::ifstream f(path);
  if (!f) return Unexpected<Error>{errno_error(Errc::not_found, "cannot read RTDB config " + path)};
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string text = ss.str();
  if (ends_with(path, ".ini")) return parse_table(text, path);
  auto cfg = parse_config(text, path);
  if (!cfg) return cfg;
  if (auto r = resolve_sizes(*cfg, types); !r) return Unexpected<Error>{r.error()};
  return cfg;
}

std::string generate_header(const Config& cfg) {
  std::ostringstream o;
  o << "/* RTDB item ids, generated by reflex-rtdb generate from " << cfg.file << ". Do not edit. */\n"
    << "#ifndef REFLEX_RTDB_ITEMS_H\n#define REFLEX_RTDB_ITEMS_H\n\n";
  std::vector<std::string> headers;
  for (const auto& it : cfg.items)
    if (!it.headerfile.empty() && std::find(headers.begin(), headers.end(), it.headerfile) == headers.end())
      headers.push_back(it.headerfile);
  for (const auto& h : headers) o << "#include \"" << h << "\"\n";
  if (!headers.empty()) o << "\n";
  o << "/* agents (Whoami() / DB_get agent numbers) */\n";
  for (std::size_t i = 0; i < cfg.agents.size(); ++i) o << "#define AGENT_" << cfg.agents[i].name << " " << i << "\n";
  o << "#define N_AGENTS " << cfg.agents.size() << "\n\n/* items */\n";
  for (std::size_t i = 0; i < cfg.items.size(); ++i) o << "#define " << cfg.items[i].name << " " << i << "\n";
  o << "#define N_ITEMS " << cfg.items.size() << "\n\n#endif\n";
  return o.str();
}

std::string generate_table(const Config& cfg) {
  std::ostringstream o;
  o << "# RTDB item table, generated by reflex-rtdb generate from " << cfg.file << ". Do not edit.\n"
    << "# [agent] then one line per item: id size period s|l  # NAME datatype\n";
  for (const auto& ag : cfg.agents) {
    o << "[" << ag.name << "]\n";
    auto line = [&](int id, char sl) {
      const auto& it = cfg.items[static_cast<std::size_t>(id)];
      o << id << " " << it.size << " " << it.period_ms << " " << sl << "  # " << it.name << " " << it.datatype << "\n";
    };
    for (int id : ag.shared) line(id, 's');
    for (int id : ag.local) line(id, 'l');
  }
  return o.str();
}

Result<Config> parse_table(std::string_view text, std::string_view file) {
  Config cfg;
  cfg.file = std::string(file);
  auto err = [&](int line, const std::string& m) {
    return fail(Errc::parse, std::string(file) + ":" + std::to_string(line) + ": " + m);
  };
  std::istringstream in{std::string(text)};
  std::string raw;
  int line = 0;
  while (std::getline(in, raw)) {
    ++line;
    std::string comment;
    if (auto h = raw.find('#'); h != std::string::npos) {
      comment = raw.substr(h + 1);
      raw.resize(h);
    }
    std::istringstream ls(raw);
    std::string first;
    if (!(ls >> first)) continue;
    if (first.front() == '[') {
      if (first.back() != ']' || first.size() < 3) return err(line, "expected [agent], got '" + first + "'");
      AgentDecl a;
      a.name = first.substr(1, first.size() - 2);
      a.line = line;
      if (cfg.agent_index(a.name) >= 0) return err(line, "agent [" + a.name + "] listed twice");
      cfg.agents.push_back(std::move(a));
      if (cfg.agents.size() > rtdb_layout::kMaxAgents) return err(line, "too many agents for this build");
      continue;
    }
    if (cfg.agents.empty()) return err(line, "item line before the first [agent]");
    long id = -1, period = -1;
    long long size = -1;
    std::string sl, extra;
    try {
      id = std::stol(first);
    } catch (...) {
      return err(line, "expected an item id, got '" + first + "'");
    }
    if (!(ls >> size >> period >> sl) || (sl != "s" && sl != "l") || (ls >> extra) || id < 0 || size <= 0 || period < 0)
      return err(line, "expected 'id size period s|l', got '" + raw + "'");
    if (id >= static_cast<long>(rtdb_layout::kMaxItems)) return err(line, "item id " + std::to_string(id) + " exceeds this build's maximum");
    std::istringstream cs(comment);
    std::string name, dt, w;
    cs >> name;
    while (cs >> w) dt += (dt.empty() ? "" : " ") + w;
    if (name.empty()) name = "ITEM_" + std::to_string(id);
    const auto uid = static_cast<std::size_t>(id);
    if (cfg.items.size() <= uid) cfg.items.resize(uid + 1);
    auto& it = cfg.items[uid];
    if (it.size != 0 && (it.size != static_cast<std::size_t>(size) || it.period_ms != period || it.name != name))
      return err(line, "item " + std::to_string(id) + " differs from its earlier line " + std::to_string(it.line));
    it.name = name;
    it.datatype = dt;
    it.size = static_cast<std::size_t>(size);
    it.period_ms = static_cast<int>(period);
    if (it.line == 0) it.line = line;
    auto& ag = cfg.agents.back();
    auto& list = sl == "s" ? ag.shared : ag.local;
    if (std::find(ag.shared.begin(), ag.shared.end(), id) != ag.shared.end() ||
        std::find(ag.local.begin(), ag.local.end(), id) != ag.local.end())
      return err(line, "item " + std::to_string(id) + " listed twice for agent " + ag.name);
    list.push_back(static_cast<int>(id));
  }
  if (cfg.agents.empty()) return err(line, "no [agent] sections");
  for (std::size_t i = 0; i < cfg.items.size(); ++i)
    if (cfg.items[i].size == 0) {  // an id no agent uses: keep the numbering, give it a name
      cfg.items[i].name = "ITEM_" + std::to_string(i);
      cfg.items[i].size = 1;
    }
  return cfg;
}

Result<std::string> default_config_path() {
  if (const char* e = std::getenv("REFLEX_RTDB_CONF"); e && *e) {
    if (!std::filesystem::exists(e)) return fail(Errc::not_found, std::string("REFLEX_RTDB_CONF=") + e + ": no such file");
    return std::string(e);
  }
  std::vector<std::string> tried = {"config/rtdb.conf"};
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto d = exe.parent_path();
    for (const char* rel : {"../share/reflex/rtdb.conf", "../config/rtdb.conf", "../../config/rtdb.conf", "../../../config/rtdb.conf"})
      tried.push_back((d / rel).lexically_normal().string());
  }
  if (*REFLEX_RTDB_INSTALLED_CONF) tried.emplace_back(REFLEX_RTDB_INSTALLED_CONF);
  if (*REFLEX_RTDB_SOURCE_CONF) tried.emplace_back(REFLEX_RTDB_SOURCE_CONF);
  std::string list;
  for (const auto& p : tried) {
    if (std::filesystem::is_regular_file(p, ec)) return p;
    list += (list.empty() ? "" : ", ") + p;
  }
  return fail(Errc::not_found, "no RTDB config found (tried " + list + "); set REFLEX_RTDB_CONF=<rtdb.conf or table.ini>");
}

}  // namespace reflex::rtdb
