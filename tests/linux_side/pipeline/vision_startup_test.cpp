// reflex-vision refuses to run when its hardware is missing at start-up: a `source: v4l2` camera
// whose device does not exist, or a `gpio:` chip that does not exist. It exits non-zero with a
// message naming the device / chip and the config line that asked for it, before the supervisor
// started anything (not a status line of a half-started system).
#include "tests/integration/vision_run.hpp"

using reflex::testing::VisionRun;

TEST(VisionStartup, MissingV4l2CameraExitsNonZeroNamingTheDevice) {
  VisionRun run("nocam", "cameras:\n  front:\n    source: v4l2\n    path: /dev/video9\n");
  run.start({"--duration", "20"});
  const int code = run.wait();
  const auto err = run.text("stderr.txt");
  EXPECT_NE(code, 0) << err;
  EXPECT_NE(err.find("/dev/video9"), std::string::npos) << err;
  EXPECT_NE(err.find("cameras.front.path"), std::string::npos) << err;
  EXPECT_EQ(run.text("summary.json"), "");
}

TEST(VisionStartup, MissingGpioChipExitsBeforeAnythingStarts) {
  VisionRun run("nochip", "gpio:\n  chip: reflex-no-such-chip\n  obstacle_alarm: {line: 17}\n");
  run.start({"--duration", "20"});
  const int code = run.wait();
  const auto err = run.text("stderr.txt");
  EXPECT_NE(code, 0) << err;
  EXPECT_NE(err.find("reflex-no-such-chip"), std::string::npos) << err;
  // Refused before the supervisor started anything: no process ran, no summary was written.
  EXPECT_EQ(err.find("capture"), std::string::npos) << err;
  EXPECT_EQ(run.text("summary.json"), "");
}
