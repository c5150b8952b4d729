// Trace analysis: the paper's tables from an activation trace. Table 1: response times (max, min,
// average, standard deviation per process); Table 3: inter-activation intervals (max, min,
// standard deviation) plus skipped frames and deadline misses. Also the Chrome/Perfetto trace
// JSON export and PNG histograms of inter-activation intervals (the paper's Figs. 5-8).
// Definitions: response = end - release; execution = end - start; interval = start(k) - start(k-1);
// deadline miss = response > period (implicit deadline); skipped frames = frames of its camera a
// process did not see beyond its period; skipped activations = its releases dropped while busy.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "linux_side/report/trace.hpp"
#include "shared/error.hpp"

namespace reflex::report {

struct Summary {
  std::uint64_t n = 0;
  double max_ms = 0, min_ms = 0, mean_ms = 0, sd_ms = 0;
};

struct ProcessReport {
  std::string name;
  std::string camera;
  int priority = 0;
  bool hard = false;
  double period_ms = 0;
  std::uint64_t activations = 0;
  Summary response;    // end - release (Table 1)
  Summary execution;   // end - start
  Summary latency;     // start - release
  Summary from_capture;  // start - the frame's capture stamp (V4L2: the driver's; pacing: trigger:
                         // the trigger edge; synthetic / recordings: the paced release)
  Summary interval;    // start(k) - start(k-1) (Table 3)
  std::uint64_t skipped_frames = 0;
  std::uint64_t skipped_activations = 0;
  std::uint64_t deadline_misses = 0;
  std::uint64_t found = 0;
  std::vector<double> intervals_ms;   // every interval, for histograms
  std::vector<double> responses_ms;
};

struct Report {
  std::string architecture;
  std::string note;
  double span_s = 0;                  // first start .. last end
  std::vector<ProcessReport> processes;  // sorted by decreasing priority (the paper's order), then name
  const ProcessReport* find(const std::string& name) const noexcept;
};

/// [non-rt] Compute the tables of a trace.
Report analyse(const Trace& t);

/// [non-rt] Table 1 (response times) as a readable table.
std::string format_table1(const Report& r);
/// [non-rt] Table 3 (inter-activation intervals, skipped frames, deadline misses).
std::string format_table3(const Report& r);
/// [non-rt] Both tables and the per-process details, for --json.
nlohmann::json to_json(const Report& r);

/// [non-rt] Chrome trace event format (loads in ui.perfetto.dev and chrome://tracing): one track
/// per process, a complete event per activation with its frame and flags.
nlohmann::json perfetto_json(const Trace& t);

/// [non-rt] Write one PNG histogram of inter-activation intervals per process plus a grid of all
/// (`<prefix>intervals.png`), with /usr/bin/python3 + matplotlib. Returns the files written.
Result<std::vector<std::string>> plot_intervals(const Report& r, const std::string& dir, const std::string& prefix);

/// [non-rt] Run a matplotlib script (`python3 SCRIPT DATA.json PREFIX`) on `data` with the files
/// named `<dir>/<prefix>...`; the script prints the files it wrote, one a line. The one way the
/// report draws PNGs.
Result<std::vector<std::string>> run_plot_script(const char* script, const nlohmann::json& data, const std::string& dir,
                                                 const std::string& prefix);

/// The experiment's comparison: monolithic processes vs modular tasks.
struct Comparison {
  double mono_interval_sd_ms = 0;        // worst (max) monolithic inter-activation stddev
  double hard_interval_sd_ms = 0;        // worst (max) modular hard-task inter-activation stddev
  double jitter_ratio = 0;               // mono / hard (paper: ~30 ms vs 2-3 ms)
  std::uint64_t mono_skipped_frames = 0;
  std::uint64_t hard_skipped_frames = 0;
  std::uint64_t hard_deadline_misses = 0;
  bool soft_jitter_ordered_by_priority = false;  // stddev non-decreasing with decreasing priority level
  std::vector<std::string> order_violations;
};
Comparison compare(const Report& monolithic, const Report& modular);
std::string format_comparison(const Comparison& c);
nlohmann::json to_json(const Comparison& c);

}  // namespace reflex::report
