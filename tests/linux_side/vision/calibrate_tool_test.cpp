// reflex-calibrate as a team uses it before a game, headless: patches of the synthetic field
// (written by reflex-sim from its ground truth) -> a fitted colours file that the robot loads, the
// classified frames and histograms as PNG, and JSON with every class; a self mask learnt from the
// frames that takes the robot's own body out of the obstacle scan; bad input named by file and
// line, and no window without a display.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "linux_side/vision/calibrate/patches.hpp"
#include "linux_side/vision/colour_config.hpp"

namespace fs = std::filesystem;

namespace {

std::string run(const std::string& cmd, int& status) {
  std::string out;
  FILE* p = ::popen(("cd " REFLEX_SOURCE_DIR " && " + cmd).c_str(), "r");
  if (!p) return out;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  status = ::pclose(p);
  return out;
}

struct TempDir {
  fs::path path = fs::temp_directory_path() / ("reflex_calibrate_" + std::to_string(::getpid()));
  TempDir() { fs::remove_all(path); fs::create_directories(path); }
  ~TempDir() { fs::remove_all(path); }
  std::string operator/(const std::string& f) const { return (path / f).string(); }
};

const std::string kCalibrate = REFLEX_CALIBRATE_BIN;

// reflex-sim writes `frames` frames (seed 3) and their patches into d/patches.yaml; its output.
std::string sim_patches(const TempDir& d, int frames, int every, int& status) {
  return run(std::string(REFLEX_SIM_BIN) + " -n " + std::to_string(frames) + " --every " + std::to_string(every) +
                 " --seed 3 --no-png -o " + d / "sim" + " --patches " + d / "patches.yaml" + " 2>&1",
             status);
}

}  // namespace

TEST(CalibrateTool, HeadlessFitFromSimulatorPatchesWritesColoursTheRobotLoads) {
  TempDir d;
  int status = -1;
  const std::string sim = sim_patches(d, 6, 5, status);
  ASSERT_EQ(status, 0) << sim;
  const std::string out = run(kCalibrate + " --sim --seed 3 --patches " + d / "patches.yaml" + " -o " + d / "colours.yaml" +
                                  " --report " + d / "report" + " --json",
                              status);
  ASSERT_EQ(status, 0) << out;
  const auto js = nlohmann::json::parse(out);
  EXPECT_EQ(js["camera"], "front");
  EXPECT_EQ(js["frames_used"], 6);
  bool field = false, ball = false;
  for (const auto& c : js["classes"]) {
    if (c["class"] == "field") field = c["fitted"] && c["samples"] > 100 && c["own"] > 0.9;
    if (c["class"] == "ball") ball = c["fitted"] && c["samples"] > 10 && c["own"] > 0.8;
  }
  EXPECT_TRUE(field) << js["classes"].dump();
  EXPECT_TRUE(ball) << js["classes"].dump();
  // The file it wrote is one the robot loads (same reader, same checks), in the declared range.
  const auto cfg = reflex::vision::load_colour_config(d / "colours.yaml");
  ASSERT_TRUE(cfg.has_value()) << cfg.error().message;
  EXPECT_TRUE(fs::exists(d / "report/histograms.png"));
  int pngs = 0;
  for (const auto& e : fs::directory_iterator(d.path / "report")) pngs += e.path().filename().string().starts_with("calibrate_");
  EXPECT_EQ(pngs, 6);
}

// Corner posts, 2-6 px wide in most views, are painted as one-pixel strips (a square patch never
// fits inside one, and a class fitted on the goals alone missed every far post); --classes refits
// only the named classes and keeps the others from the base colours.
TEST(CalibrateTool, PostsArePaintedAndNamedClassesAreRefittedAlone) {
  TempDir d;
  int status = -1;
  const std::string sim = sim_patches(d, 20, 25, status);
  ASSERT_EQ(status, 0) << sim;
  auto ps = reflex::vision::calibrate::load_patches(d / "patches.yaml");
  ASSERT_TRUE(ps) << ps.error().message;
  int strips = 0;
  for (const auto& p : ps->patches)
    strips += p.shape == reflex::vision::calibrate::Patch::Shape::rect && p.points[0][0] == p.points[1][0] &&
              (p.cls == reflex::vision::ColourClass::yellow || p.cls == reflex::vision::ColourClass::blue);
  EXPECT_GT(strips, 5);
  const std::string out = run(kCalibrate + " --sim --seed 3 --patches " + d / "patches.yaml" + " --classes yellow blue --json", status);
  ASSERT_EQ(status, 0) << out;
  const auto js = nlohmann::json::parse(out);  // (a temporary's member would die before the loop)
  for (const auto& c : js["classes"]) {
    const bool named = c["class"] == "yellow" || c["class"] == "blue";
    EXPECT_EQ(c["fitted"].get<bool>(), named) << c.dump();
  }
  const std::string bad = run(kCalibrate + " --sim --seed 3 --patches " + d / "patches.yaml" + " --classes purple 2>&1", status);
  EXPECT_NE(status, 0);
  EXPECT_NE(bad.find("purple"), std::string::npos) << bad;
}

TEST(CalibrateTool, SelfMaskTakesTheRobotsOwnBodyOutOfTheObstacleScan) {
  TempDir d;
  int status = -1;
  const std::string out = run(kCalibrate + " --sim --seed 3 -n 20 --mask-out " + d / "mask.png" + " --json", status);
  ASSERT_EQ(status, 0) << out;
  const auto m = nlohmann::json::parse(out)["self_mask"];
  EXPECT_TRUE(fs::exists(d / "mask.png"));
  EXPECT_GT(m["coverage"].get<double>(), 0.0);
  EXPECT_LT(m["coverage"].get<double>(), 0.5) << "a mask that hides half the image hides the field";
  // Sectors hit per frame with the mask well under without it (7.8 -> 1.1 on this field, which
  // has robots in view: the hits left are those robots).
  EXPECT_LT(m["sectors_hit_per_frame_with"].get<double>() * 2, m["sectors_hit_per_frame_without"].get<double>()) << m.dump();
}

TEST(CalibrateTool, BadInputIsNamedAndNothingIsWritten) {
  TempDir d;
  {
    FILE* f = std::fopen((d / "bad.yaml").c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("version: 1\nsize: [320, 240]\npatches:\n  - {class: field, frame: 0, rect: [1, 1, 5, 5]}\n"
               "  - {class: purple, frame: 0, rect: [1, 1, 5, 5]}\n",
               f);
    std::fclose(f);
  }
  int status = -1;
  std::string out = run(kCalibrate + " --sim --patches " + d / "bad.yaml" + " -o " + d / "colours.yaml" + " 2>&1", status);
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find("bad.yaml:5"), std::string::npos) << out;
  EXPECT_NE(out.find("purple"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(d / "colours.yaml"));
  out = run("env -u DISPLAY " + kCalibrate + " --sim 2>&1", status);
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find("--patches"), std::string::npos) << out;
  out = run(kCalibrate + " --sim --range sideways 2>&1", status);
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find("sideways"), std::string::npos) << out;
}
