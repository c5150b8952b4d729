// Ground truth as JSON (nlohmann::json), for the reflex-sim tool and for test logs. [non-rt]
#pragma once

#include <nlohmann/json.hpp>

#include "linux_side/sim/truth.hpp"

namespace reflex::sim {

/// [non-rt] One frame's truth: robot pose, every object with both cameras' parts, line samples.
nlohmann::json to_json(const FrameTruth& t);

}  // namespace reflex::sim
