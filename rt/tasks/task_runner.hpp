// The work of one vision task, shared by every architecture and by the evaluator: run a tracker
// of the vision library on an attached frame, spend the emulated cost of the paper's hardware
// when configured, and write the result into the task's RTDB item. Created at init (allocates);
// run() is [rt-safe]: no allocation, no lock, no log (the cost emulation reads the thread CPU
// clock — a planned syscall per spin step, only when emulation is on).
#pragma once

#include <memory>
#include <random>
#include <string>
#include <vector>

#include "linux_side/pipeline/assets.hpp"
#include "linux_side/pipeline/config.hpp"
#include "linux_side/rtdb/rtdb.hpp"
#include "linux_side/vision/tracker.hpp"
#include "linux_side/vision/tracker_registry.hpp"
#include "shared/error.hpp"
#include "shared/frame_pool.hpp"

namespace reflex::tasks {

/// The workload model of the paper's 833 MHz Pentium III.
class CostModel {
 public:
  CostModel(const pipeline::EmulationConfig& e, std::uint64_t stream) noexcept;
  bool enabled() const noexcept { return e_.enabled; }
  /// [rt-safe] Emulated cost of a task that visited `pixels`.
  Duration cost(std::uint32_t pixels, double scale) noexcept;
  /// [rt-safe] Busy-spin until this thread has used `cpu` of CPU time since `cpu_start`
  /// (thread CPU time, so time spent preempted is not counted: the work waits, as it would).
  static void spin_cpu_until(Duration cpu_start, Duration cpu) noexcept;
  /// [rt-safe] This thread's CPU time.
  static Duration thread_cpu() noexcept;

 private:
  pipeline::EmulationConfig e_;
  std::mt19937_64 rng_;
};

struct RunResult {
  bool ok = false;        // the tracker ran (frame valid)
  bool found = false;
  bool budget_hit = false;   // the tracker's pixel cap cut its search short (ball)
  bool rtdb_failed = false;  // the RTDB item could not be written
  std::uint32_t pixels = 0;
};

class TaskRunner {
 public:
  /// [init-only] The tracker of config process `index`, writing its RTDB item (by tracker kind).
  static Result<std::unique_ptr<TaskRunner>> create(const pipeline::RobotConfig& cfg, int index, const pipeline::VisionAssets& assets,
                                                     rtdb::Rtdb* db);
  /// [rt-safe] Track on an attached frame, emulate the cost (from this thread's CPU time at
  /// `cpu_start`), write the RTDB item.
  RunResult run(const FrameRef& frame, Duration cpu_start) noexcept;
  const std::string& name() const noexcept { return name_; }
  int item() const noexcept { return item_; }
  const vision::TrackOutput& last() const noexcept { return *out_; }
  /// RTDB writes that failed, and the last failure (for the process's exit message).
  std::uint64_t rtdb_errors() const noexcept { return rtdb_errors_; }
  rtdb::DbError last_rtdb_error() const noexcept { return last_rtdb_error_; }
  std::uint64_t track_errors() const noexcept { return track_errors_; }
  /// Activations whose search the tracker's pixel cap cut short (see vision::BallDetector).
  std::uint64_t budget_hits() const noexcept { return budget_hits_; }

 private:
  TaskRunner() = default;
  void write_item(const vision::TrackOutput& o, std::uint64_t frame) noexcept;
  std::string name_, kind_;
  int camera_ = 0;
  double cost_scale_ = 1;
  Duration extra_{};
  std::unique_ptr<vision::Tracker> tracker_;
  std::unique_ptr<vision::TrackOutput> out_;
  vision::TrackerState state_{};
  std::unique_ptr<CostModel> cost_;
  rtdb::Rtdb* db_ = nullptr;
  int item_ = -1;
  std::uint64_t rtdb_errors_ = 0, track_errors_ = 0, budget_hits_ = 0;
  rtdb::DbError last_rtdb_error_ = rtdb::DbError::no_data;
  void note(const Expected<void, rtdb::DbError>& r) noexcept {
    if (!r) {
      ++rtdb_errors_;
      last_rtdb_error_ = r.error();
    }
  }
  vision::TrackerOutput output_ = vision::TrackerOutput::ball;
};

}  // namespace reflex::tasks
