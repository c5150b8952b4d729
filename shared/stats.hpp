// Statistics of durations: OnlineStats (count, min, max, mean, stddev; Welford, mergeable with
// Chan's formula) and Histogram (fixed-width buckets plus under/overflow, percentiles). Neither
// allocates after construction, so both may be updated from a hard task.
#pragma once

#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "shared/clock.hpp"

namespace reflex {

class OnlineStats {
 public:
  /// [rt-safe]
  void add(Duration d) noexcept { add_ns(static_cast<double>(d.count())); }
  void add_ns(double x) noexcept {
    ++n_;
    if (x < min_) min_ = x;
    if (x > max_) max_ = x;
    const double delta = x - mean_;
    mean_ += delta / static_cast<double>(n_);
    m2_ += delta * (x - mean_);
  }
  /// [rt-safe] Combine two sets of samples (Chan et al.).
  void merge(const OnlineStats& o) noexcept {
    if (o.n_ == 0) return;
    if (n_ == 0) { *this = o; return; }
    const double n = static_cast<double>(n_ + o.n_);
    const double delta = o.mean_ - mean_;
    mean_ += delta * static_cast<double>(o.n_) / n;
    m2_ += o.m2_ + delta * delta * static_cast<double>(n_) * static_cast<double>(o.n_) / n;
    n_ += o.n_;
    if (o.min_ < min_) min_ = o.min_;
    if (o.max_ > max_) max_ = o.max_;
  }
  void reset() noexcept { *this = OnlineStats{}; }

  std::uint64_t count() const noexcept { return n_; }
  Duration min() const noexcept { return n_ ? Duration(static_cast<std::int64_t>(min_)) : Duration::zero(); }
  Duration max() const noexcept { return n_ ? Duration(static_cast<std::int64_t>(max_)) : Duration::zero(); }
  double mean_ns() const noexcept { return n_ ? mean_ : 0.0; }
  /// Sample standard deviation (n-1), 0 for fewer than two samples.
  double stddev_ns() const noexcept { return n_ > 1 ? std::sqrt(m2_ / static_cast<double>(n_ - 1)) : 0.0; }
  double min_ns() const noexcept { return n_ ? min_ : 0.0; }
  double max_ns() const noexcept { return n_ ? max_ : 0.0; }
  /// [non-rt] "n=.. min=..ms max=..ms mean=..ms sd=..ms"
  std::string to_string() const;

 private:
  std::uint64_t n_ = 0;
  double min_ = std::numeric_limits<double>::infinity();
  double max_ = -std::numeric_limits<double>::infinity();
  double mean_ = 0;
  double m2_ = 0;
};

class Histogram {
 public:
  /// [init-only] `buckets` buckets of `width` starting at `lo`; allocates here only.
  Histogram(Duration lo, Duration width, std::size_t buckets);

  /// [rt-safe]
  void add(Duration d) noexcept;
  /// [rt-safe] Same geometry required; returns false (and does nothing) otherwise.
  bool merge(const Histogram& o) noexcept;
  void reset() noexcept;

  std::uint64_t count() const noexcept { return total_; }
  std::uint64_t underflow() const noexcept { return under_; }
  std::uint64_t overflow() const noexcept { return over_; }
  std::size_t buckets() const noexcept { return counts_.size(); }
  std::uint64_t bucket(std::size_t i) const noexcept { return counts_[i]; }
  Duration bucket_lo(std::size_t i) const noexcept { return lo_ + width_ * static_cast<std::int64_t>(i); }
  Duration width() const noexcept { return width_; }
  Duration lo() const noexcept { return lo_; }
  /// [rt-safe] Upper edge of the bucket holding the q-quantile (0..1); overflow gives the top edge.
  Duration percentile(double q) const noexcept;
  /// [non-rt] Text table of the non-empty buckets, with a bar per bucket.
  std::string to_string(int bar_width = 40) const;

 private:
  Duration lo_, width_;
  std::vector<std::uint64_t> counts_;
  std::uint64_t under_ = 0, over_ = 0, total_ = 0;
};

}  // namespace reflex
