// Overload: Ball_Fr made to overrun its period ten times over (extra_work_ms = 10 x 50 ms). The
// skip policy drops its releases while it is busy (counted, never queued), and the hard tasks
// are not delayed: no missed activations beyond the stall allowance, and no response time pushed
// towards the overrunning tracker's 500 ms (compared against a run without the overload).
#include <algorithm>

#include "tests/integration/vision_run.hpp"

using reflex::testing::VisionRun;

namespace {

std::string table(int extra_ms) {
  return "policy:\n  overload: skip\nprocesses:\n"
         "  - {name: Avoid_Fr, camera: front, tracker: obstacles_front, period_ms: 50, priority: 45, class: hard}\n"
         "  - {name: Avoid_Om, camera: omni, tracker: obstacles_omni, period_ms: 50, priority: 45, class: hard}\n"
         "  - {name: Ball_Om, camera: omni, tracker: ball_omni, period_ms: 50, priority: 40}\n"
         "  - {name: Ball_Fr, camera: front, tracker: ball_front, period_ms: 50, priority: 35, extra_work_ms: " +
         std::to_string(extra_ms) + "}\n";
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

TEST(VisionOverload, OverrunningTrackerLeavesHardTasksUntouched) {
  VisionRun normal("overload-off", table(0));
  normal.start({"--duration", "5"});
  const int rc_n = normal.wait();
  ASSERT_TRUE(reflex::testing::clean_or_late(rc_n, normal.summary())) << rc_n << "\n" << normal.text("stderr.txt");
  VisionRun over("overload-on", table(500));
  over.start({"--duration", "5"});
  const int rc_o = over.wait();
  ASSERT_TRUE(reflex::testing::clean_or_late(rc_o, over.summary())) << rc_o << "\n" << over.text("stderr.txt");

  const auto sn = normal.summary(), so = over.summary();
  const auto rn = normal.report(), ro = over.report();
  // The overrun is real and handled by the policy: ~9 of 10 releases skipped, none queued.
  const auto* ball = VisionRun::process(so, "Ball_Fr");
  ASSERT_NE(ball, nullptr);
  const double released = (*ball)["released"].get<double>();
  EXPECT_GT(released, 60);
  EXPECT_GE((*ball)["skipped_activations"].get<double>(), 0.8 * released);
  EXPECT_LE((*ball)["activations"].get<double>(), 0.2 * released + 1);
  const auto* ball_n = VisionRun::process(sn, "Ball_Fr");
  EXPECT_LE((*ball_n)["skipped_activations"].get<double>(), 0.2 * released);  // ~90 % with the overrun

  for (const char* hard : {"Avoid_Fr", "Avoid_Om"}) {
    for (const auto* s : {&sn, &so}) {
      const auto* h = VisionRun::process(*s, hard);
      ASSERT_NE(h, nullptr);
      // Its own camera's frames; the last one or two may be published as the run stops.
      const double frames = VisionRun::frames(*s, std::string(hard) == "Avoid_Fr" ? "front" : "omni");
      const double allowed = reflex::testing::stall_allowance(frames);
      EXPECT_GE((*h)["activations"].get<double>(), frames - allowed) << hard;
      EXPECT_LE((*h)["skipped_frames"].get<double>(), allowed) << hard;
      EXPECT_LE((*h)["deadline_misses"].get<double>(), allowed) << hard;
    }
    const auto* pn = rn.find(hard);
    const auto* po = ro.find(hard);
    ASSERT_TRUE(pn && po);
    const double mn = median(pn->responses_ms), mo = median(po->responses_ms);
    ASSERT_GT(mn, 0);
    // Not delayed by the overrun: a hard task serialised behind Ball_Fr would wait for its
    // 500 ms of work, so the effect to catch is hundreds of ms. Only that direction is asserted,
    // with a 10 ms floor (a fifth of the period): the two runs are seconds apart on a shared VM
    // whose load alone moves a ~0.1 ms median by 2-20x either way (CI saw the run *without*
    // overload at 2.5 ms). Timing targets live in tests/bench, not here.
    const double ratio = (mo + 10.0) / (mn + 10.0);
    EXPECT_LT(ratio, 2.0) << hard << ": median response " << mn << " ms without, " << mo << " ms with overload";
  }
}
