// The RT executive of reflex-vision's modular architecture: one executive task per camera
// (dispatcher + that camera's hard task), see camera_task.cpp.
#pragma once

#include <cstddef>
#include <vector>

#include "linux_side/pipeline/role.hpp"

namespace reflex::tasks {

/// [init-only] The executive role: open the pipeline, build each camera's task, run until stop.
int run_executive_role(const pipeline::RoleArgs& a);

}  // namespace reflex::tasks
