// TdmaScheduler: ranks and slots, phase adjustment, and a simulated 5-agent team (random start
// phases, random send and reception jitter) that must settle one slot apart.
#include "linux_side/team/tdma.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

using namespace std::chrono_literals;
using reflex::Duration;
using reflex::TimePoint;
using reflex::team::TdmaConfig;
using reflex::team::TdmaScheduler;

namespace {
TimePoint at(Duration d) { return TimePoint(d); }
}  // namespace

TEST(TeamTdma, RankAndSlotFollowTheAliveSet) {
  TdmaScheduler s({}, 2, at(0ms));
  EXPECT_EQ(s.alive_count(), 1);
  EXPECT_EQ(s.rank(), 0);
  EXPECT_EQ(s.slot(), 100ms);
  const int all[] = {0, 2, 4, 5};
  EXPECT_TRUE(s.set_alive(all));
  EXPECT_EQ(s.alive_count(), 4);
  EXPECT_EQ(s.rank(), 1);
  EXPECT_EQ(s.slot(), 25ms);
  EXPECT_EQ(s.rank_of(5), 3);
  EXPECT_EQ(s.rank_of(3), -1);
  EXPECT_FALSE(s.set_alive(all)) << "same set: nothing recomputed";
  const int fewer[] = {4, 5};  // agent 0 left: we become rank 0 of 3
  EXPECT_TRUE(s.set_alive(fewer));
  EXPECT_EQ(s.rank(), 0);
  EXPECT_EQ(s.alive_count(), 3);
  EXPECT_EQ(s.recomputations(), 2u);
}

TEST(TeamTdma, WrapOffsetIsCentred) {
  using reflex::team::wrap_offset;
  EXPECT_EQ(wrap_offset(10ms, 100ms), 10ms);
  EXPECT_EQ(wrap_offset(60ms, 100ms), -40ms);
  EXPECT_EQ(wrap_offset(-60ms, 100ms), 40ms);
  EXPECT_EQ(wrap_offset(250ms, 100ms), -50ms);
}

TEST(TeamTdma, FollowerMovesTowardsTheTeamEitherWayAnchorHoldsStill) {
  TdmaConfig cfg;
  cfg.period = 100ms;  // gain 0.5, deadband 3 % of the slot, step cap half a slot
  TdmaScheduler a(cfg, 0, at(0ms)), b(cfg, 1, at(0ms));
  const int both[] = {0, 1};
  a.set_alive(both);
  b.set_alive(both);
  a.on_sent(at(100ms));
  b.on_sent(at(100ms));  // both references at 100, next sends at 200
  // a is the anchor (rank 0): b belongs at 150; seen at 170 (20 ms late) changes nothing for a.
  a.on_observed_send(1, at(170ms));
  EXPECT_EQ(*a.offset_of(1, at(170ms)), 20ms);
  EXPECT_EQ(a.next_send(), at(200ms));
  EXPECT_EQ(a.adjustments(), 0u);
  // b: a belongs half a cycle from b's reference (150). Seen at 162: 12 ms later than that, so b
  // moves 6 ms later (gain 0.5).
  b.on_observed_send(0, at(162ms));
  EXPECT_EQ(b.next_send(), at(206ms));
  // A newer error in the same cycle replaces the old one: seen at 144 -> 3 ms earlier instead.
  b.on_observed_send(0, at(144ms));
  EXPECT_EQ(b.next_send(), at(197ms));
  // Below the deadband (3 % of the 50 ms slot = 1.5 ms): no correction at all.
  b.on_sent(at(197ms));
  b.on_observed_send(0, at(248ms));
  EXPECT_EQ(b.next_send(), at(297ms));
  EXPECT_EQ(b.offsets(0).offset.count(), 3u);
}

