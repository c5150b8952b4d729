// reflex-rtdb: check an rtdb.conf, generate the item-id header and the per-agent item table (like
// CAMBADA's xrtdb), and dump the live RTDB of this host. Tables for people; --json for machines.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "linux_side/rtdb/rtdb.hpp"
#include "linux_side/rtdb/rtdb_conf.hpp"
#include "linux_side/rtdb/type_registry.hpp"

#ifndef REFLEX_RTDB_ITEMS_INCLUDE
#define REFLEX_RTDB_ITEMS_INCLUDE ""
#endif

namespace rtdb = reflex::rtdb;
using nlohmann::json;

namespace {

int die(const std::string& msg) {
  std::cerr << "reflex-rtdb: " << msg << "\n";
  return 1;
}

std::string names(const rtdb::Config& cfg, const std::vector<int>& ids) {
  std::string s;
  for (int id : ids) s += (s.empty() ? "" : ", ") + cfg.items[static_cast<std::size_t>(id)].name;
  return s.empty() ? "-" : s;
}

json to_json(const rtdb::Config& cfg) {
  json j;
  j["file"] = cfg.file;
  j["agents"] = json::array();
  for (std::size_t a = 0; a < cfg.agents.size(); ++a) {
    const auto& ag = cfg.agents[a];
    json sh = json::array(), lo = json::array();
    for (int id : ag.shared) sh.push_back(cfg.items[static_cast<std::size_t>(id)].name);
    for (int id : ag.local) lo.push_back(cfg.items[static_cast<std::size_t>(id)].name);
    j["agents"].push_back({{"id", a},
                           {"name", ag.name},
                           {"schema", ag.schema >= 0 ? cfg.schemas[static_cast<std::size_t>(ag.schema)].name : ""},
                           {"shared", sh},
                           {"local", lo}});
  }
  j["items"] = json::array();
  for (std::size_t i = 0; i < cfg.items.size(); ++i) {
    const auto& it = cfg.items[i];
    j["items"].push_back({{"id", i},
                          {"name", it.name},
                          {"datatype", it.datatype},
                          {"headerfile", it.headerfile},
                          {"period_ms", it.period_ms},
                          {"size", it.size},
                          {"line", it.line}});
  }
  return j;
}

void print_table(const rtdb::Config& cfg, std::ostream& o) {
  o << cfg.file << ": " << cfg.agents.size() << " agents, " << cfg.items.size() << " items, "
    << cfg.schemas.size() << " schemas\n\nItems\n";
  o << std::left << std::setw(4) << "id" << std::setw(18) << "name" << std::setw(22) << "datatype" << std::setw(18)
    << "headerfile" << std::right << std::setw(8) << "period" << std::setw(8) << "size" << "\n";
  for (std::size_t i = 0; i < cfg.items.size(); ++i) {
    const auto& it = cfg.items[i];
    o << std::left << std::setw(4) << i << std::setw(18) << it.name << std::setw(22) << it.datatype << std::setw(18)
      << (it.headerfile.empty() ? "-" : it.headerfile) << std::right << std::setw(8)
      << (it.period_ms ? std::to_string(it.period_ms) + "ms" : "-") << std::setw(8)
      << (it.size ? std::to_string(it.size) : "?") << "\n";
  }
  o << "\nAgents\n";
  for (std::size_t a = 0; a < cfg.agents.size(); ++a) {
    const auto& ag = cfg.agents[a];
    o << std::left << std::setw(4) << a << std::setw(14) << ag.name << "schema "
      << (ag.schema >= 0 ? cfg.schemas[static_cast<std::size_t>(ag.schema)].name : "-") << "\n"
      << "      shared: " << names(cfg, ag.shared) << "\n"
      << "      local:  " << names(cfg, ag.local) << "\n";
  }
}

// The generator path for datatypes the registry does not know: compile a probe that includes the
// items' headerfiles and prints sizeof of each such datatype, as CAMBADA's xrtdb did.
reflex::Result<void> probe_sizes(rtdb::Config& cfg, const std::vector<std::string>& include_dirs, const std::string& cc) {
  std::set<std::string> headers;
  std::vector<std::string> types;
  for (auto& it : cfg.items) {
    if (auto s = rtdb::TypeRegistry::builtin().size_of(it.datatype)) {
      it.size = *s;
      continue;
    }
    if (std::find(types.begin(), types.end(), it.datatype) == types.end()) types.push_back(it.datatype);
    if (!it.headerfile.empty()) headers.insert(it.headerfile);
  }
  if (types.empty()) return {};
  char tmpl[] = "/tmp/reflex-rtdb-probe-XXXXXX";
  if (!::mkdtemp(tmpl)) return reflex::fail(reflex::Errc::io, "mkdtemp failed");
  const std::filesystem::path dir(tmpl);
  {
    std::ofstream c(dir / "probe.c");
    c << "#include <stdio.h>\n#include <stdint.h>\n#include <stddef.h>\n";
    for (const auto& h : headers) c << "#include \"" << h << "\"\n";
    c << "int main(void) {\n";
    for (const auto& t : types) c << "  printf(\"%zu\\n\", sizeof(" << t << "));\n";
    c << "  return 0;\n}\n";
  }
  std::string cmd = cc;
  const auto conf_dir = std::filesystem::absolute(cfg.file).parent_path();
  cmd += " -I'" + conf_dir.string() + "'";
  if (*REFLEX_RTDB_ITEMS_INCLUDE) cmd += std::string(" -I'") + REFLEX_RTDB_ITEMS_INCLUDE + "'";
  for (const auto& d : include_dirs) cmd += " -I'" + d + "'";
  cmd += " -o '" + (dir / "probe").string() + "' '" + (dir / "probe.c").string() + "' 2> '" + (dir / "cc.log").string() + "'";
  auto cleanup = [&] { std::error_code ec; std::filesystem::remove_all(dir, ec); };
  if (std::system(cmd.c_str()) != 0) {
    std::ifstream log(dir / "cc.log");
    std::stringstream ss;
    ss << log.rdbuf();
    cleanup();
    std::string what;
    for (const auto& t : types) what += (what.empty() ? "" : ", ") + t;
    return reflex::fail(reflex::Errc::parse, cfg.file + ": cannot size datatypes " + what +
                                                 " with the C compiler (give their headerfile / -I): " + ss.str());
  }
  FILE* p = ::popen((dir / "probe").c_str(), "r");
  std::map<std::string, std::size_t> sizes;
  for (const auto& t : types) {
    unsigned long n = 0;
    if (!p || std::fscanf(p, "%lu", &n) != 1) break;
    sizes[t] = n;
  }
  if (p) ::pclose(p);
  cleanup();
  for (auto& it : cfg.items)
    if (it.size == 0) {
      auto s = sizes.find(it.datatype);
      if (s == sizes.end() || s->second == 0)
        return reflex::fail(reflex::Errc::parse, cfg.file + ":" + std::to_string(it.line) + ": cannot size datatype " + it.datatype);
      it.size = s->second;
    }
  return {};
}

reflex::Result<rtdb::Config> read_conf(const std::string& file, bool resolve) {
  std::ifstream f(file);
  if (!f) return reflex::fail(reflex::Errc::not_found, file + ": cannot read (" + std::strerror(errno) + ")");
  std::stringstream ss;
  ss << f.rdbuf();
  if (file.size() > 4 && file.substr(file.size() - 4) == ".ini") return rtdb::parse_table(ss.str(), file);
  auto cfg = rtdb::parse_config(ss.str(), file);
  if (!cfg || !resolve) return cfg;
  if (auto r = rtdb::resolve_sizes(*cfg, rtdb::TypeRegistry::builtin()); !r) return reflex::Unexpected<reflex::Error>{r.error()};
  return cfg;
}

int cmd_dump(bool as_json) {
  rtdb::OpenOptions o;
  o.create = false;
  auto db = rtdb::Rtdb::open(o);
  if (!db) return die(db.error().message);
  json j;
  j["region"] = db->region_name();
  j["self"] = db->self();
  j["agents"] = json::array();
  std::vector<std::byte> buf(64 * 1024);
  if (!as_json) std::cout << "RTDB " << db->region_name() << " (agent " << db->self() << ")\n";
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
        std::cout << "    " << std::left << std::setw(4) << it.id << std::setw(18) << it.name << std::setw(8)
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
  if (as_json) std::cout << j.dump(2) << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"reflex-rtdb: check and generate RTDB configurations (CAMBADA rtdb.conf), dump the live RTDB"};
  app.require_subcommand(1);

