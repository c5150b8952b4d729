// TeamView: a passive member's model of the team (reflex-monitor, its web view and its replay):
// every agent (alive, lease, slot, last seen, TDMA offset, its link reports), every shared item
// (age, new values vs re-sends), each robot's vision health and world state, and bounds that flag
// values out of range. Reader-only: it never publishes, so it takes no slot and cannot disturb
// the team. Fed either live from DDS (poll()) or from a recording (ingest_*() with the recorded
// reception times; set_now() moves its clock). Single owner thread.
#pragma once

#include <nlohmann/json.hpp>

#include <array>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "linux_side/rtdb/include/reflex_items.h"
#include "linux_side/team/peer_link.hpp"
#include "linux_side/team/sample_check.hpp"
#include "linux_side/team/team_config.hpp"
#include "linux_side/team/team_dds.hpp"

namespace reflex::team {

struct ViewItem {
  bool seen = false;
  TimePoint last_rx{};
  Duration age_at_rx{};          // age at the sender (the monitor is passive: no transit estimate)
  std::uint64_t version = 0;     // sender's write count of the value held
  std::uint64_t receptions = 0;  // every sample, re-sends included
  std::uint64_t updates = 0;     // new values (the version moved)
  double interval_ewma_ms = 0;   // smoothed time between new values (their write instants)
  TimePoint last_written{};      // the last new value's write instant (rx - age at the sender)
  std::vector<std::byte> value;  // its bytes
};

struct ViewAgent {
  bool seen = false, alive = false;
  TimePoint last_seen{};
  Duration lease{};
  Duration cycle{};
  int rank = -1, alive_count = 0;  // its slot; cleared when it is lost
  std::uint32_t burst = 0;
  std::uint32_t alive_mask = 0;
  std::uint64_t bursts_seen = 0, losses = 0;
  Duration offset{};               // last offset from its ideal slot (team phase, this observer)
  OnlineStats abs_offset;          // |offset| over the run
  double recent_abs_ns = 0;        // |offset| smoothed over ~10 sends
  std::uint64_t accepted = 0;      // its own counters (from its beacon)
  std::array<std::uint64_t, kRejectKinds> rejected{};
  std::int32_t own_late_us = 0;    // last reported
  OnlineStats own_late;            // over all its beacons
  std::array<reflex_team_PeerLink, kMaxAgents> links{};  // its link reports (Beacon.links)
  PeerLink rx_link;                // the monitor's own reception of it (loss, samples per burst)
  std::vector<ViewItem> items;     // indexed like TeamSchema::agents[a].shared
};

/// Limits above which a value is highlighted.
struct ViewBounds {
  double item_age_periods = 3;    // item age > 3 x its rtdb.conf period (or team period if none)
  double offset_slot_fraction = 0.25;  // |TDMA offset| > a quarter of the slot
  double link_loss = 0.2;         // a link losing more than 20 % of the beacons
  std::map<std::string, Duration> task_period;  // per vision task (robot config); empty: no interval check
  double interval_periods = 2;    // max inter-activation interval > 2 x the task's period
};

/// Receives every sample the view takes (valid data, before validation) with its reception
/// wall-clock time: the recorder (MCAP).
class SampleSink {
 public:
  virtual ~SampleSink() = default;
  virtual void on_item(const reflex_team_RtdbItem& s, dds_time_t source_time, dds_time_t rx_wall) = 0;
  virtual void on_beacon(const reflex_team_Beacon& b, dds_time_t source_time, dds_time_t rx_wall) = 0;
};

struct RenderOptions {
  bool color = false;
  bool wide = false;   // every column (default: what fits 80 columns)
};

class TeamView {
 public:
  /// [init-only] Live: a reader-only DDS participant on the team's partition.
  static Result<std::unique_ptr<TeamView>> create(const TeamConfig& cfg, TeamSchema schema, ViewBounds bounds = {});
  /// [init-only] Without DDS: fed by ingest_*() (replay).
  static std::unique_ptr<TeamView> create_offline(const TeamConfig& cfg, TeamSchema schema, ViewBounds bounds = {});
  /// [non-rt] Live: take what has arrived from the readers that fired (waiting up to `max_wait`).
  void poll(Duration max_wait);
  /// [non-rt] Every sample taken from now on also goes to `sink` (nullptr: none).
  void set_sink(SampleSink* sink) noexcept { sink_ = sink; }

  /// [non-rt] Feed one sample received at `rx` (this view's clock); `source_skew` is its source
  /// timestamp minus the reception wall clock. Validated like a live one.
  void ingest_item(const reflex_team_RtdbItem& s, TimePoint rx, std::optional<Duration> source_skew);
  void ingest_beacon(const reflex_team_Beacon& b, TimePoint rx, std::optional<Duration> source_skew);
  /// [non-rt] Offline: the view's clock (ages and timeouts are computed against it).
  void set_now(TimePoint t) noexcept { now_ = t; }
  /// [non-rt] Forget everything received (a replay seeking backwards).
  void reset();
  /// [non-rt] Time out agents silent for their lease (poll() does it; offline callers call this
  /// after moving the clock).
  void tick() { check_leases(now()); }

  /// [non-rt] Snapshot as JSON; "out_of_bounds" lists every flagged value.
  nlohmann::json snapshot() const;
  /// [non-rt] Text for a terminal: 80 columns unless `wide`; ANSI colours (red: lost / out of
  /// bounds, yellow: warning) if `color`.
  std::string render(RenderOptions opt) const;

  const ViewAgent& agent(int a) const { return agents_[static_cast<std::size_t>(a)]; }
  const SampleValidator& validator() const noexcept { return validator_; }
  const TeamSchema& schema() const noexcept { return schema_; }
  const TeamConfig& config() const noexcept { return cfg_; }
  TimePoint now() const noexcept { return now_ ? *now_ : Clock::now(); }

 private:
  TeamView(const TeamConfig& cfg, TeamSchema schema, ViewBounds bounds, std::unique_ptr<TeamDds> dds);
  void take_beacons();
  void take_items();
  void check_leases(TimePoint now);
  void mark_lost(std::size_t a);
  void accept_item(const reflex_team_RtdbItem& s, TimePoint rx);
  void accept_beacon(const reflex_team_Beacon& b, TimePoint rx);
  nlohmann::json agent_json(std::size_t a, TimePoint now, nlohmann::json& oob) const;
  void flag_health(const std::string& agent, nlohmann::json& vision_health, nlohmann::json& oob) const;
  TeamConfig cfg_;
  TeamSchema schema_;
  ViewBounds bounds_;
  std::unique_ptr<TeamDds> dds_;
  SampleValidator validator_;
  std::vector<ViewAgent> agents_;
  SampleSink* sink_ = nullptr;
  std::optional<TimePoint> now_;
  TimePoint started_;
};

}  // namespace reflex::team
