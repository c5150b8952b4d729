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
  ++recomputations_;
  return true;
}

std::optional<Duration> TdmaScheduler::offset_of(int agent, TimePoint rx) const noexcept {
  const int rj = rank_of(agent);
  if (rj < 0 || agent == self_) return std::nullopt;
  const int d = ((rj - rank_) % n_ + n_) % n_;
  const TimePoint ideal = ref_ + slot_ * d;
  return wrap_offset(rx - ideal, cfg_.period);
}

void TdmaScheduler::on_observed_send(int agent, TimePoint rx) noexcept {
  const auto off = offset_of(agent, rx);
  if (!off) return;
  auto& s = offsets_[static_cast<std::size_t>(agent)];
  s.offset.add(*off);
  s.abs_offset.add(off->count() < 0 ? -*off : *off);
  s.last = *off;
  s.last_seen = rx;
  const auto deadband = std::chrono::duration_cast<Duration>(slot_ * cfg_.deadband);
  if (*off <= deadband || *off <= pending_) return;
  pending_ = *off;
  // Before our first send we are only listening: align in one step. Afterwards cap each round.
  Duration step = std::chrono::duration_cast<Duration>(pending_ * cfg_.gain);
  if (own_late_.count() > 0)
    step = std::min(step, std::chrono::duration_cast<Duration>(slot_ * cfg_.max_step));
  const TimePoint delayed = ref_ + cfg_.period + step;
  if (delayed > next_) {
    total_adjust_ += delayed - next_;
    next_ = delayed;
    ++adjustments_;
  }
}

Duration TdmaScheduler::on_sent(TimePoint actual) noexcept {
  const Duration late = actual - next_;
  own_late_.add(late);
  ref_ = next_;
  next_ = ref_ + cfg_.period;
  pending_ = Duration{0};
  // A burst sent more than a round late (the process was descheduled): skip the rounds we missed
  // instead of bursting to catch up; the phase is kept.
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
