// reflex-vision with what CAMBADA's PMAN gave the paper's process manager: a precedence (BGoal
// after Ball_Fr), the process table published as a PMAN table, an external CAMBADA PMAN program
// (tracker: external, pman_test_slave, written against pman.h only) activated by the same
// dispatcher under its PMAN name, and an on-line period change of it through PMAN_msgupd
// (`reflex-pman msgupd`) while it runs: counted, traced, and followed by its activations.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <thread>

#include "linux_side/pipeline/config.hpp"
#include "linux_side/pipeline/runtime.hpp"
#include "tests/integration/vision_run.hpp"

using namespace reflex;
using reflex::testing::VisionRun;

TEST(VisionPman, PrecedenceExternalProcessAndOnLineTimingChange) {
  const std::string prefix = "reflex.pman.it" + std::to_string(::getpid()) + ".";
  ::setenv("REFLEX_PMAN_PREFIX", prefix.c_str(), 1);
  char key[32];
  std::snprintf(key, sizeof key, "0x%x", 0x400000 + (::getpid() & 0xffff));
  const std::string out = ::testing::TempDir() + "/vision-pman-cambada-" + std::to_string(::getpid()) + ".out";
  VisionRun run("pman", std::string("pman: {key: ") + key + "}\nprocesses:\n"
                "  - {name: Avoid_Fr, camera: front, tracker: obstacles_front, period_ms: 50, priority: 45, class: hard}\n"
                "  - {name: Avoid_Om, camera: omni, tracker: obstacles_omni, period_ms: 50, priority: 45, class: hard}\n"
                "  - {name: Ball_Fr, camera: front, tracker: ball_front, period_ms: 50, priority: 35}\n"
                "  - {name: BGoal, camera: front, tracker: blue_goal, period_ms: 50, priority: 25, after: [Ball_Fr]}\n"
                "  - {name: Cambada, camera: front, tracker: external, period_ms: 100, offset_ms: 50, priority: 20,\n"
                "     program: [/bin/sh, -c, \"exec '" REFLEX_PMAN_SLAVE "' " + key + " Cambada 5 > '" + out + "'\"]}\n");
  run.start({"--duration", "6", "--quiet"});
  // Once the external program has run a while, halve its rate on line, with CAMBADA's own call.
  bool changed = false;
  for (int i = 0; i < 1500 && !changed && ::waitpid(run.pid, nullptr, WNOHANG) == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    std::ifstream f(out);
    int lines = 0;
    for (std::string l; std::getline(f, l);) lines += l.rfind("Cambada ", 0) == 0;
    if (lines < 10) continue;
    const std::string cmd = std::string("REFLEX_PMAN_PREFIX=") + prefix + " '" REFLEX_PMAN_BIN "' msgupd Cambada --key " + key +
                            " --period 4 --next > /dev/null";
    changed = std::system(cmd.c_str()) == 0;
  }
  EXPECT_TRUE(changed) << run.text("stderr.txt");
  const int rc = run.wait();
  const auto s = run.summary();
  ASSERT_TRUE(reflex::testing::clean_or_late(rc, s)) << rc << "\n" << run.text("stderr.txt");
  const auto* ext = VisionRun::process(s, "Cambada");
  const auto* bgoal = VisionRun::process(s, "BGoal");
  ASSERT_NE(ext, nullptr);
  ASSERT_NE(bgoal, nullptr);
  // The external program ran once per activation of its row (its own output, line by line).
  std::ifstream f(out);
  int lines = 0;
  for (std::string l; std::getline(f, l);) lines += l.rfind("Cambada ", 0) == 0;
  const int acts = (*ext)["activations"].get<int>();
  EXPECT_GE(acts, 15);
  EXPECT_NEAR(lines, acts, 1);
  EXPECT_EQ((*ext)["no_frame"], 0) << "every activation found the program attached";
  // The change reached the dispatcher once; afterwards it runs every 4 frames, not 2: fewer
  // releases than half the frames an unchanged period 2 would give.
  EXPECT_EQ((*ext)["timing_changes"], 1);
  EXPECT_LT((*ext)["released"].get<double>(), VisionRun::frames(s, "front") / 2 - 5);
  // BGoal (every frame) waits for Ball_Fr (every frame): Ball_Fr is released first, and its
  // completion releases BGoal (through the dispatcher's poll, woken by the completion). Not every
  // time on a loaded machine: a Ball_Fr release skipped because it was still busy holds nothing
  // (47 of 84 held with stress-ng on every CPU; without precedence none is).
  EXPECT_GE((*bgoal)["held_for_predecessors"].get<double>(), 0.4 * (*bgoal)["released"].get<double>());
  EXPECT_GE((*bgoal)["activations"].get<int>(), 40);
  // In the trace: BGoal's held releases, the external's changed one.
  const auto t = report::read_trace(run.trace);
  ASSERT_TRUE(t.has_value());
  int held = 0, changed_flags = 0;
  for (const auto& r : t->records) {
    held += (r.flags & kActHeld) != 0;
    changed_flags += (r.flags & kActTimingChanged) != 0;
  }
  EXPECT_GE(held, 10);
  EXPECT_EQ(changed_flags, 1);
  std::remove(out.c_str());
  ::unsetenv("REFLEX_PMAN_PREFIX");
}
