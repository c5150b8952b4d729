// The CAMBADA C API (include/rtdb_api.h, rtdb_comm.h, rtdb_sim.h, rtdb.h) over reflex::rtdb::Rtdb.
// One process may hold several agents' RTDBs (CAMBADA's "agent memories"): DB_init opens its own,
// DB_init_all every agent's (the simulator); index n for the first team, MAX_AGENTS + n for the
// second. Init/free calls are not thread-safe against concurrent puts/gets (as in CAMBADA: call
// them at start-up and shut-down); DB_put / DB_get / DB_put_in / DB_get_from may be called from any
// thread in between and never allocate.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>

#include "linux_side/rtdb/include/rtdb.h"
#include "linux_side/rtdb/rtdb.hpp"
#include "shared/rtdb_layout.hpp"

namespace {

namespace L = reflex::rtdb_layout;
using reflex::rtdb::Rtdb;

static_assert(MAX_AGENTS == L::kMaxAgents && MAX_RECS == L::kMaxItems, "rtdbdefs.h is generated from this build's limits");
static_assert(sizeof(RTDBconf_var) == 3 * sizeof(int));

constexpr int kInstances = 2 * MAX_AGENTS;

std::optional<Rtdb> g_db[kInstances];
Rtdb* g_ptr[kInstances] = {};  // the hot paths read these, not the optionals
int g_self = -1;               // DB_init's instance, -1 before (CAMBADA's __agent)
std::string g_config_file;     // DB_set_config_file
char g_error[512] = "";

void set_error(const std::string& m) { std::snprintf(g_error, sizeof g_error, "%s", m.c_str()); }

bool second_team_from_env() {
  const char* e = std::getenv("SECOND_RTDB");
  return e && std::atoi(e) != 0;
}

reflex::rtdb::OpenOptions options(bool second) {
  reflex::rtdb::OpenOptions o;
  o.config_path = g_config_file;
  if (second) {  // the second team's regions: <prefix>2.<agent>
    const char* p = std::getenv("REFLEX_RTDB_PREFIX");
    o.region_prefix = std::string(p && *p ? p : "reflex.rtdb.") + "2.";
    o.use_env_region_name = false;
  }
  return o;
}

void note_reclaim(const Rtdb& db, const char* who) {
  if (!db.reclaimed_stale()) return;
  std::fprintf(stderr, "%s: RTDB region %s was left by a crashed run (creator pid %d): removed, starting clean\n", who,
               db.region_name().c_str(), static_cast<int>(db.reclaimed_from_pid()));
}

Rtdb* instance(int rtdb) noexcept { return static_cast<unsigned>(rtdb) < static_cast<unsigned>(kInstances) ? g_ptr[rtdb] : nullptr; }

int age_ms(const reflex::rtdb::RawSample& s) noexcept {
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(s.age).count();
  return ms > 0x7fffffff ? 0x7fffffff : static_cast<int>(ms);
}

// [rt-safe] DB_get / DB_get_from.
int get_item(Rtdb* db, int agent, int id, void* value) noexcept {
  if (!db || !value) return -1;
  if (agent == SELF) agent = db->self();
  const std::size_t n = db->item_size(agent, id);
  if (n == 0) return -1;
  auto r = db->get_raw(agent, id, value, n);
  if (r) return age_ms(*r);
  if (r.error() == reflex::rtdb::DbError::no_data) std::memset(value, 0, n);
  return -1;
}

// [rt-safe] DB_put / DB_put_in.
int put_item(Rtdb* db, int agent, int id, const void* value, int life) noexcept {
  if (!db || !value) return -1;
  if (agent == SELF) agent = db->self();
  const std::size_t n = db->item_size(agent, id);
  if (n == 0) return -1;
  if (agent == db->self() && life == 0) return db->put_raw(id, value, n) ? static_cast<int>(n) : -1;
  return db->put_in(agent, id, value, n, std::chrono::milliseconds(life < 0 ? 0 : life)) ? static_cast<int>(n) : -1;
}

void close_instance(int i) {
  g_ptr[i] = nullptr;
  g_db[i].reset();
}

// The config DB_init / DB_init_all load; a program that has none of its own is told which one.
reflex::Result<std::string> config_for(const char* who) {
  auto c = reflex::rtdb::find_config(g_config_file);
  if (!c) return reflex::Unexpected<reflex::Error>{c.error()};
  if (c->from == reflex::rtdb::ConfigFrom::installed)
    std::fprintf(stderr, "%s: no RTDB config of this program (../config/rtdb.ini, REFLEX_RTDB_CONF, DB_set_config_file): "
                 "using the installed %s, whose item ids are reflex's robots'\n", who, c->path.c_str());
  return c->path;
}

}  // namespace

