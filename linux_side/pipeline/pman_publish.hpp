// The vision process table as a CAMBADA PMAN table (robot.yaml `pman: {key}`): every soft process
// (reflex's trackers and the external ones) is an entry with its dispatcher timing (period and
// phase in frames, deadline in microseconds). `reflex-pman show` and PMAN_query see it; PMAN_msgupd
// from any CAMBADA program (or `reflex-pman msgupd`) changes a process's period / phase / deadline
// on line: the supervisor's tick forwards the change to the process's dispatcher (TimingMailbox),
// which applies it at once or at the process's next activation and counts it. External processes
// attach to this table by name (pipeline/external.cpp).
#pragma once

#include <cstddef>
#include <memory>
#include <utility>
#include <vector>

#include "linux_side/pipeline/config.hpp"
#include "linux_side/pipeline/runtime.hpp"
#include "linux_side/pman/host.hpp"

namespace reflex::pipeline {

class PmanPublisher {
 public:
  /// [init-only] Create the table (cfg.pman.key) with the soft processes of the table.
  static Result<std::unique_ptr<PmanPublisher>> create(const RobotConfig& cfg, const std::vector<RuntimeProcess>& table,
                                                       PipelineShm& shm);
  /// [non-rt] Forward PMAN_msgupd changes to the dispatchers; mirror reflex's own processes'
  /// activations and deadline misses into the table.
  void tick();
  std::uint64_t forwarded() const noexcept { return forwarded_; }
  const std::string& name() const noexcept { return table_.name(); }

 private:
  PmanPublisher(pman::HostTable t, PipelineShm& shm) noexcept : table_(std::move(t)), shm_(&shm) {}
  struct Entry {
    int index;          // in the PMAN table
    std::size_t block;  // runtime process
    bool external;
  };
  pman::HostTable table_;
  PipelineShm* shm_;
  std::vector<Entry> entries_;
  std::uint64_t forwarded_ = 0;
};

}  // namespace reflex::pipeline
