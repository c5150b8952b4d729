// Bad input before anything starts: every case is refused with exit code 2 and a message naming
// the file, the line and the key to fix, before any shared-memory region is made or any child
// forked (no region of the instance exists, no summary was printed).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/faults/fault_run.hpp"

using namespace reflex;
using reflex::testing::VisionRun;

namespace {

struct Case {
  const char* what;
  std::string yaml;              // overlay onto config/robot.yaml
  std::string expect;            // in the message
  std::vector<std::string> args = {"--duration", "3"};
};

void expect_refused(const Case& c, const std::string& tag) {
  VisionRun run(tag, c.yaml);
  run.start(c.args);
  const int rc = run.wait();
  const auto err = run.text("stderr.txt");
  EXPECT_EQ(rc, 2) << c.what << "\n" << err;
  EXPECT_NE(err.find(c.expect), std::string::npos) << c.what << ": expected '" << c.expect << "' in:\n" << err;
  EXPECT_TRUE(reflex::testing::instance_regions(run.instance).empty()) << c.what << ": a region was made";
  EXPECT_TRUE(run.text("summary.json").empty()) << c.what << ": the run started";
}

std::string write(const std::string& name, const std::string& text) {
  const auto p = ::testing::TempDir() + "/" + name + "-" + std::to_string(::getpid());
  std::ofstream(p) << text;
  return p;
}

}  // namespace

TEST(FaultsConfig, MissingOrCorruptCalibrationStopsTheStart) {
  const auto garbage = write("garbage.yaml", "%YAML:1.0\n\x01\x02 this is not a calibration {{{\n");
  const auto two_by_two = write("2x2.yaml", "%YAML:1.0\n---\nimage_width: 320\nimage_height: 240\n"
                                             "camera_matrix: !!opencv-matrix\n   rows: 2\n   cols: 2\n   dt: d\n   data: [1, 0, 0, 1]\n");
  for (const auto& [what, path] : {std::pair{"missing", std::string("/nonexistent/front.yaml")}, std::pair{"garbage", garbage},
                                   std::pair{"2x2 matrix", two_by_two}})
    expect_refused(Case{what, "cameras:\n  front: {calibration: " + path + "}\n", "cameras.front.calibration: "}, "calib");
}

TEST(FaultsConfig, EdgeCasesAreErrorsNamingFileLineAndKey) {
  const std::vector<Case> cases = {
      {"rt_cpus beyond the machine", "policy:\n  rt_cpus: [600]\n", "robot.yaml:4: policy.rt_cpus: CPU 600"},
      {"soft_cpus beyond the machine", "policy:\n  soft_cpus: [700]\n", "robot.yaml:4: policy.soft_cpus: CPU 700"},
      {"pool_slots below readers + 2", "cameras:\n  front: {pool_slots: 3}\n", "cameras.front.pool_slots: 3 is below"},
      {"camera name with a slash", "cameras:\n  fr/ont: {fps: 20}\n", "cameras.fr/ont: a camera name is"},
      {"agent not in rtdb.conf", "agent: robot9\n", "robot.yaml:3: agent: 'robot9' is not an agent"},
      {"agent without the vision items", "agent: BASE_STATION\n", "has no RTDB item"},
      {"missing colours", "colours: /nonexistent/colours.yaml\n", "robot.yaml:3: colours: "},
      {"missing rtdb.conf", "rtdb: {conf: /nonexistent/rtdb.conf}\n", "robot.yaml:3: rtdb.conf: "},
      {"missing sim config", "sim: {config: /nonexistent/sim.yaml}\n", "robot.yaml:3: sim.config: "},
      {"missing raw recording", "cameras:\n  front: {source: raw, path: /nonexistent/rec}\n", "cameras.front.path: /nonexistent/rec/front.index"},
      {"missing V4L2 device", "cameras:\n  front: {source: v4l2, path: /dev/video97}\n", "cameras.front.path: /dev/video97: no such camera device"},
      {"negative max_restarts", "policy:\n  max_restarts: -5\n", "robot.yaml:4: policy.max_restarts: -5 is outside 0..1000000"},
      {"duplicate key", "agent: robot1\nagent: robot2\n", "agent: duplicate key (first at line 3)"},
      {"unknown key", "polcy:\n  rt_cpus: [0]\n", "robot.yaml:3: polcy: unknown key"},
      {"negative duration", "", "--duration", {"--duration", "-5"}},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) expect_refused(cases[i], "cfg" + std::to_string(i));
}

TEST(FaultsConfig, ABaseCycleAndAHugeFileAreRefused) {
  const auto dir = ::testing::TempDir() + "/cycle-" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/a.yaml") << "base: b.yaml\n";
  std::ofstream(dir + "/b.yaml") << "base: a.yaml\n";
  VisionRun cyc("cycle", "");
  cyc.config = dir + "/a.yaml";
  cyc.start({"--duration", "3"});
  EXPECT_EQ(cyc.wait(), 2);
  EXPECT_NE(cyc.text("stderr.txt").find("the bases form a cycle"), std::string::npos) << cyc.text("stderr.txt");
  VisionRun big("big", "");
  {
    std::ofstream f(big.config, std::ios::app);
    const std::string pad(1000, '#');
    for (int i = 0; i < 50'000; ++i) f << pad << "\n";  // 50 MB
  }
  const auto t0 = std::chrono::steady_clock::now();
  big.start({"--duration", "3"});
  EXPECT_EQ(big.wait(), 2);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(10)) << "refused without parsing it";
  EXPECT_NE(big.text("stderr.txt").find("a config file is at most"), std::string::npos) << big.text("stderr.txt");
}

TEST(FaultsConfig, AdmissionRefusesHardTasksThatCannotMeetTheirPeriods) {
  // 5,000 ns per pixel: Avoid_Fr ~42 ms and Avoid_Om ~30 ms of work every 50 ms, both on CPU 0.
  Case c{"unschedulable hard tasks", "emulate: {enabled: true, ns_per_pixel: 5000}\npolicy: {rt_cpus: [0]}\n",
         "admission: the hard tasks cannot meet their periods"};
  expect_refused(c, "admit");
  VisionRun run("admit-ok", "emulate: {enabled: true, ns_per_pixel: 1000}\npolicy: {rt_cpus: [0]}\n");
  run.start({"--duration", "2"});
  const int rc = run.wait();
  EXPECT_TRUE(reflex::testing::clean_or_late(rc, run.summary())) << "a schedulable set is admitted (rc " << rc << ")\n" << run.text("stderr.txt");
}
