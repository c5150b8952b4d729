// TeamConfig resolution and profile loading; see team_config.hpp.
#include "linux_side/team/team_config.hpp"

#include "linux_side/pipeline/config.hpp"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace reflex::team {
namespace fs = std::filesystem;

namespace {

const char* env(const char* name) {
  const char* v = std::getenv(name);
  return v && *v ? v : nullptr;
}

Result<int> parse_int(const std::string& text, const std::string& where, int lo, int hi) {
  try {
    std::size_t pos = 0;
    const int v = std::stoi(text, &pos);
    if (pos != text.size() || v < lo || v > hi) throw std::out_of_range(text);
    return v;
  } catch (const std::exception&) {
    return fail(Errc::invalid_argument,
                where + ": '" + text + "' is not an integer in " + std::to_string(lo) + ".." + std::to_string(hi));
  }
}

fs::path exe_dir() {
  std::error_code ec;
  auto p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path(".") : p.parent_path();
}
}  // namespace

Result<std::string> default_profile_path(const std::string& name) {
  const fs::path e = exe_dir();
  const fs::path candidates[] = {fs::path("config/dds") / name,       e / "../config/dds" / name,
                                 e / "../../config/dds" / name,       e / "../../../config/dds" / name,
                                 e / "../share/reflex/dds" / name,    fs::path(REFLEX_SOURCE_DIR "/config/dds") / name};
  std::string tried;
  for (const auto& c : candidates) {
    std::error_code ec;
    if (fs::is_regular_file(c, ec)) return fs::weakly_canonical(c).string();
    tried += (tried.empty() ? "" : ", ") + c.lexically_normal().string();
  }
  return fail(Errc::not_found, "DDS profile '" + name + "' not found (tried " + tried +
                                   "); pass --profile FILE or set REFLEX_DDS_PROFILE");
}

