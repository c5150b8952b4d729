// Robot config loading and validation: the shipped configs load; a dozen malformed ones fail
// with a message naming file, line and key.
#include "linux_side/pipeline/config.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

using namespace reflex::pipeline;

namespace {

// A small valid config; each malformed case changes one line.
const char* kBase = R"(instance: t
cameras:
  front: {fps: 20}
  omni: {fps: 20}
processes:
  - {name: Avoid_Fr, camera: front, tracker: obstacles_front, period_ms: 50, priority: 45, class: hard}
  - {name: Ball_Om, camera: omni, tracker: ball_omni, period_ms: 50, priority: 40}
  - {name: BGoal, camera: front, tracker: blue_goal, period_ms: 200, priority: 25, offset_ms: 50}
)";

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) s.replace(pos, from.size(), to);
  return s;
}

std::string error_of(const std::string& text) {
  auto r = parse_config(text, "robot.yaml");
  if (r) return "";
  return r.error().message;
}

}  // namespace

TEST(Config, ShippedRobotConfigLoads) {
  auto cfg = load_config(std::string(REFLEX_SOURCE_DIR) + "/config/robot.yaml");
  ASSERT_TRUE(cfg.has_value()) << cfg.error().message;
  EXPECT_EQ(cfg->processes.size(), 10u);
  EXPECT_EQ(cfg->cameras.size(), 2u);
  const auto& bgoal = cfg->processes[static_cast<std::size_t>(cfg->process_index("BGoal"))];
  EXPECT_EQ(bgoal.period, std::chrono::milliseconds(200));
  EXPECT_EQ(bgoal.offset, std::chrono::milliseconds(50));
  EXPECT_EQ(bgoal.priority, 25);
  EXPECT_EQ(cfg->processes[0].klass, TaskClass::hard);
  EXPECT_EQ(cfg->cameras[0].period(), std::chrono::milliseconds(50));
  EXPECT_FALSE(cfg->emulate.enabled);
}

TEST(Config, PaperExperimentOverlayLoads) {
  auto cfg = load_config(std::string(REFLEX_SOURCE_DIR) + "/config/experiments/paper.yaml");
  ASSERT_TRUE(cfg.has_value()) << cfg.error().message;
  EXPECT_TRUE(cfg->emulate.enabled);
  EXPECT_GT(cfg->emulate.ns_per_pixel, 0);
  EXPECT_GT(cfg->experiment.frames, 0u);
  EXPECT_EQ(cfg->processes.size(), 10u);  // the table comes from the base
}

TEST(Config, BaseIsValid) { EXPECT_EQ(error_of(kBase), ""); }

struct Bad {
  const char* what;
  std::string text;
  const char* expect;  // substring of the message, which always starts with file:line
};

TEST(Config, MalformedConfigsNameFileLineAndKey) {
  const std::string b = kBase;
  const std::vector<Bad> cases = {
      {"period not a multiple", replace(b, "period_ms: 200", "period_ms: 70"),
       "robot.yaml:8: processes.BGoal.period_ms: 70 is not a multiple of the camera period (50 ms, camera 'front')"},
      {"offset >= period", replace(b, "offset_ms: 50", "offset_ms: 200"),
       "robot.yaml:8: processes.BGoal.offset_ms: 200 must be smaller than the period (200)"},
      {"offset not whole frames", replace(b, "offset_ms: 50", "offset_ms: 30"),
       "robot.yaml:8: processes.BGoal.offset_ms: 30 is not a multiple of the camera period (50 ms)"},
      {"priority out of range", replace(b, "priority: 40", "priority: 120"),
       "robot.yaml:7: processes.Ball_Om.priority: 120 is out of range 1..98"},
      {"duplicate name", replace(b, "name: BGoal", "name: Ball_Om"),
       "robot.yaml:8: processes.Ball_Om.name: duplicate process name 'Ball_Om'"},
      {"unknown camera", replace(b, "camera: omni", "camera: rear"),
       "robot.yaml:7: processes.Ball_Om.camera: unknown camera 'rear' (cameras: front, omni)"},
      {"unknown tracker", replace(b, "tracker: blue_goal", "tracker: red_goal"),
       "robot.yaml:8: processes.BGoal.tracker: unknown tracker 'red_goal'"},
      {"soft above hard", replace(b, "priority: 40", "priority: 50"),
       "robot.yaml:7: processes.Ball_Om.priority: 50 must be below every hard task's priority (Avoid_Fr: 45)"},
      {"missing key", replace(b, ", period_ms: 50, priority: 40", ", priority: 40"),
       "robot.yaml:7: processes.Ball_Om.period_ms: missing"},
      {"not a number", replace(b, "period_ms: 200", "period_ms: fast"),
       "robot.yaml:8: processes.BGoal.period_ms: 'fast' is not a number"},
      {"unknown key", replace(b, "instance: t", "instance: t\npolicyy: {}"), "robot.yaml:2: policyy: unknown key"},
      {"bad enum", b + "policy: {overload: drop}\n",
       "robot.yaml:9: policy.overload: 'drop' is not one of: skip, coalesce"},
      {"bad fps", replace(b, "front: {fps: 20}", "front: {fps: -3}"), "robot.yaml:3: cameras.front.fps: must be in (0, 120]"},
      {"hard task not every frame", replace(b, "period_ms: 50, priority: 45", "period_ms: 100, priority: 45"),
       "robot.yaml:6: processes.Avoid_Fr.period_ms: a hard task runs on every frame: period must be 50"},
      {"unbounded hard task", replace(b, "tracker: obstacles_front", "tracker: ball_front"),
       "robot.yaml:6: processes.Avoid_Fr.tracker: 'ball_front' has unbounded run time and cannot be a hard task"},
      {"yaml syntax", replace(b, "- {name: BGoal", "- {name: [BGoal"), "robot.yaml:"},
      {"camera unused", replace(b, "camera: omni", "camera: front"), "robot.yaml:4: cameras.omni: no process uses this camera"},
      {"source without path", replace(b, "omni: {fps: 20}", "omni: {fps: 20, source: video}"),
       "robot.yaml:4: cameras.omni.path: source 'video' needs a path"},
  };
  EXPECT_GE(cases.size(), 12u);
  for (const auto& c : cases) {
    const auto msg = error_of(c.text);
    EXPECT_NE(msg.find(c.expect), std::string::npos) << c.what << "\n  got:      " << msg << "\n  expected: " << c.expect;
    EXPECT_EQ(msg.rfind("robot.yaml:", 0), 0u) << c.what << ": " << msg;
  }
}