extern "C" {

int DB_init(void) {
  if (g_self >= 0) return 0;
  const bool second = second_team_from_env();
  auto path = config_for("DB_init");
  if (!path) {
    set_error(path.error().message);
    std::fprintf(stderr, "DB_init: %s\n", g_error);
    return -1;
  }
  auto o = options(second);
  o.config_path = *path;
  auto db = Rtdb::open(o);
  if (!db) {
    set_error(db.error().message);
    std::fprintf(stderr, "DB_init: %s\n", g_error);
    return -1;
  }
  note_reclaim(*db, "DB_init");
  const int i = db->self() + (second ? MAX_AGENTS : 0);
  close_instance(i);
  g_db[i].emplace(std::move(*db));
  g_ptr[i] = &*g_db[i];
  g_self = i;
  g_error[0] = '\0';
  return 0;
}

void DB_free(void) {
  if (g_self < 0) return;
  close_instance(g_self);
  g_self = -1;
}

int DB_init_all(int second_rtdb) {
  const bool second = second_rtdb != 0;
  auto path = config_for("DB_init_all");
  if (!path) {
    set_error(path.error().message);
    std::fprintf(stderr, "DB_init_all: %s\n", g_error);
    return -1;
  }
  auto cfg = reflex::rtdb::load_config(*path, reflex::rtdb::TypeRegistry::builtin());
  if (!cfg) {
    set_error(cfg.error().message);
    std::fprintf(stderr, "DB_init_all: %s\n", g_error);
    return -1;
  }
  const int base = second ? MAX_AGENTS : 0;
  for (int a = 0; a < static_cast<int>(cfg->agents.size()); ++a) {
    if (g_ptr[base + a]) continue;
    auto o = options(second);
    o.agent = std::to_string(a);
    o.use_env_region_name = false;  // one process, many agents: <prefix><agent> each
    auto db = Rtdb::open(*cfg, o);
    if (!db) {
      set_error(db.error().message);
      std::fprintf(stderr, "DB_init_all: agent %s: %s\n", cfg->agents[static_cast<std::size_t>(a)].name.c_str(), g_error);
      return -1;
    }
    note_reclaim(*db, "DB_init_all");
    g_db[base + a].emplace(std::move(*db));
    g_ptr[base + a] = &*g_db[base + a];
  }
  g_error[0] = '\0';
  return 0;
}

void DB_free_all(int second_rtdb) {
  const int base = second_rtdb != 0 ? MAX_AGENTS : 0;
  for (int i = base; i < base + MAX_AGENTS; ++i)
    if (i != g_self) close_instance(i);
}

void DB_set_config_file(const char* cf) { g_config_file = cf ? cf : ""; }

int DB_put(int id, void* value) { return g_self < 0 ? -1 : put_item(g_ptr[g_self], SELF, id, value, 0); }

int DB_get(int agent, int id, void* value) { return g_self < 0 ? -1 : get_item(g_ptr[g_self], agent, id, value); }

int DB_put_in(int rtdb, int to_agent, int id, void* value, int life) { return put_item(instance(rtdb), to_agent, id, value, life); }

int DB_get_from(int rtdb, int from_agent, int id, void* value) { return get_item(instance(rtdb), from_agent, id, value); }

int Whoami(void) {
  if (g_self >= 0) return g_ptr[g_self]->self();
  // Before DB_init (CAMBADA code may ask first): resolve $AGENT against the config.
  auto path = reflex::rtdb::default_config_path(g_config_file);
  if (!path) return -1;
  auto cfg = reflex::rtdb::read_config(*path);
  if (!cfg) return -1;
  auto self = Rtdb::resolve_agent(*cfg);
  return self ? *self : -1;
}

int DB_comm_put(int agent, int id, int size, void* value, int life) {
  Rtdb* db = g_self < 0 ? nullptr : g_ptr[g_self];
  const std::string what = "DB_comm_put(agent " + std::to_string(agent) + ", item " + std::to_string(id) + "): ";
  if (!db || !value || size < 0) {
    set_error(what + "RTDB not initialised (call DB_init) or bad arguments");
    return -1;
  }
  if (agent == SELF || agent == db->self()) {
    set_error(what + "cannot write the running agent's own items");
    return -1;
  }
  const std::size_t n = db->item_size(agent, id);
  if (n == 0) {
    set_error(what + "not a shared item of that agent in " + db->config().file);
    return -1;
  }
  if (static_cast<std::size_t>(size) != n) {
    set_error(what + "received " + std::to_string(size) + " bytes, the item has " + std::to_string(n) + " (not written)");
    return -1;
  }
  auto r = db->write_remote(agent, id, value, n, std::chrono::milliseconds(life < 0 ? 0 : life));
  if (!r) {
    set_error(what + reflex::rtdb::to_string(r.error()));
    return -1;
  }
  return static_cast<int>(n);
}

int DB_comm_ini(RTDBconf_var* rec) {
  if (g_self < 0 || !rec) return -1;
  const Rtdb& db = *g_ptr[g_self];
  const auto& cfg = db.config();
  int n = 0;
  for (int id : cfg.agents[static_cast<std::size_t>(db.self())].shared) {
    if (n >= MAX_RECS) break;
    const auto& it = cfg.items[static_cast<std::size_t>(id)];
    rec[n++] = RTDBconf_var{id, static_cast<int>(it.size), it.period_ms};
  }
  return n;
}

const char* DB_error(void) { return g_error; }

}  // extern "C"
