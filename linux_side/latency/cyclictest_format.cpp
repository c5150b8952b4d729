// cyclictest 2.4 output format (see cyclictest_format.hpp). Field widths follow rt-tests 2.4's
// print_stat() and print_hist(), checked against /usr/bin/cyclictest 2.40's output.
#include "linux_side/latency/cyclictest_format.hpp"

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <optional>
#include <sstream>

namespace reflex::latency {

std::string format_summary_line(const ThreadSummary& t) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "T:%2d (%5d) P:%2d I:%ld C:%7lu Min:%7ld Act:%5ld Avg:%5ld Max:%8ld", t.index, t.tid,
                t.priority, t.interval_us, t.cycles, t.min_us, t.act_us, t.avg_us, t.max_us);
  return buf;
}

std::string format_histogram(const HistogramDump& h) {
  std::string o = "# Histogram\n";
  char buf[64];
  const std::size_t n = h.threads();
  for (std::size_t b = 0; b < h.buckets; ++b) {
    std::snprintf(buf, sizeof buf, "%06zu ", b);
    o += buf;
    for (std::size_t t = 0; t < n; ++t) {
      std::snprintf(buf, sizeof buf, "%s%06" PRIu64, t ? "\t" : "", h.counts[t][b]);
      o += buf;
    }
    o += "\n";
  }
  auto row = [&](const char* title, auto get, const char* fmt) {
    o += title;
    for (std::size_t t = 0; t < n; ++t) {
      std::snprintf(buf, sizeof buf, fmt, get(t));
      o += buf;
    }
    o += "\n";
  };
  row("# Total:", [&](std::size_t t) { return static_cast<unsigned long long>(h.total[t]); }, " %09llu");
  row("# Min Latencies:", [&](std::size_t t) { return h.min_us[t]; }, " %05ld");
  row("# Avg Latencies:", [&](std::size_t t) { return h.avg_us[t]; }, " %05ld");
  row("# Max Latencies:", [&](std::size_t t) { return h.max_us[t]; }, " %05ld");
  row("# Histogram Overflows:", [&](std::size_t t) { return static_cast<unsigned long long>(h.overflows[t]); }, " %05llu");
  o += "# Histogram Overflow at cycle number:\n";
  for (std::size_t t = 0; t < n; ++t) {
    std::snprintf(buf, sizeof buf, "# Thread %zu:", t);
    o += buf;
    for (auto c : h.overflow_cycles[t]) {
      std::snprintf(buf, sizeof buf, " %05" PRIu64, c);
      o += buf;
    }
    if (h.overflow_others[t]) {
      std::snprintf(buf, sizeof buf, " # %05" PRIu64 " others", h.overflow_others[t]);
      o += buf;
    }
    o += "\n";
  }
  o += "\n";
  return o;
}

namespace {

std::string strip_escapes(std::string_view line) {
  // cyclictest's live display moves the cursor up with ESC [ n A before reprinting.
  std::string s;
  for (std::size_t i = 0; i < line.size(); ++i) {
    if (line[i] == '\033' && i + 1 < line.size() && line[i + 1] == '[') {
      i += 2;
      while (i < line.size() && !std::isalpha(static_cast<unsigned char>(line[i]))) ++i;
      continue;
    }
    if (line[i] != '\r') s += line[i];
  }
  return s;
}

template <class T>
bool read_row(const std::string& rest, std::vector<T>& out) {
  std::istringstream in(rest);
  long long v;
  while (in >> v) out.push_back(static_cast<T>(v));
  return in.eof();
}

bool starts(const std::string& s, const char* p) { return s.rfind(p, 0) == 0; }

}  // namespace

