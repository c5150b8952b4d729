// reflex-report's statistics against a trace written by hand, with the expected numbers worked
// out by hand in the comments; the trace file round trip; the Perfetto export; the comparison.
#include "linux_side/report/analysis.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

using namespace reflex::report;

namespace {

// Times in ns. Avoid (hard, 50 ms, prio 45) starts at 0, 50, 101, 149 ms, released 1 ms before
// each start, ends 2, 3, 60, 4 ms after it. Ball (soft, 200 ms, prio 25) starts at 10, 230 ms.
const char* kTrace = R"(# reflex-trace 1
architecture modular
note hand-made
camera front 50000000
process Ball 0 ball_front 200000000 0 25 soft
process Avoid 0 obstacles_front 50000000 0 45 hard
# a process release start end capture frame_seq frames_skipped skipped_activations pixels flags found
a 1 -1000000 0 2000000 -1500000 0 0 0 100 0 1
a 1 49000000 50000000 53000000 48500000 1 0 0 100 0 1
a 1 100000000 101000000 161000000 99500000 2 0 0 100 0 1
a 1 148000000 149000000 153000000 147500000 3 0 0 100 0 0
a 0 0 10000000 20000000 0 0 0 0 5000 0 1
a 0 200000000 230000000 250000000 200000000 6 2 1 5000 8 1
)";

Trace hand_made() {
  auto t = parse_trace(kTrace, "hand.trace");
  EXPECT_TRUE(t.has_value()) << (t ? "" : t.error().message);
  return *t;
}

}  // namespace

TEST(Report, StatisticsMatchHandComputation) {
  const auto rep = analyse(hand_made());
  ASSERT_EQ(rep.processes.size(), 2u);
  // Sorted by decreasing priority, as the paper's Table 3.
  EXPECT_EQ(rep.processes[0].name, "Avoid");
  EXPECT_EQ(rep.processes[1].name, "Ball");
  const auto& a = rep.processes[0];
  EXPECT_EQ(a.activations, 4u);
  // Responses 3, 4, 61, 5 ms: max 61, min 3, mean 18.25, sd sqrt(2438.75 / 3) = 28.5117.
  EXPECT_NEAR(a.response.max_ms, 61.0, 1e-9);
  EXPECT_NEAR(a.response.min_ms, 3.0, 1e-9);
  EXPECT_NEAR(a.response.mean_ms, 18.25, 1e-9);
  EXPECT_NEAR(a.response.sd_ms, std::sqrt(2438.75 / 3.0), 1e-6);
  // Intervals 50, 51, 48 ms: max 51, min 48, mean 49.667, sd sqrt(4.6667 / 2) = 1.5275.
  EXPECT_EQ(a.interval.n, 3u);
  EXPECT_NEAR(a.interval.max_ms, 51.0, 1e-9);
  EXPECT_NEAR(a.interval.min_ms, 48.0, 1e-9);
  EXPECT_NEAR(a.interval.mean_ms, 149.0 / 3.0, 1e-9);
  EXPECT_NEAR(a.interval.sd_ms, std::sqrt((1.0 / 9 + 16.0 / 9 + 25.0 / 9) / 2.0), 1e-6);
  EXPECT_EQ(a.deadline_misses, 1u);  // the 61 ms response > 50 ms period
  EXPECT_EQ(a.skipped_frames, 0u);
  EXPECT_EQ(a.found, 3u);
  EXPECT_NEAR(a.execution.mean_ms, (2 + 3 + 60 + 4) / 4.0, 1e-9);
  EXPECT_NEAR(a.latency.mean_ms, 1.0, 1e-9);
  const auto& b = rep.processes[1];
  EXPECT_EQ(b.activations, 2u);
  EXPECT_NEAR(b.interval.max_ms, 220.0, 1e-9);
  EXPECT_NEAR(b.interval.sd_ms, 0.0, 1e-9);  // a single interval
  EXPECT_NEAR(b.response.max_ms, 50.0, 1e-9);
  EXPECT_EQ(b.deadline_misses, 0u);
  EXPECT_EQ(b.skipped_frames, 2u);
  EXPECT_EQ(b.skipped_activations, 1u);
  EXPECT_NEAR(rep.span_s, 0.250, 1e-9);
}

