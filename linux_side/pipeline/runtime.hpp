// The running pipeline as every process of it sees it: which runtime processes exist for the
// configured architecture, the names of the shm regions, and a typed view of the pipeline region
// (layout.hpp). The supervisor creates; every child opens. [init-only] unless tagged otherwise.
#pragma once

#include <string>
#include <vector>

#include "linux_side/pipeline/config.hpp"
#include "linux_side/pipeline/layout.hpp"
#include "shared/error.hpp"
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

/// [init-only] The runtime table for cfg.architecture. Monolithic: "Frontvision" / "Omnivision"
/// (camera name capitalised + "vision"), each running all of its camera's trackers in table order.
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

class PipelineShm {
 public:
  /// [init-only] Supervisor: create and fill the static part.
  static Result<PipelineShm> create(const RobotConfig& cfg, const std::vector<RuntimeProcess>& table);
  /// [init-only] Children: open the running instance's region.
  static Result<PipelineShm> open(const RobotConfig& cfg);

  PipelineHeader& header() const noexcept { return *hdr_; }
  CameraBlock& camera(std::size_t i) const noexcept { return hdr_->cameras[i]; }
  ProcessBlock& process(std::size_t i) const noexcept { return hdr_->processes[i]; }
  std::size_t process_count() const noexcept { return hdr_->process_count; }
  /// [init-only] A handle on process i's rings (each handle used by one side only).
  SpscRing<ActivationRecord> activation_ring(std::size_t i) const noexcept;
  SpscRing<report::TraceRecord> trace_ring(std::size_t i) const noexcept;
  const shm::Region& region() const noexcept { return region_; }

 private:
  explicit PipelineShm(shm::Region r) noexcept;
  shm::Region region_;
  PipelineHeader* hdr_ = nullptr;
};

/// [rt-safe] Copy a name into a fixed char field, NUL-terminated.
template <std::size_t N>
void copy_name(char (&dst)[N], const std::string& s) noexcept {
  std::size_t i = 0;
  for (; i + 1 < N && i < s.size(); ++i) dst[i] = s[i];
  for (; i < N; ++i) dst[i] = '\0';
}

}  // namespace reflex::pipeline
