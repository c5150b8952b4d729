// reflex-plan's search: offsets for the processes of a robot config (per process, whole frames of
// its camera, below its period; hard tasks run every frame and keep 0) that minimise the predicted
// worst case — first the number of deadline misses, then the largest response / deadline, then the
// sum of responses (objective `response`) — or the peak cost released at one frame of a camera
// (objective `load`). Exhaustive over the combinations when they are few (<= kExhaustive), else
// greedy: each process in priority order takes its best offset with the others fixed, repeated
// until a pass changes nothing. Optionally deadline-monotonic priorities for the soft processes
// first. The result is written as a robot.yaml overlay (`base:` + the whole process table). [non-rt]
#pragma once

#include <string>
#include <vector>

#include "linux_side/pipeline/config.hpp"
#include "linux_side/sched/config_model.hpp"

namespace reflex::sched {

enum class Objective : std::uint8_t { response, load };

struct PlanScore {
  int misses = 0;
  double worst_ratio = 0;   // max R / D (inf when a bound diverges)
  double sum_ms = 0;        // sum of bounds
  double peak_load_ms = 0;  // the most cost released at one frame of one camera
};

struct Plan {
  pipeline::RobotConfig before, after;
  Analysis before_analysis, after_analysis;
  PlanScore before_score, after_score;
  bool exhaustive = false;
  std::size_t evaluated = 0;   // offset tables analysed
  std::vector<std::string> notes;
};

inline constexpr std::size_t kExhaustive = 4096;

/// [non-rt] Soft processes' priorities by deadline (= period) order: the table's own soft
/// priority values, largest to the shortest period (ties keep their order).
void deadline_monotonic(pipeline::RobotConfig& cfg);

/// [non-rt] Search offsets for `cfg` with `costs` (see config_model) on `online` CPUs; with `dm`,
/// from deadline-monotonic priorities (the "before" is `cfg` as given).
Plan plan(const pipeline::RobotConfig& cfg, const Costs& costs, long online, Objective objective, bool dm = false);

/// [non-rt] The overlay: `base: <base_path>` and the whole process table of `cfg`.
std::string overlay_yaml(const pipeline::RobotConfig& cfg, const std::string& base_path);

/// [non-rt] Before/after per process (offset, priority, bound, deadline) within 80 columns.
std::string describe(const Plan& p);

}  // namespace reflex::sched
