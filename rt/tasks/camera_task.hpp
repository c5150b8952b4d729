// The RT executive of reflex-vision's modular architecture: one executive task per camera
// (dispatcher + that camera's hard task), see camera_task.cpp.
#pragma once

#include <cstddef>
#include <vector>

#include "linux_side/pipeline/role.hpp"

namespace reflex::tasks {

/// [init-only] The executive role: open the pipeline, build each camera's task, run until stop.
int run_executive_role(const pipeline::RoleArgs& a);

/// [init-only] The CPU of each camera's task: policy.rt_cpus (or every online CPU) in turn, so
/// the hard tasks get a CPU each while there are CPUs.
std::vector<int> hard_task_cpus(const pipeline::RobotConfig& cfg, std::size_t cameras, long online);

}  // namespace reflex::tasks
