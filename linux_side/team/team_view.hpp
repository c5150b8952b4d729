// TeamView: a passive member's model of the team (reflex-monitor): every agent (alive, lease,
// slot, last seen, TDMA offset from its ideal slot), every shared item (age, update rate), each
// robot's VISION_HEALTH, and bounds that flag values out of range. Reader-only DDS participant:
// it never publishes, so it takes no slot and cannot disturb the team. Single owner thread.
#pragma once

#include <nlohmann/json.hpp>

#include <array>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "linux_side/rtdb/include/reflex_items.h"
#include "linux_side/team/sample_check.hpp"
#include "linux_side/team/team_config.hpp"
#include "linux_side/team/team_dds.hpp"

namespace reflex::team {

struct ViewItem {
  bool seen = false;
  TimePoint last_rx{};
  Duration age_at_rx{};        // age at the sender + nothing (we do not store; reported at rx)
  std::uint64_t updates = 0;
  double interval_ewma_ms = 0;  // smoothed time between updates
};

struct ViewAgent {
  bool seen = false, alive = false;
  TimePoint last_seen{};
  Duration lease{};
  int rank = -1, alive_count = 0;
  std::uint32_t burst = 0;
  std::uint32_t alive_mask = 0;
  std::uint64_t bursts_seen = 0, losses = 0;
  Duration offset{};            // last offset from its ideal slot (team phase, this observer)
  OnlineStats abs_offset;       // |offset| over the run
  std::uint64_t accepted = 0;   // its own counters (from its beacon)
  std::array<std::uint64_t, kRejectKinds> rejected{};
  std::int32_t own_late_us = 0;
  std::vector<ViewItem> items;  // indexed like TeamSchema::agents[a].shared
  bool health_valid = false;
  ReflexVisionHealth health{};
};

/// Limits above which a value is highlighted.
struct ViewBounds {
  double item_age_periods = 3;    // item age > 3 x its rtdb.conf period (or team period if none)
  double offset_slot_fraction = 0.25;  // |TDMA offset| > a quarter of the slot
  std::map<std::string, Duration> task_period;  // per vision task (robot config); empty: no interval check
  double interval_periods = 2;    // max inter-activation interval > 2 x the task's period
};

class TeamView {
 public:
  /// [init-only]
  static Result<std::unique_ptr<TeamView>> create(const TeamConfig& cfg, TeamSchema schema, ViewBounds bounds = {});
  /// [non-rt] Take what has arrived (waiting up to `max_wait` for something).
  void poll(Duration max_wait);
  /// [non-rt] Snapshot as JSON; "out_of_bounds" lists every flagged value.
  nlohmann::json snapshot() const;
  /// [non-rt] Text for a terminal; ANSI colours (red: lost / out of bounds, yellow: warning) if `color`.
  std::string render(bool color) const;

  const ViewAgent& agent(int a) const { return agents_[static_cast<std::size_t>(a)]; }
  const SampleValidator& validator() const noexcept { return validator_; }
  const TeamSchema& schema() const noexcept { return schema_; }

 private:
  TeamView(const TeamConfig& cfg, TeamSchema schema, ViewBounds bounds, std::unique_ptr<TeamDds> dds);
  void take_beacons();
  void take_items();
  void recompute_offsets();
  TeamConfig cfg_;
  TeamSchema schema_;
  ViewBounds bounds_;
  std::unique_ptr<TeamDds> dds_;
  SampleValidator validator_;
  std::vector<ViewAgent> agents_;
  int health_item_ = -1;
  TimePoint started_;
};

}  // namespace reflex::team