TEST(Config, MissingFileNamesTheFix) {
  auto r = load_config("/nonexistent/robot.yaml");
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("/nonexistent/robot.yaml: cannot open"), std::string::npos);
}

TEST(Config, OverlayErrorsNameTheOverlayFile) {
  const std::string dir = ::testing::TempDir();
  {
    std::ofstream(dir + "/base.yaml") << kBase;
    std::ofstream(dir + "/over.yaml") << "base: base.yaml\npolicy:\n  overload: coalesce\nprocesses:\n"
                                         "  - {name: Avoid_Fr, camera: front, tracker: obstacles_front, period_ms: 50, priority: 45}\n"
                                         "  - {name: Ball_Om, camera: omni, tracker: ball_omni, period_ms: 75, priority: 40}\n";
  }
  auto r = load_config(dir + "/over.yaml");
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("over.yaml:6: processes.Ball_Om.period_ms: 75 is not a multiple"), std::string::npos)
      << r.error().message;
  {
    std::ofstream(dir + "/over2.yaml") << "base: base.yaml\npolicy:\n  overload: coalesce\n";
  }
  auto ok = load_config(dir + "/over2.yaml");
  ASSERT_TRUE(ok.has_value()) << ok.error().message;
  EXPECT_EQ(ok->policy.overload, OverloadPolicy::coalesce);
  EXPECT_EQ(ok->processes.size(), 3u);
}

TEST(Config, BaseCyclesDepthDuplicatesAndSizeAreErrors) {
  const std::string dir = ::testing::TempDir() + "/cfg-cycle-" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/self.yaml") << "base: self.yaml\n";
  auto r = load_config(dir + "/self.yaml");
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("self.yaml:1: base: "), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("the bases form a cycle"), std::string::npos) << r.error().message;
  std::ofstream(dir + "/a.yaml") << "base: b.yaml\n";
  std::ofstream(dir + "/b.yaml") << "agent: robot2\nbase: a.yaml\n";
  r = load_config(dir + "/a.yaml");
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("the bases form a cycle"), std::string::npos) << r.error().message;
  for (int i = 0; i < 12; ++i) std::ofstream(dir + "/d" + std::to_string(i) + ".yaml") << "base: d" << i + 1 << ".yaml\n";
  std::ofstream(dir + "/d12.yaml") << kBase;
  r = load_config(dir + "/d0.yaml");
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("nested bases"), std::string::npos) << r.error().message;

  EXPECT_EQ(error_of(std::string(kBase) + "agent: a\nagent: b\n"), "robot.yaml:10: agent: duplicate key (first at line 9)");
  {
    std::ofstream big(dir + "/big.yaml");
    big << kBase;
    for (int i = 0; i < 40000; ++i) big << "# padding padding padding padding padding padding\n";
  }
  r = load_config(dir + "/big.yaml");
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("a config file is at most"), std::string::npos) << r.error().message;
  std::filesystem::remove_all(dir);
}
