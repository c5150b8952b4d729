// ExecStatsReader: another process's view of a running executive — its tasks, their latest stats
// (consistent copies, never blocking the executive) and, for ONE reader per executive, the
// trace rings. Opens the "reflex.exec" region read/write (the ring's consumer index lives there).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "rt/executive/exec_layout.hpp"
#include "shared/error.hpp"
#include "shared/shm_region.hpp"

namespace reflex::exec {

struct TaskInfo {
  std::string name, module;
  int priority = 0, cpu = 0;
  bool event = false, best_effort = false;
  bool hosted = false;  // recorded in its host program's log (e.g. reflex-vision's pipeline region), not here
  Duration period{}, deadline{}, watchdog{};
};

class ExecStatsReader {
 public:
  /// [non-rt] Open the region of the executive named `shm_name` (ExecutiveConfig::shm_name).
  static Result<ExecStatsReader> open(const std::string& shm_name);
  std::size_t task_count() const noexcept { return infos_.size(); }
  const TaskInfo& info(std::size_t i) const noexcept { return infos_[i]; }
  /// [rt-safe] Latest stats of task i (false: hosted elsewhere, or no consistent copy).
  bool read(std::size_t i, ActivationStats& out) const noexcept { return logs_[i] && logs_[i]->read_stats(out); }
  bool best_effort() const noexcept { return header().best_effort != 0; }
  bool running() const noexcept { return header().running != 0; }
  bool creator_alive() const;
  int pid() const noexcept { return header().pid; }
  /// [non-rt] Trace consumer for task i (only one consumer per ring across all processes).
  bool try_pop_trace(std::size_t i, ActivationRecord& out) noexcept { return logs_[i] && logs_[i]->try_pop(out); }

 private:
  explicit ExecStatsReader(shm::Region r) : region_(std::move(r)) {}
  const ExecHeader& header() const noexcept { return *static_cast<const ExecHeader*>(region_.payload()); }
  shm::Region region_;
  std::vector<TaskInfo> infos_;
  std::vector<std::optional<ActivationLog>> logs_;
};

}  // namespace reflex::exec
