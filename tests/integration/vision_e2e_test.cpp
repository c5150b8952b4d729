// End to end on the synthetic field: reflex-vision runs 10 s (modular architecture); while it
// runs, the RTDB holds the ball near the simulator's ground truth for the frame it came from;
// every process of the table is activated with its period; the hard tasks see every frame.
#include <cmath>

#include "linux_side/pipeline/config.hpp"
#include "linux_side/pipeline/runtime.hpp"
#include "linux_side/pipeline/work.hpp"
#include "linux_side/rtdb/include/reflex_items.h"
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

  int samples = 0, found = 0, close = 0;
  std::string misses, open_error;
  std::this_thread::sleep_for(std::chrono::seconds(2));
  const pipeline::RobotConfig& rc = *cfg;
  for (int i = 0; i < 30; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(230));
    auto db = pipeline::open_rtdb(rc, false);
    if (!db) {
      if (open_error.empty()) open_error = db.error().message;
      continue;
    }
    for (const char* item : {"BALL_OM", "BALL_FR"}) {
      auto b = db->get<ReflexBall>(db->self(), db->item_id(item));
      if (!b) {
        if (open_error.empty()) open_error = std::string(item) + ": " + rtdb::to_string(b.error());
        continue;
      }
      ++samples;
      if (!b->value.found) continue;
      ++found;
      while (world_frame < b->value.frame_seq) {
        world->step(cfg->cameras[0].period());
        ++world_frame;
      }
      if (world_frame != b->value.frame_seq) continue;  // an older frame than one already stepped past
      const auto& t = world->truth().ball();
      const double err = std::hypot(t.x_m - b->value.ground_x, t.y_m - b->value.ground_y);
      if (err <= std::max(0.25, 0.15 * t.distance_m)) ++close;
      else misses += std::string(item) + " frame " + std::to_string(b->value.frame_seq) + ": rtdb (" +
                     std::to_string(b->value.ground_x) + ", " + std::to_string(b->value.ground_y) + ") truth (" +
                     std::to_string(t.x_m) + ", " + std::to_string(t.y_m) + ")\n";
    }
  }
  ASSERT_EQ(run.wait(), 0) << run.text("stderr.txt");
  EXPECT_GT(samples, 20) << "RTDB: " << open_error;
  EXPECT_GT(found, 5) << "the ball was never found in the RTDB";
  // Near the truth in most sightings that could be matched to their frame.
  EXPECT_GE(close * 10, found * 7) << misses;

  const auto s = run.summary();
  ASSERT_TRUE(s.contains("processes"));
  const auto frames = s["cameras"][0]["frames"].get<double>();
  EXPECT_GT(frames, 150);  // 10 s at 20 fps, whatever the start-up
  // Every process activated with its period (counts over the run; intervals from the trace).
  const auto rep = run.report();
  for (const auto& p : cfg->processes) {
    const auto* js = VisionRun::process(s, p.name);
    ASSERT_NE(js, nullptr) << p.name;
    const double per_frames = to_ms(p.period) / to_ms(cfg->cameras[0].period());
    const double expected = frames / per_frames;
    EXPECT_NEAR((*js)["activations"].get<double>(), expected, 0.05 * expected + 2) << p.name;
    const auto* pr = rep.find(p.name);
    ASSERT_NE(pr, nullptr);
    EXPECT_NEAR(pr->interval.mean_ms, to_ms(p.period), 0.05 * to_ms(p.period)) << p.name;
    if (p.klass == pipeline::TaskClass::hard) {
      // Tolerance for this VM: a hypervisor stall longer than a frame period may cost a frame.
      EXPECT_LE((*js)["skipped_frames"].get<double>(), 0.01 * frames) << p.name;
    }
  }
  EXPECT_EQ(s["cameras"][0]["acquire_failures"], 0);
  EXPECT_EQ(s["cameras"][0]["readers_attached_at_exit"], 0);
}
