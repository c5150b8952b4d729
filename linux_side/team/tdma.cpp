// TdmaScheduler implementation; see tdma.hpp for the model.
#include "linux_side/team/tdma.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace reflex::team {

Duration wrap_offset(Duration d, Duration period) noexcept {
  const auto p = period.count();
  if (p <= 0) return d;
  auto x = (d.count() + p / 2) % p;
  if (x < 0) x += p;
  return Duration(x - p / 2);
}

TdmaScheduler::TdmaScheduler(TdmaConfig cfg, int self, TimePoint start) noexcept
    : cfg_(cfg), self_(self), slot_(cfg.period), ref_(start), next_(start + cfg.period) {
  if (self_ >= 0 && self_ < kMaxAgents) alive_[static_cast<std::size_t>(self_)] = true;
}

int TdmaScheduler::rank_of(int agent) const noexcept {
  if (!alive(agent)) return -1;
  int r = 0;
  for (int a = 0; a < agent; ++a) r += alive_[static_cast<std::size_t>(a)] ? 1 : 0;
  return r;
}

bool TdmaScheduler::set_alive(std::span<const int> agents) noexcept {
  std::array<bool, kMaxAgents> now{};
  if (self_ >= 0 && self_ < kMaxAgents) now[static_cast<std::size_t>(self_)] = true;
  for (int a : agents)
    if (a >= 0 && a < kMaxAgents) now[static_cast<std::size_t>(a)] = true;
  if (now == alive_) return false;
  alive_ = now;
  n_ = static_cast<int>(std::count(alive_.begin(), alive_.end(), true));
  rank_ = rank_of(self_);
  slot_ = cfg_.period / std::max(n_, 1);
  // Errors of this cycle were measured against the old slot layout.
  cycle_heard_.fill(false);
  ++recomputations_;
  return true;
}

std::optional<Duration> TdmaScheduler::offset_of(int agent, TimePoint ideal) const noexcept {
  const int rj = rank_of(agent);
  if (rj < 0 || agent == self_) return std::nullopt;
  const int d = ((rj - rank_) % n_ + n_) % n_;
  const TimePoint expected = ref_ + slot_ * d;
  return wrap_offset(ideal - expected, cfg_.period);
}

void TdmaScheduler::on_observed_send(int agent, TimePoint ideal) noexcept {
  const auto off = offset_of(agent, ideal);
  if (!off) return;
  auto& s = offsets_[static_cast<std::size_t>(agent)];
  const Duration abs = off->count() < 0 ? -*off : *off;
  s.offset.add(*off);
  s.abs_offset.add(abs);
  s.recent_abs_ns = s.abs_offset.count() == 1 ? static_cast<double>(abs.count())
                                              : 0.9 * s.recent_abs_ns + 0.1 * static_cast<double>(abs.count());
  s.last = *off;
  s.last_seen = ideal;
  cycle_err_[static_cast<std::size_t>(agent)] = *off;
  cycle_heard_[static_cast<std::size_t>(agent)] = true;
  replan(ideal);
}

// Our next send from this cycle's errors (see the class comment). `latest` is the newest
// observation: while joining we never plan a send before it.
void TdmaScheduler::replan(TimePoint latest) noexcept {
  if (cfg_.gain <= 0) return;  // TDMA off (the control configuration)
  // The errors are phases on a circle of one period: their mean is the circular mean. The
  // arithmetic mean of wrapped errors has stable wrong equilibria (errors of +x and -x across the
  // wrap cancel): from random joined phases 30 % of five-agent teams froze with three agents in
  // one slot. With the circular mean the spread team is the only stable state.
  double sx = 0, sy = 0;
  int k = 0;
  const double turn = 2 * std::numbers::pi / static_cast<double>(cfg_.period.count());
  for (std::size_t a = 0; a < cycle_heard_.size(); ++a)
    if (cycle_heard_[a]) {
      const double th = turn * static_cast<double>(cycle_err_[a].count());
      sx += std::cos(th);
      sy += std::sin(th);
      ++k;
    }
  if (k == 0) return;
  const Duration mean(static_cast<Duration::rep>(std::atan2(sy, sx) / turn));
  Duration c{0};
  if (!joined()) {
    c = mean;  // listening: align in one step
  } else if (rank_ != 0) {
    const auto deadband = std::chrono::duration_cast<Duration>(slot_ * cfg_.deadband);
    const auto cap = std::chrono::duration_cast<Duration>(slot_ * cfg_.max_step);
    if ((mean.count() < 0 ? -mean : mean) >= deadband) c = std::clamp(std::chrono::duration_cast<Duration>(mean * cfg_.gain), -cap, cap);
  }
  TimePoint target = ref_ + cfg_.period + c;
  if (!joined())
    while (target <= latest) target += cfg_.period;
  const Duration applied = target - (ref_ + cfg_.period);
  if (applied == applied_) return;
  const Duration step = applied - applied_;
  if (joined()) {  // the one-step alignment while joining is not a correction of a running team
    total_abs_adjust_ += step.count() < 0 ? -step : step;
    net_adjust_ += step;
  }
  applied_ = applied;
  next_ = target;
  ++adjustments_;
}

Duration TdmaScheduler::on_sent(TimePoint actual) noexcept {
  const Duration late = actual - next_;
  if (sent_ > 0) own_late_.add(late);  // the first send comes after start-up (DDS discovery...)
  ++sent_;
  ref_ = next_;
  next_ = ref_ + cfg_.period;
  applied_ = Duration{0};
  cycle_heard_.fill(false);
  // A burst sent more than a cycle late (the process was descheduled): skip the cycles we
  // missed instead of bursting to catch up; the phase is kept.
  while (next_ <= actual) {
    ref_ = next_;
    next_ += cfg_.period;
  }
  return late;
}

void team_slot_offsets(std::span<const ObservedSend> sends, Duration period, std::span<Duration> offsets) noexcept {
  const double p = static_cast<double>(period.count());
  if (p <= 0) return;
  double sx = 0, sy = 0;
  auto phase_of = [&](const ObservedSend& s) {
    const int n = std::max(s.alive_count, 1);
    const auto slot = period / n;
    const auto ph = (s.rx.time_since_epoch() - slot * s.rank).count() % period.count();
    return static_cast<double>(ph < 0 ? ph + period.count() : ph);
  };
  for (const auto& s : sends) {
    const double th = 2 * std::numbers::pi * phase_of(s) / p;
    sx += std::cos(th);
    sy += std::sin(th);
  }
  double mean = std::atan2(sy, sx) / (2 * std::numbers::pi) * p;
  if (mean < 0) mean += p;
  for (std::size_t i = 0; i < sends.size() && i < offsets.size(); ++i) {
    const auto d = Duration(static_cast<std::int64_t>(phase_of(sends[i]) - mean));
    offsets[i] = wrap_offset(d, period);
  }
}

}  // namespace reflex::team
