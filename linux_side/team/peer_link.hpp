// PeerLink: what one team member knows of its link to one team-mate — the round trip estimated
// from echoed beacon stamps (as NTP does), beacon loss from burst numbers, samples per burst.
// Guarantees: pure (no clock reads, no I/O, no allocation); an implausible round-trip sample
// (negative, or longer than the limit) is discarded and counted, never used.
#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include "shared/clock.hpp"

namespace reflex::team {

/// Round trip from one echo (all in the local clock but `hold`, a duration in the peer's):
/// our beacon left at `echo_tx`, the peer received it and `hold` later sent the beacon that we
/// received at `rx`. rtt = rx - echo_tx - hold (NTP's delay, without the clock offset).
/// nullopt when the sample is implausible (negative, or above `limit`).
std::optional<Duration> rtt_sample(TimePoint echo_tx, Duration hold, TimePoint rx, Duration limit) noexcept;

/// One link's state. Thread-compatible.
class PeerLink {
 public:
  /// Round-trip samples kept for the estimate (NTP's clock filter keeps 8 and takes the one of
  /// least delay: queueing only ever adds to a sample, so the minimum is the cleanest).
  static constexpr std::size_t kRttWindow = 8;

  /// [rt-safe] A beacon of the peer arrived at `rx` (local clock): `burst` its burst number,
  /// `tx_us` its own stamp of sending (the peer's clock, kept to echo back).
  void on_beacon(TimePoint rx, std::uint32_t burst, std::uint64_t tx_us) noexcept;
  /// [rt-safe] An echo of one of our beacons (see rtt_sample()); false if discarded.
  bool on_echo(TimePoint echo_tx, Duration hold, TimePoint rx, Duration limit) noexcept;
  /// [rt-safe] One of the peer's items of burst `burst` arrived.
  void on_item(std::uint32_t burst) noexcept;
  /// [rt-safe] The peer left or was lost: its next beacon starts a new burst sequence.
  void reset_sequence() noexcept { have_burst_ = false; }

  /// Current round-trip estimate (minimum of the window), if any sample was accepted.
  std::optional<Duration> rtt() const noexcept;
  /// Half the round trip: the one-way transit we add to received ages and take out of TDMA
  /// offsets (symmetric links assumed, as NTP and PTP do). Zero until the first sample.
  Duration transit() const noexcept;
  /// Last accepted round-trip sample.
  Duration last_rtt() const noexcept { return last_rtt_; }
  /// What to echo in our next beacon: the peer's last tx stamp and when we received it.
  std::uint64_t echo_tx_us() const noexcept { return echo_tx_us_; }
  TimePoint echo_rx() const noexcept { return echo_rx_; }

  std::uint64_t beacons() const noexcept { return beacons_; }
  std::uint64_t lost() const noexcept { return lost_; }
  /// Recent loss of the peer's beacons (0..1), smoothed over ~32 bursts.
  double recent_loss() const noexcept { return loss_ewma_; }
  std::uint64_t rtt_discarded() const noexcept { return rtt_discarded_; }
  std::uint64_t rtt_samples() const noexcept { return rtt_n_; }
  /// Samples (items + the beacon) per burst of the peer, smoothed.
  double samples_per_burst() const noexcept { return per_burst_ewma_; }

 private:
  std::array<Duration, kRttWindow> rtt_{};
  std::size_t rtt_next_ = 0;
  std::uint64_t rtt_n_ = 0, rtt_discarded_ = 0;
  Duration last_rtt_{0};
  std::uint64_t echo_tx_us_ = 0;
  TimePoint echo_rx_{};
  bool have_burst_ = false;
  std::uint32_t last_burst_ = 0;
  std::uint64_t beacons_ = 0, lost_ = 0;
  double loss_ewma_ = 0;
  std::uint32_t item_burst_ = 0, items_in_burst_ = 0;
  double per_burst_ewma_ = 0;
};

}  // namespace reflex::team
