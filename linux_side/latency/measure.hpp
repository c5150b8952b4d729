// The measurement: cyclictest's loop, built on reflex's RT layer (rt::apply for SCHED_FIFO,
// affinity and pre-faulting; rt::PeriodicTimer for absolute-deadline releases; rt/hygiene for
// mlockall and cpu_dma_latency). Per wake-up it records the latency the task body sees
// (body start - release) and the layer's own overhead (body start - return from the kernel).
// Nothing in the measuring loop allocates; sizes are fixed before the threads start.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <vector>

#include "linux_side/latency/cyclictest_format.hpp"
#include "linux_side/latency/options.hpp"
#include "rt/hygiene/hygiene.hpp"
#include "shared/stats.hpp"

namespace reflex::latency {

inline constexpr std::size_t kFineBuckets = 50'000;  // 1-us buckets for percentiles (50 ms)

struct ThreadResult {
  ThreadSummary summary;                 // cyclictest's numbers (integer us)
  int cpu = -1;                          // pinned CPU, -1 if not pinned
  double avg_exact_us = 0;               // sum of integer-us samples / cycles (cyclictest's JSON "avg")
  std::vector<std::uint64_t> fine;       // kFineBuckets 1-us buckets (percentiles)
  std::uint64_t fine_overflow = 0;
  std::vector<std::uint64_t> overflow_cycles;  // first -h cycle numbers with latency >= -h
  std::uint64_t overflow_count = 0;
  std::uint64_t overruns = 0;            // releases dropped because a wake-up came a period or more late
  OnlineStats overhead;                  // body start - kernel wake-up (ns)
  std::vector<std::uint64_t> overhead_hist;  // 10-ns buckets, 0..10 us, for its p99
  bool best_effort = false;              // this thread did not get what was asked
  std::vector<std::string> warnings;
  /// Percentiles in integer us; a quantile beyond the 50 ms of fine buckets reports the maximum.
  long percentile(double q) const {
    const long p = percentile_us(fine, fine_overflow, q);
    return p < 0 ? summary.max_us : p;
  }
  long p50_us() const { return percentile(0.50); }
  long p99_us() const { return percentile(0.99); }
  long p999_us() const { return percentile(0.999); }
  double overhead_p99_ns() const;
};

struct RunResult {
  std::vector<ThreadResult> threads;
  rt::HygieneReport rt;
  bool best_effort = false;              // any degraded item, process or thread
  std::string start_time, end_time;      // RFC 2822, like cyclictest's JSON
  HistogramDump histogram() const;       // the -h view of the fine histograms (Options::histogram_us)
  int histogram_us = 0;
};

/// Called about every 100 ms from the main thread with the live summaries (for the display).
using ProgressFn = std::function<void(const std::vector<ThreadSummary>&)>;

/// [non-rt] Run the measurement. `stop` may be set (e.g. by SIGINT) to end early. With
/// opts.strict any missing privilege is an error naming the fix; otherwise it runs best-effort.
Result<RunResult> run(const Options& opts, const std::atomic<bool>& stop, const ProgressFn& progress = {});

}  // namespace reflex::latency
