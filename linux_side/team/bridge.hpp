// Bridge: one team member's link between its local RTDB and the team over DDS (reflex-bridge).
// Each TDMA slot it publishes its shared items with their current age, then a Beacon; it
// writes valid team-mates' items into their areas of the local RTDB with their age at the sender,
// tracks who is alive (DDS liveliness) and re-computes the slots when agents join or leave.
// Guarantees: refused samples never reach the store; single-threaded (one owner thread);
// never called from a hard task (DDS writes allocate) — it reads the RTDB like any other reader.
#pragma once

#include <nlohmann/json.hpp>

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "linux_side/team/item_store.hpp"
#include "linux_side/team/sample_check.hpp"
#include "linux_side/team/tdma.hpp"
#include "linux_side/team/team_config.hpp"
#include "linux_side/team/team_dds.hpp"

namespace reflex::team {

struct AgentState {
  bool alive = false;
  TimePoint last_seen{};          // last valid beacon, local time
  std::uint32_t burst = 0;        // its last burst number
  int claimed_rank = -1;          // rank and team size as it announced them
  int claimed_alive = 0;
  std::uint64_t joins = 0, losses = 0;
  std::uint64_t items_received = 0;
};

struct BridgeStats {
  std::uint64_t bursts = 0;
  std::uint64_t items_sent = 0;
  std::uint64_t items_received = 0;   // valid, written into the RTDB
  std::uint64_t store_failures = 0;   // valid but refused by the store
  std::uint64_t beacons_received = 0;
};

/// What the bridge does on TDMA: `adaptive` false sends on the period boundaries of the host
/// clock, no re-synchronisation — every such bridge at the same instant (the control
/// configuration for tests and benchmarks: TDMA off).
struct BridgeOptions {
  TdmaConfig tdma{};
  bool adaptive = true;
};

class Bridge {
 public:
  /// [init-only] `schema.team` must equal cfg.team; `self` our agent number in the schema.
  static Result<std::unique_ptr<Bridge>> create(const TeamConfig& cfg, TeamSchema schema, int self, ItemStore& store,
                                                BridgeOptions opt = {});

  /// [non-rt] Receive until `max_wait` has passed or our slot comes, then send if it is due.
  void poll(Duration max_wait);

  const TeamConfig& config() const noexcept { return cfg_; }
  const TeamSchema& schema() const noexcept { return schema_; }
  int self() const noexcept { return self_; }
  const TdmaScheduler& tdma() const noexcept { return tdma_; }
  const SampleValidator& validator() const noexcept { return validator_; }
  const AgentState& agent(int a) const noexcept { return agents_[static_cast<std::size_t>(a)]; }
  const BridgeStats& stats() const noexcept { return stats_; }
  TeamDds& dds() noexcept { return *dds_; }

  /// [non-rt] The status as JSON (what --json prints each interval) and as a table for people.
  nlohmann::json status_json() const;
  std::string status_table() const;

 private:
  Bridge(const TeamConfig& cfg, TeamSchema schema, int self, ItemStore& store, BridgeOptions opt,
         std::unique_ptr<TeamDds> dds);
  void send_burst(TimePoint now);
  void take_beacons();
  void take_items();
  void check_timeouts(TimePoint now);
  void mark_lost(int agent);
  void update_alive();

  TeamConfig cfg_;
  TeamSchema schema_;
  int self_;
  ItemStore& store_;
  BridgeOptions opt_;
  std::unique_ptr<TeamDds> dds_;
  TdmaScheduler tdma_;
  SampleValidator validator_;
  std::array<AgentState, kMaxAgents> agents_{};
  BridgeStats stats_;
  std::vector<std::byte> buf_;  // one item, sized for the largest
  std::uint32_t burst_ = 0;
};

}  // namespace reflex::team
