// reflex-monitor: team-wide monitoring. Subscribes to a team (never publishes) and shows every
// agent, every shared item, each robot's vision health and world state, with out-of-bound
// values highlighted: in the terminal (refreshing like top, 80 columns unless --wide), as JSON,
// and/or as a live web page (--web). Records what it receives (--record game.mcap) and replays a
// recording into the same views (--replay game.mcap --speed X, seek from the page).
//   reflex-monitor [--team T] [--domain N] [--web [ADDR:]PORT] [--record F.mcap] [--json] [--once]
//   reflex-monitor --replay F.mcap [--speed 2] [--start-s 10] [--web ...]
// Exit 1: bad configuration; 2: the recording or replay lost samples (counted and printed).
#include <CLI/CLI.hpp>

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <thread>
#include <unistd.h>

#include "linux_side/pipeline/config.hpp"
#include "linux_side/config/yaml_reader.hpp"
#include "linux_side/team/rtdb_store.hpp"
#include "linux_side/team/team_cli.hpp"
#include "linux_side/team/team_log.hpp"
#include "linux_side/team/team_view.hpp"
#include "linux_side/team/web_view.hpp"

namespace {
volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

using namespace reflex;
using namespace reflex::team;

// The field's dimensions for the page (config/field.yaml, the synthetic field's own file), read
// with the project's one YAML reader. A bad file is reported (file:line:key) and the page draws
// the default 18 x 12 m field.
nlohmann::json load_field(const std::string& path) {
  nlohmann::json f;
  std::error_code ec;
  if (path.empty() || !std::filesystem::is_regular_file(path, ec)) return f;
  auto doc = config::Document::load_file(path);
  auto r = doc ? config::guard(path, [&] {
    const auto root = doc->root();
    if (const auto field = root["field"])
      for (const char* k : {"length", "width", "margin", "centre_circle_radius", "goal_area_depth", "goal_area_width",
                            "penalty_area_depth", "penalty_area_width"})
        if (const auto v = field[k]) f[k] = v.number(0, 1000);
    if (const auto goals = root["goals"])
      if (const auto w = goals["width"]) f["goal_width"] = w.number(0, 100);
  }) : Result<void>(Unexpected<Error>{doc.error()});
  if (!r) {
    std::fprintf(stderr, "reflex-monitor: %s (the page draws the default 18 x 12 m field)\n", r.error().message.c_str());
    return nlohmann::json{};
  }
  return f;
}

std::string default_field_path() {
  for (const std::string p : {"config/field.yaml", REFLEX_SOURCE_DIR "/config/field.yaml"}) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(p, ec)) return p;
  }
  return {};
}

// Replay position and controls, shared with the web server's threads.
struct ReplayClock {
  std::mutex mu;
  bool paused = false;
  double speed = 1;
  std::uint64_t pos_ns = 0, begin_ns = 0, end_ns = 0;
  TimePoint last_wall = Clock::now();

  std::uint64_t tick() {
    std::lock_guard lk(mu);
    const TimePoint now = Clock::now();
    if (!paused) {
      const double adv = static_cast<double>(std::chrono::duration_cast<std::chrono::nanoseconds>(now - last_wall).count()) * speed;
      pos_ns = std::min(end_ns, pos_ns + static_cast<std::uint64_t>(adv));
    }
    last_wall = now;
    return pos_ns;
  }
  std::string control(const std::string& cmd, double v) {
    std::lock_guard lk(mu);
    if (cmd == "pause") paused = true;
    else if (cmd == "play") paused = false;
    else if (cmd == "speed") {
      if (!(v > 0 && v <= 100)) return "speed must be in (0, 100]";
      speed = v;
    } else if (cmd == "seek") {
      if (!(v >= 0)) return "seek: seconds from the start, >= 0";
      const double span = static_cast<double>(end_ns - begin_ns);
      pos_ns = v * 1e9 >= span ? end_ns : begin_ns + static_cast<std::uint64_t>(v * 1e9);
    } else {
      return "unknown command '" + cmd + "' (pause, play, speed, seek)";
    }
    return {};
  }
  nlohmann::json json() {
    std::lock_guard lk(mu);
    auto s = [](std::uint64_t ns) { return static_cast<double>(ns) / 1e9; };
    return {{"paused", paused}, {"speed", speed}, {"begin_s", s(begin_ns)}, {"end_s", s(end_ns)}, {"position_s", s(pos_ns)},
            {"ended", pos_ns >= end_ns}};
  }
};
struct Args {
  TeamOverrides o;
  std::string rtdb_conf, web, web_token, record, replay, field_path = default_field_path();
  int interval_ms = 500, wait_ms = 1500;
  double duration_s = 0, speed = 1, start_s = 0;
  bool json = false, once = false, color_flag = false, no_color = false, wide = false, quiet = false, web_on = false;
};

