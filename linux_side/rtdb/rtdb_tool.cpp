// reflex-rtdb: check an rtdb.conf (or a generated table), generate rtdb_user.h and rtdb.ini as
// CAMBADA's xrtdb does (sizing headerfile datatypes with --probe), dump the live RTDB of this host,
// and clean regions left by crashed runs (CAMBADA's rtdb_clean). Tables for people, --json for
// machines; exit 0 on success, 1 on any error (printed as file:line: message).
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "linux_side/rtdb/conf_text.hpp"
#include "linux_side/rtdb/rtdb.hpp"
#include "linux_side/rtdb/rtdb_conf.hpp"
#include "linux_side/rtdb/rtdb_probe.hpp"
#include "linux_side/rtdb/type_registry.hpp"

#ifndef REFLEX_RTDB_ITEMS_INCLUDE  // the source tree's include dir (build trees)
#define REFLEX_RTDB_ITEMS_INCLUDE ""
#endif
#ifndef REFLEX_RTDB_INCLUDEDIR  // CMAKE_INSTALL_INCLUDEDIR (installed: <prefix>/<includedir>/reflex)
#define REFLEX_RTDB_INCLUDEDIR "include"
#endif

namespace rtdb = reflex::rtdb;
namespace fs = std::filesystem;
using nlohmann::json;
using reflex::rtdb::printable;

