// The dispatcher: the paper's process manager as a pure function. On the arrival of frame N of a
// camera it scans the process table and names the processes whose period and offset fall on that
// frame. Periods and offsets are whole frames (the config validator guarantees it), so the
// decision is integer arithmetic on the frame number: no clocks, no state, no allocation.
#pragma once

#include <array>
#include <cstdint>

#include "linux_side/pipeline/config.hpp"
#include "rt/dispatch/release_rule.hpp"

namespace reflex::pipeline {

/// Bit i set = process i of the table is activated.
using ActivationSet = std::uint32_t;
static_assert(kMaxProcesses <= 32);

struct DispatchEntry {
  std::uint8_t camera = 0;          // index into RobotConfig::cameras
  std::uint8_t hard = 0;
  std::uint32_t period_frames = 1;  // >= 1
  std::uint32_t offset_frames = 0;  // < period_frames
};

struct DispatchTable {
  std::array<DispatchEntry, kMaxProcesses> entries{};
  std::uint32_t count = 0;
};

/// [init-only] The table in frames, from a validated config.
DispatchTable make_dispatch_table(const RobotConfig& cfg) noexcept;

/// [rt-safe] Process p runs on frame `frame` (0 = the first frame of its camera) iff
/// frame >= offset and (frame - offset) is a multiple of the period, i.e. frame mod period == offset.
constexpr bool activates(const DispatchEntry& e, std::uint64_t frame) noexcept {
  return dispatch::is_released(frame, e.period_frames, e.offset_frames);
}

/// [rt-safe] Which processes of `camera` frame `frame` activates. Pure.
constexpr ActivationSet dispatch(const DispatchTable& t, unsigned camera, std::uint64_t frame) noexcept {
  ActivationSet s = 0;
  for (std::uint32_t i = 0; i < t.count; ++i) {
    const auto& e = t.entries[i];
    if (e.camera == camera && activates(e, frame)) s |= ActivationSet{1} << i;
  }
  return s;
}

/// [rt-safe] Same, restricted to soft (or to hard) processes.
constexpr ActivationSet dispatch_class(const DispatchTable& t, unsigned camera, std::uint64_t frame, bool hard) noexcept {
  ActivationSet s = dispatch(t, camera, frame);
  for (std::uint32_t i = 0; i < t.count; ++i)
    if ((t.entries[i].hard != 0) != hard) s &= ~(ActivationSet{1} << i);
  return s;
}

}  // namespace reflex::pipeline
