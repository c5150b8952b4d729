// End to end on the synthetic field: reflex-vision runs 10 s (modular architecture); while it
// runs, the RTDB holds the ball near the simulator's ground truth for the frame it came from;
// every process of the table is activated with its period; the hard tasks see every frame.
#include <algorithm>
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

  ASSERT_EQ(run.wait(), 0) << run.text("stderr.txt");
  const auto s = run.summary();
  ASSERT_TRUE(s.contains("processes"));
  // The supervisor read BALL_FR / BALL_OM from the RTDB every 500 ms while the pipeline ran
  // (through the RTDB API, as control code does); compare each sighting with the truth of the
  // frame it came from.
  std::vector<nlohmann::json> sightings;
  int samples = 0;
  for (const auto& b : s["rtdb_ball_samples"]) {
    ++samples;
    if (b["found"].get<bool>()) sightings.push_back(b);
  }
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
    EXPECT_NEAR((*js)["activations"].get<double>(), expected, 0.05 * expected + 2) << p.name;
    const auto* pr = rep.find(p.name);
    ASSERT_NE(pr, nullptr);
    // The typical interval is the period (median: one skipped release of an 800 ms process in a
    // 10 s run must not decide it; the counts above bound the skips).
    auto iv = pr->intervals_ms;
    ASSERT_FALSE(iv.empty()) << p.name;
    std::nth_element(iv.begin(), iv.begin() + static_cast<long>(iv.size() / 2), iv.end());
    EXPECT_NEAR(iv[iv.size() / 2], to_ms(p.period), 0.05 * to_ms(p.period)) << p.name;
    if (p.klass == pipeline::TaskClass::hard) {
      // Tolerance for this VM: a hypervisor stall longer than a frame period may cost a frame.
      EXPECT_LE((*js)["skipped_frames"].get<double>(), 0.01 * frames) << p.name;
    }
  }
  EXPECT_EQ(s["cameras"][0]["acquire_failures"], 0);
  EXPECT_EQ(s["cameras"][0]["readers_attached_at_exit"], 0);
}