TEST(Report, TablesAndJsonCarryTheNumbers) {
  const auto rep = analyse(hand_made());
  const auto t1 = format_table1(rep);
  const auto t3 = format_table3(rep);
  EXPECT_NE(t1.find("Avoid"), std::string::npos);
  EXPECT_NE(t1.find("61.0"), std::string::npos);
  EXPECT_NE(t3.find("51.0"), std::string::npos);
  const auto j = to_json(rep);
  EXPECT_EQ(j["processes"][0]["name"], "Avoid");
  EXPECT_EQ(j["processes"][0]["deadline_misses"], 1);
  EXPECT_NEAR(j["processes"][0]["interval"]["max_ms"].get<double>(), 51.0, 1e-9);
}

TEST(Report, TraceFileRoundTrip) {
  const auto t = hand_made();
  const auto path = ::testing::TempDir() + "/rt.trace";
  ASSERT_TRUE(write_trace(t, path).has_value());
  auto back = read_trace(path);
  ASSERT_TRUE(back.has_value()) << back.error().message;
  ASSERT_EQ(back->records.size(), t.records.size());
  EXPECT_EQ(back->note, "hand-made");
  for (std::size_t i = 0; i < t.records.size(); ++i) {
    EXPECT_EQ(back->records[i].start, t.records[i].start);
    EXPECT_EQ(back->records[i].end, t.records[i].end);
    EXPECT_EQ(back->records[i].frame_seq, t.records[i].frame_seq);
    EXPECT_EQ(back->records[i].flags, t.records[i].flags);
  }
}

TEST(Report, MalformedTracesNameTheLine) {
  auto r = parse_trace("# reflex-trace 1\ncamera f 50\nprocess A 3 x 50 0 1 soft\n", "bad.trace");
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("bad.trace:3: process A: undeclared camera 3"), std::string::npos) << r.error().message;
  r = parse_trace("hello\n", "bad.trace");
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("bad.trace:1: not a reflex trace"), std::string::npos);
  r = parse_trace("# reflex-trace 1\ncamera f 50\nprocess A 0 x 50 0 1 soft\na 0 1 2\n", "bad.trace");
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("bad.trace:4: activation line needs 11 fields"), std::string::npos);
}

TEST(Report, PerfettoExportHasOneEventPerActivation) {
  const auto t = hand_made();
  const auto j = perfetto_json(t);
  int complete = 0, names = 0;
  for (const auto& e : j["traceEvents"]) {
    if (e["ph"] == "X") {
      ++complete;
      EXPECT_GE(e["dur"].get<double>(), 0.0);
    }
    if (e["ph"] == "M" && e["name"] == "thread_name") ++names;
  }
  EXPECT_EQ(complete, 6);
  EXPECT_EQ(names, 2);
}

TEST(Report, ComparisonRatioAndPriorityOrder) {
  Report mono, mod;
  ProcessReport fv;
  fv.name = "Frontvision";
  fv.interval.sd_ms = 30.0;
  fv.skipped_frames = 40;
  mono.processes = {fv};
  ProcessReport h, s1, s2, s3;
  h.name = "Avoid";
  h.hard = true;
  h.priority = 45;
  h.interval.sd_ms = 2.0;
  s1.name = "Ball";
  s1.priority = 40;
  s1.interval.sd_ms = 5.0;
  s2.name = "Goal";
  s2.priority = 30;
  s2.interval.sd_ms = 20.0;
  s3.name = "Post";
  s3.priority = 15;
  s3.interval.sd_ms = 60.0;
  mod.processes = {h, s1, s2, s3};
  auto c = compare(mono, mod);
  EXPECT_NEAR(c.jitter_ratio, 15.0, 1e-9);
  EXPECT_EQ(c.mono_skipped_frames, 40u);
  EXPECT_TRUE(c.soft_jitter_ordered_by_priority);
  mod.processes[3].interval.sd_ms = 10.0;  // the lowest priority now jitters less than a higher one
  c = compare(mono, mod);
  EXPECT_FALSE(c.soft_jitter_ordered_by_priority);
  ASSERT_EQ(c.order_violations.size(), 1u);
}

TEST(Report, HistogramPngsAreWritten) {
  if (!std::filesystem::exists("/usr/bin/python3")) GTEST_SKIP() << "/usr/bin/python3 not installed";
  const auto dir = ::testing::TempDir() + "/report-plots";
  auto files = plot_intervals(analyse(hand_made()), dir, "t-");
  ASSERT_TRUE(files.has_value()) << files.error().message;
  EXPECT_EQ(files->size(), 3u);  // Avoid, Ball, and the grid
  for (const auto& f : *files) EXPECT_GT(std::filesystem::file_size(f), 1000u) << f;
}
