// The dispatcher (the paper's process manager) on the default process table: which processes
// each of the first 16 frames activates, against a table written by hand from Table 2.
#include "linux_side/pipeline/dispatcher.hpp"

#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>
#include <vector>

using namespace reflex::pipeline;

namespace {

RobotConfig default_config() {
  auto cfg = load_config(std::string(REFLEX_SOURCE_DIR) + "/config/robot.yaml");
  EXPECT_TRUE(cfg.has_value()) << (cfg ? "" : cfg.error().message);
  return *cfg;
}

std::set<std::string> names(const RobotConfig& cfg, ActivationSet s) {
  std::set<std::string> out;
  for (std::size_t i = 0; i < cfg.processes.size(); ++i)
    if (s & (1u << i)) out.insert(cfg.processes[i].name);
  return out;
}

}  // namespace

TEST(Dispatcher, DefaultTableFirstSixteenFrames) {
  const auto cfg = default_config();
  const auto table = make_dispatch_table(cfg);
  // Written by hand from the periods/offsets (camera period 50 ms): KGoal every 2nd frame from 0,
  // BGoal/YGoal every 4th from 1/3, Line every 8th from 0, BPost/YPost every 16th from 2/4.
  const std::vector<std::set<std::string>> extra = {
      {"KGoal", "Line"},   // 0
      {"BGoal"},           // 1
      {"KGoal", "BPost"},  // 2
      {"YGoal"},           // 3
      {"KGoal", "YPost"},  // 4
      {"BGoal"},           // 5
      {"KGoal"},           // 6
      {"YGoal"},           // 7
      {"KGoal", "Line"},   // 8
      {"BGoal"},           // 9
      {"KGoal"},           // 10
      {"YGoal"},           // 11
      {"KGoal"},           // 12
      {"BGoal"},           // 13
      {"KGoal"},           // 14
      {"YGoal"},           // 15
  };
  const std::set<std::string> every = {"Avoid_Fr", "Avoid_Om", "Ball_Om", "Ball_Fr"};
  const unsigned front = static_cast<unsigned>(cfg.camera_index("front"));
  const unsigned omni = static_cast<unsigned>(cfg.camera_index("omni"));
  for (std::uint64_t f = 0; f < 16; ++f) {
    auto expected = every;
    expected.insert(extra[f].begin(), extra[f].end());
    auto got = names(cfg, dispatch(table, front, f));
    const auto om = names(cfg, dispatch(table, omni, f));
    got.insert(om.begin(), om.end());
    EXPECT_EQ(got, expected) << "frame " << f;
    // The paper: besides obstacle and ball processes, at most two others per frame.
    EXPECT_LE(got.size(), every.size() + 2) << "frame " << f;
  }
  // The pattern repeats with the hyperperiod (16 frames = 800 ms).
  for (std::uint64_t f = 0; f < 64; ++f) {
    EXPECT_EQ(dispatch(table, front, f), dispatch(table, front, f + 16));
    EXPECT_EQ(dispatch(table, omni, f), dispatch(table, omni, f + 16));
  }
}

TEST(Dispatcher, CamerasOnlyActivateTheirOwnProcesses) {
  const auto cfg = default_config();
  const auto table = make_dispatch_table(cfg);
  for (std::uint64_t f = 0; f < 32; ++f) {
    for (const auto& n : names(cfg, dispatch(table, 0, f)))
      EXPECT_EQ(cfg.processes[static_cast<std::size_t>(cfg.process_index(n))].camera, cfg.cameras[0].name);
  }
}

TEST(Dispatcher, HardAndSoftSplit) {
  const auto cfg = default_config();
  const auto table = make_dispatch_table(cfg);
  const unsigned front = static_cast<unsigned>(cfg.camera_index("front"));
  EXPECT_EQ(names(cfg, dispatch_class(table, front, 5, true)), (std::set<std::string>{"Avoid_Fr"}));
  EXPECT_EQ(names(cfg, dispatch_class(table, front, 5, false)), (std::set<std::string>{"Ball_Fr", "BGoal"}));
  EXPECT_EQ(dispatch_class(table, front, 5, true) | dispatch_class(table, front, 5, false), dispatch(table, front, 5));
}

TEST(Dispatcher, ActivationCountsMatchPeriods) {
  const auto cfg = default_config();
  const auto table = make_dispatch_table(cfg);
  std::map<std::string, int> count;
  const int frames = 160;
  for (std::uint64_t f = 0; f < static_cast<std::uint64_t>(frames); ++f)
    for (unsigned c = 0; c < cfg.cameras.size(); ++c)
      for (const auto& n : names(cfg, dispatch(table, c, f))) ++count[n];
  for (const auto& p : cfg.processes) {
    const auto per = static_cast<int>(p.period / cfg.camera(p.camera)->period());
    EXPECT_EQ(count[p.name], frames / per) << p.name;
  }
}

static_assert(activates(DispatchEntry{0, 0, 4, 1}, 1));
static_assert(!activates(DispatchEntry{0, 0, 4, 1}, 0));
static_assert(activates(DispatchEntry{0, 0, 4, 1}, 5));
