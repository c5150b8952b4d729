// OnlineStats against a two-pass computation, merge equal to a single pass; Histogram buckets,
// under/overflow, percentiles, merge geometry checks.
#include "shared/stats.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

using namespace reflex;
using namespace std::chrono_literals;

namespace {

std::vector<double> samples(std::size_t n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::lognormal_distribution<double> d(13.0, 0.7);  // ~0.5 ms typical, long tail, in ns
  std::vector<double> v(n);
  for (auto& x : v) x = std::round(d(rng));
  return v;
}

}  // namespace

TEST(OnlineStats, MatchesTwoPass) {
  const auto v = samples(10000, 1);
  OnlineStats s;
  for (double x : v) s.add(Duration(static_cast<std::int64_t>(x)));
  double sum = 0, mn = v[0], mx = v[0];
  for (double x : v) {
    sum += x;
    mn = std::min(mn, x);
    mx = std::max(mx, x);
  }
  const double mean = sum / static_cast<double>(v.size());
  double ss = 0;
  for (double x : v) ss += (x - mean) * (x - mean);
  const double sd = std::sqrt(ss / static_cast<double>(v.size() - 1));
  EXPECT_EQ(s.count(), v.size());
  EXPECT_NEAR(s.mean_ns(), mean, mean * 1e-12);
  EXPECT_NEAR(s.stddev_ns(), sd, sd * 1e-9);
  EXPECT_EQ(s.min_ns(), mn);
  EXPECT_EQ(s.max_ns(), mx);
  EXPECT_EQ(s.min(), Duration(static_cast<std::int64_t>(mn)));
  EXPECT_FALSE(s.to_string().empty());
}

TEST(OnlineStats, MergeEqualsSinglePass) {
  const auto v = samples(5000, 2);
  OnlineStats all, a, b, empty;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Duration d(static_cast<std::int64_t>(v[i]));
    all.add(d);
    (i < 1234 ? a : b).add(d);
  }
  OnlineStats m = a;
  m.merge(b);
  m.merge(empty);
  EXPECT_EQ(m.count(), all.count());
  EXPECT_NEAR(m.mean_ns(), all.mean_ns(), all.mean_ns() * 1e-12);
  EXPECT_NEAR(m.stddev_ns(), all.stddev_ns(), all.stddev_ns() * 1e-9);
  EXPECT_EQ(m.min_ns(), all.min_ns());
  EXPECT_EQ(m.max_ns(), all.max_ns());
  OnlineStats e;
  e.merge(a);
  EXPECT_EQ(e.count(), a.count());
  EXPECT_EQ(e.mean_ns(), a.mean_ns());
}

TEST(OnlineStats, EmptyAndSingle) {
  OnlineStats s;
  EXPECT_EQ(s.count(), 0u);
  EXPECT_EQ(s.mean_ns(), 0.0);
  EXPECT_EQ(s.stddev_ns(), 0.0);
  EXPECT_EQ(s.min(), Duration::zero());
  s.add(5ms);
  EXPECT_EQ(s.stddev_ns(), 0.0);
  EXPECT_EQ(s.min(), 5ms);
  EXPECT_EQ(s.max(), 5ms);
}

TEST(Histogram, BucketsUnderOverflow) {
  Histogram h(1ms, 1ms, 10);  // [1,2) .. [10,11) ms
  h.add(500us);               // under
  h.add(1ms);                 // bucket 0 (lower edge inclusive)
  h.add(1999us);              // bucket 0
  h.add(2ms);                 // bucket 1
  h.add(10500us);             // bucket 9
  h.add(11ms);                // over (upper edge exclusive)
  h.add(1s);                  // over
  EXPECT_EQ(h.count(), 7u);
  EXPECT_EQ(h.underflow(), 1u);
  EXPECT_EQ(h.overflow(), 2u);
  EXPECT_EQ(h.bucket(0), 2u);
  EXPECT_EQ(h.bucket(1), 1u);
  EXPECT_EQ(h.bucket(9), 1u);
  EXPECT_EQ(h.bucket_lo(3), 4ms);
  const auto text = h.to_string();
  EXPECT_NE(text.find("< 1.000ms"), std::string::npos) << text;
  EXPECT_NE(text.find(">= 11.000ms"), std::string::npos) << text;
}

TEST(Histogram, Percentiles) {
  Histogram h(0ms, 1ms, 100);
  for (int i = 0; i < 100; ++i) h.add(std::chrono::microseconds(i * 1000 + 500));  // one per bucket
  EXPECT_EQ(h.percentile(0.5), 50ms);    // upper edge of the bucket holding the 50th sample
  EXPECT_EQ(h.percentile(0.99), 99ms);
  EXPECT_EQ(h.percentile(1.0), 100ms);
  EXPECT_EQ(h.percentile(0.0), 1ms);     // the smallest sample's bucket, not an empty one
  Histogram sparse(0ms, 1ms, 10);
  sparse.add(7500us);
  EXPECT_EQ(sparse.percentile(0.0), 8ms);
  EXPECT_EQ(sparse.percentile(0.5), 8ms);
  Histogram over(0ms, 1ms, 2);
  over.add(5ms);
  EXPECT_EQ(over.percentile(0.5), 2ms);  // top edge when the quantile is in the overflow
  Histogram empty(0ms, 1ms, 2);
  EXPECT_EQ(empty.percentile(0.5), Duration::zero());
}

TEST(Histogram, MergeSameGeometryOnly) {
  Histogram a(0ms, 1ms, 10), b(0ms, 1ms, 10), other(0ms, 2ms, 10);
  a.add(1500us);
  b.add(1500us);
  b.add(20ms);
  ASSERT_TRUE(a.merge(b));
  EXPECT_EQ(a.count(), 3u);
  EXPECT_EQ(a.bucket(1), 2u);
  EXPECT_EQ(a.overflow(), 1u);
  EXPECT_FALSE(a.merge(other));
  EXPECT_EQ(a.count(), 3u);
  a.reset();
  EXPECT_EQ(a.count(), 0u);
  EXPECT_EQ(a.bucket(1), 0u);
}