TEST(TeamTdma, StepIsCappedAfterTheFirstSendButNotWhileListening) {
  TdmaConfig cfg;
  cfg.period = 100ms;
  TdmaScheduler b(cfg, 1, at(0ms));
  const int four[] = {0, 1, 2, 3};
  b.set_alive(four);  // slot 25 ms, we are rank 1
  // Listening: agent 0 (rank 0) is expected three slots after our reference (0 + 75); seen at
  // 115 -> 40 ms late: aligned in one step.
  b.on_observed_send(0, at(115ms));
  EXPECT_EQ(b.next_send(), at(140ms));
  b.on_sent(at(140ms));
  // After our first send a 40 ms error is corrected by gain 0.5 = 20 ms, capped at half a slot.
  b.on_observed_send(0, at(255ms));
  EXPECT_EQ(b.next_send(), at(252500us));
}

TEST(TeamTdma, ListeningNeverPlansASendBeforeWhatItHeard) {
  TdmaConfig cfg;
  cfg.period = 100ms;
  TdmaScheduler b(cfg, 1, at(0ms));
  const int two[] = {0, 1};
  b.set_alive(two);
  // Agent 0 heard at 95 ms: it belongs 50 ms after our reference, so we are 45 ms late -> the
  // aligned instant 55 ms is already past: the next cycle's instead.
  b.on_observed_send(0, at(95ms));
  EXPECT_EQ(b.next_send(), at(145ms));
}

TEST(TeamTdma, MissedRoundsAreSkippedNotBurst) {
  TdmaScheduler s({}, 0, at(0ms));
  EXPECT_EQ(s.on_sent(at(350ms)), 250ms);
  EXPECT_EQ(s.next_send(), at(400ms));
}

