// The synthetic field's truth into the RTDB: SIM_TRUTH (robot, ball, other robots, field frame)
// and POSE with source REFLEX_POSE_SIM_TRUTH (reflex runs no localisation; on the synthetic
// field the truth stands in for it, and says so), every 100 ms of simulated frames — the items'
// declared period. Written by the capture process of the first synthetic camera only (one
// writer), never for a real camera. [non-rt]: the capture process is not a hard task.
#pragma once

#include <cstdint>

#include "linux_side/rtdb/rtdb.hpp"
#include "linux_side/sim/truth.hpp"
#include "shared/clock.hpp"

namespace reflex::pipeline {

class SimTruthWriter {
 public:
  /// `db` must outlive the writer. Items missing from the RTDB's config are said once and skipped.
  SimTruthWriter(rtdb::Rtdb& db, Duration frame_period, const char* who);

  /// [non-rt] After frame `seq` was rendered with truth `t`: write when 100 ms have passed.
  /// Returns false when a write failed (counted by the caller as an RTDB error).
  bool frame(std::uint64_t seq, const sim::FrameTruth& t) noexcept;

 private:
  rtdb::Rtdb& db_;
  int truth_item_ = -1, pose_item_ = -1;
  std::uint64_t every_ = 1, next_ = 0;
};

}  // namespace reflex::pipeline
