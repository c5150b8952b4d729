// The supervisor's children: which processes a run has (capture per camera, the RT executive,
// one per soft tracker or monolithic loop, the display, the team bridge), forking them (the
// child runs its role with the supervisor's config and assets: no exec), reaping them,
// reclaiming the frame-pool attachments of a dead one, and restarting the restartable ones with
// a back-off — at most policy.max_restarts crashes per policy.restart_window, after which that
// one process is given up on and everything else runs on. [non-rt].
#pragma once

#include <sys/types.h>

#include <chrono>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "linux_side/pipeline/runtime.hpp"
#include "linux_side/pipeline/signal_wait.hpp"
#include "linux_side/pipeline/supervisor.hpp"
#include "shared/frame_pool.hpp"

namespace reflex::pipeline {

using SteadyTime = std::chrono::steady_clock::time_point;

enum class ChildRole : std::uint8_t { capture, executive, soft, monolithic, display, bridge };
const char* to_string(ChildRole r) noexcept;

struct Child {
  ChildRole role = ChildRole::soft;
  std::string arg;         // camera (capture, monolithic, display) or process (soft)
  int block = -1;          // runtime process index (soft, monolithic), -1 otherwise
  int camera = -1;
  bool restartable = false;
  pid_t pid = 0;
  int restarts = 0;
  std::deque<SteadyTime> crashes;  // within the restart window
  SteadyTime restart_at{};
  bool exited = false;     // for good (ended cleanly, fatal, or given up)
  bool given_up = false;   // crashed too often: left dead, the others run on
  int status = 0;
  std::string label() const { return std::string(to_string(role)) + (arg.empty() ? "" : " " + arg); }
};

class Children {
 public:
  Children(const RunOptions& o, PipelineShm& shm, std::vector<std::unique_ptr<FramePool>>& pools,
           const VisionAssets* assets, const SignalWait& sig);

  /// The children of the configured architecture: readers first (they register on the pools),
  /// capture last.
  void plan(const std::vector<RuntimeProcess>& table);
  void spawn_all();
  /// Reap exited children (WNOHANG): reclaim their pool attachments; a restartable one that
  /// crashed is scheduled for restart or given up on; anything else that failed is fatal.
  void reap(bool stopping);
  /// Restart the children whose back-off has passed.
  void restart_due(SteadyTime now);
  /// The earliest pending restart (max() if none).
  SteadyTime next_restart() const;
  bool any_alive() const;
  void signal_all(int sig) const;
  bool capture_running(int camera) const;
  const Child* process_child(int block) const;
  /// Set when a child whose loss stops the run failed (the executive, a capture process, ...).
  const std::string& fatal() const noexcept { return fatal_; }
  const std::vector<Child>& list() const noexcept { return kids_; }
  int restarts() const;
  std::size_t reclaimed(int camera) const { return reclaimed_[static_cast<std::size_t>(camera)]; }

 private:
  pid_t spawn(const Child& c) const;
  pid_t spawn_bridge() const;
  void exited(Child& k, int status, bool stopping);
  const RunOptions& o_;
  PipelineShm& shm_;
  std::vector<std::unique_ptr<FramePool>>& pools_;
  const VisionAssets* assets_;
  const SignalWait& sig_;
  std::vector<Child> kids_;
  std::vector<std::size_t> reclaimed_;
  std::string fatal_;
};

/// "exited with status 3", "killed by signal Killed".
std::string describe_exit(int status);

/// [non-rt] The children a dead supervisor of region `pipeline_region` left running (a stopped
/// one ignores the parent-death signal): killed, and said. Only pids the region recorded whose
/// process is still one of reflex-vision's (`rv-*`, reflex-bridge) are touched. Returns how many.
std::size_t kill_orphans(const std::string& pipeline_region);

}  // namespace reflex::pipeline