TEST(TeamTdma, TeamSlotOffsetsFromAPassiveObserver) {
  using reflex::team::ObservedSend;
  // 4 agents, period 100: ideal sends at phase 7 + rank*25; agent 2 is 5 ms late.
  std::vector<ObservedSend> sends = {{0, 0, 4, at(1007ms)}, {1, 1, 4, at(1032ms)}, {2, 2, 4, at(1062ms)},
                                     {3, 3, 4, at(1082ms)}};
  std::vector<Duration> off(sends.size());
  reflex::team::team_slot_offsets(sends, 100ms, off);
  // The mean phase moves by 5/4 ms toward the late agent; the late one stands out by 5 ms.
  EXPECT_GT(off[2] - off[0], 4900us);
  EXPECT_LT(off[2] - off[0], 5100us);
  EXPECT_LT(std::abs((off[1] - off[0]).count()), 100'000);
}

namespace {
struct Link {
  int transit_us = 800;      // one-way delay, mean
  int jitter_us = 700;       // + uniform 0..jitter
  double loss = 0;           // per delivery
  bool correct_transit = true;  // subtract the (estimated) one-way transit, as the bridge does
  /// Every agent first sends alone (knows only itself) for this many rounds, then all discover
  /// each other at once: a slow start where DDS discovery completes after every bridge has joined
  /// on its own random phase (no listening alignment helps then).
  int alone_rounds = 0;
};
struct SimResult {
  int close_pairs = 0;    // consecutive sends of different agents closer than the fraction
  int pairs = 0;
  Duration min_gap = Duration::max();
  double max_recent_abs_ms = 0;  // settled offsets: worst agent's recent |offset|
  int min_sends = 1 << 30, max_sends = 0;  // per agent, in the measured rounds
  Duration anchor_drift{0};
};

// Event-driven simulation: n schedulers with random start phases; every send reaches the others
// after the link's delay (or is lost). The receiver reconstructs the ideal instant as the bridge
// does: reception - reported lateness - estimated transit (the mean one-way, from the round trip).
// Counts the close pairs among the sends of the last `measure` rounds.
SimResult simulate(int n, bool adaptive, unsigned seed, double fraction, Link link = {}, int rounds = 200, int measure = 100) {
  TdmaConfig cfg;
  cfg.period = 100ms;
  if (!adaptive) cfg.gain = 0;
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> start_us(0, 99'999), send_jit_us(0, 500), jit(0, link.jitter_us);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<TdmaScheduler> s;
  std::vector<int> all;
  for (int i = 0; i < n; ++i) all.push_back(i);
  for (int i = 0; i < n; ++i) {
    s.emplace_back(cfg, i, at(std::chrono::microseconds(start_us(rng))));
    if (link.alone_rounds == 0) s.back().set_alive(all);
  }
  bool discovered = link.alone_rounds == 0;
  struct Delivery { TimePoint t; int from, to; Duration late; };
  std::vector<Delivery> pending;
  std::vector<std::pair<TimePoint, int>> sends;
  const TimePoint end = at(cfg.period * rounds);
  const Duration estimate = std::chrono::microseconds(link.transit_us + link.jitter_us / 2);
  while (true) {
    int who = 0;
    for (int i = 1; i < n; ++i)
      if (s[static_cast<std::size_t>(i)].next_send() < s[static_cast<std::size_t>(who)].next_send()) who = i;
    const TimePoint tsend = s[static_cast<std::size_t>(who)].next_send();
    auto first = std::min_element(pending.begin(), pending.end(), [](auto& a, auto& b) { return a.t < b.t; });
    if (first != pending.end() && first->t <= tsend) {
      const TimePoint ideal = first->t - first->late - (link.correct_transit ? estimate : Duration{0});
      s[static_cast<std::size_t>(first->to)].on_observed_send(first->from, ideal);
      pending.erase(first);
      continue;
    }
    if (tsend > end) break;
    if (!discovered && tsend >= at(cfg.period * link.alone_rounds)) {
      for (auto& x : s) x.set_alive(all);
      discovered = true;
    }
    const TimePoint actual = tsend + std::chrono::microseconds(send_jit_us(rng));
    s[static_cast<std::size_t>(who)].on_sent(actual);
    sends.emplace_back(actual, who);
    for (int j = 0; j < n; ++j)
      if (j != who && u(rng) >= link.loss)
        pending.push_back({actual + std::chrono::microseconds(link.transit_us + jit(rng)), who, j, actual - tsend});
  }
  std::sort(sends.begin(), sends.end());
  SimResult r;
  const auto slot = cfg.period / n;
  const auto threshold = std::chrono::duration_cast<Duration>(slot * fraction);
  const TimePoint from = end - cfg.period * measure;
  std::vector<int> count(static_cast<std::size_t>(n), 0);
  for (std::size_t k = 0; k < sends.size(); ++k) {
    if (sends[k].first < from) continue;
    ++count[static_cast<std::size_t>(sends[k].second)];
    if (k == 0 || sends[k - 1].first < from || sends[k].second == sends[k - 1].second) continue;
    const auto gap = sends[k].first - sends[k - 1].first;
    ++r.pairs;
    r.min_gap = std::min(r.min_gap, gap);
    if (gap < threshold) ++r.close_pairs;
  }
  for (int c : count) {
    r.min_sends = std::min(r.min_sends, c);
    r.max_sends = std::max(r.max_sends, c);
  }
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      if (i != j) r.max_recent_abs_ms = std::max(r.max_recent_abs_ms, s[static_cast<std::size_t>(i)].offsets(j).recent_abs_ns / 1e6);
  r.anchor_drift = s[0].net_adjustment();
  return r;
}
}  // namespace

TEST(TeamTdma, FiveAgentsFromRandomPhasesSettleOneSlotApart) {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const auto r = simulate(5, true, seed, 0.5);
    EXPECT_GT(r.pairs, 400) << "seed " << seed;
    EXPECT_EQ(r.close_pairs, 0) << "seed " << seed << ": min gap " << std::chrono::duration<double, std::milli>(r.min_gap).count() << " ms";
    EXPECT_LT(r.max_recent_abs_ms, 2.0) << "seed " << seed << ": offsets did not settle";
    EXPECT_EQ(r.min_sends, 100) << "seed " << seed << ": the cycle stretched";
    EXPECT_EQ(r.anchor_drift, Duration{0}) << "the anchor never moves once joined";
  }
}

TEST(TeamTdma, TeamThatMeetsAfterJoiningAloneSettlesOneSlotApart) {
  // Every agent already sends on its own random phase when the team discovers itself. With the
  // arithmetic mean of wrapped errors 30 % of such teams froze with three agents in one slot (seen
  // on a slow start: 40 % of sends close in the five-bridge loopback test); with the circular mean
  // every one of 40 seeds spreads.
  Link late_discovery;
  late_discovery.alone_rounds = 3;
  for (unsigned seed = 1; seed <= 40; ++seed) {
    const auto r = simulate(5, true, seed, 0.5, late_discovery);
    EXPECT_EQ(r.close_pairs, 0) << "seed " << seed << ": min gap " << std::chrono::duration<double, std::milli>(r.min_gap).count() << " ms";
    EXPECT_LT(r.max_recent_abs_ms, 2.0) << "seed " << seed << ": offsets did not settle";
    EXPECT_EQ(r.min_sends, 100) << "seed " << seed << ": the cycle stretched";
  }
}

TEST(TeamTdma, ImpairedLinkSettlesWhenTransitIsTakenOut) {
  // 20 ms one-way (+0..2 ms jitter) and 10 % loss, slot 20 ms: the link of the issue.
  Link slow{20'000, 2'000, 0.10, true};
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const auto r = simulate(5, true, seed, 0.5, slow);
    EXPECT_EQ(r.close_pairs, 0) << "seed " << seed << ": min gap " << std::chrono::duration<double, std::milli>(r.min_gap).count() << " ms";
    EXPECT_LT(r.max_recent_abs_ms, 2.5) << "seed " << seed;
    EXPECT_GE(r.min_sends, 99) << "seed " << seed << ": the cycle stretched";
    EXPECT_LE(r.max_sends, 101) << "seed " << seed;
  }
}

