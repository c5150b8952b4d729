// reflex-bridge: one robot's (or the base station's) RTDB shared with its team over Cyclone DDS.
//   reflex-bridge [--agent NAME] [--team T] [--domain N] [--profile config/dds/loopback.xml] ...
// Prints a status table every --status-ms (or one JSON object per line with --json) until
// SIGINT/SIGTERM or --duration-s. Exit 1 with a message naming what to fix on a config error.
#include <CLI/CLI.hpp>

#include <csignal>
#include <cstdio>
#include <iostream>
#include <unistd.h>

#include "linux_side/team/bridge.hpp"
#include "linux_side/team/rtdb_store.hpp"
#include "linux_side/team/team_cli.hpp"
#include "linux_side/team/world_state.hpp"

namespace {
volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }
}  // namespace

int main(int argc, char** argv) {
  using namespace reflex;
  using namespace reflex::team;
  CLI::App app{"reflex-bridge: share this agent's RTDB items with the team over DDS (adaptive TDMA)"};
  TeamOverrides o;
  std::string rtdb_conf, rtdb_name;
  int status_ms = 1000;
  double duration_s = 0;
  bool json = false, no_adapt = false, quiet = false;
  app.add_option("--agent", o.agent, "agent name from rtdb.conf AGENTS (default: robot config, $AGENT)");
  add_team_options(app, o,
                   {"team name: DDS partition reflex.team.<T> (default: robot config, $REFLEX_TEAM, 'reflex')",
                    "robot config with agent: and team: {...} ($REFLEX_ROBOT_CONFIG)"});
  app.add_option("--rtdb-conf", rtdb_conf, "rtdb.conf (default: $REFLEX_RTDB_CONF or the installed one)");
  app.add_option("--rtdb-name", rtdb_name, "RTDB shm region (default: $REFLEX_RTDB_NAME or reflex.rtdb.<agent>)");
  app.add_option("--status-ms", status_ms, "status print interval (0: none)");
  app.add_option("--duration-s", duration_s, "stop after this many seconds (0: run until SIGINT/SIGTERM)");
  app.add_flag("--json", json, "one JSON status object per line instead of the table");
  app.add_flag("--no-adapt", no_adapt, "TDMA off: send on the period boundaries of the host clock, no re-synchronisation (the control configuration)");
  app.add_flag("--quiet", quiet, "no periodic status; one final status at exit");
  CLI11_PARSE(app, argc, argv);

  auto cfg = resolve_team_config(o);
  if (!cfg) {
    std::fprintf(stderr, "reflex-bridge: %s\n", cfg.error().message.c_str());
    return 1;
  }
  rtdb::OpenOptions ro;
  ro.config_path = rtdb_conf;
  ro.agent = cfg->agent;
  ro.region_name = rtdb_name;
  auto db = rtdb::Rtdb::open(ro);
  if (!db) {
    std::fprintf(stderr, "reflex-bridge: RTDB: %s\n", db.error().message.c_str());
    return 1;
  }
  cfg->agent = db->agents()[static_cast<std::size_t>(db->self())].name;
  RtdbStore store(*db);
  BridgeOptions bo;
  bo.adaptive = !no_adapt;
  // The world state (WORLD_BALL, WORLD_OBSTACLES in field coordinates) is composed from POSE and
  // the vision items right before each burst reads them.
  auto composer = WorldComposer::create(*db);
  if (composer) bo.before_burst = [&composer] { composer->update(); };
  auto bridge = Bridge::create(*cfg, schema_from_rtdb(*db, cfg->team), db->self(), store, bo);
  if (!bridge) {
    std::fprintf(stderr, "reflex-bridge: %s\n", bridge.error().message.c_str());
    return 1;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  if (!json && !quiet)
    std::printf("reflex-bridge: agent %s (%d), team %s, domain %d, profile %s, period %.0f ms (TDMA cycle %.0f ms), lease %.0f ms, RTDB %s\n",
                cfg->agent.c_str(), db->self(), cfg->team.c_str(), cfg->domain, cfg->profile.c_str(), to_ms(cfg->period),
                to_ms((*bridge)->cycle()), to_ms(cfg->lease), db->region_name().c_str());
  std::fflush(stdout);
  const TimePoint start = Clock::now();
  TimePoint next_status = start + std::chrono::milliseconds(status_ms);
  auto print = [&] {
    if (json) std::cout << (*bridge)->status_json().dump() << std::endl;
    else std::cout << (*bridge)->status_table() << std::flush;
  };
  // Sleeps in poll() until the next deadline (our slot, a lease expiry), at most until the next
  // status line and never longer than 200 ms (so SIGINT/SIGTERM and --duration-s are seen soon).
  while (!g_stop) {
    TimePoint wake = Clock::now() + std::chrono::milliseconds(200);
    if (status_ms > 0 && !quiet) wake = std::min(wake, next_status);
    (*bridge)->poll(std::max(Duration{0}, wake - Clock::now()));
    Clock::resync();  // non-RT loop: keeps the machine's shared Clock on CLOCK_MONOTONIC (rate-limited)
    const TimePoint now = Clock::now();
    if (duration_s > 0 && now - start >= std::chrono::duration<double>(duration_s)) break;
    if (status_ms > 0 && !quiet && now >= next_status) {
      print();
      next_status += std::chrono::milliseconds(status_ms);
      if (next_status < now) next_status = now + std::chrono::milliseconds(status_ms);
    }
  }
  if (quiet || status_ms == 0) print();
  return 0;
}
