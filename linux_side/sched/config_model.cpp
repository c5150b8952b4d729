// The task set of a robot config (see config_model.hpp).
#include "linux_side/sched/config_model.hpp"

#include <algorithm>
#include <set>

#include "rt/tasks/placement.hpp"

namespace reflex::sched {

using pipeline::RobotConfig;
using pipeline::SoftScheduling;
using pipeline::TaskClass;

namespace {

/// The CPU a process is modelled on: hard tasks where the executive puts their camera; soft ones
/// on policy.soft_cpus dealt out by camera, or (no soft_cpus) beside their camera's hard task.
int process_cpu(const RobotConfig& cfg, const std::vector<int>& hard_cpus, std::size_t i) {
  const auto& p = cfg.processes[i];
  const auto cam = static_cast<std::size_t>(std::max(0, cfg.camera_index(p.camera)));
  if (p.klass == TaskClass::hard || cfg.policy.soft_cpus.empty()) return hard_cpus[cam];
  return cfg.policy.soft_cpus[cam % cfg.policy.soft_cpus.size()];
}

void add_notes(const RobotConfig& cfg, const Costs& costs, bool hard_only, ConfigModel& m) {
  if (!hard_only && cfg.policy.soft_scheduling == SoftScheduling::normal)
    m.notes.push_back("soft processes run at SCHED_OTHER (policy.soft_scheduling: normal): modelled as fixed "
                      "priorities by their table priority, below every hard task");
  if (!hard_only && cfg.policy.soft_cpus.size() != 1)
    m.notes.push_back("soft processes may migrate between CPUs: each is modelled on " +
                      std::string(cfg.policy.soft_cpus.empty() ? "its camera's hard-task CPU" : "one of policy.soft_cpus by camera"));
  for (std::size_t c = 0; c < cfg.cameras.size(); ++c)
    if (c >= costs.capture.size() || costs.capture[c] <= Duration::zero())
      m.notes.push_back("capture " + cfg.cameras[c].name + ": not modelled (no cost: set cameras." + cfg.cameras[c].name +
                        ".capture_wcet_ms)");
  m.notes.push_back("cameras run free: no phase between cameras is assumed; offsets count within a camera");
}

}  // namespace

ConfigModel config_model(const RobotConfig& cfg, const Costs& costs, bool hard_only, long online) {
  ConfigModel m;
  const auto hard_cpus = tasks::hard_task_cpus(cfg, cfg.cameras.size(), online);
  int top = 0;
  for (const auto& p : cfg.processes) top = std::max(top, p.priority);
  std::set<int> used;
  for (std::size_t i = 0; i < cfg.processes.size(); ++i) {
    const auto& p = cfg.processes[i];
    if ((hard_only && p.klass != TaskClass::hard) || i >= costs.process.size() || costs.process[i] <= Duration::zero()) continue;
    TaskModel t;
    t.name = p.name;
    t.cpu = process_cpu(cfg, hard_cpus, i);
    t.priority = p.priority;
    t.period = p.period;
    t.deadline = p.period;
    t.wcet = costs.process[i];
    t.offset = p.offset;
    t.transaction = cfg.camera_index(p.camera);
    m.tasks.push_back(t);
    m.process.push_back(static_cast<int>(i));
    used.insert(t.cpu);
  }
  // The capture processes run above every task, on the RT CPUs when given (else anywhere): each
  // interferes on every modelled CPU it may run on, released at its camera's frames.
  for (std::size_t c = 0; c < cfg.cameras.size() && c < costs.capture.size(); ++c) {
    if (costs.capture[c] <= Duration::zero()) continue;
    for (int cpu : used) {
      const auto& rt = cfg.policy.rt_cpus;
      if (!rt.empty() && std::find(rt.begin(), rt.end(), cpu) == rt.end()) continue;
      m.tasks.push_back({"capture " + cfg.cameras[c].name, cpu, top + 1, cfg.cameras[c].period(), {}, costs.capture[c], {}, {}, false,
                         {}, static_cast<int>(c)});
      m.process.push_back(-1);
    }
  }
  const bool fair = cfg.policy.soft_scheduling == SoftScheduling::normal;
  auto at = [](const std::map<int, Duration>& per_cpu, int cpu) {
    auto it = per_cpu.find(cpu);
    return it == per_cpu.end() ? Duration::zero() : it->second;
  };
  for (std::size_t k = 0; k < m.tasks.size(); ++k) {
    const bool other = fair && m.process[k] >= 0 && cfg.processes[static_cast<std::size_t>(m.process[k])].klass == TaskClass::soft;
    m.tasks[k].blocking = std::max(at(costs.latency, m.tasks[k].cpu), other ? at(costs.soft_latency, m.tasks[k].cpu) : Duration::zero());
  }
  add_notes(cfg, costs, hard_only, m);
  return m;
}

}  // namespace reflex::sched
