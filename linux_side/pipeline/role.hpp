// What every process of a running pipeline shares: its arguments (RoleArgs, handed over by the
// supervisor's fork — config and vision assets are inherited, not reloaded) and one RoleContext
// that opens what the role needs (the pipeline region, a camera's frame pool as a reader or the
// writer, the RTDB, the assets) with one error message per failure, instead of each role
// repeating the same prologue. [init-only] throughout; the roles' loops are elsewhere.
#pragma once

#include <atomic>
#include <memory>
#include <optional>
#include <string>

#include "linux_side/pipeline/assets.hpp"
#include "linux_side/pipeline/config.hpp"
#include "linux_side/pipeline/runtime.hpp"
#include "linux_side/rtdb/rtdb.hpp"
#include "shared/frame_pool.hpp"

namespace reflex::pipeline {

struct RoleArgs {
  RobotConfig cfg;
  std::string camera;       // capture, mono, display
  std::string process;      // soft
  std::string record_dir;   // capture: also write a raw recording here
  const VisionAssets* assets = nullptr;  // loaded once by the supervisor (nullptr: the role loads them)
};

/// What a role asks its context to open.
struct RoleNeeds {
  int camera = -1;             // its camera's frame pool (-1: none)
  bool pool_writer = false;    // as the pool's writer (capture) instead of a registered reader
  bool rtdb = false;
  bool assets = false;
};

class RoleContext {
 public:
  /// Open what `needs` names for the role called `who` (messages start with it).
  static Result<std::unique_ptr<RoleContext>> open(const RoleArgs& a, const std::string& who, const RoleNeeds& needs);
  ~RoleContext();
  RoleContext(const RoleContext&) = delete;
  RoleContext& operator=(const RoleContext&) = delete;

  const RobotConfig& cfg;
  const std::string who;
  PipelineShm& shm() noexcept { return *shm_; }
  FramePool& pool() noexcept { return *pool_; }
  bool has_pool() const noexcept { return pool_.has_value(); }
  ReaderId reader() const noexcept { return reader_; }
  rtdb::Rtdb& db() noexcept { return *db_; }
  const VisionAssets& assets() const noexcept { return *assets_; }
  /// The header's stop word or SIGTERM: the role's loop ends.
  bool stopping() const noexcept;

 private:
  RoleContext(const RoleArgs& a, std::string w) : cfg(a.cfg), who(std::move(w)) {}
  std::optional<PipelineShm> shm_;
  std::optional<FramePool> pool_;
  ReaderId reader_ = 0;
  bool registered_ = false;
  std::optional<rtdb::Rtdb> db_;
  std::unique_ptr<VisionAssets> own_assets_;
  const VisionAssets* assets_ = nullptr;
};

/// Open the pipeline's RTDB (create it when absent), per cfg.
Result<rtdb::Rtdb> open_rtdb(const RobotConfig& cfg, bool create);

/// Print "<who>: <message>" on stderr and return the role's failure exit code (1).
int role_failed(const std::string& who, const Error& e);

/// Set by SIGTERM in a child (SIGINT is ignored: the supervisor coordinates Ctrl-C).
extern std::atomic<bool> g_child_stop;
/// Child signal set-up and parent-death signal.
void child_signals();

int run_capture(const RoleArgs& a);
int run_soft(const RoleArgs& a);
int run_monolithic(const RoleArgs& a);
int run_display(const RoleArgs& a);

}  // namespace reflex::pipeline
