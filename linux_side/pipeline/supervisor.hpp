// The supervisor of reflex-vision: refuses to start over a running instance, creates the shared
// memory (pipeline control region, one frame pool per camera, the RTDB), forks every process of
// the architecture (children.hpp), releases the cameras on a common start time, collects the
// activation records (collector.hpp), writes VISION_HEALTH and the live status line (health.hpp),
// restarts soft processes that die, stops everything on SIGINT/SIGTERM/SIGHUP, --duration or
// the frame budget, prints the per-process table and removes its shm. [non-rt] throughout: it is
// the one process that may allocate and log freely.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "linux_side/pipeline/config.hpp"
#include "linux_side/pipeline/role.hpp"
#include "linux_side/report/trace.hpp"
#include "shared/error.hpp"

namespace reflex::pipeline {

/// Runs one role in a forked child (main.cpp's dispatch to run_capture, run_soft, ...).
using RoleMain = int (*)(const std::string& role, const RoleArgs& args);

struct RunOptions {
  RobotConfig cfg;
  std::string self_exe;                 // this binary (reflex-bridge is exec'd from beside it)
  RoleMain run_role = nullptr;          // a forked child runs its role with the supervisor's config and assets
  const VisionAssets* assets = nullptr; // loaded by the start-up checks (nullptr: run_supervisor loads them)
  Duration duration{};                  // 0: until SIGINT/SIGTERM (or the frame budget)
  std::uint64_t frame_budget = 0;       // capture stops after this many frames per camera (0: none)
  std::string record_dir;               // capture processes also write raw recordings here
  std::string trace_file;               // write the activation trace here (empty: none)
  bool status_line = true;              // live status on stderr
  bool print_table = true;              // per-process table at exit on stdout
  bool display = false;                 // start the display process (also: cfg.display.enabled)
};

struct RunOutcome {
  int exit_code = 0;
  report::Trace trace;
  nlohmann::json summary;               // per process counters, cameras, pools, restarts, rt status
};

/// [non-rt] Run the whole subsystem until it is told to stop. Returns an error before anything
/// was started (another instance running, shm cannot be created, ...).
Result<RunOutcome> run_supervisor(const RunOptions& opts);

/// [non-rt] Set by SIGINT/SIGTERM in the supervisor (the handlers are installed by run_supervisor).
void request_stop() noexcept;

}  // namespace reflex::pipeline
