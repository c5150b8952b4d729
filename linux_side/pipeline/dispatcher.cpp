// Building the dispatcher's frame-based table from a validated config.
#include "linux_side/pipeline/dispatcher.hpp"

#include <cmath>

namespace reflex::pipeline {

DispatchTable make_dispatch_table(const RobotConfig& cfg) noexcept {
  DispatchTable t;
  for (const auto& p : cfg.processes) {
    if (t.count == kMaxProcesses) break;
    const int cam = cfg.camera_index(p.camera);
    const double cms = to_ms(cfg.cameras[static_cast<std::size_t>(cam < 0 ? 0 : cam)].period());
    auto& e = t.entries[t.count++];
    e.camera = static_cast<std::uint8_t>(cam < 0 ? 0 : cam);
    e.hard = p.klass == TaskClass::hard;
    const auto pf = std::llround(to_ms(p.period) / cms);
    const auto of = std::llround(to_ms(p.offset) / cms);
    e.period_frames = static_cast<std::uint32_t>(pf < 1 ? 1 : pf);
    e.offset_frames = static_cast<std::uint32_t>(of < 0 ? 0 : of) % e.period_frames;
  }
  return t;
}

}  // namespace reflex::pipeline
