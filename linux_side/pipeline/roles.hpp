// The processes of a running pipeline, each the main of `reflex-vision --role R` — the supervisor
// forks and calls the role directly (no exec: a child then pays neither the dynamic linking of
// the binary's ~260 libraries nor the config parse nor the asset loading, which it inherits
// from the supervisor copy-on-write); `--role` on the command line still works. ReadXC capture per camera, the RT executive hosting the
// hard tasks and the dispatcher, one soft tracker process per soft table row, the monolithic
// Frontvision/Omnivision loops, and the display. Each opens the supervisor's shm, marks itself
// ready, runs until the header's stop word (or SIGTERM), and returns a process exit code.
#pragma once

#include <atomic>
#include <string>

#include "linux_side/pipeline/config.hpp"
#include "linux_side/pipeline/work.hpp"

namespace reflex::pipeline {

struct RoleArgs {
  RobotConfig cfg;
  std::string camera;       // capture, mono, display
  std::string process;      // soft
  std::string record_dir;   // capture: also write a raw recording here
  const VisionAssets* assets = nullptr;  // loaded once by the supervisor (nullptr: the role loads them)
};

/// [init-only] The role's assets: `a.assets`, else loaded into `own`.
Result<const VisionAssets*> role_assets(const RoleArgs& a, std::unique_ptr<VisionAssets>& own);

int run_capture(const RoleArgs& a);
int run_executive(const RoleArgs& a);
int run_soft(const RoleArgs& a);
int run_monolithic(const RoleArgs& a);
int run_display(const RoleArgs& a);

/// Set by SIGTERM in a child (SIGINT is ignored: the supervisor coordinates Ctrl-C).
extern std::atomic<bool> g_child_stop;
/// [init-only] Child signal set-up and parent-death signal.
void child_signals();

}  // namespace reflex::pipeline
