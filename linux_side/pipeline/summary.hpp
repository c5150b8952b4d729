// The end of a run: the JSON summary (--json: per process, cameras, pools, restarts, RTDB, the
// ball items), the exit table for people, and the exit code — which says what went wrong:
//   0  the run was clean                       3  a hard task missed a deadline
//   1  a process the run needs failed          4  degraded: a soft tracker was given up on,
//      (the executive, a capture process)         RTDB writes failed, or records were lost
//   2  the configuration was refused (main)
// [non-rt].
#pragma once

#include <nlohmann/json.hpp>

#include <memory>
#include <string>
#include <vector>

#include "linux_side/pipeline/children.hpp"
#include "linux_side/pipeline/collector.hpp"
#include "linux_side/pipeline/health.hpp"
#include "linux_side/pipeline/supervisor.hpp"

namespace reflex::pipeline {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFault = 1;
inline constexpr int kExitConfig = 2;
inline constexpr int kExitHardMiss = 3;
inline constexpr int kExitDegraded = 4;

/// What the supervisor gathered on the way.
struct SummaryInputs {
  std::string fatal;                                       // why the run stopped early ("" = it did not)
  nlohmann::json ball_samples = nlohmann::json::array();   // the RTDB's ball items every 500 ms
  std::uint64_t clock_resyncs = 0;
  double duration_s = 0;
  int stop_signal = 0;                                     // SIGINT / SIGTERM / SIGHUP that stopped it
};

/// Append what a control process would read now: the RTDB's ball items.
void sample_balls(rtdb::Rtdb& db, nlohmann::json& samples);

/// Build the outcome: summary, exit table (opts.print_table), exit code and its message.
Result<RunOutcome> summarise(const RunOptions& o, const std::vector<RuntimeProcess>& table, PipelineShm& shm,
                             const std::vector<std::unique_ptr<FramePool>>& pools, rtdb::Rtdb& db, const Children& kids,
                             const HealthMonitor& health, const TraceCollector& collector, const SummaryInputs& in);

}  // namespace reflex::pipeline