void add_options(CLI::App& app, Args& a) {
  add_team_options(app, a.o,
                   {"team to watch (default: robot config, $REFLEX_TEAM, 'reflex')",
                    "robot config: team: {...} and the process table (task periods)"});
  app.add_option("--rtdb-conf", a.rtdb_conf, "rtdb.conf with the team's items (default: $REFLEX_RTDB_CONF or the installed one)");
  app.add_option("--interval-ms", a.interval_ms, "refresh interval");
  app.add_option("--wait-ms", a.wait_ms, "with --once: how long to listen before the snapshot");
  app.add_option("--duration-s", a.duration_s, "stop after this many seconds (0: until Ctrl-C)");
  app.add_flag("--json", a.json, "one JSON object per refresh");
  app.add_flag("--once", a.once, "one snapshot, then exit");
  app.add_flag("--wide", a.wide, "every column (the default table fits 80 columns)");
  app.add_flag("--quiet", a.quiet, "no terminal table (with --web or --record)");
  app.add_flag("--color", a.color_flag, "ANSI colours even when stdout is not a terminal");
  app.add_flag("--no-color", a.no_color, "no ANSI colours");
  app.add_option("--web", a.web, "serve the live page on [ADDR:]PORT (default 127.0.0.1:8765; other addresses need the printed token)")
      ->expected(0, 1)
      ->default_str("127.0.0.1:8765");
  app.add_option("--web-token", a.web_token, "token for --web (generated when the address is not loopback)");
  app.add_option("--field", a.field_path, "field dimensions for the page (config/field.yaml)");
  app.add_option("--record", a.record, "write every team sample with its reception time to this MCAP file");
  app.add_option("--replay", a.replay, "replay an MCAP recording instead of listening");
  app.add_option("--speed", a.speed, "replay speed (1 = as recorded)")->check(CLI::Range(0.01, 100.0));
  app.add_option("--start-s", a.start_s, "replay from this many seconds into the recording");
}

// Everything the loop runs with. Members are destroyed in reverse order: the web server first,
// then the recorder (its file closed by finish()), then the view.
struct Monitor {
  TeamConfig cfg;
  std::unique_ptr<TeamView> view;
  std::optional<Replayer> player;
  ReplayClock rclock;
  std::unique_ptr<Recorder> recorder;
  std::unique_ptr<WebView> web;
  nlohmann::json field;
};

// The team configuration, rtdb.conf and the robot config's task periods -> the view (live or
// offline for a replay). An error message names what to fix.
Result<void> open_view(const Args& a, Monitor& m) {
  TeamOverrides o = a.o;
  o.agent = "monitor";
  auto cfg = resolve_team_config(o);
  if (!cfg) return Unexpected<Error>{cfg.error()};
  m.cfg = *cfg;
  std::string conf_path = a.rtdb_conf;
  if (conf_path.empty()) {
    auto p = rtdb::default_config_path();
    if (!p) return Unexpected<Error>{p.error()};
    conf_path = *p;
  }
  auto rc = rtdb::load_config(conf_path, rtdb::TypeRegistry::builtin());
  if (!rc) return Unexpected<Error>{rc.error()};
  ViewBounds bounds;
  // Task periods for the max-interval bound: the robot config's process table, when given.
  const char* env_robot = std::getenv("REFLEX_ROBOT_CONFIG");
  const std::string robot = !o.robot_config.empty() ? o.robot_config : (env_robot ? env_robot : "");
  if (!robot.empty()) {
    auto rcfg = reflex::pipeline::load_config(robot);
    if (!rcfg) return Unexpected<Error>{rcfg.error()};
    for (const auto& p : rcfg->processes) bounds.task_period[p.name] = p.period;
  }
  if (a.replay.empty()) {
    auto v = TeamView::create(m.cfg, schema_from_config(*rc, m.cfg.team), bounds);
    if (!v) return Unexpected<Error>{v.error()};
    m.view = std::move(*v);
    return {};
  }
  auto p = Replayer::open(a.replay);
  if (!p) return Unexpected<Error>{p.error()};
  m.player.emplace(std::move(*p));
  m.rclock.begin_ns = m.player->begin_ns();
  m.rclock.end_ns = m.player->end_ns();
  m.rclock.speed = a.speed;
  if (auto e = m.rclock.control("seek", std::max(0.0, a.start_s)); !e.empty()) return fail(Errc::invalid_argument, "--start-s: " + e);
  m.view = TeamView::create_offline(m.cfg, schema_from_config(*rc, m.cfg.team), bounds);
  return {};
}

