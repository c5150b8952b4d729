// reflex-vision: the vision subsystem of the robot, from config/robot.yaml. Without --role it is
// the supervisor (runs until Ctrl-C or --duration, with a live status line and a per-process
// table at exit); with --role it is one of the processes the supervisor starts. --experiment
// runs the paper's experiment: monolithic then modular on the same seeded input, both tables,
// the comparison and the figures.
#include <CLI/CLI.hpp>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "linux_side/pipeline/role.hpp"
#include "linux_side/pipeline/summary.hpp"
#include "linux_side/pipeline/supervisor.hpp"
#include "linux_side/report/analysis.hpp"
#include "linux_side/team/team_config.hpp"
#include "rt/tasks/camera_task.hpp"

using namespace reflex;
using namespace reflex::pipeline;

namespace {

std::string self_exe(const char* argv0) {
  std::error_code ec;
  auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(argv0) : p.string();
}

/// --experiment NAME: config/experiments/NAME.yaml beside the --config file; or a path.
std::string experiment_path(const std::string& config, const std::string& e) {
  if (e.find('/') != std::string::npos || e.ends_with(".yaml")) return e;
  return (std::filesystem::path(config).parent_path() / "experiments" / (e + ".yaml")).string();
}

int run_experiment(RunOptions o, const std::string& overlay_file) {
  auto& cfg = o.cfg;
  if (cfg.experiment.frames == 0) {
    std::fprintf(stderr, "reflex-vision: %s: experiment.frames: must be > 0 for an experiment\n", overlay_file.c_str());
    return 2;
  }
  const auto dir = cfg.experiment.output_dir;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  o.frame_budget = cfg.experiment.frames;
  nlohmann::json all;
  std::vector<report::Report> reps;
  for (auto arch : {Architecture::monolithic, Architecture::modular}) {
    cfg.architecture = arch;
    o.trace_file = dir + "/" + to_string(arch) + ".trace";
    RunOptions run = o;
    std::fprintf(stderr, "== experiment %s: %s, %llu frames per camera ==\n", overlay_file.c_str(), to_string(arch),
                 static_cast<unsigned long long>(cfg.experiment.frames));
    auto r = run_supervisor(run);
    if (!r) {
      std::fprintf(stderr, "reflex-vision: %s\n", r.error().message.c_str());
      return 1;
    }
    if (r->exit_code != 0) return r->exit_code;
    auto rep = report::analyse(r->trace);
    std::ofstream(dir + "/" + to_string(arch) + ".perfetto.json") << report::perfetto_json(r->trace).dump();
    auto plots = report::plot_intervals(rep, dir, std::string(to_string(arch)) + "-");
    if (!plots) std::fprintf(stderr, "reflex-vision: plots: %s\n", plots.error().message.c_str());
    all[to_string(arch)] = {{"report", report::to_json(rep)}, {"run", r->summary}};
    reps.push_back(std::move(rep));
    if (report::analyse(r->trace).processes.empty()) return 1;
  }
  const auto cmp = report::compare(reps[0], reps[1]);
  all["comparison"] = report::to_json(cmp);
  std::string text = report::format_table1(reps[0]) + "\n" + report::format_table3(reps[0]) + "\n" +
                     report::format_table1(reps[1]) + "\n" + report::format_table3(reps[1]) + "\n" +
                     report::format_comparison(cmp);
  std::ofstream(dir + "/tables.txt") << text;
  std::ofstream(dir + "/summary.json") << all.dump(2);
  std::printf("\n%s\nresults in %s/ (tables.txt, summary.json, *.trace, *-intervals.png, *.perfetto.json)\n", text.c_str(),
              dir.c_str());
  return 0;
}

int run_role(const std::string& role, const RoleArgs& ra) {
  if (role == "capture") return run_capture(ra);
  if (role == "executive") return tasks::run_executive_role(ra);
  if (role == "soft") return run_soft(ra);
  if (role == "monolithic") return run_monolithic(ra);
  if (role == "display") return run_display(ra);
  std::fprintf(stderr, "reflex-vision: unknown role '%s'\n", role.c_str());
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"reflex-vision: the real-time vision subsystem (Pedreiras et al. 2005, modular architecture)"};
  std::string config = "config/robot.yaml", architecture, experiment, record, trace, instance, role, camera, process;
  double duration = 0;
  std::uint64_t frames = 0;
  bool json = false, quiet = false, display = false;
  app.add_option("--config", config, "robot configuration")->capture_default_str();
  app.add_option("--duration", duration, "run this many seconds (default: until Ctrl-C)");
  app.add_option("--architecture", architecture, "modular | monolithic (overrides the config)");
  app.add_option("--experiment", experiment, "run an experiment: a name under config/experiments/ (e.g. paper) or a file");
  app.add_option("--record", record, "also write raw recordings of the cameras into this directory");
  app.add_option("--trace", trace, "write the activation trace to this file (read it with reflex-report)");
  app.add_option("--instance", instance, "shared-memory name prefix (overrides the config)");
  app.add_option("--frames", frames, "stop after this many frames per camera");
  app.add_flag("--display", display, "start the display process (window, or PNG snapshots without a display)");
  app.add_flag("--json", json, "print the run summary as JSON at exit");
  app.add_flag("--quiet", quiet, "no live status line");
  app.add_option("--role", role, "internal: run as one of the supervisor's processes")->group("");
  app.add_option("--camera", camera, "internal: camera of a capture/monolithic/display role")->group("");
  app.add_option("--process", process, "internal: process of a soft role")->group("");
  CLI11_PARSE(app, argc, argv);

