// Where the RT executive's camera tasks run: policy.rt_cpus (or, when it is empty, every online
// CPU) dealt out in turn, so the hard tasks get a CPU each while there are CPUs and never queue
// behind each other on one CPU while another is free. The admission check uses the same rule.
#pragma once

#include <cstddef>
#include <vector>

#include "linux_side/pipeline/config.hpp"

namespace reflex::tasks {

/// [init-only] The CPU of each camera's task (index = camera index).
std::vector<int> hard_task_cpus(const pipeline::RobotConfig& cfg, std::size_t cameras, long online);

}  // namespace reflex::tasks
