// Registry of tracker kinds by name, so the pipeline instantiates trackers from the process table:
// ball_front, ball_omni, blue_goal, yellow_goal, blue_post, yellow_post, lines_omni, kgoal_omni,
// obstacles_front, obstacles_omni. Creation is [init-only]; the trackers' track() is [rt-safe].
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

struct TrackerSetup {
  int width = 320, height = 240;
  const ColourTable* table = nullptr;        // borrowed; must outlive the tracker
  const GroundModel* geometry = nullptr;     // borrowed, optional (no ground positions without it)
  const ScanParams* scan = nullptr;          // obstacle kinds: the camera's scan geometry (nullptr: built-in)
  std::span<const std::uint8_t> self_mask;   // width * height, non-zero = our own robot (empty: none)
};

/// Every registered kind name.
std::span<const std::string_view> tracker_kinds() noexcept;
/// [init-only] A tracker of the named kind; the error lists the known kinds.
Result<std::unique_ptr<Tracker>> make_tracker(std::string_view kind, const TrackerSetup& setup);

}  // namespace reflex::vision