namespace {

// Each reader below: a line's problem ("malformed ..."), or nothing when the line was fine.
using LineError = std::optional<std::string>;

// "T:0 ( 123) P:80 I:1000 C: 5000 Min: ... Max: ...": the latest line of a thread wins.
LineError read_summary(const std::string& line, CyclictestOutput& out) {
  ThreadSummary t;
  const int n = std::sscanf(line.c_str(), "T:%d (%d) P:%d I:%ld C:%lu Min:%ld Act:%ld Avg:%ld Max:%ld", &t.index,
                            &t.tid, &t.priority, &t.interval_us, &t.cycles, &t.min_us, &t.act_us, &t.avg_us, &t.max_us);
  if (n != 9) return "malformed summary line";
  for (auto& old : out.threads)
    if (old.index == t.index) {
      old = t;
      return {};
    }
  out.threads.push_back(t);
  return {};
}

// A histogram row: bucket, then one count per thread.
LineError read_histogram_row(const std::string& line, HistogramDump& h) {
  std::vector<std::uint64_t> row;
  if (!read_row(line, row) || row.size() < 2) return "malformed histogram row";
  const std::size_t b = static_cast<std::size_t>(row[0]);
  if (b != h.buckets) return "histogram rows out of order";
  if (h.counts.empty()) h.counts.resize(row.size() - 1);
  if (h.counts.size() != row.size() - 1) return "histogram row with a different number of threads";
  for (std::size_t t = 0; t + 1 < row.size(); ++t) h.counts[t].push_back(row[t + 1]);
  ++h.buckets;
  return {};
}

// The histogram's footer rows (# Total:, # Min/Avg/Max Latencies:, # Histogram Overflows:).
// `matched` says whether the line was one of them.
LineError read_footer(const std::string& line, HistogramDump& h, bool& matched) {
  struct Row { const char* title; int kind; };
  static constexpr Row rows[] = {{"# Total:", 0}, {"# Min Latencies:", 1}, {"# Avg Latencies:", 2},
                                 {"# Max Latencies:", 3}, {"# Histogram Overflows:", 4}};
  matched = false;
  for (const auto& r : rows) {
    if (!starts(line, r.title)) continue;
    const std::string rest = line.substr(std::char_traits<char>::length(r.title));
    bool ok = false;
    switch (r.kind) {
      case 0: ok = read_row(rest, h.total); break;
      case 1: ok = read_row(rest, h.min_us); break;
      case 2: ok = read_row(rest, h.avg_us); break;
      case 3: ok = read_row(rest, h.max_us); break;
      default: ok = read_row(rest, h.overflows); break;
    }
    if (!ok) return std::string("malformed \"") + r.title + "\" row";
    matched = true;
  }
  return {};
}

// "# Thread 0: 12 345 # 7 others": the cycles whose latency overflowed the histogram.
LineError read_overflow_row(const std::string& line, HistogramDump& h) {
  const auto colon = line.find(':');
  if (colon == std::string::npos) return "malformed overflow row";
  std::string rest = line.substr(colon + 1);
  std::uint64_t others = 0;
  if (const auto hash = rest.find('#'); hash != std::string::npos) {
    unsigned long long o = 0;
    if (std::sscanf(rest.c_str() + hash, "# %llu others", &o) != 1) return "malformed overflow count";
    others = o;
    rest = rest.substr(0, hash);
  }
  std::vector<std::uint64_t> cyc;
  if (!read_row(rest, cyc)) return "malformed overflow cycles";
  h.overflow_cycles.push_back(std::move(cyc));
  h.overflow_others.push_back(others);
  return {};
}

// One line of cyclictest's output, by what it starts with and where it stands (histogram block,
// overflow list); anything else (policy: ... loadavg line, tool chatter) is ignored, as scripts do.
LineError read_line(const std::string& line, CyclictestOutput& out, HistogramDump& h, bool& in_hist, bool& in_overflow_cycles) {
  if (starts(line, "T:")) return read_summary(line, out);
  if (starts(line, "# /dev/cpu_dma_latency set to")) {
    out.dma_latency_line = true;
    return {};
  }
  if (line == "# Histogram") {
    in_hist = true;
    return {};
  }
  if (in_hist && std::isdigit(static_cast<unsigned char>(line[0]))) return read_histogram_row(line, h);
  if (in_hist) {
    bool footer = false;
    if (auto e = read_footer(line, h, footer); e || footer) return e;
  }
  if (in_hist && line == "# Histogram Overflow at cycle number:") {
    in_overflow_cycles = true;
    return {};
  }
  if (in_overflow_cycles && starts(line, "# Thread ")) return read_overflow_row(line, h);
  if (line[0] == '#') out.other_comments.push_back(line);
  return {};
}

// A complete histogram block has one column per thread in every row.
Result<void> check_histogram(HistogramDump& h) {
  if (h.counts.empty()) {
    // -h with no rows cannot happen in cyclictest; a block without rows is malformed
    if (h.total.empty()) return fail(Errc::parse, "histogram block without rows or totals");
    h.counts.resize(h.total.size());
  }
  const std::size_t nt = h.counts.size();
  if (h.total.size() != nt || h.min_us.size() != nt || h.avg_us.size() != nt || h.max_us.size() != nt ||
      h.overflows.size() != nt)
    return fail(Errc::parse, "histogram footer rows do not have one column per thread (" + std::to_string(nt) + ")");
  h.overflow_cycles.resize(nt);
  h.overflow_others.resize(nt);
  return {};
}

}  // namespace

Result<CyclictestOutput> parse_cyclictest_output(std::string_view text) {
  CyclictestOutput out;
  HistogramDump h;
  bool in_hist = false, in_overflow_cycles = false;
  std::size_t lineno = 0;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    const std::string line = strip_escapes(text.substr(start, end - start));
    start = end + 1;
    ++lineno;
    if (line.empty()) continue;
    if (auto e = read_line(line, out, h, in_hist, in_overflow_cycles))
      return fail(Errc::parse, "line " + std::to_string(lineno) + ": " + *e + ": \"" + line + "\"");
  }
  if (in_hist) {
    if (auto c = check_histogram(h); !c) return Unexpected<Error>{c.error()};
    out.histogram = std::move(h);
  }
  return out;
}

long percentile_us(const std::vector<std::uint64_t>& buckets, std::uint64_t overflow, double q) {
  std::uint64_t total = overflow;
  for (auto c : buckets) total += c;
  if (total == 0) return 0;
  const auto need = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(total)));
  std::uint64_t cum = 0;
  for (std::size_t b = 0; b < buckets.size(); ++b) {
    cum += buckets[b];
    if (cum >= need && cum > 0) return static_cast<long>(b);
  }
  return -1;
}

}  // namespace reflex::latency
