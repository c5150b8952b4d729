// The one table of tracker kinds: for each kind the process table may name (ball_front, ...,
// obstacles_omni) what it produces, the RTDB item it writes and whether its run time is bounded
// (only those may be hard tasks) — every part of reflex asks here instead of matching names.
// Creation is [init-only]; the trackers' track() is [rt-safe].
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string_view>

#include "linux_side/vision/tracker.hpp"
#include "linux_side/vision/ymp.hpp"
#include "shared/error.hpp"

namespace reflex::vision {

struct ScanParams;
struct BallParams;

struct TrackerSetup {
  int width = 320, height = 240;
  const ColourTable* table = nullptr;        // borrowed; must outlive the tracker
  const GroundModel* geometry = nullptr;     // borrowed, optional (no ground positions without it)
  const ScanParams* scan = nullptr;          // obstacle kinds: the camera's scan geometry (nullptr: built-in)
  std::span<const std::uint8_t> self_mask;   // width * height, non-zero = our own robot (empty: none)
  const BallParams* ball = nullptr;          // ball kinds: the camera's ball_search tunables (nullptr: built-in)
};

/// What a tracker kind produces (and so the type of its RTDB item).
enum class TrackerOutput : std::uint8_t { ball, goal, lines, obstacles };

struct TrackerDescriptor {
  std::string_view kind;   // the process table's `tracker:`
  TrackerOutput output;
  std::string_view item;   // the RTDB item it writes (config/rtdb.conf)
  bool bounded;            // constant-cost scan: may be a hard task (the others search, unbounded)
};

/// Every registered kind, in a fixed order.
std::span<const TrackerDescriptor> tracker_descriptors() noexcept;
/// The descriptor of `kind`, nullptr if unknown.
const TrackerDescriptor* find_tracker(std::string_view kind) noexcept;
/// Every registered kind name.
std::span<const std::string_view> tracker_kinds() noexcept;
/// [init-only] A tracker of the named kind; the error lists the known kinds.
Result<std::unique_ptr<Tracker>> make_tracker(std::string_view kind, const TrackerSetup& setup);

}  // namespace reflex::vision
