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

#include "linux_side/pipeline/preflight.hpp"
#include "linux_side/pipeline/role.hpp"
#include "linux_side/pipeline/signal_wait.hpp"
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
  int worst = kExitOk;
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
    if (r->exit_code == kExitFault) return r->exit_code;
    if (g_stop.load()) {  // a stop signal ends the experiment, not just this half of it
      std::fprintf(stderr, "reflex-vision: experiment stopped during the %s run; no comparison\n", to_string(arch));
      return std::max(r->exit_code, 1);
    }
    worst = std::max(worst, r->exit_code);  // misses are results of the experiment: reported, and in the exit code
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
  return worst;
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

/// The command line.
struct Cli {
  std::string config = "config/robot.yaml", architecture, experiment, record, trace, instance, role, camera, process;
  double duration = 0;
  std::uint64_t frames = 0;
  bool json = false, quiet = false, display = false;
};

void add_options(CLI::App& app, Cli& c) {
  app.add_option("--config", c.config, "robot configuration")->capture_default_str();
  app.add_option("--duration", c.duration, "run this many seconds (default: until Ctrl-C)")->check(CLI::PositiveNumber);
  app.add_option("--architecture", c.architecture, "modular | monolithic (overrides the config)");
  app.add_option("--experiment", c.experiment, "run an experiment: a name under config/experiments/ (e.g. paper) or a file");
  app.add_option("--record", c.record, "also write raw recordings of the cameras into this directory");
  app.add_option("--trace", c.trace, "write the activation trace to this file (read it with reflex-report)");
  app.add_option("--instance", c.instance, "shared-memory name prefix (overrides the config)");
  app.add_option("--frames", c.frames, "stop after this many frames per camera");
  app.add_flag("--display", c.display, "start the display process (window, or PNG snapshots without a display)");
  app.add_flag("--json", c.json, "print the run summary as JSON at exit");
  app.add_flag("--quiet", c.quiet, "no live status line");
  app.add_option("--role", c.role, "debugging: run one of the supervisor's processes on its own")->group("");
  app.add_option("--camera", c.camera, "debugging: camera of a capture/monolithic/display role")->group("");
  app.add_option("--process", c.process, "debugging: process of a soft role")->group("");
}

/// The config with the experiment overlay and the command line's overrides, validated.
Result<RobotConfig> configure(const Cli& c, std::string& overlay) {
  auto cfg = load_config(c.config);
  if (!cfg) return cfg;
  if (!c.experiment.empty()) {
    overlay = experiment_path(c.config, c.experiment);
    cfg = apply_overlay(std::move(*cfg), overlay);
    if (!cfg) return cfg;
  }
  if (!c.architecture.empty()) {
    if (c.architecture == "modular") cfg->architecture = Architecture::modular;
    else if (c.architecture == "monolithic") cfg->architecture = Architecture::monolithic;
    else return fail(Errc::invalid_argument, "--architecture: '" + c.architecture + "' is not modular or monolithic");
  }
  if (!c.instance.empty()) cfg->instance = c.instance;
  if (auto v = validate(*cfg); !v) return Unexpected<Error>{v.error()};
  return cfg;
}

}  // namespace

int main(int argc, char** argv) {
  catch_stop_signals();  // a role child replaces these (child_signals)
  CLI::App app{"reflex-vision: the real-time vision subsystem (Pedreiras et al. 2005, modular architecture)"};
  Cli c;
  add_options(app, c);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    (void)app.exit(e);  // prints what is wrong with the command line
    return kExitConfig;
  }
  std::string overlay;
  auto cfg = configure(c, overlay);
  if (!cfg) {
    std::fprintf(stderr, "reflex-vision: %s\n", cfg.error().message.c_str());
    return kExitConfig;
  }
  if (!c.role.empty()) {
    child_signals();
    return run_role(c.role, RoleArgs{*cfg, c.camera, c.process, c.record, nullptr});
  }
  // Everything that can be wrong with the inputs, before any region is made or child forked.
  auto pf = preflight(*cfg, self_exe(argv[0]));
  if (!pf) {
    std::fprintf(stderr, "reflex-vision: %s\n", pf.error().message.c_str());
    return kExitConfig;
  }
  for (const auto& w : pf->warnings) std::fprintf(stderr, "reflex-vision: warning: %s\n", w.c_str());
  RunOptions o;
  o.cfg = *cfg;
  o.self_exe = self_exe(argv[0]);
  o.run_role = &run_role;
  o.assets = pf->assets.get();
  o.duration = std::chrono::duration_cast<Duration>(std::chrono::duration<double>(c.duration));
  o.frame_budget = c.frames;
  o.record_dir = c.record;
  o.trace_file = c.trace.empty() ? cfg->trace_file : c.trace;
  o.status_line = !c.quiet && !c.json;
  o.display = c.display;
  if (!c.experiment.empty()) {
    if (!c.architecture.empty()) std::fprintf(stderr, "reflex-vision: --architecture is ignored by --experiment (it runs both)\n");
    return run_experiment(o, overlay);
  }
  if (!c.json) {
    std::printf("reflex-vision: %s architecture, instance '%s', %zu cameras, %zu processes (%s)\n", to_string(cfg->architecture),
                cfg->instance.c_str(), cfg->cameras.size(), cfg->processes.size(), cfg->file.c_str());
    std::fflush(stdout);
  }
  o.print_table = !c.json;
  auto r = run_supervisor(o);
  if (!r) {
    std::fprintf(stderr, "reflex-vision: %s\n", r.error().message.c_str());
    return kExitFault;
  }
  if (c.json) std::cout << r->summary.dump(2) << "\n";
  return r->exit_code;
}
