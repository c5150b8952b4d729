// reflex-plan --config robot.yaml [--trace T]: chooses the processes' offsets (whole frames of
// their camera) that minimise the predicted worst-case response (or, --objective load, the peak
// cost released at one frame), optionally with deadline-monotonic priorities, shows the before /
// after prediction and writes a robot.yaml overlay (--out). Costs: the trace's measured maxima x
// --margin, else each process's declared wcet_ms; the capture processes' cameras.*.capture_wcet_ms.
// Exit: 0 the planned table is schedulable, 3 it is not, 2 bad input.
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "linux_side/report/schedulability.hpp"
#include "linux_side/sched/plan.hpp"

using namespace reflex;

namespace {

/// The costs the plan uses, or an error naming what has none.
Result<sched::Costs> costs_of(const pipeline::RobotConfig& cfg, const std::string& trace_path, double margin, long online) {
  sched::Costs c;
  if (!trace_path.empty()) {
    auto t = report::read_trace(trace_path);
    if (!t) return Unexpected<Error>{t.error()};
    c = report::schedulability(*t, cfg, margin, online).costs;  // the report's costs and platform latency
  } else {
    for (const auto& cam : cfg.cameras) c.capture.push_back(cam.capture_wcet);
    for (const auto& p : cfg.processes) c.process.push_back(p.wcet);
  }
  std::string none;
  for (std::size_t i = 0; i < cfg.processes.size(); ++i)
    if (c.process[i] <= Duration::zero()) none += (none.empty() ? "" : ", ") + cfg.processes[i].name;
  if (!none.empty())
    return fail(Errc::invalid_argument, "no cost for " + none + ": give --trace (a reflex-vision trace) or wcet_ms in the process table");
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"reflex-plan: offsets (and priorities) for a robot.yaml process table, from the response-time analysis"};
  std::string config, trace, out, priorities = "table", objective = "response";
  double margin = 1.2;
  app.add_option("--config", config, "robot.yaml to plan")->required();
  app.add_option("--trace", trace, "reflex-vision trace whose execution times are the costs (default: wcet_ms)");
  app.add_option("--priorities", priorities, "table (keep) | dm (deadline-monotonic for the soft processes)")
      ->check(CLI::IsMember({"table", "dm"}));
  app.add_option("--objective", objective, "response (worst response / deadline) | load (peak cost per frame)")
      ->check(CLI::IsMember({"response", "load"}));
  app.add_option("--margin", margin, "WCET estimate = measured max x this (with --trace)")->check(CLI::Range(1.0, 100.0));
  app.add_option("--out", out, "write the overlay here (default: print it)");
  CLI11_PARSE(app, argc, argv);

  auto cfg = pipeline::load_config(config);
  if (!cfg) {
    std::fprintf(stderr, "reflex-plan: %s\n", cfg.error().message.c_str());
    return 2;
  }
  const long online = std::max(1L, ::sysconf(_SC_NPROCESSORS_ONLN));
  auto costs = costs_of(*cfg, trace, margin, online);
  if (!costs) {
    std::fprintf(stderr, "reflex-plan: %s\n", costs.error().message.c_str());
    return 2;
  }
  const auto p = sched::plan(*cfg, *costs, online, objective == "load" ? sched::Objective::load : sched::Objective::response,
                             priorities == "dm");
  std::cout << sched::describe(p);
  if (!trace.empty())
    std::printf("costs: the execution times of %s, max x %.2f, and its platform latency (reflex-report --schedulability)\n",
                trace.c_str(), margin);
  else std::printf("costs: the process table's wcet_ms\n");
  namespace fs = std::filesystem;
  const auto dir = out.empty() ? fs::current_path() : fs::absolute(out).parent_path();
  // the base beside or above the overlay by a relative path (the overlay moves with the config
  // folder), else absolute
  auto base = fs::relative(fs::absolute(config), dir);
  if (base.empty() || base.string().rfind("../../..", 0) == 0) base = fs::absolute(config).lexically_normal();
  const auto yaml = sched::overlay_yaml(p.after, base.string());
  if (out.empty()) {
    std::cout << "\n" << yaml;
  } else {
    std::ofstream f(out);
    if (!(f << yaml)) {
      std::fprintf(stderr, "reflex-plan: cannot write %s\n", out.c_str());
      return 2;
    }
    std::cout << "overlay: " << out << "\n";
  }
  return p.after_analysis.schedulable() ? 0 : 3;
}
