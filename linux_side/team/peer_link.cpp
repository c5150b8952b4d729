// PeerLink implementation; see peer_link.hpp.
#include "linux_side/team/peer_link.hpp"

#include <algorithm>

namespace reflex::team {

std::optional<Duration> rtt_sample(TimePoint echo_tx, Duration hold, TimePoint rx, Duration limit) noexcept {
  if (hold < Duration{0}) return std::nullopt;
  const Duration rtt = rx - echo_tx - hold;
  if (rtt < Duration{0} || rtt > limit) return std::nullopt;
  return rtt;
}

void PeerLink::on_beacon(TimePoint rx, std::uint32_t burst, std::uint64_t tx_us) noexcept {
  ++beacons_;
  echo_tx_us_ = tx_us;
  echo_rx_ = rx;
  std::uint32_t lost_now = 0;
  if (have_burst_) {
    const std::uint32_t gap = burst - last_burst_;  // modulo 2^32
    // A gap of up to 1000 bursts is loss; anything else (a restart, a wrap we cannot tell) starts
    // a new sequence without counting.
    if (gap >= 1 && gap <= 1000) {
      lost_ += gap - 1;
      lost_now = gap - 1;
    }
  }
  // One beacon received after `lost_now` lost: each is one observation of the loss process.
  const double alpha = 1.0 / 32;
  for (std::uint32_t k = 0; k < std::min<std::uint32_t>(lost_now, 32); ++k) loss_ewma_ += alpha * (1 - loss_ewma_);
  loss_ewma_ += alpha * (0 - loss_ewma_);
  have_burst_ = true;
  last_burst_ = burst;
  const double n = static_cast<double>((item_burst_ == burst ? items_in_burst_ : 0) + 1);
  per_burst_ewma_ = beacons_ == 1 ? n : 0.9 * per_burst_ewma_ + 0.1 * n;
  items_in_burst_ = 0;
}

bool PeerLink::on_echo(TimePoint echo_tx, Duration hold, TimePoint rx, Duration limit) noexcept {
  const auto r = rtt_sample(echo_tx, hold, rx, limit);
  if (!r) {
    ++rtt_discarded_;
    return false;
  }
  rtt_[rtt_next_] = *r;
  rtt_next_ = (rtt_next_ + 1) % kRttWindow;
  ++rtt_n_;
  last_rtt_ = *r;
  return true;
}

void PeerLink::on_item(std::uint32_t burst) noexcept {
  if (burst != item_burst_) {
    item_burst_ = burst;
    items_in_burst_ = 0;
  }
  ++items_in_burst_;
}

std::optional<Duration> PeerLink::rtt() const noexcept {
  if (rtt_n_ == 0) return std::nullopt;
  const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(rtt_n_, kRttWindow));
  return *std::min_element(rtt_.begin(), rtt_.begin() + static_cast<std::ptrdiff_t>(n));
}

Duration PeerLink::transit() const noexcept {
  const auto r = rtt();
  return r ? *r / 2 : Duration{0};
}

}  // namespace reflex::team
