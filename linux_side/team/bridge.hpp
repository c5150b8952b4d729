// Bridge: one team member's link between its local RTDB and the team over DDS (reflex-bridge).
// Each TDMA slot it publishes its shared items that are due (each at its rtdb.conf period) with
// their current age, then a Beacon, as one batched burst; it writes valid team-mates' items into
// their areas of the local RTDB with their age at the sender plus the one-way transit, tracks who
// is alive (signs of life within the lease) and re-computes the slots when agents join or leave.
// Threads: DDS's receive thread runs the listeners (validation and the lock-free RTDB write happen
// there, on arrival); the owner thread runs poll() (sleeps until the next deadline, sends). The
// state they share is guarded by one mutex (never held across a DDS write).
// Guarantees: refused samples never reach the store; never called from a hard task (DDS writes
// allocate) — it reads the RTDB like any other reader.
#pragma once

#include <nlohmann/json.hpp>

#include <array>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "linux_side/team/item_store.hpp"
#include "linux_side/team/peer_link.hpp"
#include "linux_side/team/sample_check.hpp"
#include "linux_side/team/tdma.hpp"
#include "linux_side/team/team_config.hpp"
#include "linux_side/team/team_dds.hpp"

namespace reflex::team {

struct AgentState {
  bool alive = false;
  TimePoint last_seen{};          // last valid sample of it (beacon or item): its last sign of life
  TimePoint last_beacon{};
  bool dds_not_alive = false;     // DDS reported no live writer (deleted): confirmed by silence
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
  std::uint64_t write_failures = 0;   // dds_write returned an error
  std::uint64_t wakeups = 0;          // times poll() woke up (deadline or listener event)
  OnlineStats wake_late;              // poll()'s wake-up after the send deadline (this host's scheduling)
  OnlineStats compose;                // deadline wake-up -> beacon written (composer, items, writes)
  std::uint64_t stalls = 0;           // poll() ran more than two cycles late (this process was stalled)
};

/// How one of our items is scheduled: sent in the bursts where burst % every == 0.
struct ItemCadence {
  int id = -1;
  std::size_t size = 0;
  std::uint32_t every = 1;
};

/// What the bridge does on TDMA: `adaptive` false sends on the cycle boundaries of the host
/// clock, no re-synchronisation — every such bridge at the same instant (the control
/// configuration for tests and benchmarks: TDMA off). `before_burst` runs on the owner thread
/// before each burst reads the RTDB (e.g. the world-state composer writing its items).
struct BridgeOptions {
  TdmaConfig tdma{};
  bool adaptive = true;
  std::function<void()> before_burst;
};

/// [init-only] The TDMA cycle for a team period and the schema: the period split into k equal
/// cycles, k the smallest number such that every shared item's rtdb.conf period (of any agent) is
/// at least one cycle, so each item can be sent at its own period (e.g. 100 ms and BALL_OM at 50
/// ms: two cycles of 50 ms).
Duration tdma_cycle(Duration period, const TeamSchema& schema) noexcept;
/// [init-only] The cadence of each of `agent`'s shared items for that cycle (period 0: once per
/// team period).
std::vector<ItemCadence> item_cadence(const TeamSchema& schema, int agent, Duration period, Duration cycle);

class Bridge {
 public:
  /// [init-only] `schema.team` must equal cfg.team; `self` our agent number in the schema.
  static Result<std::unique_ptr<Bridge>> create(const TeamConfig& cfg, TeamSchema schema, int self, ItemStore& store,
                                                BridgeOptions opt = {});
  ~Bridge();
  Bridge(const Bridge&) = delete;
  Bridge& operator=(const Bridge&) = delete;

  /// [non-rt] Sleep until our slot, a team-mate's lease expiry or `max_wait`, whichever comes
  /// first (a listener event that moves our slot earlier wakes it); then time out the silent
  /// and send if our slot has come.
  void poll(Duration max_wait);

  const TeamConfig& config() const noexcept { return cfg_; }
  const TeamSchema& schema() const noexcept { return schema_; }
  int self() const noexcept { return self_; }
  Duration cycle() const noexcept { return cycle_; }
  /// [non-rt] Copies under the lock (the receive thread updates them).
  TdmaScheduler tdma() const;
  AgentState agent(int a) const;
  BridgeStats stats() const;
  RejectCounters counters() const;
  TeamDds& dds() noexcept { return *dds_; }

  /// [non-rt] The status as JSON (what --json prints each interval) and as a table for people.
  nlohmann::json status_json() const;
  std::string status_table() const;

 private:
  Bridge(const TeamConfig& cfg, TeamSchema schema, int self, ItemStore& store, BridgeOptions opt,
         std::unique_ptr<TeamDds> dds, Duration cycle);
  static void on_items(dds_entity_t reader, void* arg);
  static void on_beacons(dds_entity_t reader, void* arg);
  void take_beacons();
  void take_items();
  void on_beacon(const reflex_team_Beacon& b, const dds_sample_info_t& info, TimePoint rx, dds_time_t wall);
  void send_burst(TimePoint woke);
  void fill_beacon(reflex_team_Beacon& b) const;
  void check_timeouts(TimePoint now);
  TimePoint next_deadline(TimePoint now, Duration max_wait) const;
  void mark_lost(int agent);
  void update_alive();
  void wake();

  const TeamConfig cfg_;
  const TeamSchema schema_;
  const int self_;
  ItemStore& store_;
  const BridgeOptions opt_;
  const Duration cycle_;
  const std::vector<ItemCadence> cadence_;
  std::vector<std::byte> buf_;  // one item, sized for the largest (owner thread only)
  std::uint32_t burst_ = 0;     // owner thread only

  mutable std::mutex mu_;  // guards everything below (and is never held across a DDS write)
  std::condition_variable cv_;
  bool woken_ = false;
  TimePoint last_poll_{};    // when poll() last ran its checks
  TimePoint grace_until_{};  // after a stall of this process: no timeouts until the listener has drained
  TdmaScheduler tdma_;
  SampleValidator validator_;
  std::array<AgentState, kMaxAgents> agents_{};
  std::array<PeerLink, kMaxAgents> links_{};
  BridgeStats stats_;

  // Last member: destroyed first, which clears the listeners before anything they touch goes.
  std::unique_ptr<TeamDds> dds_;
};

}  // namespace reflex::team
