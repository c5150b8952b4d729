// Executive config from YAML (yaml-cpp). Every error names file:line: key and what is expected.
#include <yaml-cpp/yaml.h>

#include <fstream>
#include <sstream>

#include "rt/executive/executive.hpp"

namespace reflex::exec {
namespace {

struct Ctx {
  std::string source;
  std::string at(const YAML::Node& n, const std::string& key) const {
    const int line = n.Mark().line >= 0 ? n.Mark().line + 1 : 0;
    return source + ":" + std::to_string(line) + ": " + key;
  }
};

Unexpected<Error> bad(const Ctx& c, const YAML::Node& n, const std::string& key, const std::string& what) {
  return fail(Errc::parse, c.at(n, key) + ": " + what);
}

template <class T>
Result<T> get(const Ctx& c, const YAML::Node& parent, const char* name, const std::string& key, T fallback) {
  const YAML::Node n = parent[name];
  if (!n) return fallback;
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    return bad(c, n, key + "." + name, "\"" + n.as<std::string>("?") + "\" has the wrong type");
  }
}

Result<Duration> get_ms(const Ctx& c, const YAML::Node& parent, const char* name, const std::string& key) {
  auto v = get<double>(c, parent, name, key, 0.0);
  if (!v) return Unexpected<Error>{v.error()};
  if (*v < 0) return bad(c, parent[name], key + "." + name, "must be >= 0 (milliseconds)");
  return std::chrono::duration_cast<Duration>(std::chrono::duration<double, std::milli>(*v));
}

}  // namespace

Result<ExecutiveConfig> parse_config(const std::string& text, const std::string& source) {
  Ctx c{source};
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    return fail(Errc::parse, source + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  const YAML::Node ex = root["executive"];
  if (!ex || !ex.IsMap()) return fail(Errc::parse, source + ": executive: missing section (a map with tasks:)");
  ExecutiveConfig cfg;
  cfg.source = source;
  const std::string k = "executive";
#define REFLEX_GET(field, type, name)                            \
  do {                                                           \
    auto r_ = get<type>(c, ex, name, k, cfg.field);              \
    if (!r_) return Unexpected<Error>{r_.error()};               \
    cfg.field = *r_;                                             \
  } while (0)
  REFLEX_GET(shm_name, std::string, "shm_name");
  REFLEX_GET(rt_cpu, int, "rt_cpu");
  REFLEX_GET(lock_memory, bool, "lock_memory");
  REFLEX_GET(hold_dma_latency, bool, "hold_dma_latency");
  REFLEX_GET(strict, bool, "strict");
  REFLEX_GET(trace_capacity, std::size_t, "trace_capacity");
#undef REFLEX_GET
  const YAML::Node tasks = ex["tasks"];
  if (!tasks || !tasks.IsSequence() || tasks.size() == 0)
    return bad(c, tasks ? tasks : ex, k + ".tasks", "expected a non-empty list of tasks");
  const auto registered = ModuleRegistry::names();
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    const YAML::Node t = tasks[i];
    const std::string tk = k + ".tasks[" + std::to_string(i) + "]";
    if (!t.IsMap()) return bad(c, t, tk, "expected a map (name, module, release, period_ms, priority, ...)");
    TaskConfig tc;
    auto name = get<std::string>(c, t, "name", tk, "");
    if (!name) return Unexpected<Error>{name.error()};
    if (name->empty()) return bad(c, t, tk + ".name", "missing");
    tc.name = *name;
    auto mod = get<std::string>(c, t, "module", tk, "");
    if (!mod) return Unexpected<Error>{mod.error()};
    if (!ModuleRegistry::find(*mod)) {
      std::string list;
      for (const auto& n : registered) list += (list.empty() ? "" : ", ") + n;
      return bad(c, t["module"] ? t["module"] : t, tk + ".module",
                 "\"" + *mod + "\" is not a registered module (registered: " + (list.empty() ? "(none)" : list) + ")");
    }
    tc.module = *mod;
    auto rel = get<std::string>(c, t, "release", tk, "periodic");
    if (!rel) return Unexpected<Error>{rel.error()};
    if (*rel == "periodic") tc.release = ReleaseKind::periodic;
    else if (*rel == "event") tc.release = ReleaseKind::event;
    else return bad(c, t["release"], tk + ".release", "\"" + *rel + "\": expected periodic or event");
    for (auto [field, nm] : {std::pair{&tc.period, "period_ms"}, std::pair{&tc.offset, "offset_ms"},
                             std::pair{&tc.deadline, "deadline_ms"}, std::pair{&tc.watchdog, "watchdog_ms"}}) {
      auto d = get_ms(c, t, nm, tk);
      if (!d) return Unexpected<Error>{d.error()};
      *field = *d;
    }
    if (tc.release == ReleaseKind::periodic && tc.period <= Duration::zero())
      return bad(c, t, tk + ".period_ms", "a periodic task needs period_ms > 0");
    auto ev = get<std::string>(c, t, "event", tk, "");
    if (!ev) return Unexpected<Error>{ev.error()};
    tc.event = *ev;
    if (tc.release == ReleaseKind::event && tc.event.empty())
      return bad(c, t, tk + ".event", "an event task needs the name of its event source");
    auto prio = get<int>(c, t, "priority", tk, 50);
    if (!prio) return Unexpected<Error>{prio.error()};
    if (*prio < 1 || *prio > 99) return bad(c, t["priority"], tk + ".priority", std::to_string(*prio) + " is outside 1..99");
    tc.priority = *prio;
    auto cpu = get<int>(c, t, "cpu", tk, -1);
    if (!cpu) return Unexpected<Error>{cpu.error()};
    tc.cpu = *cpu;
    auto pol = get<std::string>(c, t, "overrun", tk, "catch_up");
    if (!pol) return Unexpected<Error>{pol.error()};
    if (*pol == "catch_up") tc.overrun = rt::OverrunPolicy::catch_up;
    else if (*pol == "skip") tc.overrun = rt::OverrunPolicy::skip;
    else return bad(c, t["overrun"], tk + ".overrun", "\"" + *pol + "\": expected catch_up or skip");
    auto scratch = get<std::size_t>(c, t, "scratch_bytes", tk, 0);
    if (!scratch) return Unexpected<Error>{scratch.error()};
    tc.scratch_bytes = *scratch;
    if (const YAML::Node p = t["params"]) {
      if (!p.IsMap()) return bad(c, p, tk + ".params", "expected a map of key: value");
      for (const auto& kv : p) tc.params[kv.first.as<std::string>()] = kv.second.as<std::string>("");
    }
    cfg.tasks.push_back(std::move(tc));
  }
  return cfg;
}

Result<ExecutiveConfig> load_config(const std::string& path) {
  std::ifstream f(path);
  if (!f) return fail(Errc::not_found, path + ": cannot open executive config");
  std::stringstream ss;
  ss << f.rdbuf();
  return parse_config(ss.str(), path);
}

}  // namespace reflex::exec
