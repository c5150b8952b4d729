// reflex-report TRACE: the paper's Table 1 (response times) and Table 3 (inter-activation
// intervals, skipped frames, deadline misses) from a reflex-vision trace; PNG histograms of the
// intervals (Figs. 5-8); a Perfetto/Chrome trace JSON for a timeline view; --json for machines.
// With --baseline MONO_TRACE it also compares a monolithic run against this (modular) one.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <fstream>
#include <iostream>

#include "linux_side/report/analysis.hpp"

using namespace reflex::report;

int main(int argc, char** argv) {
  CLI::App app{"reflex-report: tables, histograms and a timeline from a reflex-vision trace"};
  std::string trace_path, baseline, plots, perfetto, prefix;
  bool json = false;
  app.add_option("trace", trace_path, "trace file written by reflex-vision (--trace)")->required();
  app.add_flag("--json", json, "print JSON instead of tables");
  app.add_option("--plots", plots, "write PNG histograms of inter-activation intervals into this directory");
  app.add_option("--prefix", prefix, "file name prefix for the plots (default: the architecture and '-')");
  app.add_option("--perfetto", perfetto, "write a Chrome/Perfetto trace JSON (open in ui.perfetto.dev)");
  app.add_option("--baseline", baseline, "monolithic trace to compare this modular trace against");
  CLI11_PARSE(app, argc, argv);

  auto trace = read_trace(trace_path);
  if (!trace) {
    std::fprintf(stderr, "reflex-report: %s\n", trace.error().message.c_str());
    return 1;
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
