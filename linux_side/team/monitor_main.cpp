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
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"reflex-monitor: watch a team's agents, shared RTDB items and vision health over DDS"};
  TeamOverrides o;
  std::string rtdb_conf, web, web_token, record, replay, field_path = default_field_path();
  int interval_ms = 500, wait_ms = 1500;
  double duration_s = 0, speed = 1, start_s = 0;
  bool json = false, once = false, color_flag = false, no_color = false, wide = false, quiet = false;
  add_team_options(app, o,
                   {"team to watch (default: robot config, $REFLEX_TEAM, 'reflex')",
                    "robot config: team: {...} and the process table (task periods)"});
  app.add_option("--rtdb-conf", rtdb_conf, "rtdb.conf with the team's items (default: $REFLEX_RTDB_CONF or the installed one)");
  app.add_option("--interval-ms", interval_ms, "refresh interval");
  app.add_option("--wait-ms", wait_ms, "with --once: how long to listen before the snapshot");
  app.add_option("--duration-s", duration_s, "stop after this many seconds (0: until Ctrl-C)");
  app.add_flag("--json", json, "one JSON object per refresh");
  app.add_flag("--once", once, "one snapshot, then exit");
  app.add_flag("--wide", wide, "every column (the default table fits 80 columns)");
  app.add_flag("--quiet", quiet, "no terminal table (with --web or --record)");
  app.add_flag("--color", color_flag, "ANSI colours even when stdout is not a terminal");
  app.add_flag("--no-color", no_color, "no ANSI colours");
  app.add_option("--web", web, "serve the live page on [ADDR:]PORT (default 127.0.0.1:8765; other addresses need the printed token)")
      ->expected(0, 1)
      ->default_str("127.0.0.1:8765");
  app.add_option("--web-token", web_token, "token for --web (generated when the address is not loopback)");
  app.add_option("--field", field_path, "field dimensions for the page (config/field.yaml)");
  app.add_option("--record", record, "write every team sample with its reception time to this MCAP file");
  app.add_option("--replay", replay, "replay an MCAP recording instead of listening");
  app.add_option("--speed", speed, "replay speed (1 = as recorded)")->check(CLI::Range(0.01, 100.0));
  app.add_option("--start-s", start_s, "replay from this many seconds into the recording");
  CLI11_PARSE(app, argc, argv);
  const bool web_on = app.count("--web") > 0;
  if (web_on && web.empty()) web = "127.0.0.1:8765";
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
  // The view: live from DDS, or offline fed by the replay.
  std::unique_ptr<TeamView> view;
  std::optional<Replayer> player;
  ReplayClock rclock;
  if (!replay.empty()) {
    auto p = Replayer::open(replay);
    if (!p) {
      std::fprintf(stderr, "reflex-monitor: %s\n", p.error().message.c_str());
      return 1;
    }
    player.emplace(std::move(*p));
    rclock.begin_ns = player->begin_ns();
    rclock.end_ns = player->end_ns();
    rclock.speed = speed;
    if (auto e = rclock.control("seek", std::max(0.0, start_s)); !e.empty()) return std::fprintf(stderr, "reflex-monitor: --start-s: %s\n", e.c_str()), 1;
    view = TeamView::create_offline(*cfg, schema_from_config(*rc, cfg->team), bounds);
  } else {
    auto v = TeamView::create(*cfg, schema_from_config(*rc, cfg->team), bounds);
    if (!v) {
      std::fprintf(stderr, "reflex-monitor: %s\n", v.error().message.c_str());
      return 1;
    }
    view = std::move(*v);
  }
  std::unique_ptr<Recorder> recorder;
  if (!record.empty()) {
    if (player) {
      std::fprintf(stderr, "reflex-monitor: --record and --replay together: record while listening, replay a recording\n");
      return 1;
    }
    auto r = Recorder::create(record, *cfg);
    if (!r) {
      std::fprintf(stderr, "reflex-monitor: --record: %s\n", r.error().message.c_str());
      return 1;
    }
    recorder = std::move(*r);
    view->set_sink(recorder.get());
  }
  std::unique_ptr<WebView> webview;
  if (web_on) {
    auto wo = parse_web_address(web);
    if (!wo) {
      std::fprintf(stderr, "reflex-monitor: %s\n", wo.error().message.c_str());
      return 1;
    }
    wo->token = web_token;
    if (player) wo->control = [&rclock](const std::string& cmd, double v) { return rclock.control(cmd, v); };
    auto w = WebView::start(*wo);
    if (!w) {
      std::fprintf(stderr, "reflex-monitor: %s\n", w.error().message.c_str());
      return 1;
    }
    webview = std::move(*w);
    std::fprintf(stderr, "reflex-monitor: web view at %s\n", webview->url().c_str());
  }
  const nlohmann::json field = load_field(field_path);
  const bool tty = isatty(STDOUT_FILENO);
  const bool color = !no_color && (color_flag || tty);
  const bool terminal = !quiet && !json;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const TimePoint start = Clock::now();
  TimePoint next = start + std::chrono::milliseconds(once && !player ? wait_ms : (web_on ? std::min(interval_ms, 250) : interval_ms));
  const auto refresh = std::chrono::milliseconds(web_on ? std::min(interval_ms, 250) : interval_ms);
  TimePoint next_print = start;
  if (terminal && !once && !tty) std::printf("reflex-monitor: team %s, refresh every %d ms\n", cfg->team.c_str(), interval_ms);
  while (!g_stop) {
    if (player) {
      if (once) rclock.control("seek", 1e12);  // --once: the whole recording, then one snapshot
      player->advance_to(rclock.tick(), *view);
      view->tick();
      std::this_thread::sleep_for(std::chrono::milliseconds(10));  // replay pacing, not synchronisation
    } else {
      view->poll(std::clamp<Duration>(next - Clock::now(), Duration{0}, std::chrono::milliseconds(100)));
    }
    const TimePoint now = Clock::now();
    if (now < next && !(player && once)) continue;
    nlohmann::json snap = view->snapshot();
    if (!field.empty()) snap["field"] = field;
    if (player) snap["replay"] = rclock.json();
    if (recorder) snap["recording"] = {{"file", record}, {"messages", recorder->messages()}, {"failures", recorder->failures()}};
    if (webview) webview->publish(snap.dump());
    if (now >= next_print || once) {
      if (json) {
        std::cout << snap.dump() << std::endl;
      } else if (terminal) {
        if (tty && !once) std::cout << "\x1b[H\x1b[2J";  // like top: redraw from the top-left
        std::cout << view->render({color, wide}) << std::flush;
        if (!tty && !once) std::cout << "\n";
      }
      next_print = now + std::chrono::milliseconds(interval_ms);
    }
    if (once) break;
    if (duration_s > 0 && now - start >= std::chrono::duration<double>(duration_s)) break;
    if (player && !webview && rclock.json()["ended"].get<bool>()) break;  // terminal replay: done at the end
    next += refresh;
    if (next < now) next = now + refresh;
  }
  int rc_exit = 0;
  if (recorder) {
    auto r = recorder->close();
    std::fprintf(stderr, "reflex-monitor: recorded %llu samples to %s\n", static_cast<unsigned long long>(recorder->messages()), record.c_str());
    if (!r || recorder->failures()) {
      std::fprintf(stderr, "reflex-monitor: --record: %llu samples not written (%s)\n", static_cast<unsigned long long>(recorder->failures()),
                   !r ? r.error().message.c_str() : recorder->first_error().c_str());
      rc_exit = 2;
    }
  }
  if (player && player->decode_failures()) {
    std::fprintf(stderr, "reflex-monitor: --replay: %llu of %zu messages could not be decoded\n",
                 static_cast<unsigned long long>(player->decode_failures()), player->size());
    rc_exit = 2;
  }
  return rc_exit;
}
