// TeamConfig: who we are on the team network (agent, team, DDS domain, profile, interface, period,
// lease), resolved from the command line, then the environment, then the robot config's `team:`
// section, then defaults. Errors name the file, line and key, or the variable, to fix.
#pragma once

#include <optional>
#include <string>

#include "shared/clock.hpp"
#include "shared/error.hpp"

namespace reflex::team {

struct TeamConfig {
  std::string agent;             // rtdb.conf agent name (robot1.., BASE_STATION)
  std::string team = "reflex";   // team name: DDS partition "reflex.team.<team>" and a sample field
  int domain = 0;                // DDS domain id (a tournament may also give each team its own)
  std::string profile;           // Cyclone XML profile file (config/dds/loopback.xml by default)
  std::string interface;         // network interface for ${REFLEX_DDS_INTERFACE} in the profile
  Duration period = std::chrono::milliseconds(100);  // team period (items without a period are sent once per period)
  int lease_periods = 3;                             // liveliness lease in team periods
  /// Liveliness lease: a team-mate silent this long (no beacon, no item) is lost. lease_periods x
  /// period unless a lease in ms was given explicitly (--lease-ms, lease_ms, REFLEX_TEAM_LEASE_MS).
  Duration lease = std::chrono::milliseconds(300);
  Duration max_clock_skew = std::chrono::seconds(30);  // source timestamps further off are refused

  std::string partition() const { return "reflex.team." + team; }
};

/// What the command line gave (empty / nullopt: not given).
struct TeamOverrides {
  std::string agent, team, profile, interface, robot_config;
  std::optional<int> domain;
  std::optional<int> period_ms, lease_ms, lease_periods, max_clock_skew_ms;
};

/// [non-rt] Resolve the configuration. Sources, first that sets a value wins:
///   command line; environment AGENT, REFLEX_TEAM, REFLEX_DDS_DOMAIN, REFLEX_DDS_PROFILE,
///   REFLEX_DDS_INTERFACE, REFLEX_TEAM_PERIOD_MS, REFLEX_TEAM_LEASE_PERIODS, REFLEX_TEAM_LEASE_MS;
///   the robot config (--robot-config or REFLEX_ROBOT_CONFIG: keys `agent` and `team: {name,
///   domain, profile, interface, period_ms, lease_periods, lease_ms, max_clock_skew_ms}`);
///   defaults (profile: default_profile_path("loopback.xml")). A lease in ms, from any source,
///   wins over lease_periods.
Result<TeamConfig> resolve_team_config(const TeamOverrides& cli);

/// [non-rt] Find config/dds/<name>: ./config/dds, then relative to the executable
/// (<exe>/../config/dds, <exe>/../../config/dds, <exe>/../../../config/dds, <exe>/../share/reflex/dds),
/// then the source tree. The error lists what was tried.
Result<std::string> default_profile_path(const std::string& name);

/// [non-rt] Read a Cyclone XML profile and expand ${VAR} and ${VAR:-default} from the config
/// (REFLEX_DDS_INTERFACE) and the environment, so one file serves every robot.
Result<std::string> load_profile(const TeamConfig& cfg);

}  // namespace reflex::team
