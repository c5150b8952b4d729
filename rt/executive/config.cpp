// Executive config (`executive:` section of a YAML file) through the one YAML reader
// (linux_side/config). Every error names file:line: key and what is expected.
#include "linux_side/config/yaml_reader.hpp"
#include "rt/executive/executive.hpp"

namespace reflex::exec {
namespace {

using config::Node;

TaskConfig parse_task(const Node& t) {
  t.expect_map("name, module, release, period_ms, priority, ...");
  t.allow_keys({"name", "module", "release", "period_ms", "offset_ms", "deadline_ms", "watchdog_ms", "event", "priority",
                "cpu", "overrun", "scratch_bytes", "params"});
  TaskConfig tc;
  tc.name = t.need("name").str();
  if (tc.name.empty()) t["name"].fail("missing");
  const auto mod = t.need("module");
  tc.module = mod.str();
  if (!ModuleRegistry::find(tc.module)) {
    std::string list;
    for (const auto& n : ModuleRegistry::names()) list += (list.empty() ? "" : ", ") + n;
    mod.fail("\"" + tc.module + "\" is not a registered module (registered: " + (list.empty() ? "(none)" : list) + ")");
  }
  if (auto v = t["release"]) tc.release = v.choice<ReleaseKind>({{"periodic", ReleaseKind::periodic}, {"event", ReleaseKind::event}});
  if (auto v = t["period_ms"]) tc.period = v.ms();
  if (auto v = t["offset_ms"]) tc.offset = v.ms();
  if (auto v = t["deadline_ms"]) tc.deadline = v.ms();
  if (auto v = t["watchdog_ms"]) tc.watchdog = v.ms();
  if (tc.release == ReleaseKind::periodic && tc.period <= Duration::zero())
    t["period_ms"].fail("a periodic task needs period_ms > 0");
  if (auto v = t["event"]) tc.event = v.str();
  if (tc.release == ReleaseKind::event && tc.event.empty()) t["event"].fail("an event task needs the name of its event source");
  if (auto v = t["priority"]) tc.priority = v.integer(1, 99);
  if (auto v = t["cpu"]) tc.cpu = v.integer(-1, 1023);
  if (auto v = t["overrun"])
    tc.overrun = v.choice<rt::OverrunPolicy>({{"catch_up", rt::OverrunPolicy::catch_up}, {"skip", rt::OverrunPolicy::skip}});
  if (auto v = t["scratch_bytes"]) tc.scratch_bytes = static_cast<std::size_t>(v.u64());
  if (const auto p = t["params"]) {
    p.expect_map("key: value");
    for (const auto& [k, v] : p.entries()) tc.params[k.str()] = v ? v.str() : "";
  }
  return tc;
}

ExecutiveConfig parse_root(const Node& root, const std::string& source) {
  root.expect_map("an executive: section");
  const auto ex = root["executive"];
  if (!ex.is_map()) ex.fail("missing section (a map with tasks:)");
  ex.allow_keys({"shm_name", "rt_cpu", "lock_memory", "hold_dma_latency", "strict", "trace_capacity", "tasks"});
  ExecutiveConfig cfg;
  cfg.source = source;
  if (auto v = ex["shm_name"]) cfg.shm_name = v.str();
  if (auto v = ex["rt_cpu"]) cfg.rt_cpu = v.integer(-1, 1023);
  if (auto v = ex["lock_memory"]) cfg.lock_memory = v.boolean();
  if (auto v = ex["hold_dma_latency"]) cfg.hold_dma_latency = v.boolean();
  if (auto v = ex["strict"]) cfg.strict = v.boolean();
  if (auto v = ex["trace_capacity"]) cfg.trace_capacity = static_cast<std::size_t>(v.u64());
  const auto tasks = ex["tasks"];
  if (!tasks.is_seq() || tasks.size() == 0) tasks.fail("expected a non-empty list of tasks");
  for (const auto& t : tasks.elements()) cfg.tasks.push_back(parse_task(t));
  return cfg;
}

Result<ExecutiveConfig> parse_doc(const config::Document& doc) {
  ExecutiveConfig cfg;
  auto r = config::guard(doc.file(), [&] { cfg = parse_root(doc.root(), doc.file()); });
  if (!r) return Unexpected<Error>{r.error()};
  return cfg;
}

}  // namespace

Result<ExecutiveConfig> parse_config(const std::string& text, const std::string& source) {
  auto doc = config::Document::parse(text, source);
  if (!doc) return Unexpected<Error>{doc.error()};
  return parse_doc(*doc);
}

Result<ExecutiveConfig> load_config(const std::string& path) {
  auto doc = config::Document::load_file(path);
  if (!doc) return Unexpected<Error>{doc.error()};
  return parse_doc(*doc);
}

}  // namespace reflex::exec
