// reflex-plan's search on a small table whose best offsets are worked out by hand, the overlay it
// writes read back through the config reader, deadline-monotonic priorities.
#include "linux_side/sched/plan.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

using namespace reflex;
using namespace reflex::sched;
using std::chrono::milliseconds;

namespace {

// One 20 fps camera on one CPU: Avoid (hard, every frame, 10 ms), A and B (100 ms, 30 and 35 ms).
// Both at offset 0: B waits for two Avoids and A: 35+10+30 = 75 -> 35+20+30 = 85 ms of 100.
// One of them a frame later (50 ms): each shares its frame with one Avoid only: A 10+30 = 40,
// B 10+35 = 45 (either way round). Peak cost per frame: 75 -> 45 ms.
const char* kTable = R"(instance: plan-test
cameras:
  front: {fps: 20}
processes:
  - {name: Avoid, camera: front, tracker: obstacles_front, period_ms: 50, priority: 45, class: hard, wcet_ms: 10}
  - {name: A, camera: front, tracker: ball_front, period_ms: 100, priority: 30, wcet_ms: 30}
  - {name: B, camera: front, tracker: blue_goal, period_ms: 100, priority: 25, wcet_ms: 35}
)";

Costs declared(const pipeline::RobotConfig& cfg) {
  Costs c;
  for (const auto& p : cfg.processes) c.process.push_back(p.wcet);
  c.capture.assign(cfg.cameras.size(), Duration::zero());
  return c;
}

Duration bound(const Analysis& a, const std::string& name) {
  for (const auto& t : a.tasks)
    if (t.name == name) return t.response;
  return Duration::zero();
}

}  // namespace

TEST(Plan, FindsTheOffsetThatHalvesTheWorstResponse) {
  auto cfg = pipeline::parse_config(kTable, "robot.yaml");
  ASSERT_TRUE(cfg.has_value()) << cfg.error().message;
  const auto p = plan(*cfg, declared(*cfg), 1, Objective::response);
  EXPECT_TRUE(p.exhaustive);
  EXPECT_EQ(p.evaluated, 4u);
  EXPECT_EQ(bound(p.before_analysis, "B"), milliseconds(85));
  EXPECT_EQ(p.after.processes[1].offset + p.after.processes[2].offset, milliseconds(50));  // one of them moved a frame
  EXPECT_EQ(bound(p.after_analysis, "B"), milliseconds(45));
  EXPECT_EQ(bound(p.after_analysis, "A"), milliseconds(40));
  EXPECT_DOUBLE_EQ(p.before_score.peak_load_ms, 75);
  EXPECT_DOUBLE_EQ(p.after_score.peak_load_ms, 45);
  EXPECT_NE(describe(p).find("0->50"), std::string::npos) << describe(p);
  const auto q = plan(*cfg, declared(*cfg), 1, Objective::load);
  EXPECT_DOUBLE_EQ(q.after_score.peak_load_ms, 45);
}

TEST(Plan, OverlayReadsBackThroughTheConfigReader) {
  const auto dir = std::filesystem::path(::testing::TempDir()) / ("plan-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir / "sub");
  std::ofstream(dir / "robot.yaml") << kTable;
  auto cfg = pipeline::load_config((dir / "robot.yaml").string());
  ASSERT_TRUE(cfg.has_value()) << cfg.error().message;
  const auto p = plan(*cfg, declared(*cfg), 1, Objective::response);
  std::ofstream(dir / "sub" / "planned.yaml") << overlay_yaml(p.after, "../robot.yaml");
  auto back = pipeline::load_config((dir / "sub" / "planned.yaml").string());
  ASSERT_TRUE(back.has_value()) << back.error().message;
  ASSERT_EQ(back->processes.size(), 3u);
  EXPECT_EQ(back->processes[1].offset + back->processes[2].offset, milliseconds(50));
  EXPECT_EQ(back->processes[2].wcet, milliseconds(35));
  EXPECT_EQ(back->processes[0].klass, pipeline::TaskClass::hard);
  EXPECT_EQ(back->instance, "plan-test");  // the rest comes from the base
  std::filesystem::remove_all(dir);
}

TEST(Plan, DeadlineMonotonicPriorities) {
  auto cfg = pipeline::parse_config(kTable, "robot.yaml");
  ASSERT_TRUE(cfg.has_value());
  cfg->processes[1].period = milliseconds(200);  // A now has the longer period but the higher priority
  deadline_monotonic(*cfg);
  EXPECT_EQ(cfg->processes[0].priority, 45);  // the hard task keeps its own
  EXPECT_EQ(cfg->processes[2].priority, 30);
  EXPECT_EQ(cfg->processes[1].priority, 25);
}
