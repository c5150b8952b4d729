// What reflex-vision checks before it creates any region or forks any child, so that a bad
// input is a clear `file:line: key: what` error and nothing is left behind: the CPUs named in
// the policy exist, the colour and camera calibrations load (no camera runs without geometry),
// rtdb.conf has the agent and every item the trackers write, every camera's source is there
// (sim config, recording, video file, V4L2 device), the GPIO lines are free, the team bridge
// can run — and the admission check: the hard tasks' worst-case response times (fixed
// priorities on their CPUs, each task's declared or measured cost, the capture processes'
// interference) fit their periods. [init-only], non-RT.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "linux_side/pipeline/assets.hpp"
#include "linux_side/pipeline/config.hpp"
#include "linux_side/sched/rta.hpp"

namespace reflex::pipeline {

struct Preflight {
  std::unique_ptr<VisionAssets> assets;  // loaded once; the supervisor's children inherit them
  std::vector<std::string> warnings;     // said on stderr by reflex-vision
  sched::Analysis admission;             // the hard-task set as it was admitted
  std::vector<sched::TaskModel> models;  // what the admission analysed (costs as measured/declared)
};

/// Every check above; `exe` is reflex-vision's path (reflex-bridge is beside it).
Result<Preflight> preflight(const RobotConfig& cfg, const std::string& exe);

/// The admission models alone: the camera tasks (their hard task's declared `wcet_ms`, else its
/// cost measured here on a blank frame plus the emulated cost) and the capture processes.
Result<std::vector<sched::TaskModel>> admission_models(const RobotConfig& cfg, const VisionAssets& assets);

}  // namespace reflex::pipeline
