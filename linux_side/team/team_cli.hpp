// The command-line options every team tool (reflex-bridge, reflex-monitor) shares, bound to a
// TeamOverrides for resolve_team_config(). Guarantees: one spelling and one meaning per option
// across tools; an option left out (or --domain < 0, --period-ms <= 0) leaves its field unset.
#pragma once

#include <CLI/CLI.hpp>

#include "linux_side/team/team_config.hpp"

namespace reflex::team {

/// Help texts that differ by tool (what the team is for, what is read from the robot config).
struct TeamOptionHelp {
  const char* team;
  const char* robot_config;
};

/// [init-only] Adds --team, --domain, --profile, --interface, --robot-config, --period-ms,
/// --lease-periods, --lease-ms and --max-clock-skew-ms to
/// `app`, writing into `o` (which must outlive the parse).
inline void add_team_options(CLI::App& app, TeamOverrides& o, const TeamOptionHelp& help) {
  app.add_option("--team", o.team, help.team);
  app.add_option_function<int>(
      "--domain", [&o](const int& v) { if (v >= 0) o.domain = v; },
      "DDS domain id (default: robot config, $REFLEX_DDS_DOMAIN, 0)");
  app.add_option("--profile", o.profile, "Cyclone XML profile (default: config/dds/loopback.xml; $REFLEX_DDS_PROFILE)");
  app.add_option("--interface", o.interface, "network interface for ${REFLEX_DDS_INTERFACE} in the profile");
  app.add_option("--robot-config", o.robot_config, help.robot_config);
  app.add_option_function<int>(
      "--period-ms", [&o](const int& v) { if (v > 0) o.period_ms = v; }, "team period (default 100)");
  app.add_option_function<int>(
      "--lease-periods", [&o](const int& v) { if (v > 0) o.lease_periods = v; },
      "liveliness lease in team periods (default 3): a team-mate silent that long is lost");
  app.add_option_function<int>(
      "--lease-ms", [&o](const int& v) { if (v > 0) o.lease_ms = v; }, "liveliness lease in ms (overrides --lease-periods)");
  app.add_option_function<int>(
      "--max-clock-skew-ms", [&o](const int& v) { if (v > 0) o.max_clock_skew_ms = v; },
      "samples whose DDS source timestamp is further from our clock are refused (default 30000)");
}

}  // namespace reflex::team