// The recorder and the web server, when asked for.
Result<void> open_outputs(const Args& a, Monitor& m) {
  if (!a.record.empty()) {
    if (m.player) return fail(Errc::invalid_argument, "--record and --replay together: record while listening, replay a recording");
    auto r = Recorder::create(a.record, m.cfg);
    if (!r) return fail(Errc::io, "--record: " + r.error().message);
    m.recorder = std::move(*r);
    m.view->set_sink(m.recorder.get());
  }
  if (a.web_on) {
    auto wo = parse_web_address(a.web.empty() ? "127.0.0.1:8765" : a.web);
    if (!wo) return Unexpected<Error>{wo.error()};
    wo->token = a.web_token;
    if (m.player) wo->control = [&m](const std::string& cmd, double v) { return m.rclock.control(cmd, v); };
    auto w = WebView::start(*wo);
    if (!w) return Unexpected<Error>{w.error()};
    m.web = std::move(*w);
    std::fprintf(stderr, "reflex-monitor: web view at %s\n", m.web->url().c_str());
  }
  m.field = load_field(a.field_path);
  return {};
}

// Refresh loop: take (or replay) samples, publish a snapshot to the page every refresh and print
// the table / JSON every interval, until SIGINT/SIGTERM, --duration-s, --once or the replay's end.
void run(const Args& a, Monitor& m) {
  const bool tty = isatty(STDOUT_FILENO);
  const bool color = !a.no_color && (a.color_flag || tty);
  const bool terminal = !a.quiet && !a.json;
  const TimePoint start = Clock::now();
  const auto refresh = std::chrono::milliseconds(m.web ? std::min(a.interval_ms, 250) : a.interval_ms);
  TimePoint next = start + (a.once && !m.player ? std::chrono::milliseconds(a.wait_ms) : refresh);
  TimePoint next_print = start;
  if (terminal && !a.once && !tty) std::printf("reflex-monitor: team %s, refresh every %d ms\n", m.cfg.team.c_str(), a.interval_ms);
  while (!g_stop) {
    if (m.player) {
      if (a.once) m.rclock.control("seek", 1e12);  // --once: the whole recording, then one snapshot
      m.player->advance_to(m.rclock.tick(), *m.view);
      m.view->tick();
      std::this_thread::sleep_for(std::chrono::milliseconds(10));  // replay pacing, not synchronisation
    } else {
      m.view->poll(std::clamp<Duration>(next - Clock::now(), Duration{0}, std::chrono::milliseconds(100)));
    }
    const TimePoint now = Clock::now();
    if (now < next && !(m.player && a.once)) continue;
    nlohmann::json snap = m.view->snapshot();
    if (!m.field.empty()) snap["field"] = m.field;
    if (m.player) snap["replay"] = m.rclock.json();
    if (m.recorder) snap["recording"] = {{"file", a.record}, {"messages", m.recorder->messages()}, {"failures", m.recorder->failures()}};
    if (m.web) m.web->publish(snap.dump());
    if (now >= next_print || a.once) {
      if (a.json) {
        std::cout << snap.dump() << std::endl;
      } else if (terminal) {
        if (tty && !a.once) std::cout << "\x1b[H\x1b[2J";  // like top: redraw from the top-left
        std::cout << m.view->render({color, a.wide}) << std::flush;
        if (!tty && !a.once) std::cout << "\n";
      }
      next_print = now + std::chrono::milliseconds(a.interval_ms);
    }
    if (a.once) break;
    if (a.duration_s > 0 && now - start >= std::chrono::duration<double>(a.duration_s)) break;
    if (m.player && !m.web && m.rclock.json()["ended"].get<bool>()) break;  // terminal replay: done at the end
    next += refresh;
    if (next < now) next = now + refresh;
  }
}

// Close the recording; the exit code says whether samples were lost on the way.
int finish(const Args& a, Monitor& m) {
  int rc = 0;
  if (m.recorder) {
    auto r = m.recorder->close();
    std::fprintf(stderr, "reflex-monitor: recorded %llu samples to %s\n", static_cast<unsigned long long>(m.recorder->messages()), a.record.c_str());
    if (!r || m.recorder->failures()) {
      std::fprintf(stderr, "reflex-monitor: --record: %llu samples not written (%s)\n", static_cast<unsigned long long>(m.recorder->failures()),
                   !r ? r.error().message.c_str() : m.recorder->first_error().c_str());
      rc = 2;
    }
  }
  if (m.player && m.player->decode_failures()) {
    std::fprintf(stderr, "reflex-monitor: --replay: %llu of %zu messages could not be decoded\n",
                 static_cast<unsigned long long>(m.player->decode_failures()), m.player->size());
    rc = 2;
  }
  return rc;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"reflex-monitor: watch a team's agents, shared RTDB items and vision health over DDS"};
  Args a;
  add_options(app, a);
  CLI11_PARSE(app, argc, argv);
  a.web_on = app.count("--web") > 0;
  Monitor m;
  if (auto r = open_view(a, m); !r) return std::fprintf(stderr, "reflex-monitor: %s\n", r.error().message.c_str()), 1;
  if (auto r = open_outputs(a, m); !r) return std::fprintf(stderr, "reflex-monitor: %s\n", r.error().message.c_str()), 1;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  run(a, m);
  return finish(a, m);
}
