// End to end on the synthetic field: reflex-vision runs 10 s (modular architecture); while it
// runs, this test process — as the robot's control code does — reads the ball through the RTDB C
// API (DB_init / DB_get, agent robot1, the instance's region by $REFLEX_RTDB_NAME) and finds it
// near the simulator's ground truth for the frame it came from;
// every process of the table is activated with its period; the hard tasks see every frame.
#include <algorithm>
#include <cmath>

#include "linux_side/pipeline/config.hpp"
#include "linux_side/pipeline/runtime.hpp"
#include "linux_side/pipeline/runtime.hpp"
#include "linux_side/rtdb/include/reflex_items.h"
#include "linux_side/rtdb/include/rtdb.h"
#include "linux_side/rtdb/rtdb_conf.hpp"
#include "linux_side/rtdb/type_registry.hpp"
#include "linux_side/sim/config.hpp"
#include "linux_side/sim/simulator.hpp"
#include "tests/integration/vision_run.hpp"

using namespace reflex;
using reflex::testing::VisionRun;

TEST(VisionEndToEnd, TenSecondsOnTheSyntheticField) {
  VisionRun run("e2e", "");
  auto cfg = pipeline::load_config(run.config);
  ASSERT_TRUE(cfg.has_value()) << cfg.error().message;
  run.start({"--duration", "10"});

  // Ground truth: the same seeded world, stepped to the frame each sample came from.
  auto spec = sim::load_sim(std::string(REFLEX_SOURCE_DIR) + "/" + cfg->sim.config);
  ASSERT_TRUE(spec.has_value()) << spec.error().message;
  if (cfg->sim.seed) spec->seed = cfg->sim.seed;
  std::filesystem::current_path(REFLEX_SOURCE_DIR);  // relative config paths, as reflex-vision sees them
  auto world = sim::Simulator::load(*spec, cfg->sim.config, 320, 240);
  ASSERT_TRUE(world.has_value()) << world.error().message;
  std::vector<std::uint8_t> buf(world->frame_bytes());
  std::uint64_t world_frame = 0;

  // The robot's control code: its own process, the CAMBADA C API. It finds the running
  // instance's RTDB by the environment (agent robot1; the region reflex-vision names
  // "<instance>.rtdb.<agent>", or reflex.rtdb.<agent> for the default instance).
  const auto names = pipeline::shm_names(*cfg);
  const std::string conf = std::string(REFLEX_SOURCE_DIR) + "/" + cfg->rtdb_conf;
  ::setenv("AGENT", cfg->agent.c_str(), 1);
  ::setenv("REFLEX_RTDB_NAME", names.rtdb.c_str(), 1);
  ::setenv("REFLEX_RTDB_CONF", conf.c_str(), 1);
  auto rc = rtdb::load_config(conf, rtdb::TypeRegistry::builtin());
  ASSERT_TRUE(rc.has_value()) << rc.error().message;
  const int ids[2] = {rc->item_index("BALL_FR"), rc->item_index("BALL_OM")};
  ASSERT_GE(ids[0], 0);
  ASSERT_GE(ids[1], 0);
  // Open once reflex-vision is live — its region created (DB_init would otherwise create an
  // empty one of its own) and the cameras released — so that the reads below all fall inside
  // the run however long the start-up took (a bounded wait on a condition).
  bool live = false;
  for (int i = 0; i < 3000 && !live && ::waitpid(run.pid, nullptr, WNOHANG) == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    auto p = pipeline::PipelineShm::open(*cfg);
    live = p && p->header().go.load() != 0 && shm::Region::inspect(names.rtdb).exists;
  }
  ASSERT_TRUE(live) << run.text("stderr.txt");
  ASSERT_EQ(DB_init(), 0) << DB_error();
  const int me = Whoami();
  ASSERT_EQ(me, rc->agent_index(cfg->agent));
  std::vector<nlohmann::json> sightings;
  int samples = 0, reads = 0;
  for (int i = 0; i < 34 && ::waitpid(run.pid, nullptr, WNOHANG) == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(230));  // the control loop's pace
    for (int k = 0; k < 2; ++k) {
      ReflexBall b{};
      ++reads;
      const int age = DB_get(me, ids[k], &b);
      if (age < 0) continue;  // not written yet (start-up)
      ++samples;
      if (b.found)
        sightings.push_back({{"item", k == 0 ? "BALL_FR" : "BALL_OM"}, {"frame_seq", b.frame_seq},
                             {"ground_x", b.ground_x}, {"ground_y", b.ground_y}});
    }
  }
  // The synthetic field's truth is published beside the estimates, and POSE says it is the truth.
  ReflexSimTruth truth{};
  ReflexPose pose{};
  const int truth_age = DB_get(me, rc->item_index("SIM_TRUTH"), &truth);
  const int pose_age = DB_get(me, rc->item_index("POSE"), &pose);
  DB_free();
  EXPECT_GE(truth_age, 0) << "SIM_TRUTH never written";
  EXPECT_GE(pose_age, 0) << "POSE never written";
  EXPECT_EQ(pose.source, REFLEX_POSE_SIM_TRUTH);
  EXPECT_LT(std::abs(truth.robot_x), 12.0f);
  EXPECT_LT(std::abs(truth.robot_y), 9.0f);
  EXPECT_GT(truth.frame_seq, 0u);
  const int code = run.wait();
  const auto s = run.summary();
  ASSERT_TRUE(s.contains("processes"));
  EXPECT_TRUE(reflex::testing::clean_or_late(code, s)) << code << "\n" << run.text("stderr.txt");
  EXPECT_GE(samples * 10, reads * 5) << "DB_get from outside the pipeline failed in most reads";
  std::sort(sightings.begin(), sightings.end(),
            [](const auto& a, const auto& b) { return a["frame_seq"].template get<std::uint64_t>() < b["frame_seq"].template get<std::uint64_t>(); });
  int found = 0, close = 0;
  std::string misses;
  for (const auto& b : sightings) {
    const auto seq = b["frame_seq"].get<std::uint64_t>();
    while (world_frame < seq) {
      world->step(cfg->cameras[0].period());
      ++world_frame;
    }
    if (world_frame != seq) continue;
    ++found;
    const auto& t = world->truth().ball();
    const double x = b["ground_x"].get<double>(), y = b["ground_y"].get<double>();
    const double err = std::hypot(t.x_m - x, t.y_m - y);
    if (err <= std::max(0.25, 0.15 * t.distance_m)) ++close;
    else misses += b["item"].get<std::string>() + " frame " + std::to_string(seq) + ": rtdb (" + std::to_string(x) + ", " +
                   std::to_string(y) + ") truth (" + std::to_string(t.x_m) + ", " + std::to_string(t.y_m) + ")\n";
  }
  EXPECT_GE(samples, 30);
  // The supervisor's own samples (same API, inside the pipeline) agree that the RTDB was fed.
  EXPECT_GE(s["rtdb_ball_samples"].size(), 10u);
  // The supervisor steered the shared clock about once a second.
  EXPECT_GE(s["clock_resyncs"].get<double>(), s["duration_s"].get<double>() - 3) << s["duration_s"];
  EXPECT_GT(found, 3) << "the ball was (almost) never found in the RTDB";
  // Near the truth in most sightings.
  EXPECT_GE(close * 10, found * 7) << misses;

  const auto frames = s["cameras"][0]["frames"].get<double>();
  EXPECT_GT(frames, 150);  // 10 s at 20 fps, whatever the start-up
  // Every process activated with its period (counts over the run; intervals from the trace).
  const auto rep = run.report();
  for (const auto& p : cfg->processes) {
    const auto* js = VisionRun::process(s, p.name);
    ASSERT_NE(js, nullptr) << p.name;
    const double per_frames = to_ms(p.period) / to_ms(cfg->cameras[0].period());
    const double expected = frames / per_frames;
    // Within the stall allowance (a wrong period or a process that stops is off by half or more).
    EXPECT_NEAR((*js)["activations"].get<double>(), expected, reflex::testing::stall_allowance(expected) + 0.04 * expected) << p.name;
    const auto* pr = rep.find(p.name);
    ASSERT_NE(pr, nullptr);
    // The typical interval is the period (median: one skipped release of an 800 ms process in a
    // 10 s run must not decide it; the counts above bound the skips).
    auto iv = pr->intervals_ms;
    ASSERT_FALSE(iv.empty()) << p.name;
    std::nth_element(iv.begin(), iv.begin() + static_cast<long>(iv.size() / 2), iv.end());
    EXPECT_NEAR(iv[iv.size() / 2], to_ms(p.period), 0.05 * to_ms(p.period)) << p.name;
    if (p.klass == pipeline::TaskClass::hard) {
      EXPECT_LE((*js)["skipped_frames"].get<double>(), reflex::testing::stall_allowance(frames)) << p.name;
    }
  }
  EXPECT_EQ(s["cameras"][0]["acquire_failures"], 0);
  EXPECT_EQ(s["cameras"][0]["readers_attached_at_exit"], 0);
}
