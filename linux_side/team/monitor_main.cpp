// reflex-monitor: team-wide monitoring, refreshing in the terminal like top. Subscribes to a team
// (never publishes) and shows every agent, every shared item and each robot's vision health, with
// out-of-bound values highlighted (ANSI colours when stdout is a terminal).
//   reflex-monitor [--team T] [--domain N] [--profile FILE] [--interval-ms 500] [--json] [--once]
#include <CLI/CLI.hpp>

#include <csignal>
#include <cstdio>
#include <iostream>
#include <unistd.h>

#include "linux_side/pipeline/config.hpp"
#include "linux_side/team/rtdb_store.hpp"
#include "linux_side/team/team_cli.hpp"
#include "linux_side/team/team_view.hpp"

namespace {
volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }
}  // namespace

int main(int argc, char** argv) {
  using namespace reflex;
  using namespace reflex::team;
  CLI::App app{"reflex-monitor: watch a team's agents, shared RTDB items and vision health over DDS"};
  TeamOverrides o;
  std::string rtdb_conf;
  int interval_ms = 500, wait_ms = 1500;
  double duration_s = 0;
  bool json = false, once = false, color_flag = false, no_color = false;
  add_team_options(app, o,
                   {"team to watch (default: robot config, $REFLEX_TEAM, 'reflex')",
                    "robot config: team: {...} and the process table (task periods)"});
  app.add_option("--rtdb-conf", rtdb_conf, "rtdb.conf with the team's items (default: $REFLEX_RTDB_CONF or the installed one)");
  app.add_option("--interval-ms", interval_ms, "refresh interval");
  app.add_option("--wait-ms", wait_ms, "with --once: how long to listen before the snapshot");
  app.add_option("--duration-s", duration_s, "stop after this many seconds (0: until Ctrl-C)");
  app.add_flag("--json", json, "one JSON object per refresh");
  app.add_flag("--once", once, "one snapshot, then exit");
  app.add_flag("--color", color_flag, "ANSI colours even when stdout is not a terminal");
  app.add_flag("--no-color", no_color, "no ANSI colours");
  CLI11_PARSE(app, argc, argv);
  o.agent = "monitor";
  auto cfg = resolve_team_config(o);
  if (!cfg) {
    std::fprintf(stderr, "reflex-monitor: %s\n", cfg.error().message.c_str());
    return 1;
  }
  std::string conf_path = rtdb_conf;
  if (conf_path.empty()) {
    auto p = rtdb::default_config_path();
    if (!p) {
      std::fprintf(stderr, "reflex-monitor: %s\n", p.error().message.c_str());
      return 1;
    }
    conf_path = *p;
  }
  auto rc = rtdb::load_config(conf_path, rtdb::TypeRegistry::builtin());
  if (!rc) {
    std::fprintf(stderr, "reflex-monitor: %s\n", rc.error().message.c_str());
    return 1;
  }
  ViewBounds bounds;
  // Task periods for the max-interval bound: the robot config's process table, when given.
  std::string robot = !o.robot_config.empty() ? o.robot_config : (std::getenv("REFLEX_ROBOT_CONFIG") ? std::getenv("REFLEX_ROBOT_CONFIG") : "");
  if (!robot.empty()) {
    auto rcfg = reflex::pipeline::load_config(robot);
    if (!rcfg) {
      std::fprintf(stderr, "reflex-monitor: %s\n", rcfg.error().message.c_str());
      return 1;
    }
    for (const auto& p : rcfg->processes) bounds.task_period[p.name] = p.period;
  }
  auto view = TeamView::create(*cfg, schema_from_config(*rc, cfg->team), bounds);
  if (!view) {
    std::fprintf(stderr, "reflex-monitor: %s\n", view.error().message.c_str());
    return 1;
  }
  const bool tty = isatty(STDOUT_FILENO);
  const bool color = !no_color && (color_flag || tty);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const TimePoint start = Clock::now();
  TimePoint next = start + std::chrono::milliseconds(once ? wait_ms : interval_ms);
  if (!json && !once && !tty) std::printf("reflex-monitor: team %s, refresh every %d ms\n", cfg->team.c_str(), interval_ms);
  while (!g_stop) {
    (*view)->poll(std::chrono::milliseconds(20));
    const TimePoint now = Clock::now();
    if (now < next) continue;
    if (json) {
      std::cout << (*view)->snapshot().dump() << std::endl;
    } else {
      if (tty && !once) std::cout << "\x1b[H\x1b[2J";  // like top: redraw from the top-left
      std::cout << (*view)->render(color) << std::flush;
      if (!tty && !once) std::cout << "\n";
    }
    if (once) break;
    if (duration_s > 0 && now - start >= std::chrono::duration<double>(duration_s)) break;
    next += std::chrono::milliseconds(interval_ms);
    if (next < now) next = now + std::chrono::milliseconds(interval_ms);
  }
  return 0;
}
