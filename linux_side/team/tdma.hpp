// TdmaScheduler: CAMBADA's adaptive TDMA (Santos et al., WACERTS 2004) as a pure state machine,
// made to converge on links with delay and loss. Guarantees: no I/O, no clock reads, no
// allocation after construction — every input is an event with its (local) time, every output a
// time, so it is unit-tested with simulated clocks.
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
  Duration period = std::chrono::milliseconds(100);  // the TDMA cycle (one slot per agent)
  /// Fraction of the mean phase error corrected per cycle (0 < gain <= 1; 0 = TDMA off).
  double gain = 0.5;
  /// A mean phase error smaller than this fraction of the slot is reception jitter: no correction
  /// (the steady state is within it).
  double deadband = 0.03;
  /// At most this fraction of a slot is corrected in one cycle, either way (a burst of odd
  /// receptions cannot throw our slot far in one step). Not applied while joining.
  double max_step = 0.5;
};

/// Offset of one agent's sends from its ideal slot, as seen by this scheduler (signed; > 0 late).
struct SlotOffsetStats {
  OnlineStats offset;        // signed offsets, whole run
  OnlineStats abs_offset;    // |offset|, whole run
  double recent_abs_ns = 0;  // |offset| smoothed over the last ~10 observations (has it settled?)
  Duration last{};
  TimePoint last_seen{};
};

/// The adaptive TDMA cycle of one agent. Thread-compatible (one owner at a time).
///
/// Model: the cycle of period P is split into n slots of P/n, n = number of agents alive; the
/// agent of rank r (its index among the alive agents, sorted by agent number) owns slot r. Our own
/// ideal send instants S_k are our phase reference: agent j, of rank r_j, is expected at
/// S_k + ((r_j - r) mod n) * P/n. The caller reports j's *ideal* send instant in our clock (its
/// reception minus the lateness j reports minus the one-way transit, half the round trip), so
/// the error e_j = observed - expected is a pure phase error, wrapped into [-P/2, P/2).
///
/// Convergence (anchored consensus): the agent of rank 0 is the team's phase anchor and never
/// moves once it has joined; every other agent moves its next send by gain x mean(e_j) over the
/// team-mates heard in this cycle, later or earlier, at most max_step of a slot per cycle. The
/// mean is the circular mean (the errors are phases on a circle of P): the arithmetic mean of
/// wrapped errors has stable wrong states where errors across the wrap cancel (three agents in
/// one slot). Near the spread state the errors then shrink geometrically to the reception jitter
/// (a contraction for 0 < gain <= 1), from any other state they leave it; the period stays P
/// (nobody only ever delays) and the team does not drift.
/// Joining (before our first send) we only listen, then align in one step to the team's mean.
/// Join or leave: ranks and slot length are recomputed at once; the anchor keeps its phase.
class TdmaScheduler {
 public:
  /// [non-rt] `self` is our agent number; `start` the time we begin (we first listen for one
  /// cycle: the first send is at start + period, phase-adjusted by what we hear meanwhile).
  TdmaScheduler(TdmaConfig cfg, int self, TimePoint start) noexcept;

  /// [rt-safe] The set of agents currently alive (we are always counted). Returns true when ranks
  /// or the slot length changed.
  bool set_alive(std::span<const int> agents) noexcept;
  /// [rt-safe] Agent `agent` would have sent at `ideal` (local clock), as reconstructed by the
  /// caller from a reception (see the class comment).
  void on_observed_send(int agent, TimePoint ideal) noexcept;
  /// [rt-safe] When we should send next.
  TimePoint next_send() const noexcept { return next_; }
  /// [rt-safe] We sent our burst at `actual`. Advances the cycle; returns our lateness against
  /// the ideal instant (our own offset, from our scheduling).
  Duration on_sent(TimePoint actual) noexcept;

  int rank() const noexcept { return rank_; }
  int alive_count() const noexcept { return n_; }
  Duration slot() const noexcept { return slot_; }
  Duration period() const noexcept { return cfg_.period; }
  int self() const noexcept { return self_; }
  bool joined() const noexcept { return sent_ > 0; }
  bool anchor() const noexcept { return rank_ == 0; }
  bool alive(int agent) const noexcept { return agent >= 0 && agent < kMaxAgents && alive_[static_cast<std::size_t>(agent)]; }
  /// Rank of `agent` among the alive ones, or -1.
  int rank_of(int agent) const noexcept;
  std::uint64_t recomputations() const noexcept { return recomputations_; }
  std::uint64_t adjustments() const noexcept { return adjustments_; }
  /// Sum of |corrections| applied since we joined, and their signed sum (drift of our phase).
  Duration total_adjustment() const noexcept { return total_abs_adjust_; }
  Duration net_adjustment() const noexcept { return net_adjust_; }
  const SlotOffsetStats& offsets(int agent) const noexcept { return offsets_[static_cast<std::size_t>(agent)]; }
  /// Our own lateness against our ideal instants (scheduling jitter of this process), from the
  /// second send on.
  const OnlineStats& own_lateness() const noexcept { return own_late_; }

  /// [rt-safe] The signed offset of `agent` sending at `ideal` from its expected instant,
  /// against our current reference, wrapped into [-P/2, P/2). nullopt for unknown/dead agents.
  std::optional<Duration> offset_of(int agent, TimePoint ideal) const noexcept;

 private:
  void replan(TimePoint latest) noexcept;
  TdmaConfig cfg_;
  int self_;
  std::array<bool, kMaxAgents> alive_{};
  int n_ = 1;
  int rank_ = 0;
  Duration slot_;
  TimePoint ref_;    // our last ideal send instant (the phase reference)
  TimePoint next_;   // our next ideal send instant
  std::array<Duration, kMaxAgents> cycle_err_{};  // this cycle's phase error per team-mate
  std::array<bool, kMaxAgents> cycle_heard_{};
  std::array<SlotOffsetStats, kMaxAgents> offsets_{};
  OnlineStats own_late_;
  std::uint64_t sent_ = 0;
  std::uint64_t recomputations_ = 0;
  std::uint64_t adjustments_ = 0;
  Duration applied_{0};  // correction applied to next_ in this cycle
  Duration total_abs_adjust_{0}, net_adjust_{0};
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
/// [non-rt] offsets[i] belongs to sends[i]; `period` the TDMA cycle. Agents whose rank claims
/// disagree with the majority's alive_count still get an offset (measured against their claim).
void team_slot_offsets(std::span<const ObservedSend> sends, Duration period, std::span<Duration> offsets) noexcept;

}  // namespace reflex::team
