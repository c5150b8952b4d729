// TdmaScheduler: CAMBADA's adaptive TDMA (Santos et al., WACERTS 2004) as a pure state machine.
// Guarantees: no I/O, no clock reads, no allocation after construction — every input is an event
// with its (local) time, every output a time, so it is unit-tested with simulated clocks.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>

#include "shared/clock.hpp"
#include "shared/stats.hpp"

namespace reflex::team {

/// Agents are rtdb.conf agent numbers 0..kMaxAgents-1 (the order of AGENTS).
inline constexpr int kMaxAgents = 16;

struct TdmaConfig {
  Duration period = std::chrono::milliseconds(100);  // the team round ("Ttup")
  /// Fraction of an observed lateness applied to our next send (1 = CAMBADA's full delay; lower
  /// filters reception jitter).
  double gain = 1.0;
  /// Observed offsets smaller than this fraction of the slot are reception jitter, not a phase
  /// error: ignored for the adjustment (they still enter the offset statistics).
  double deadband = 0.03;
  /// At most this fraction of the slot is added to one round (a burst of late receptions cannot
  /// throw our slot far away in one step).
  double max_step = 1.0;
};

/// Offset of one agent's sends from its ideal slot, as seen by this scheduler (signed; > 0 late).
struct SlotOffsetStats {
  OnlineStats offset;        // signed offsets
  OnlineStats abs_offset;    // |offset|
  Duration last{};
  TimePoint last_seen{};
};

/// The adaptive TDMA round of one agent. Thread-compatible (one owner thread).
///
/// Model: the round of period P is split into n slots of P/n, n = number of agents alive; the
/// agent of rank r (its index among the alive agents, sorted by agent number) owns slot r. Our own
/// ideal send instants S_k are the phase reference: agent j, of rank r_j, is expected at
/// S_k + ((r_j - r) mod n) * P/n. An observed send of j later than that by more than the deadband
/// means we are early: our next send is delayed by gain * (largest such lateness in the round),
/// capped at max_step of a slot. Agents only ever delay, never advance (so two agents cannot
/// chase each other); pairwise offsets are antisymmetric modulo P, so at most one side of each
/// pair delays and the team settles one slot apart. Join or leave: ranks and the slot length are
/// recomputed at once, the reference keeps its phase and the others re-synchronise on it.
class TdmaScheduler {
 public:
  /// [non-rt] `self` is our agent number; `start` the time we begin (we first listen for one
  /// round: the first send is at start + period, phase-adjusted by what we hear meanwhile).
  TdmaScheduler(TdmaConfig cfg, int self, TimePoint start) noexcept;

  /// [rt-safe] The set of agents currently alive (we are always counted). Returns true when ranks
  /// or the slot length changed.
  bool set_alive(std::span<const int> agents) noexcept;
  /// [rt-safe] Agent `agent` was seen sending (the first sample of its burst) at local time `rx`.
  void on_observed_send(int agent, TimePoint rx) noexcept;
  /// [rt-safe] When we should send next.
  TimePoint next_send() const noexcept { return next_; }
  /// [rt-safe] We sent our burst at `actual` (>= next_send()). Advances the round; returns our
  /// lateness against the ideal instant (our own offset, from our scheduling).
  Duration on_sent(TimePoint actual) noexcept;

  int rank() const noexcept { return rank_; }
  int alive_count() const noexcept { return n_; }
  Duration slot() const noexcept { return slot_; }
  Duration period() const noexcept { return cfg_.period; }
  int self() const noexcept { return self_; }
  bool alive(int agent) const noexcept { return agent >= 0 && agent < kMaxAgents && alive_[static_cast<std::size_t>(agent)]; }
  /// Rank of `agent` among the alive ones, or -1.
  int rank_of(int agent) const noexcept;
  std::uint64_t recomputations() const noexcept { return recomputations_; }
  std::uint64_t adjustments() const noexcept { return adjustments_; }
  /// Total delay applied so far (how much phase correction the round needed).
  Duration total_adjustment() const noexcept { return total_adjust_; }
  const SlotOffsetStats& offsets(int agent) const noexcept { return offsets_[static_cast<std::size_t>(agent)]; }
  /// Our own lateness against our ideal instants (scheduling jitter of this process).
  const OnlineStats& own_lateness() const noexcept { return own_late_; }

  /// [rt-safe] The signed offset of an observation of `agent` at `rx` from its ideal instant,
  /// against our current reference, wrapped into [-P/2, P/2). nullopt for unknown/dead agents.
  std::optional<Duration> offset_of(int agent, TimePoint rx) const noexcept;

 private:
  TdmaConfig cfg_;
  int self_;
  std::array<bool, kMaxAgents> alive_{};
  int n_ = 1;
  int rank_ = 0;
  Duration slot_;
  TimePoint ref_;    // our last ideal send instant (the phase reference)
  TimePoint next_;   // our next ideal send instant
  Duration pending_{0};  // largest lateness seen in this round
  std::array<SlotOffsetStats, kMaxAgents> offsets_{};
  OnlineStats own_late_;
  std::uint64_t recomputations_ = 0;
  std::uint64_t adjustments_ = 0;
  Duration total_adjust_{0};
};

/// [rt-safe] Wrap `d` into [-period/2, period/2).
Duration wrap_offset(Duration d, Duration period) noexcept;

/// A passive observer's view (reflex-monitor): each agent's latest send, its rank and the number
/// of agents it announced. The team phase is the circular mean of (send - rank*slot) mod P;
/// an agent's offset is its own phase minus the team phase, wrapped. Outputs one offset per input.
struct ObservedSend {
  int agent = -1;
  int rank = 0;
  int alive_count = 1;
  TimePoint rx{};
};
/// [non-rt] offsets[i] belongs to sends[i]; `period` the team period. Agents whose rank claims
/// disagree with the majority's alive_count still get an offset (measured against their claim).
void team_slot_offsets(std::span<const ObservedSend> sends, Duration period, std::span<Duration> offsets) noexcept;

}  // namespace reflex::team
