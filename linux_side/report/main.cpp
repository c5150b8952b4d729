// reflex-report TRACE: the paper's Table 1 (response times) and Table 3 (inter-activation
// intervals, skipped frames, deadline misses) from a reflex-vision trace; PNG histograms of the
// intervals (Figs. 5-8); a Perfetto/Chrome trace JSON for a timeline view; --json for machines.
// With --baseline MONO_TRACE it also compares a monolithic run against this (modular) one.
// With --schedulability: the response-time analysis of the process table (the trace's, or
// --config's) with the costs measured in the trace; exit 3 when it is not schedulable.
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>

#include "linux_side/report/analysis.hpp"
#include "linux_side/report/schedulability.hpp"

using namespace reflex::report;

namespace {

struct SchedArgs {
  std::string config, plots;
  double margin = 1.2;
  bool json = false, no_latency = false;
};

/// --schedulability: 0 schedulable, 2 the config does not load, 3 not schedulable.
int run_schedulability(const Trace& trace, const SchedArgs& a) {
  reflex::pipeline::RobotConfig cfg;
  if (a.config.empty()) {
    cfg = config_from_trace(trace);
  } else {
    auto c = reflex::pipeline::load_config(a.config);
    if (!c) {
      std::fprintf(stderr, "reflex-report: %s\n", c.error().message.c_str());
      return 2;
    }
    cfg = std::move(*c);
  }
  const long online = std::max(1L, ::sysconf(_SC_NPROCESSORS_ONLN));
  const auto s = schedulability(trace, cfg, a.margin, online, !a.no_latency);
  auto out = to_json(s);
  if (!a.json) std::cout << format_schedulability(s);
  if (!a.plots.empty()) {
    auto files = plot_schedulability(s, a.plots);
    if (!files) {
      std::fprintf(stderr, "reflex-report: %s\n", files.error().message.c_str());
      return 1;
    }
    if (files->empty()) {
      std::fprintf(stderr, "reflex-report: the plot script wrote no file\n");
      return 1;
    }
    out["plots"] = *files;
    if (!a.json) std::cout << "plot: " << files->front() << "\n";
  }
  if (a.json) std::cout << out.dump(2) << "\n";
  return s.schedulable ? 0 : 3;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"reflex-report: tables, histograms and a timeline from a reflex-vision trace"};
  std::string trace_path, baseline, plots, perfetto, prefix;
  bool json = false, sched = false;
  SchedArgs sa;
  app.add_option("trace", trace_path, "trace file written by reflex-vision (--trace)")->required();
  app.add_flag("--json", json, "print JSON instead of tables");
  app.add_option("--plots", plots, "write PNG histograms of inter-activation intervals into this directory");
  app.add_option("--prefix", prefix, "file name prefix for the plots (default: the architecture and '-')");
  app.add_option("--perfetto", perfetto, "write a Chrome/Perfetto trace JSON (open in ui.perfetto.dev)");
  app.add_option("--baseline", baseline, "monolithic trace to compare this modular trace against");
  app.add_flag("--schedulability", sched,
               "response-time analysis of the process table with the trace's execution times (exit 3: not schedulable)");
  app.add_option("--config", sa.config, "--schedulability: robot.yaml whose table and CPUs to analyse (default: the trace's table)");
  app.add_option("--margin", sa.margin, "--schedulability: WCET estimate = measured max x this")->check(CLI::Range(1.0, 100.0));
  app.add_flag("--no-latency", sa.no_latency,
               "--schedulability: leave out the platform latency measured on each CPU (analysed as blocking)");
  CLI11_PARSE(app, argc, argv);

  auto trace = read_trace(trace_path);
  if (!trace) {
    std::fprintf(stderr, "reflex-report: %s\n", trace.error().message.c_str());
    return 1;
  }
  if (sched) {
    sa.json = json;
    sa.plots = plots;
    return run_schedulability(*trace, sa);
  }
  const auto rep = analyse(*trace);
  nlohmann::json out = to_json(rep);
  if (!baseline.empty()) {
    auto mono = read_trace(baseline);
    if (!mono) {
      std::fprintf(stderr, "reflex-report: %s\n", mono.error().message.c_str());
      return 1;
    }
    const auto mrep = analyse(*mono);
    const auto cmp = compare(mrep, rep);
    out["baseline"] = to_json(mrep);
    out["comparison"] = to_json(cmp);
    if (!json) {
      std::cout << format_table1(mrep) << "\n" << format_table3(mrep) << "\n";
    }
    if (!json) std::cout << format_table1(rep) << "\n" << format_table3(rep) << "\n" << format_comparison(cmp);
  } else if (!json) {
    std::cout << format_table1(rep) << "\n" << format_table3(rep);
  }
  if (!plots.empty()) {
    auto files = plot_intervals(rep, plots, prefix.empty() ? rep.architecture + "-" : prefix);
    if (!files) {
      std::fprintf(stderr, "reflex-report: %s\n", files.error().message.c_str());
      return 1;
    }
    out["plots"] = *files;
    if (!json) std::cout << "\nplots: " << files->size() << " PNG files in " << plots << "\n";
  }
  if (!perfetto.empty()) {
    std::ofstream f(perfetto);
    if (!f) {
      std::fprintf(stderr, "reflex-report: cannot write %s\n", perfetto.c_str());
      return 1;
    }
    f << perfetto_json(*trace).dump();
    out["perfetto"] = perfetto;
    if (!json) std::cout << "timeline: " << perfetto << " (open in https://ui.perfetto.dev)\n";
  }
  if (json) std::cout << out.dump(2) << "\n";
  return 0;
}