namespace {

int die(const std::string& msg) {
  std::cerr << "reflex-rtdb: " << msg << "\n";
  return 1;
}

// JSON never aborts on bytes that are not UTF-8 (a file name, say): they become U+FFFD.
void print_json(const json& j) { std::cout << j.dump(2, ' ', false, json::error_handler_t::replace) << "\n"; }

// Item names, wrapped to 80 columns after a 14-column indent.
std::string names(const rtdb::Config& cfg, const std::vector<int>& ids) {
  std::string s, line;
  for (std::size_t k = 0; k < ids.size(); ++k) {
    const std::string n = cfg.items[static_cast<std::size_t>(ids[k])].name + (k + 1 < ids.size() ? "," : "");
    if (!line.empty() && 14 + line.size() + 1 + n.size() > 80) {
      s += line + "\n" + std::string(14, ' ');
      line.clear();
    }
    line += (line.empty() ? "" : " ") + n;
  }
  s += line;
  return s.empty() ? "-" : s;
}

const char* size_from(rtdb::SizeFrom f) {
  switch (f) {
    case rtdb::SizeFrom::none: return "headerfile";
    case rtdb::SizeFrom::builtin: return "builtin";
    case rtdb::SizeFrom::probe: return "probe";
    case rtdb::SizeFrom::table: return "table";
  }
  return "?";
}

json to_json(const rtdb::Config& cfg) {
  json j;
  j["file"] = cfg.file;
  j["format"] = cfg.format == rtdb::Config::Format::conf ? "conf" : "table";
  j["agents"] = json::array();
  for (std::size_t a = 0; a < cfg.agents.size(); ++a) {
    const auto& ag = cfg.agents[a];
    json sh = json::array(), lo = json::array();
    for (int id : ag.shared) sh.push_back(cfg.items[static_cast<std::size_t>(id)].name);
    for (int id : ag.local) lo.push_back(cfg.items[static_cast<std::size_t>(id)].name);
    j["agents"].push_back({{"id", a}, {"name", ag.name},
                           {"schema", ag.schema >= 0 ? cfg.schemas[static_cast<std::size_t>(ag.schema)].name : ""},
                           {"shared", sh}, {"local", lo}});
  }
  j["items"] = json::array();
  for (std::size_t i = 0; i < cfg.items.size(); ++i) {
    const auto& it = cfg.items[i];
    json ji{{"id", i}, {"name", it.name}, {"datatype", it.datatype}, {"headerfile", it.effective_headerfile()},
            {"period_ms", it.period_ms}, {"size_from", size_from(it.size_from)}, {"line", it.line},
            {"assigned", cfg.assigned(static_cast<int>(i))}};
    ji["size"] = it.size_from == rtdb::SizeFrom::none ? json(nullptr) : json(it.size);
    j["items"].push_back(ji);
  }
  return j;
}

std::string fit(const std::string& s, std::size_t w) { return s.size() < w ? s : s.substr(0, w - 2) + "~"; }

void print_table(const rtdb::Config& cfg, std::ostream& o) {
  o << printable(cfg.file) << ": " << cfg.agents.size() << " agents, " << cfg.items.size() << " items, "
    << cfg.schemas.size() << " schemas\n\nItems\n";
  o << std::left << std::setw(4) << "id" << std::setw(19) << "name" << std::setw(19) << "datatype" << std::setw(19)
    << "headerfile" << std::right << std::setw(7) << "period" << std::setw(10) << "size" << "\n";
  bool deferred = false;
  for (std::size_t i = 0; i < cfg.items.size(); ++i) {
    const auto& it = cfg.items[i];
    std::string size = it.size_from == rtdb::SizeFrom::none ? "header" : std::to_string(it.size);
    if (it.size_from == rtdb::SizeFrom::none) deferred = true;
    if (!cfg.assigned(static_cast<int>(i))) size += "*";
    o << std::left << std::setw(4) << i << std::setw(19) << fit(it.name, 19) << std::setw(19) << fit(printable(it.datatype), 19)
      << std::setw(19) << fit(printable(it.effective_headerfile()), 19) << std::right << std::setw(7) << it.period_ms
      << std::setw(10) << size << "\n";
  }
  if (deferred)
    o << "(size 'header': from its headerfile at build time; generate --probe sizes it)\n";
  if (std::any_of(cfg.items.begin(), cfg.items.end(), [&](const auto& it) { return !cfg.assigned(cfg.item_index(it.name)); }))
    o << "(*: assigned to no agent, never stored)\n";
  o << "\nAgents\n";
  for (std::size_t a = 0; a < cfg.agents.size(); ++a) {
    const auto& ag = cfg.agents[a];
    o << std::left << std::setw(4) << a << std::setw(18) << ag.name << "schema "
      << (ag.schema >= 0 ? cfg.schemas[static_cast<std::size_t>(ag.schema)].name : "-") << "\n"
      << "      shared: " << names(cfg, ag.shared) << "\n"
      << "      local:  " << names(cfg, ag.local) << "\n";
  }
}

// reflex's own headers (reflex_items.h): installed beside the tool, or the source tree's.
std::vector<std::string> reflex_include_dirs() {
  std::vector<std::string> v;
  std::error_code ec;
  const auto exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto d = (exe.parent_path() / ".." / REFLEX_RTDB_INCLUDEDIR / "reflex").lexically_normal();
    if (fs::is_regular_file(d / "reflex_items.h", ec)) v.push_back(d.string());
  }
  if (v.empty() && *REFLEX_RTDB_ITEMS_INCLUDE && fs::is_directory(REFLEX_RTDB_ITEMS_INCLUDE, ec)) v.emplace_back(REFLEX_RTDB_ITEMS_INCLUDE);
  return v;
}

struct DumpItem {
  json j;
  std::string line;
};

int cmd_dump(bool as_json) {
  rtdb::OpenOptions o;
  o.create = false;
  o.reclaim_stale = false;  // look, do not touch
  auto db = rtdb::Rtdb::open(o);
  if (!db) return die(db.error().message);
  const auto use = rtdb::Rtdb::usage(db->region_name());
  json j{{"region", db->region_name()}, {"self", db->self()}, {"creator_pid", use.creator_pid},
         {"creator_alive", use.creator_alive}, {"agents", json::array()}};
  std::vector<std::byte> buf;
  if (!as_json) {
    std::cout << "RTDB " << db->region_name() << " (agent " << db->self() << ")";
    if (!use.creator_alive) std::cout << "  creator pid " << use.creator_pid << " is gone";
    std::cout << "\n";
  }
  for (const auto& ag : db->agents()) {
    json ja{{"id", ag.id}, {"name", ag.name}, {"items", json::array()}};
    if (!as_json) std::cout << ag.id << " " << ag.name << (ag.self ? " (self)" : "") << "\n";
    for (const auto& it : db->items(ag.id)) {
      if (buf.size() < it.size) buf.resize(it.size);
      auto r = db->get_raw(ag.id, it.id, buf.data(), it.size);
      json ji{{"id", it.id}, {"name", it.name}, {"shared", it.shared}, {"size", it.size}};
      if (r) {
        ji["age_ms"] = reflex::to_ms(r->age);
        ji["version"] = r->version;
      } else {
        ji["error"] = rtdb::to_string(r.error());
      }
      if (!as_json) {
        std::cout << "    " << std::left << std::setw(4) << it.id << std::setw(20) << it.name << std::setw(8)
                  << (it.shared ? "shared" : "local");
        if (r)
          std::cout << std::right << std::setw(12) << std::fixed << std::setprecision(1) << reflex::to_ms(r->age)
                    << " ms  v" << r->version << "\n";
        else
          std::cout << "  " << rtdb::to_string(r.error()) << "\n";
      }
      ja["items"].push_back(ji);
    }
    j["agents"].push_back(ja);
  }
  if (as_json) print_json(j);
  return 0;
}