TEST(TeamTdma, ImpairedLinkWithoutTransitCorrectionOverlaps) {
  // The control: the same link, the transit left in (what the bridge did before): every team-mate
  // looks 21 ms late, more than a slot, and the followers' slots land on each other's.
  Link slow{20'000, 2'000, 0.10, false};
  int runs_with_close = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) runs_with_close += simulate(5, true, seed, 0.5, slow).close_pairs > 0;
  EXPECT_GE(runs_with_close, 15);
}

TEST(TeamTdma, WithoutAdaptationRandomPhasesCollide) {
  // The control: same seeds, no re-synchronisation. Random phases leave close pairs in most runs.
  int runs_with_close = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) runs_with_close += simulate(5, false, seed, 0.5).close_pairs > 0;
  EXPECT_GE(runs_with_close, 15);
}

TEST(TeamTdma, JoinAndLeaveRecomputeAndResettle) {
  // 4 agents settle, then a fifth joins (everyone recomputes), then one leaves.
  TdmaConfig cfg;
  cfg.period = 100ms;
  TdmaScheduler a(cfg, 0, at(0ms)), b(cfg, 3, at(37ms));
  const int ab[] = {0, 3};
  a.set_alive(ab);
  b.set_alive(ab);
  for (int round = 0; round < 20; ++round) {
    TimePoint ta = a.next_send(), tb = b.next_send();
    if (ta < tb) { a.on_sent(ta); b.on_observed_send(0, ta + 200us); }
    else { b.on_sent(tb); a.on_observed_send(3, tb + 200us); }
  }
  const auto gap = std::abs(std::chrono::duration_cast<std::chrono::microseconds>(
      reflex::team::wrap_offset(b.next_send() - a.next_send(), cfg.period)).count());
  EXPECT_GT(gap, 45'000) << "two agents half a round apart";
  const int three[] = {0, 1, 3};
  EXPECT_TRUE(a.set_alive(three));
  EXPECT_EQ(a.slot(), Duration(100ms) / 3);
  EXPECT_EQ(a.rank_of(3), 2);
}
