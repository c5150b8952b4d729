// The synthetic field's truth into the RTDB (see sim_truth.hpp).
#include "linux_side/pipeline/sim_truth.hpp"

#include <algorithm>
#include <cstdio>

#include "reflex_items.h"

namespace reflex::pipeline {

SimTruthWriter::SimTruthWriter(rtdb::Rtdb& db, Duration frame_period, const char* who) : db_(db) {
  truth_item_ = db.item_id("SIM_TRUTH");
  pose_item_ = db.item_id("POSE");
  if (truth_item_ < 0 || pose_item_ < 0)
    std::fprintf(stderr, "%s: the RTDB config has no %s item: the synthetic field's truth is not published\n", who,
                 truth_item_ < 0 ? "SIM_TRUTH" : "POSE");
  const auto per = std::max<std::int64_t>(1, std::chrono::duration_cast<std::chrono::nanoseconds>(frame_period).count());
  every_ = static_cast<std::uint64_t>(std::max<std::int64_t>(1, 100'000'000 / per));
}

bool SimTruthWriter::frame(std::uint64_t seq, const sim::FrameTruth& t) noexcept {
  if (seq < next_) return true;
  next_ = seq + every_;
  bool ok = true;
  if (truth_item_ >= 0) {
    ReflexSimTruth v{};
    v.frame_seq = seq;
    v.robot_x = static_cast<float>(t.robot.x);
    v.robot_y = static_cast<float>(t.robot.y);
    v.robot_heading_rad = static_cast<float>(t.robot.heading_rad);
    v.ball_x = static_cast<float>(t.ball().world_x);
    v.ball_y = static_cast<float>(t.ball().world_y);
    for (const auto& o : t.all()) {
      if (o.kind != sim::ObjectKind::robot || v.robot_count >= REFLEX_MAX_TRUTH_ROBOTS) continue;
      v.robots_xy[v.robot_count][0] = static_cast<float>(o.world_x);
      v.robots_xy[v.robot_count][1] = static_cast<float>(o.world_y);
      ++v.robot_count;
    }
    ok &= db_.put(truth_item_, v).has_value();
  }
  if (pose_item_ >= 0) {
    ReflexPose p{};
    p.frame_seq = seq;
    p.x = static_cast<float>(t.robot.x);
    p.y = static_cast<float>(t.robot.y);
    p.heading_rad = static_cast<float>(t.robot.heading_rad);
    p.confidence = 1.0f;
    p.source = REFLEX_POSE_SIM_TRUTH;
    ok &= db_.put(pose_item_, p).has_value();
  }
  return ok;
}

}  // namespace reflex::pipeline
