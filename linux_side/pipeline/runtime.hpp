// The running pipeline as every process of it sees it: which runtime processes exist for the
// configured architecture, the names of the shm regions, a typed view of the pipeline region
// (shared/pipeline_layout.hpp) and the camera dispatchers built from the process table. The
// supervisor creates; every child opens. [init-only] unless tagged otherwise.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "linux_side/pipeline/config.hpp"
#include "rt/dispatch/dispatcher.hpp"
#include "shared/activation.hpp"
#include "shared/error.hpp"
#include "shared/pipeline_layout.hpp"
#include "shared/shm_region.hpp"
#include "shared/spsc_ring.hpp"

namespace reflex::pipeline {

/// One process of the running system (modular: one per table row; monolithic: one per camera).
struct RuntimeProcess {
  std::string name;
  std::string tracker;              // monolithic: "all"
  int camera = 0;
  int priority = 0;
  Duration period{};
  Duration offset{};
  RuntimeKind kind = RuntimeKind::soft;
  std::vector<int> members;         // config process indices it runs (modular: itself)
};

/// The runtime table for cfg.architecture. Monolithic: "Frontvision" / "Omnivision" (camera name
/// capitalised + "vision"), each running all of its camera's trackers in table order.
std::vector<RuntimeProcess> runtime_table(const RobotConfig& cfg);

struct ShmNames {
  std::string pipeline;             // "<instance>.pipeline"
  std::vector<std::string> pools;   // "<instance>.frames.<camera>"
  std::string exec;                 // "<instance>.exec"
  std::string rtdb;                 // "" = the RTDB's default name (instance "reflex"), else "<instance>.rtdb.<agent>"
};
ShmNames shm_names(const RobotConfig& cfg);

/// Readers a camera's frame pool must admit: the processes that use it, the display, a spare for
/// a restarted process whose dead predecessor is not reclaimed yet.
std::uint32_t pool_readers(const RobotConfig& cfg, int camera);

/// A process's period and offset in frames of its camera (the config validator guarantees whole
/// frames; the dispatcher and the trackers count in frames).
struct FramePeriod {
  std::uint32_t period = 1, phase = 0;
};
FramePeriod frames_of(const RobotConfig& cfg, const ProcessConfig& p);

class PipelineShm {
 public:
  /// Supervisor: create and fill the static part.
  static Result<PipelineShm> create(const RobotConfig& cfg, const std::vector<RuntimeProcess>& table);
  /// Children: open the running instance's region; every offset in it is checked.
  static Result<PipelineShm> open(const RobotConfig& cfg);

  PipelineHeader& header() const noexcept { return *hdr_; }
  CameraBlock& camera(std::size_t i) const noexcept { return hdr_->cameras[i]; }
  ProcessBlock& process(std::size_t i) const noexcept { return hdr_->processes[i]; }
  std::size_t process_count() const noexcept { return hdr_->process_count; }
  /// A handle on process i's release ring (each handle used by one side only; soft processes).
  SpscRing<Release> release_ring(std::size_t i) const noexcept;
  /// Process i's activation log: to read its stats or collect its trace (attach), or to record
  /// into it as its one writer (take_over: a restarted process continues its predecessor's counts).
  ActivationLog log(std::size_t i) const noexcept;
  ActivationLog take_over_log(std::size_t i) const noexcept;
  const shm::Region& region() const noexcept { return region_; }

 private:
  explicit PipelineShm(shm::Region r) noexcept;
  Result<void> check() const;
  shm::Region region_;
  PipelineHeader* hdr_ = nullptr;
};

/// The dispatcher of one camera: its soft processes as targets. Owns the ring handles it
/// pushes into; hand it to the camera's hard-task module.
struct CameraDispatch {
  dispatch::Dispatcher dispatcher;
  std::vector<std::unique_ptr<SpscRing<Release>>> rings;  // stable addresses for the targets
  std::vector<std::size_t> processes;                     // runtime process index per target
};
/// Build camera `camera`'s dispatcher from the table (modular architecture).
Result<std::unique_ptr<CameraDispatch>> make_camera_dispatch(const RobotConfig& cfg, const std::vector<RuntimeProcess>& table,
                                                              const PipelineShm& shm, int camera);

}  // namespace reflex::pipeline
