// Text output of the statistics types.
#include "shared/stats.hpp"

#include <algorithm>
#include <cstdio>

namespace reflex {

std::string OnlineStats::to_string() const {
  char buf[160];
  std::snprintf(buf, sizeof buf, "n=%llu min=%.3fms max=%.3fms mean=%.3fms sd=%.3fms",
                static_cast<unsigned long long>(n_), min_ns() / 1e6, max_ns() / 1e6, mean_ns() / 1e6,
                stddev_ns() / 1e6);
  return buf;
}

Histogram::Histogram(Duration lo, Duration width, std::size_t buckets)
    : lo_(lo), width_(width.count() > 0 ? width : Duration(1)), counts_(std::max<std::size_t>(buckets, 1), 0) {}

void Histogram::add(Duration d) noexcept {
  ++total_;
  if (d < lo_) { ++under_; return; }
  const auto i = static_cast<std::uint64_t>((d - lo_).count() / width_.count());
  if (i >= counts_.size()) { ++over_; return; }
  ++counts_[i];
}

bool Histogram::merge(const Histogram& o) noexcept {
  if (o.lo_ != lo_ || o.width_ != width_ || o.counts_.size() != counts_.size()) return false;
  for (std::size_t i = 0; i < counts_.size(); ++i) counts_[i] += o.counts_[i];
  under_ += o.under_;
  over_ += o.over_;
  total_ += o.total_;
  return true;
}

void Histogram::reset() noexcept {
  std::fill(counts_.begin(), counts_.end(), 0);
  under_ = over_ = total_ = 0;
}

Duration Histogram::percentile(double q) const noexcept {
  if (total_ == 0) return Duration::zero();
  // The k-th smallest sample (1-based), k >= 1: q = 0 means the smallest sample, not bucket 0.
  const auto target = std::max<std::uint64_t>(
      1, static_cast<std::uint64_t>(std::ceil(std::clamp(q, 0.0, 1.0) * static_cast<double>(total_))));
  std::uint64_t acc = under_;
  if (acc >= target && under_ > 0) return lo_;
  for (std::size_t i = 0; i < counts_.size(); ++i) {
    acc += counts_[i];
    if (acc >= target) return bucket_lo(i) + width_;
  }
  return bucket_lo(counts_.size());
}

std::string Histogram::to_string(int bar_width) const {
  std::uint64_t peak = std::max(under_, over_);
  for (auto c : counts_) peak = std::max(peak, c);
  std::string out;
  char buf[128];
  auto row = [&](const char* label, std::uint64_t c) {
    const int n = peak ? static_cast<int>(static_cast<double>(c) * bar_width / static_cast<double>(peak)) : 0;
    std::snprintf(buf, sizeof buf, "%14s %10llu ", label, static_cast<unsigned long long>(c));
    out += buf;
    out.append(static_cast<std::size_t>(n), '#');
    out += '\n';
  };
  if (under_) {
    std::snprintf(buf, sizeof buf, "< %.3fms", to_ms(lo_));
    row(std::string(buf).c_str(), under_);
  }
  for (std::size_t i = 0; i < counts_.size(); ++i) {
    if (!counts_[i]) continue;
    char label[32];
    std::snprintf(label, sizeof label, "%.3fms", to_ms(bucket_lo(i)));
    row(label, counts_[i]);
  }
  if (over_) {
    std::snprintf(buf, sizeof buf, ">= %.3fms", to_ms(bucket_lo(counts_.size())));
    row(std::string(buf).c_str(), over_);
  }
  return out;
}

}  // namespace reflex
