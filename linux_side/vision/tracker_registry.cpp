// Tracker registry: kind name -> parameters -> tracker.
#include "linux_side/vision/tracker_registry.hpp"

#include <array>
#include <string>

#include "linux_side/vision/ball_detector.hpp"
#include "linux_side/vision/line_tracker.hpp"
#include "linux_side/vision/obstacle_scan.hpp"
#include "linux_side/vision/region_tracker.hpp"

namespace reflex::vision {

namespace {
using O = TrackerOutput;
constexpr std::array<TrackerDescriptor, 10> kTrackers = {{
    {"ball_front", O::ball, "BALL_FR", false},
    {"ball_omni", O::ball, "BALL_OM", false},
    {"blue_goal", O::goal, "GOAL_BLUE", false},
    {"yellow_goal", O::goal, "GOAL_YELLOW", false},
    {"blue_post", O::goal, "POST_BLUE", false},
    {"yellow_post", O::goal, "POST_YELLOW", false},
    {"lines_omni", O::lines, "FIELD_LINES", false},
    {"kgoal_omni", O::lines, "GOAL_LINES", false},
    {"obstacles_front", O::obstacles, "OBSTACLES_FR", true},
    {"obstacles_omni", O::obstacles, "OBSTACLES_OM", true},
}};
constexpr auto kKinds = [] {
  std::array<std::string_view, kTrackers.size()> k{};
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = kTrackers[i].kind;
  return k;
}();
template <class T>
Result<std::unique_ptr<Tracker>> up(Result<std::unique_ptr<T>> r) {
  if (!r) return Unexpected<Error>{r.error()};
  return std::unique_ptr<Tracker>(std::move(*r));
}
}  // namespace

std::span<const TrackerDescriptor> tracker_descriptors() noexcept { return kTrackers; }
std::span<const std::string_view> tracker_kinds() noexcept { return kKinds; }

const TrackerDescriptor* find_tracker(std::string_view kind) noexcept {
  for (const auto& d : kTrackers)
    if (d.kind == kind) return &d;
  return nullptr;
}

Result<std::unique_ptr<Tracker>> make_tracker(std::string_view kind, const TrackerSetup& s) {
  if (!s.table) return fail(Errc::invalid_argument, "make_tracker(" + std::string(kind) + "): no colour table given");
  if (BallParams bp; ball_params_for(kind, bp)) {
    if (s.ball) {
      bp = *s.ball;
      bp.kind = std::string(kind);
    }
    return up(BallDetector::create(bp, s.width, s.height, *s.table, s.geometry, s.self_mask));
  }
  if (RegionParams rp; region_params_for(kind, rp)) return up(RegionTracker::create(rp, s.width, s.height, *s.table, s.geometry));
  if (ScanParams sp; scan_params_for(kind, sp)) {
    if (s.scan) {
      sp = *s.scan;
      sp.kind = std::string(kind);
    }
    return up(ObstacleScan::create(sp, s.width, s.height, *s.table, s.geometry, s.self_mask));
  }
  if (LineParams lp; line_params_for(kind, lp)) return up(LineTracker::create(lp, s.width, s.height, *s.table, s.geometry));
  std::string known;
  for (auto k : kKinds) known += (known.empty() ? "" : ", ") + std::string(k);
  return fail(Errc::not_found, "unknown tracker kind '" + std::string(kind) + "' (known: " + known + ")");
}

}  // namespace reflex::vision