  auto cfg = load_config(config);
  if (!cfg) {
    std::fprintf(stderr, "reflex-vision: %s\n", cfg.error().message.c_str());
    return 2;
  }
  std::string overlay;
  if (!experiment.empty()) {
    overlay = experiment_path(config, experiment);
    auto c = apply_overlay(std::move(*cfg), overlay);
    if (!c) {
      std::fprintf(stderr, "reflex-vision: %s\n", c.error().message.c_str());
      return 2;
    }
    cfg = std::move(c);
  }
  if (!architecture.empty()) {
    if (architecture == "modular") cfg->architecture = Architecture::modular;
    else if (architecture == "monolithic") cfg->architecture = Architecture::monolithic;
    else {
      std::fprintf(stderr, "reflex-vision: --architecture: '%s' is not modular or monolithic\n", architecture.c_str());
      return 2;
    }
  }
  if (!instance.empty()) cfg->instance = instance;
  if (auto v = validate(*cfg); !v) {
    std::fprintf(stderr, "reflex-vision: %s\n", v.error().message.c_str());
    return 2;
  }

  if (!role.empty()) {
    child_signals();
    RoleArgs ra{*cfg, camera, process, record, nullptr};
    return run_role(role, ra);
  }

  // GPIO lines (`gpio:`) are checked before anything starts: a missing chip or a busy line is a
  // start-up error naming it (the RT executive requests them again for good).
  if (!cfg->gpio.empty()) {
    if (auto g = hw::GpioSet::open(cfg->gpio); !g) {
      std::fprintf(stderr, "reflex-vision: %s: %s\n", cfg->file.c_str(), g.error().message.c_str());
      return 1;
    }
  }

  // `team:`: the bridge reads that section itself; check it here so a bad value stops us first.
  if (cfg->team.enabled) {
    team::TeamOverrides t;  // what the supervisor will pass reflex-bridge on its command line
    t.agent = cfg->agent;
    t.team = cfg->team.name;
    t.profile = cfg->team.profile;
    t.interface = cfg->team.interface;
    if (cfg->team.domain >= 0) t.domain = cfg->team.domain;
    if (cfg->team.period_ms > 0) t.period_ms = cfg->team.period_ms;
    if (cfg->team.lease_ms > 0) t.lease_ms = cfg->team.lease_ms;
    if (auto tc = team::resolve_team_config(t); !tc) {
      std::fprintf(stderr, "reflex-vision: %s\n", tc.error().message.c_str());
      return 2;
    }
    const std::string exe = self_exe(argv[0]);
    const std::string bridge = exe.substr(0, exe.rfind('/') + 1) + "reflex-bridge";
    if (::access(bridge.c_str(), X_OK) != 0) {
      std::fprintf(stderr, "reflex-vision: %s: team.name is set but %s is missing (build or install reflex-bridge)\n",
                   cfg->file.c_str(), bridge.c_str());
      return 2;
    }
  }

  RunOptions o;
  o.cfg = *cfg;
  o.self_exe = self_exe(argv[0]);
  o.run_role = &run_role;
  o.duration = std::chrono::duration_cast<Duration>(std::chrono::duration<double>(duration));
  o.frame_budget = frames;
  o.record_dir = record;
  o.trace_file = trace.empty() ? cfg->trace_file : trace;
  o.status_line = !quiet && !json;
  o.display = display;
  if (!experiment.empty()) {
    if (!architecture.empty()) std::fprintf(stderr, "reflex-vision: --architecture is ignored by --experiment (it runs both)\n");
    return run_experiment(o, overlay);
  }
  if (!json) {
    std::printf("reflex-vision: %s architecture, instance '%s', %zu cameras, %zu processes (%s)\n", to_string(cfg->architecture),
                cfg->instance.c_str(), cfg->cameras.size(), cfg->processes.size(), cfg->file.c_str());
    std::fflush(stdout);
  }
  o.print_table = !json;
  auto r = run_supervisor(o);
  if (!r) {
    std::fprintf(stderr, "reflex-vision: %s\n", r.error().message.c_str());
    return 1;
  }
  if (json) std::cout << r->summary.dump(2) << "\n";
  return r->exit_code;
}