// CAMBADA's rtdb_clean: remove RTDB regions nobody uses (all of them, or the named ones).
int cmd_clean(const std::vector<std::string>& named, bool force, bool dry_run, bool as_json) {
  const bool all = named.empty();
  const auto regions = all ? rtdb::Rtdb::list_regions() : named;
  json j = json::array();
  int failed = 0;
  if (!as_json && regions.empty()) std::cout << "no RTDB regions\n";
  for (const auto& name : regions) {
    const auto u = rtdb::Rtdb::usage(name);
    std::string state;
    if (!u.exists) {
      state = "not found";
      ++failed;
    } else if (!u.rtdb) {
      state = "not an RTDB region: kept";
      ++failed;
    } else if (u.in_use && !force) {
      std::string who;
      for (pid_t p : u.users) who += (who.empty() ? "" : ",") + std::to_string(p);
      state = "in use" + (who.empty() ? std::string() : " by pid " + who) + ": kept";
      if (!all) ++failed;
    } else if (dry_run) {
      state = u.creator_alive ? "unused: would remove" : "left by a crashed run: would remove";
    } else if (auto r = rtdb::Rtdb::remove(name); !r) {
      state = r.error().message;
      ++failed;
    } else {
      state = u.in_use ? "removed (forced: its users keep their mapping)"
                       : u.creator_alive ? "removed (unused)" : "removed (left by a crashed run)";
    }
    j.push_back({{"region", name}, {"state", state}, {"creator_pid", u.creator_pid}, {"creator_alive", u.creator_alive},
                 {"in_use", u.in_use}});
    if (!as_json) std::cout << std::left << std::setw(40) << name << " " << state << "\n";
  }
  if (as_json) print_json(j);
  return failed ? 1 : 0;
}

struct GenArgs {
  std::string file, header, table;
  std::vector<std::string> includes;
  std::string cc, cxx, lang = "auto";
  bool probe = false, verbose = false;
};

