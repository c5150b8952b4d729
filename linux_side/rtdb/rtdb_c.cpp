// The CAMBADA C API (include/rtdb.h) over one process-wide reflex::rtdb::Rtdb.
// DB_init/DB_free are not thread-safe against concurrent DB_put/DB_get (as in CAMBADA: call them
// once at start-up and shut-down); DB_put/DB_get may be called from any thread in between.
#include "linux_side/rtdb/include/rtdb.h"

#include <cstdio>
#include <cstring>
#include <optional>

#include "linux_side/rtdb/rtdb.hpp"

namespace {

std::optional<reflex::rtdb::Rtdb> g_db;
reflex::rtdb::Rtdb* g_ptr = nullptr;
char g_error[512] = "";

void set_error(const std::string& m) {
  std::snprintf(g_error, sizeof g_error, "%s", m.c_str());
}

}  // namespace

extern "C" {

int DB_init(void) {
  if (g_ptr) return 0;
  auto db = reflex::rtdb::Rtdb::open();
  if (!db) {
    set_error(db.error().message);
    std::fprintf(stderr, "DB_init: %s\n", g_error);
    return -1;
  }
  g_db.emplace(std::move(*db));
  g_ptr = &*g_db;
  g_error[0] = '\0';
  return 0;
}

void DB_free(void) {
  g_ptr = nullptr;
  g_db.reset();
}

int DB_put(int id, const void* value) {
  if (!g_ptr || !value) return -1;
  const std::size_t n = g_ptr->item_size(g_ptr->self(), id);
  if (n == 0) return -1;
  return g_ptr->put_raw(id, value, n) ? 0 : -1;
}

int DB_get(int agent, int id, void* value) {
  if (!g_ptr || !value) return -1;
  const std::size_t n = g_ptr->item_size(agent, id);
  if (n == 0) return -1;
  auto r = g_ptr->get_raw(agent, id, value, n);
  if (!r) return -1;
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(r->age).count();
  return ms > 0x7fffffff ? 0x7fffffff : static_cast<int>(ms);
}

int Whoami(void) {
  if (g_ptr) return g_ptr->self();
  // Before DB_init (CAMBADA code may ask first): resolve $AGENT against the default config.
  auto path = reflex::rtdb::default_config_path();
  if (!path) return -1;
  auto cfg = reflex::rtdb::load_config(*path, reflex::rtdb::TypeRegistry::builtin());
  if (!cfg) return -1;
  auto self = reflex::rtdb::Rtdb::resolve_agent(*cfg);
  return self ? *self : -1;
}

int DB_comm_put(int agent, int id, int size, const void* value, int life) {
  if (!g_ptr || !value || size < 0) {
    set_error("DB_comm_put: RTDB not initialised (call DB_init) or bad arguments");
    return -1;
  }
  auto r = g_ptr->write_remote(agent, id, value, static_cast<std::size_t>(size), std::chrono::milliseconds(life));
  if (!r) {
    set_error(std::string("DB_comm_put(agent ") + std::to_string(agent) + ", item " + std::to_string(id) +
              "): " + reflex::rtdb::to_string(r.error()));
    return -1;
  }
  return 0;
}

const char* DB_error(void) { return g_error; }

}  // extern "C"
