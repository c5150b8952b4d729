// Start-up checks and admission (see preflight.hpp).
#include "linux_side/pipeline/preflight.hpp"

#include <sched.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <vector>

#include "linux_side/pipeline/sources.hpp"
#include "linux_side/rtdb/rtdb_conf.hpp"
#include "linux_side/sched/config_model.hpp"
#include "linux_side/rtdb/type_registry.hpp"
#include "linux_side/sim/config.hpp"
#include "linux_side/team/team_config.hpp"
#include "linux_side/vision/tracker_registry.hpp"
#include "rt/tasks/placement.hpp"
#include "rt/tasks/task_runner.hpp"

namespace reflex::pipeline {

namespace {

Unexpected<Error> bad(const Where& w, const std::string& key, const std::string& what) {
  return fail(Errc::invalid_argument, w.str() + ": " + key + ": " + what);
}

std::vector<int> online_cpus() {
  std::vector<int> out;
  cpu_set_t set;
  CPU_ZERO(&set);
  if (::sched_getaffinity(0, sizeof set, &set) == 0)
    for (int c = 0; c < CPU_SETSIZE; ++c)
      if (CPU_ISSET(c, &set)) out.push_back(c);
  return out;
}

Result<void> check_cpus(const RobotConfig& cfg) {
  const auto online = online_cpus();
  std::string list;
  for (int c : online) list += (list.empty() ? "" : ",") + std::to_string(c);
  for (const auto& [cpus, where, key] : {std::tuple{&cfg.policy.rt_cpus, &cfg.policy.where_rt_cpus, "policy.rt_cpus"},
                                         std::tuple{&cfg.policy.soft_cpus, &cfg.policy.where_soft_cpus, "policy.soft_cpus"}})
    for (int c : *cpus)
      if (std::find(online.begin(), online.end(), c) == online.end())
        return bad(*where, key, "CPU " + std::to_string(c) + " is not one this process may use (online: " + list + ")");
  return {};
}

/// rtdb.conf loads, names this agent, and has every item the trackers write.
Result<void> check_rtdb(const RobotConfig& cfg) {
  std::string path = cfg.rtdb_conf;
  if (path.empty()) {
    auto p = rtdb::default_config_path();
    if (!p) return bad(Where{cfg.file, 0}, "rtdb.conf", p.error().message);
    path = *p;
  }
  auto rc = rtdb::load_config(path, rtdb::TypeRegistry::builtin());
  if (!rc) return bad(cfg.where_rtdb_conf, "rtdb.conf", rc.error().message);
  const int ai = rc->agent_index(cfg.agent);
  if (ai < 0) {
    std::string list;
    for (const auto& a : rc->agents) list += (list.empty() ? "" : ", ") + a.name;
    return bad(cfg.where_agent, "agent", "'" + cfg.agent + "' is not an agent of " + path + " (agents: " + list + ")");
  }
  const auto& agent = rc->agents[static_cast<std::size_t>(ai)];
  const auto owns = [&](int item) {
    return std::find(agent.shared.begin(), agent.shared.end(), item) != agent.shared.end() ||
           std::find(agent.local.begin(), agent.local.end(), item) != agent.local.end();
  };
  // Every item a task writes (and VISION_HEALTH, which the supervisor writes) must be this agent's:
  // otherwise each write fails and the hard task's result never reaches the RTDB.
  std::vector<std::pair<std::string, std::string>> writes{{"VISION_HEALTH", "agent"}};
  for (const auto& p : cfg.processes)
    if (const auto* d = vision::find_tracker(p.tracker)) writes.emplace_back(std::string(d->item), p.name);
  for (const auto& [item, who] : writes) {
    const int id = rc->item_index(item);
    const bool by_process = who != "agent";
    const auto& w = by_process ? cfg.processes[static_cast<std::size_t>(cfg.process_index(who))].where_tracker : cfg.where_agent;
    const std::string key = by_process ? "processes." + who + ".tracker" : std::string("agent");
    if (id < 0) return bad(w, key, "the RTDB item " + item + " is not declared in " + path);
    if (!owns(id))
      return bad(w, key, "agent '" + cfg.agent + "' has no RTDB item " + item + " in " + path +
                             " (its schema does not list it): every write of it would fail — run vision as a robot agent");
  }
  return {};
}

/// Every camera's source is there.
Result<void> check_sources(const RobotConfig& cfg) {
  bool sim_loaded = false;
  for (const auto& c : cfg.cameras) {
    const std::string key = "cameras." + c.name + ".path";
    struct stat st {};
    switch (c.source) {
      case SourceKind::synthetic:
        if (!sim_loaded) {
          if (auto s = sim::load_sim(cfg.sim.config); !s) return bad(cfg.where_sim_config, "sim.config", s.error().message);
          sim_loaded = true;
        }
        break;
      case SourceKind::raw:
        if (::stat((c.source_path + "/" + c.name + ".index").c_str(), &st) != 0)
          return bad(c.where_path, key, c.source_path + "/" + c.name + ".index: no recording of camera '" + c.name +
                                            "' there (record one with --record DIR)");
        break;
      case SourceKind::video:
        if (::stat(c.source_path.c_str(), &st) != 0 || !S_ISREG(st.st_mode))
          return bad(c.where_path, key, c.source_path + ": no such video file");
        break;
      case SourceKind::v4l2:
        if (::stat(c.source_path.c_str(), &st) != 0 || !S_ISCHR(st.st_mode))
          return bad(c.where_path, key, c.source_path + ": no such camera device (is it plugged in? `v4l2-ctl --list-devices`)");
        break;
    }
  }
  return {};
}

Result<void> check_team(const RobotConfig& cfg, const std::string& exe) {
  if (!cfg.team.enabled) return {};
  team::TeamOverrides t;  // what the supervisor will pass reflex-bridge on its command line
  t.agent = cfg.agent;
  t.team = cfg.team.name;
  t.profile = cfg.team.profile;
  t.interface = cfg.team.interface;
  if (cfg.team.domain >= 0) t.domain = cfg.team.domain;
  if (cfg.team.period_ms > 0) t.period_ms = cfg.team.period_ms;
  if (cfg.team.lease_ms > 0) t.lease_ms = cfg.team.lease_ms;
  if (auto tc = team::resolve_team_config(t); !tc) return Unexpected<Error>{tc.error()};
  const std::string bridge = exe.substr(0, exe.rfind('/') + 1) + "reflex-bridge";
  if (::access(bridge.c_str(), X_OK) != 0)
    return fail(Errc::not_found, cfg.file + ": team.name is set but " + bridge + " is missing (build or install reflex-bridge)");
  return {};
}

/// The CPU time one call of `f` takes at most, over a few calls after a first one that may set
/// things up lazily. Thread CPU time, so preemption by other processes does not count, but a VM's
/// stolen time does (the guest cannot see it: this one stalls for tens of ms). So: three rounds of
/// `calls`, each round's maximum, and the smallest of those: a code path that is slow shows in
/// every round, a one-off stall in one only (it refused admission under load, 110 ms per frame).
template <class F>
Duration worst_cpu(F&& f, int calls) {
  f();
  Duration best_round = Duration::max();
  for (int round = 0; round < 3; ++round) {
    Duration worst{};
    for (int i = 0; i < calls; ++i) {
      const auto t0 = tasks::CostModel::thread_cpu();
      f();
      worst = std::max(worst, tasks::CostModel::thread_cpu() - t0);
    }
    best_round = std::min(best_round, worst);
  }
  return best_round;
}

/// A hard task's cost: declared, or its scan measured natively on a blank frame plus what the
/// emulation adds per activation (its scan's pixels at ns_per_pixel, with the jitter's worst).
Result<Duration> hard_cost(const RobotConfig& cfg, int index, const VisionAssets& assets) {
  const auto& p = cfg.processes[static_cast<std::size_t>(index)];
  if (p.wcet > Duration::zero()) return p.wcet;
  RobotConfig native = cfg;
  native.emulate.enabled = false;
  auto r = tasks::TaskRunner::create(native, index, assets, nullptr);
  if (!r) return Unexpected<Error>{r.error()};
  const auto& cam = *cfg.camera(p.camera);
  std::vector<std::uint8_t> blank(static_cast<std::size_t>(cam.width) * static_cast<std::size_t>(cam.height) * 2, 128);
  FrameRef f;
  f.data = blank.data();
  f.bytes = blank.size();
  f.width = static_cast<std::uint32_t>(cam.width);
  f.height = static_cast<std::uint32_t>(cam.height);
  f.stride = f.width * 2;
  f.fourcc = static_cast<std::uint32_t>(vision::PixelFormat::yuyv);
  std::uint32_t pixels = 0;
  const auto native_cost = worst_cpu([&] { pixels = std::max(pixels, (*r)->run(f, tasks::CostModel::thread_cpu()).pixels); }, 8);
  Duration cost = native_cost + p.extra_work;
  if (cfg.emulate.enabled) {
    const double ns = static_cast<double>(cfg.emulate.per_activation.count()) +
                      cfg.emulate.ns_per_pixel * static_cast<double>(pixels) * p.cost_scale;
    cost += Duration(static_cast<std::int64_t>(ns * (1.0 + cfg.emulate.jitter)));
  }
  return cost;
}

/// A capture process's cost per frame: its source's next(), measured (V4L2: a dequeue, small).
Duration capture_cost(const RobotConfig& cfg, int camera) {
  const auto& c = cfg.cameras[static_cast<std::size_t>(camera)];
  if (c.source == SourceKind::v4l2) return std::chrono::microseconds(200);
  auto src = make_source(cfg, camera);
  if (!src || !(*src)->start()) return std::chrono::milliseconds(1);
  std::vector<std::uint8_t> buf((*src)->format().bytes());
  return worst_cpu([&] { (void)(*src)->next(buf, c.period()); }, 4);
}

}  // namespace

Result<std::vector<sched::TaskModel>> admission_models(const RobotConfig& cfg, const VisionAssets& assets) {
  if (cfg.architecture != Architecture::modular) return std::vector<sched::TaskModel>{};
  sched::Costs costs;
  costs.process.assign(cfg.processes.size(), Duration::zero());
  for (std::size_t i = 0; i < cfg.processes.size(); ++i) {
    if (cfg.processes[i].klass != TaskClass::hard) continue;
    auto cost = hard_cost(cfg, static_cast<int>(i), assets);
    if (!cost) return Unexpected<Error>{cost.error()};
    costs.process[i] = *cost;
  }
  for (std::size_t c = 0; c < cfg.cameras.size(); ++c)
    costs.capture.push_back(cfg.cameras[c].capture_wcet > Duration::zero() ? cfg.cameras[c].capture_wcet
                                                                          : capture_cost(cfg, static_cast<int>(c)));
  return sched::config_model(cfg, costs, true, static_cast<long>(online_cpus().size())).tasks;
}

Result<Preflight> preflight(const RobotConfig& cfg, const std::string& exe) {
  Preflight pf;
  if (auto r = check_cpus(cfg); !r) return Unexpected<Error>{r.error()};
  if (auto r = check_sources(cfg); !r) return Unexpected<Error>{r.error()};
  if (auto r = check_rtdb(cfg); !r) return Unexpected<Error>{r.error()};
  auto assets = VisionAssets::load(cfg);
  if (!assets) return Unexpected<Error>{assets.error()};
  pf.assets = std::move(*assets);
  pf.warnings = pf.assets->warnings;
  // GPIO lines (`gpio:`): a missing chip or a busy line is a start-up error naming it (the RT
  // executive requests them again for good).
  if (!cfg.gpio.empty())
    if (auto g = hw::GpioSet::open(cfg.gpio); !g) return fail(g.error().code, cfg.file + ": " + g.error().message);
  if (auto r = check_team(cfg, exe); !r) return Unexpected<Error>{r.error()};
  if (cfg.policy.admission == PolicyConfig::Admission::off) return pf;
  auto models = admission_models(cfg, *pf.assets);
  if (!models) return Unexpected<Error>{models.error()};
  pf.models = std::move(*models);
  pf.admission = sched::analyse(pf.models);
  if (!pf.admission.schedulable()) {
    const std::string what = "admission: the hard tasks cannot meet their periods on these CPUs:\n" + sched::describe(pf.admission) +
                             "give each hard task its own CPU (policy.rt_cpus), lower their cost (emulate, wcet_ms), or set "
                             "policy.admission: warn to run anyway";
    if (cfg.policy.admission == PolicyConfig::Admission::refuse) return fail(Errc::invalid_argument, cfg.file + ": " + what);
    pf.warnings.push_back(what);
  }
  return pf;
}

}  // namespace reflex::pipeline