Result<TeamConfig> resolve_team_config(const TeamOverrides& cli) {
  TeamConfig cfg;
  std::optional<Duration> lease_ms;  // an explicit lease in ms, from any source
  // 1. Robot config (lowest precedence of the explicit sources).
  std::string robot = !cli.robot_config.empty() ? cli.robot_config : (env("REFLEX_ROBOT_CONFIG") ? env("REFLEX_ROBOT_CONFIG") : "");
  if (!robot.empty()) {
    // The robot config through the pipeline's own reader: one meaning of `team:` everywhere.
    auto rc = pipeline::load_config(robot);
    if (!rc) return Unexpected<Error>{rc.error()};
    cfg.agent = rc->agent;
    const auto& t = rc->team;
    if (t.enabled) cfg.team = t.name;
    if (t.domain >= 0) cfg.domain = t.domain;
    if (!t.profile.empty()) cfg.profile = t.profile;
    if (!t.interface.empty()) cfg.interface = t.interface;
    if (t.period_ms > 0) cfg.period = std::chrono::milliseconds(t.period_ms);
    if (t.lease_ms > 0) lease_ms = std::chrono::milliseconds(t.lease_ms);
    if (t.lease_periods > 0) cfg.lease_periods = t.lease_periods;
    if (t.max_clock_skew_ms > 0) cfg.max_clock_skew = std::chrono::milliseconds(t.max_clock_skew_ms);
  }
  // 2. Environment.
  if (env("AGENT")) cfg.agent = env("AGENT");
  if (env("REFLEX_TEAM")) cfg.team = env("REFLEX_TEAM");
  if (env("REFLEX_DDS_PROFILE")) cfg.profile = env("REFLEX_DDS_PROFILE");
  if (env("REFLEX_DDS_INTERFACE")) cfg.interface = env("REFLEX_DDS_INTERFACE");
  if (env("REFLEX_DDS_DOMAIN")) {
    auto d = parse_int(env("REFLEX_DDS_DOMAIN"), "REFLEX_DDS_DOMAIN", 0, 230);
    if (!d) return Unexpected<Error>{d.error()};
    cfg.domain = *d;
  }
  if (env("REFLEX_TEAM_PERIOD_MS")) {
    auto d = parse_int(env("REFLEX_TEAM_PERIOD_MS"), "REFLEX_TEAM_PERIOD_MS", 10, 10000);
    if (!d) return Unexpected<Error>{d.error()};
    cfg.period = std::chrono::milliseconds(*d);
  }
  if (env("REFLEX_TEAM_LEASE_MS")) {
    auto d = parse_int(env("REFLEX_TEAM_LEASE_MS"), "REFLEX_TEAM_LEASE_MS", 10, 60000);
    if (!d) return Unexpected<Error>{d.error()};
    lease_ms = std::chrono::milliseconds(*d);
  }
  if (env("REFLEX_TEAM_LEASE_PERIODS")) {
    auto d = parse_int(env("REFLEX_TEAM_LEASE_PERIODS"), "REFLEX_TEAM_LEASE_PERIODS", 1, 100);
    if (!d) return Unexpected<Error>{d.error()};
    cfg.lease_periods = *d;
  }
  // 3. Command line.
  if (!cli.agent.empty()) cfg.agent = cli.agent;
  if (!cli.team.empty()) cfg.team = cli.team;
  if (!cli.profile.empty()) cfg.profile = cli.profile;
  if (!cli.interface.empty()) cfg.interface = cli.interface;
  if (cli.domain) cfg.domain = *cli.domain;
  if (cli.period_ms) cfg.period = std::chrono::milliseconds(*cli.period_ms);
  if (cli.lease_ms) lease_ms = std::chrono::milliseconds(*cli.lease_ms);
  if (cli.lease_periods) cfg.lease_periods = *cli.lease_periods;
  if (cli.max_clock_skew_ms) cfg.max_clock_skew = std::chrono::milliseconds(*cli.max_clock_skew_ms);

  if (cfg.domain < 0 || cfg.domain > 230) return fail(Errc::invalid_argument, "team domain " + std::to_string(cfg.domain) + " is outside 0..230");
  if (cfg.team.empty() || cfg.team.size() > 31) return fail(Errc::invalid_argument, "team name '" + cfg.team + "' must have 1..31 characters");
  if (cfg.period < std::chrono::milliseconds(10)) return fail(Errc::invalid_argument, "team period must be >= 10 ms");
  if (cfg.lease_periods < 1 || cfg.lease_periods > 100)
    return fail(Errc::invalid_argument, "team lease_periods " + std::to_string(cfg.lease_periods) + " is outside 1..100");
  if (cfg.max_clock_skew < std::chrono::milliseconds(1)) return fail(Errc::invalid_argument, "team max_clock_skew_ms must be >= 1");
  cfg.lease = lease_ms ? *lease_ms : cfg.period * cfg.lease_periods;
  if (cfg.lease < cfg.period) return fail(Errc::invalid_argument, "lease (" + std::to_string(to_ms(cfg.lease)) + " ms) must be at least one team period: a live agent would be reported lost between bursts");
  if (cfg.profile.empty()) {
    auto p = default_profile_path("loopback.xml");
    if (!p) return Unexpected<Error>{p.error()};
    cfg.profile = *p;
  }
  return cfg;
}

Result<std::string> load_profile(const TeamConfig& cfg) {
  std::ifstream in(cfg.profile);
  if (!in) return fail(Errc::not_found, "DDS profile " + cfg.profile + ": cannot read (pass --profile FILE or set REFLEX_DDS_PROFILE)");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size();) {
    if (text.compare(i, 2, "${") != 0) {
      out += text[i++];
      continue;
    }
    const auto close = text.find('}', i);
    if (close == std::string::npos) return fail(Errc::parse, cfg.profile + ": unterminated ${ at offset " + std::to_string(i));
    std::string name = text.substr(i + 2, close - i - 2), def;
    bool has_def = false;
    if (auto d = name.find(":-"); d != std::string::npos) {
      def = name.substr(d + 2);
      name.resize(d);
      has_def = true;
    }
    std::string value;
    if (name == "REFLEX_DDS_INTERFACE" && !cfg.interface.empty()) value = cfg.interface;
    else if (env(name.c_str())) value = env(name.c_str());
    else if (has_def) value = def;
    else return fail(Errc::invalid_argument, cfg.profile + ": ${" + name + "} is not set (export it, or give a default as ${" + name + ":-value})");
    out += value;
    i = close + 1;
  }
  return out;
}

}  // namespace reflex::team
