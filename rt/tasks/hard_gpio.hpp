// GPIO of the hard obstacle tasks (linux_side/hw wired into the RT executive's camera task): a
// task's activity pin is high from the start of its run to its end, and the obstacle alarm is
// driven from the scan's nearest obstacle inside that same activation, before the pin goes low.
// Lines are requested at init (hw::GpioSet::open); run_hard_task() is [rt-safe]: no allocation.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "linux_side/hw/gpio.hpp"
#include "linux_side/vision/tracker.hpp"

namespace reflex::tasks {

/// One hard task's GPIO (all optional: with no `gpio:` section both are nullptr).
struct HardTaskGpio {
  hw::ActivityPin* pin = nullptr;      // high while the task runs
  hw::ObstacleAlarm* alarm = nullptr;  // reported with the scan's nearest obstacle
  unsigned reporter = 0;               // this task's reporter index on the alarm
};

/// [rt-safe] Nearest obstacle of a scan in metres; +infinity if none, or if the scan is not
/// metric (image radii in pixels are no distance to compare with the alarm's threshold).
inline float nearest_obstacle_m(const vision::ObstacleScanResult& s) noexcept {
  float best = std::numeric_limits<float>::infinity();
  if (!s.metric) return best;
  const int n = std::min<int>(s.n_sectors, vision::kMaxSectors);
  for (int i = 0; i < n; ++i) {
    const auto& sec = s.sectors[static_cast<std::size_t>(i)];
    if (sec.found && sec.distance_m > 0 && std::isfinite(sec.distance_m) && sec.distance_m < best) best = sec.distance_m;
  }
  return best;
}

/// [rt-safe] Run one hard task: `run()` (returns the task's result) with the activity pin high
/// around it, then report `scan()` (the scan that run produced) to the obstacle alarm while the
/// pin is still high — so the alarm changes within the activation that saw the obstacle.
template <class Run, class Scan>
auto run_hard_task(const HardTaskGpio& io, Run&& run, Scan&& scan) noexcept {
  hw::ActivityPin::Scope active(io.pin);
  auto r = std::forward<Run>(run)();
  if (io.alarm) (void)io.alarm->report(io.reporter, nearest_obstacle_m(std::forward<Scan>(scan)()));
  return r;
}

}  // namespace reflex::tasks