  std::string check_file;
  bool check_json = false;
  auto* check = app.add_subcommand("check", "validate an rtdb.conf and print its agents and items");
  check->add_option("FILE", check_file, "rtdb.conf (or a generated .ini table)")->required();
  check->add_flag("--json", check_json, "print JSON");

  std::string gen_file, gen_header, gen_table, gen_cc = "cc";
  std::vector<std::string> gen_includes;
  bool gen_probe = false;
  auto* gen = app.add_subcommand("generate", "write the item-id header and the per-agent item table");
  gen->add_option("FILE", gen_file, "rtdb.conf")->required();
  gen->add_option("--header", gen_header, "item-id header to write (#define BALL 0 ...)");
  gen->add_option("--table", gen_table, "per-agent table to write (id size period s|l)");
  gen->add_flag("--probe", gen_probe, "size datatypes unknown to the registry by compiling their headerfiles");
  gen->add_option("-I,--include", gen_includes, "include directory for --probe");
  gen->add_option("--cc", gen_cc, "C compiler for --probe");

  bool dump_json = false;
  auto* dump = app.add_subcommand("dump", "print the ages of the live items (AGENT, REFLEX_RTDB_CONF, REFLEX_RTDB_NAME)");
  dump->add_flag("--json", dump_json, "print JSON");

  CLI11_PARSE(app, argc, argv);

  if (*check) {
    auto cfg = read_conf(check_file, true);
    if (!cfg) return die(cfg.error().message);
    if (check_json) std::cout << to_json(*cfg).dump(2) << "\n";
    else print_table(*cfg, std::cout);
    return 0;
  }
  if (*gen) {
    if (gen_header.empty() && gen_table.empty()) return die("generate: give --header and/or --table");
    auto cfg = read_conf(gen_file, !gen_probe);
    if (!cfg) return die(cfg.error().message);
    if (gen_probe)
      if (auto r = probe_sizes(*cfg, gen_includes, gen_cc); !r) return die(r.error().message);
    auto write = [](const std::string& path, const std::string& text) {
      std::ofstream f(path);
      f << text;
      return static_cast<bool>(f);
    };
    if (!gen_header.empty() && !write(gen_header, rtdb::generate_header(*cfg))) return die("cannot write " + gen_header);
    if (!gen_table.empty() && !write(gen_table, rtdb::generate_table(*cfg))) return die("cannot write " + gen_table);
    std::cout << "reflex-rtdb: " << cfg->items.size() << " items, " << cfg->agents.size() << " agents";
    if (!gen_header.empty()) std::cout << " -> " << gen_header;
    if (!gen_table.empty()) std::cout << " -> " << gen_table;
    std::cout << "\n";
    return 0;
  }
  if (*dump) return cmd_dump(dump_json);
  return 0;
}
