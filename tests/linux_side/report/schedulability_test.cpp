// reflex-report --schedulability on a trace written by hand: the execution-time percentiles, the
// WCET estimate, the bounds with and without offsets and the verdicts worked out by hand below;
// an overloaded table reported unschedulable with its worst interferer; the table's width.
#include "linux_side/report/schedulability.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>

using namespace reflex;
using namespace reflex::report;
using std::chrono::milliseconds;

namespace {

// One camera (50 ms). Avoid: hard, every frame, prio 45, executions 1..10 ms. Ball: soft, 100 ms,
// prio 35, offset 0, 20 ms each. Goal: soft, 100 ms, prio 25, offset 50 ms, 20 ms each. Every
// response is its execution + 1 ms (released 1 ms before it started).
Trace hand_made() {
  Trace t;
  t.cameras.push_back({"front", milliseconds(50)});
  t.processes.push_back({"Avoid", 0, "obstacles_front", milliseconds(50), {}, 45, true});
  t.processes.push_back({"Ball", 0, "ball_front", milliseconds(100), {}, 35, false});
  t.processes.push_back({"Goal", 0, "blue_goal", milliseconds(100), milliseconds(50), 25, false});
  auto add = [&](std::uint16_t proc, TimePoint start, Duration exec) {
    ActivationRecord r;
    r.process = proc;
    r.release = start - milliseconds(1);
    r.start = start;
    r.end = start + exec;
    t.records.push_back(r);
  };
  const TimePoint t0 = TimePoint{} + std::chrono::seconds(1);
  for (int k = 0; k < 10; ++k) add(0, t0 + k * milliseconds(50), milliseconds(1 + k));
  for (int k = 0; k < 5; ++k) add(1, t0 + k * milliseconds(100) + milliseconds(12), milliseconds(20));
  for (int k = 0; k < 5; ++k) add(2, t0 + k * milliseconds(100) + milliseconds(62), milliseconds(20));
  return t;
}

const ProcessSchedulability& find(const Schedulability& s, const std::string& name) {
  for (const auto& p : s.processes)
    if (p.name == name) return p;
  throw std::runtime_error("no process " + name);
}

}  // namespace

// By hand, all on one CPU, margin 1.2: WCET Avoid 12, Ball 24, Goal 24 ms.
// Avoid: 12. Ball: 24 + 12 = 36. Goal released with everything: 24+12+24 = 60 -> 24+24+24 = 72;
// at its offset (the second frame of each 100 ms) only that frame's Avoid is ahead: 24+12 = 36.
// Utilisation 12/50 + 24/100 + 24/100 = 0.72.
TEST(Schedulability, HandMadeTraceMatchesHandAnalysis) {
  const auto t = hand_made();
  const auto s = schedulability(t, config_from_trace(t), 1.2, 1, false);
  const auto& avoid = find(s, "Avoid");
  EXPECT_EQ(avoid.execution.n, 10u);
  EXPECT_DOUBLE_EQ(avoid.execution.p50_ms, 5);
  EXPECT_DOUBLE_EQ(avoid.execution.p99_ms, 10);
  EXPECT_DOUBLE_EQ(avoid.execution.max_ms, 10);
  EXPECT_NEAR(avoid.wcet_ms, 12, 1e-9);
  EXPECT_NEAR(avoid.bound_ms, 12, 1e-6);
  EXPECT_NEAR(find(s, "Ball").bound_ms, 36, 1e-6);
  EXPECT_NEAR(find(s, "Goal").bound_ms, 36, 1e-6);
  EXPECT_NEAR(find(s, "Goal").bound_without_offsets_ms, 72, 1e-6);
  EXPECT_EQ(find(s, "Goal").worst_interferer, "Avoid");
  EXPECT_DOUBLE_EQ(avoid.measured_max_ms, 11);
  EXPECT_EQ(avoid.measured_over_bound, 0u);
  EXPECT_TRUE(s.schedulable);
  ASSERT_EQ(s.cpus.size(), 1u);
  EXPECT_NEAR(s.cpus[0].utilisation, 0.72, 1e-6);
  // the capture processes have no cost here: said, not silently left out
  bool said = false;
  for (const auto& n : s.notes) said |= n.find("capture front: not modelled") != std::string::npos;
  EXPECT_TRUE(said);
  const auto j = to_json(s);
  EXPECT_EQ(j["processes"].size(), 3u);
  EXPECT_TRUE(j["schedulable"].get<bool>());
  EXPECT_DOUBLE_EQ(j["processes"][0]["execution"]["max_ms"].get<double>(), 10);
}

// Margin 3: WCET 30, 60, 60 ms: utilisation 1.8, nothing below Avoid has a bound.
TEST(Schedulability, OverloadedTableIsReportedUnschedulable) {
  const auto t = hand_made();
  const auto s = schedulability(t, config_from_trace(t), 3.0, 1, false);
  EXPECT_FALSE(s.schedulable);
  EXPECT_TRUE(find(s, "Avoid").meets);
  EXPECT_FALSE(find(s, "Ball").meets);
  EXPECT_LT(find(s, "Ball").bound_ms, 0);  // unbounded
  EXPECT_FALSE(find(s, "Goal").meets);
  const auto text = format_schedulability(s);
  EXPECT_NE(text.find("NOT SCHEDULABLE"), std::string::npos) << text;
  EXPECT_NE(text.find("unbounded"), std::string::npos) << text;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) EXPECT_LE(line.size(), 80u) << line;
}

// A declared wcet_ms stands in for a process the trace does not have; the capture's declared cost
// interferes (two CPUs, but one camera: its tasks share the CPU the executive gives it).
TEST(Schedulability, DeclaredCostsAndCaptureAreModelled) {
  auto t = hand_made();
  auto cfg = config_from_trace(t);
  cfg.cameras[0].capture_wcet = milliseconds(2);
  cfg.processes[2].wcet = milliseconds(5);
  t.records.erase(std::remove_if(t.records.begin(), t.records.end(), [](const auto& r) { return r.process == 2; }), t.records.end());
  const auto s = schedulability(t, cfg, 1.2, 2, false);
  EXPECT_TRUE(find(s, "Goal").declared);
  EXPECT_NEAR(find(s, "Avoid").bound_ms, 14, 1e-6);  // 12 + the capture's 2
  EXPECT_EQ(find(s, "Avoid").worst_interferer, "capture front");
  EXPECT_NEAR(find(s, "Goal").bound_ms, 5 + 12 + 2, 1e-6);  // at its offset: that frame's capture and Avoid
}

// The platform latency: Avoid, the hard task, starts 1 ms after each release: 1 ms of blocking
// for every task of its CPU. Avoid 1 + 12 = 13; Goal at its offset 1 + 24 + 12 = 37.
TEST(Schedulability, MeasuredPlatformLatencyIsAnalysedAsBlocking) {
  const auto t = hand_made();
  const auto s = schedulability(t, config_from_trace(t), 1.2, 1);
  EXPECT_NEAR(find(s, "Avoid").bound_ms, 13, 1e-6);
  EXPECT_NEAR(find(s, "Goal").bound_ms, 37, 1e-6);
  ASSERT_EQ(s.latency_ms.size(), 1u);
  EXPECT_DOUBLE_EQ(s.latency_ms[0].second, 1);
  EXPECT_EQ(to_json(s)["platform_latency"][0]["latency_ms"].get<double>(), 1);
}
