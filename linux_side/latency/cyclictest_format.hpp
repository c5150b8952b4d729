// cyclictest 2.4's text output, both ways: the per-thread summary line ("T: 0 ( 1234) P:80 I:1000
// C:   1000 Min:      5 Act:    7 Avg:    8 Max:      30") and the -h histogram block, formatted
// byte for byte as rt-tests 2.4 prints them, and one parser that reads both cyclictest's and
// reflex-latency's output (the tests check the two with the same parser).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "shared/error.hpp"

namespace reflex::latency {

struct ThreadSummary {
  int index = 0;
  int tid = 0;
  int priority = 0;
  long interval_us = 0;
  unsigned long cycles = 0;
  long min_us = 0, act_us = 0, avg_us = 0, max_us = 0;
};

struct HistogramDump {
  std::size_t buckets = 0;                            // -h N
  std::vector<std::vector<std::uint64_t>> counts;     // [thread][bucket]
  std::vector<std::uint64_t> total;                   // samples inside the histogram, per thread
  std::vector<long> min_us, avg_us, max_us;
  std::vector<std::uint64_t> overflows;               // samples >= N us
  std::vector<std::vector<std::uint64_t>> overflow_cycles;  // first cycle numbers of overflows (<= N listed)
  std::vector<std::uint64_t> overflow_others;         // overflows not listed
  std::size_t threads() const noexcept { return counts.size(); }
};

struct CyclictestOutput {
  bool dma_latency_line = false;                      // "# /dev/cpu_dma_latency set to 0us"
  std::vector<ThreadSummary> threads;                 // last "T:" line of each thread
  std::optional<HistogramDump> histogram;
  std::vector<std::string> other_comments;            // "# ..." lines neither of the above understands
};

/// [non-rt] One summary line, without the newline.
std::string format_summary_line(const ThreadSummary& t);
/// [non-rt] The whole -h block ("# Histogram" ... trailing blank line).
std::string format_histogram(const HistogramDump& h);
/// [non-rt] Parse cyclictest (or reflex-latency) output. Fails on a malformed line of a known kind.
Result<CyclictestOutput> parse_cyclictest_output(std::string_view text);

/// [non-rt] The q-quantile (0..1) of 1-us buckets with `overflow` samples beyond the last bucket:
/// the smallest bucket b with cumulative count >= q * total; -1 when it falls in the overflow.
long percentile_us(const std::vector<std::uint64_t>& buckets, std::uint64_t overflow, double q);

}  // namespace reflex::latency