int cmd_generate(const GenArgs& g) {
  if (g.header.empty() && g.table.empty()) return die("generate: give --header rtdb_user.h and/or --table rtdb.ini");
  auto cfg = rtdb::read_config(g.file);
  if (!cfg) return die(cfg.error().message);
  if (g.probe) {
    rtdb::ProbeOptions po;
    po.include_dirs = g.includes;
    po.reflex_include_dirs = reflex_include_dirs();
    po.cc = g.cc;
    po.cxx = g.cxx;
    po.language = g.lang == "c" ? rtdb::ProbeOptions::Language::c
                  : g.lang == "c++" ? rtdb::ProbeOptions::Language::cxx : rtdb::ProbeOptions::Language::automatic;
    po.verbose = g.verbose;
    auto rep = rtdb::probe_sizes(*cfg, po);
    if (!rep) return die(rep.error().message);
    if (!rep->language.empty())
      std::cout << "reflex-rtdb: sized " << rep->datatypes.size() << " datatypes as " << rep->language << " (" << rep->command << ")\n";
  } else if (!g.table.empty()) {
    if (auto r = rtdb::resolve_sizes(*cfg, rtdb::TypeRegistry::builtin()); !r) return die(r.error().message);
  }
  auto write = [](const std::string& path, const std::string& text) {
    std::ofstream f(path);
    f << text;
    return static_cast<bool>(f);
  };
  if (!g.table.empty()) {
    auto t = rtdb::generate_table(*cfg, fs::path(g.table).filename().string());
    if (!t) return die(t.error().message);
    if (!write(g.table, *t)) return die("cannot write " + g.table + ": " + std::strerror(errno));
  }
  if (!g.header.empty() && !write(g.header, rtdb::generate_user_header(*cfg)))
    return die("cannot write " + g.header + ": " + std::strerror(errno));
  std::cout << "reflex-rtdb: " << cfg->items.size() << " items, " << cfg->agents.size() << " agents";
  if (!g.header.empty()) std::cout << " -> " << g.header;
  if (!g.table.empty()) std::cout << " -> " << g.table;
  std::cout << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"reflex-rtdb: check and generate RTDB configurations (CAMBADA rtdb.conf / rtdb.ini), dump the live RTDB, "
               "clean regions of crashed runs"};
  app.require_subcommand(1);

  std::string check_file;
  bool check_json = false;
  auto* check = app.add_subcommand("check", "validate an rtdb.conf or rtdb.ini and print its agents and items");
  check->add_option("FILE", check_file, "rtdb.conf, or a generated rtdb.ini")->required();
  check->add_flag("--json", check_json, "print JSON");

  GenArgs g;
  auto* gen = app.add_subcommand("generate", "write rtdb_user.h and rtdb.ini as CAMBADA's xrtdb does");
  gen->add_option("FILE", g.file, "rtdb.conf")->required();
  gen->add_option("--header", g.header, "rtdb_user.h to write (#define CAMBADA_1 1, #define ROBOT_WS 0, ...)");
  gen->add_option("--table", g.table, "rtdb.ini to write (# n NAME blocks of id size period s|l)");
  gen->add_flag("--probe", g.probe, "size datatypes of headerfiles by compiling them (as xrtdb)");
  gen->add_option("-I,--include", g.includes, "include directory for --probe (searched before reflex's own)");
  gen->add_option("--cc", g.cc, "C compiler for --probe (default $CC or cc)");
  gen->add_option("--cxx", g.cxx, "C++ compiler for --probe (default $CXX or c++)");
  gen->add_option("--lang", g.lang, "language of the headers: auto, c or c++")->check(CLI::IsMember({"auto", "c", "c++"}));
  gen->add_flag("--verbose", g.verbose, "show the compiler's whole output on errors");

  bool dump_json = false;
  auto* dump = app.add_subcommand("dump", "print the ages of the live items (AGENT, REFLEX_RTDB_CONF, REFLEX_RTDB_NAME)");
  dump->add_flag("--json", dump_json, "print JSON");

  std::vector<std::string> clean_names;
  bool clean_force = false, clean_dry = false, clean_json = false;
  auto* clean = app.add_subcommand("clean", "remove RTDB regions nobody uses (CAMBADA's rtdb_clean)");
  clean->add_option("REGION", clean_names, "region names (default: every RTDB region in /dev/shm)");
  clean->add_flag("--force", clean_force, "remove named regions even while in use");
  clean->add_flag("--dry-run", clean_dry, "only say what would be removed");
  clean->add_flag("--json", clean_json, "print JSON");

  CLI11_PARSE(app, argc, argv);

  if (*check) {
    auto cfg = rtdb::read_config(check_file);
    if (!cfg) return die(cfg.error().message);
    for (auto& it : cfg->items)  // built-in datatypes get their size; the rest come from headerfiles
      if (it.size_from == rtdb::SizeFrom::none)
        if (auto s = rtdb::TypeRegistry::builtin().size_of(it.datatype)) {
          it.size = *s;
          it.size_from = rtdb::SizeFrom::builtin;
        }
    if (check_json) print_json(to_json(*cfg));
    else print_table(*cfg, std::cout);
    return 0;
  }
  if (*gen) return cmd_generate(g);
  if (*dump) return cmd_dump(dump_json);
  if (*clean) return cmd_clean(clean_names, clean_force, clean_dry, clean_json);
  return 0;
}
