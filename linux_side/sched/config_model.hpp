// The task set a robot.yaml describes, for the response-time analysis: each camera is one
// transaction (its processes are released by its frames, at their offsets in whole frames; the
// cameras run free, so no phase between them is assumed); the hard tasks on the CPU the RT
// executive gives their camera (tasks::hard_task_cpus), the capture processes above every task on
// every CPU they may share, the soft processes at their table priority. Used by the admission
// check (hard tasks, declared or measured costs), reflex-report --schedulability (costs from a
// trace) and reflex-plan. [non-rt]
#pragma once

#include <map>
#include <string>
#include <vector>

#include "linux_side/pipeline/config.hpp"
#include "linux_side/sched/rta.hpp"

namespace reflex::sched {

struct Costs {
  std::vector<Duration> process;  // per cfg.processes entry; 0: not modelled
  std::vector<Duration> capture;  // per camera; 0: its capture process is not modelled
  // The platform's own delay before a released task starts (wake-up latency), per CPU, analysed
  // as blocking of every task there; `soft_latency` instead for soft processes at SCHED_OTHER.
  std::map<int, Duration> latency, soft_latency;
};

struct ConfigModel {
  std::vector<TaskModel> tasks;
  std::vector<int> process;       // per task: its cfg.processes index, or -1 (a capture process)
  std::vector<std::string> notes;  // what the model assumes, for the reader of a report
};

/// [non-rt] The task set of `cfg` with `costs`; soft processes too unless `hard_only`. `online` is
/// the number of online CPUs (the hard tasks' CPUs when policy.rt_cpus is empty).
ConfigModel config_model(const pipeline::RobotConfig& cfg, const Costs& costs, bool hard_only, long online);

}  // namespace reflex::sched
