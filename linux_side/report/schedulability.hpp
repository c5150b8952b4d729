// reflex-report --schedulability: from an activation trace, each process's execution-time
// distribution (p50, p99, p99.9, max of end - start) and a WCET estimate (max x margin); the
// response-time analysis with offsets (linux_side/sched) of the config's process table on its CPU
// assignment with those costs; the predicted worst-case response next to the measured one, the
// utilisation per CPU, the verdict and the worst interferer. Table (80 columns), JSON, and a PNG:
// one hyperperiod of the simulated schedule per CPU above the measured response-time histograms
// with the predicted bound drawn in. [non-rt]
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <utility>
#include <vector>

#include "linux_side/pipeline/config.hpp"
#include "linux_side/report/trace.hpp"
#include "linux_side/sched/config_model.hpp"
#include "linux_side/sched/rta.hpp"
#include "shared/error.hpp"

namespace reflex::report {

struct ExecDistribution {
  std::uint64_t n = 0;
  double p50_ms = 0, p99_ms = 0, p999_ms = 0, max_ms = 0;  // nearest rank
};

struct ProcessSchedulability {
  std::string name;
  int cpu = -1;                  // -1: not modelled (no cost)
  int priority = 0;
  bool hard = false;
  double period_ms = 0, deadline_ms = 0;
  ExecDistribution execution;    // end - start, from the trace
  double wcet_ms = 0;            // the cost analysed: max x margin (or the declared wcet_ms)
  bool declared = false;         // wcet_ms from the config (the process is not in the trace)
  double bound_ms = -1;          // predicted worst-case response; -1 unbounded / not modelled
  double bound_without_offsets_ms = -1;
  double measured_max_ms = 0;    // end - release, the largest in the trace
  std::uint64_t measured_over_bound = 0;  // activations whose response exceeded the bound
  bool meets = false;
  std::string worst_interferer;
  double interference_ms = 0;
  std::vector<double> responses_ms;
};

struct Schedulability {
  double margin = 1.2;
  long online_cpus = 1;
  std::string config;            // config file analysed ("" = the trace's own table)
  std::vector<ProcessSchedulability> processes;  // the trace's / config's order
  std::vector<sched::CpuLoad> cpus;
  std::vector<std::pair<int, double>> latency_ms;  // per CPU: the platform latency analysed (blocking)
  std::vector<std::string> notes;    // the model's assumptions, unmodelled parts
  bool schedulable = false;          // every modelled process meets its deadline
  std::vector<sched::TaskModel> models;  // what was analysed (for the timeline)
  sched::Costs costs;                    // the costs it was analysed with
};

/// [non-rt] The process table of a trace as a robot config (cameras, processes; default policy).
pipeline::RobotConfig config_from_trace(const Trace& t);

/// [non-rt] Analyse `t` against `cfg`'s process table and CPUs (`online` CPUs when policy.rt_cpus
/// is empty). Processes of the config are matched to the trace by name. With `latency`, the
/// platform's wake-up latency measured on each CPU (its hard tasks' worst start - release) is
/// analysed as blocking of every task there: the machine's own delays, which no table models.
Schedulability schedulability(const Trace& t, const pipeline::RobotConfig& cfg, double margin, long online, bool latency = true);

/// [non-rt] The execution-time table and the analysis table, each within 80 columns.
std::string format_schedulability(const Schedulability& s);
nlohmann::json to_json(const Schedulability& s);
/// [non-rt] `<dir>/schedulability.png`: timeline of one hyperperiod + response histograms.
Result<std::vector<std::string>> plot_schedulability(const Schedulability& s, const std::string& dir);

}  // namespace reflex::report
