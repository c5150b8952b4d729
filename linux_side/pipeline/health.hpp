// What the supervisor knows about the running system, gathered once per tick from the
// processes' activation logs, the dispatcher's counters, the children and the RTDB: the
// VISION_HEALTH item (what a team-mate or the base station sees), the live status line (what a
// person running the robot wants: where the ball is and who sees it, the nearest obstacle,
// hard-task misses and the worst response so far) and the per-process part of the summary.
// [non-rt].
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "linux_side/pipeline/children.hpp"
#include "linux_side/pipeline/runtime.hpp"
#include "linux_side/rtdb/include/reflex_items.h"
#include "linux_side/rtdb/rtdb.hpp"

namespace reflex::pipeline {

struct ProcessSnapshot {
  ActivationStats stats{};
  bool stats_ok = false;           // a consistent copy was read
  std::uint64_t released = 0;      // soft: times the dispatcher found it due
  std::uint64_t dropped = 0;       // soft: of those, dropped (busy / ring full)
  std::uint64_t held = 0;          // soft: of those, held for a predecessor (`after:`)
  std::uint64_t timing_changes = 0;  // soft: on-line period / phase / deadline changes applied
  std::uint32_t restarts = 0;
  std::uint8_t state = REFLEX_TASKSTATE_STARTING;
  // Stall watch (hard tasks): the camera's frame count when its activations last moved.
  std::uint64_t seen_activations = 0, frames_at_progress = 0;
  bool stalled = false;
  SteadyTime stalled_since{};
};

class HealthMonitor {
 public:
  HealthMonitor(const RobotConfig& cfg, const std::vector<RuntimeProcess>& table, PipelineShm& shm, rtdb::Rtdb& db);

  /// Read every process's counters and state.
  void sample(const Children& kids);
  /// The VISION_HEALTH item into the RTDB (no item in rtdb.conf: nothing).
  void write_rtdb(const Children& kids);
  /// One line for people, e.g. "[  12.3s] ball omni 0.42 m (0.40,+0.12) | obstacle 1.8 m front |
  /// hard 492 act, 0 missed, worst 3.1 ms | soft 5 dropped".
  std::string status_line(double seconds) const;
  const std::vector<ProcessSnapshot>& processes() const noexcept { return snap_; }
  std::uint64_t hard_misses() const noexcept;           // deadline misses of hard tasks
  std::uint64_t hard_frames_skipped() const noexcept;   // frames a hard task never scanned
  std::uint64_t exec_stalls() const noexcept { return exec_stalls_; }
  std::uint64_t rtdb_errors() const noexcept;
  /// The per-process part of the summary.
  nlohmann::json processes_json() const;

 private:
  void watch_stall(std::size_t i, ProcessSnapshot& n, const ProcessSnapshot& old);
  std::string ball_text() const;
  std::string obstacle_text() const;
  const RobotConfig& cfg_;
  const std::vector<RuntimeProcess>& table_;
  PipelineShm& shm_;
  rtdb::Rtdb& db_;
  std::vector<ActivationLog> logs_;
  std::vector<ProcessSnapshot> snap_;
  std::uint64_t exec_stalls_ = 0;
  int health_item_ = -1;
  int ball_items_[2] = {-1, -1};       // BALL_OM, BALL_FR (the nearer camera first)
  int obstacle_items_[2] = {-1, -1};   // OBSTACLES_FR, OBSTACLES_OM
};

}  // namespace reflex::pipeline
