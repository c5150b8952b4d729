// Robot config loading through the one YAML reader (linux_side/config). Parsing fills a
// RobotConfig key by key (only keys present in the file, so an overlay parses into an existing
// config with the same code); every value keeps the file and line it came from, so validation
// errors after merging still point at the line to fix. `base:` chains are followed with cycle
// and depth checks.
#include "linux_side/pipeline/config.hpp"

#include "linux_side/capture/v4l2_source.hpp"
#include "linux_side/config/yaml_reader.hpp"
#include "linux_side/vision/tracker_registry.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace reflex::pipeline {

namespace {

using config::Node;

Where where(const Node& n) { return Where{n.file(), n.where().line}; }

void parse_camera(CameraConfig& c, const Node& n) {
  n.expect_map();
  n.allow_keys({"source", "path", "loop", "width", "height", "fps", "pool_slots", "calibration", "controls",
                "capture_wcet_ms", "pacing"});
  c.where = where(n);
  if (auto v = n["pacing"]) {
    c.trigger_paced = v.choice<bool>({{"timer", false}, {"trigger", true}});
    c.where_pacing = where(v);
  }
  if (auto v = n["source"])
    c.source = v.choice<SourceKind>({{"synthetic", SourceKind::synthetic}, {"raw", SourceKind::raw},
                                     {"video", SourceKind::video}, {"v4l2", SourceKind::v4l2}});
  if (auto v = n["path"]) {
    c.source_path = v.str();
    c.where_path = where(v);
  }
  if (auto v = n["loop"]) c.loop = v.boolean();
  if (auto v = n["width"]) c.width = v.integer();
  if (auto v = n["height"]) c.height = v.integer();
  if (auto v = n["fps"]) c.fps = v.number();
  if (auto v = n["pool_slots"]) c.pool_slots = v.integer();
  if (auto v = n["capture_wcet_ms"]) c.capture_wcet = v.ms();
  if (auto v = n["calibration"]) {
    c.calibration = v.str();
    c.where_calibration = where(v);
  }
  if (const auto cn = n["controls"]) {  // {exposure: 300, gain: 10, ...}: V4L2 controls by name
    cn.expect_map();
    c.controls.clear();
    const auto known = capture::known_v4l2_controls();
    for (const auto& [k, v] : cn.entries()) {
      const auto name = k.str();
      if (std::none_of(known.begin(), known.end(), [&](const auto& kc) { return name == kc.name; })) {
        std::string list;
        for (const auto& kc : known) list += std::string(list.empty() ? "" : ", ") + kc.name;
        k.fail("unknown camera control (known: " + list + ")");
      }
      c.controls.push_back(CameraControl{name, v.integer(), where(v)});
    }
  }
  const auto at = [&](const char* k) { return n[k] ? n[k] : n; };
  if (c.width <= 0 || c.width > 1280 || c.width % 2 != 0)
    at("width").fail(std::to_string(c.width) + " must be even and in 2..1280");
  if (c.height <= 0 || c.height > 960) at("height").fail(std::to_string(c.height) + " must be in 1..960");
  if (!(c.fps > 0 && c.fps <= 120)) at("fps").fail("must be in (0, 120]");
  if (c.source != SourceKind::synthetic && c.source_path.empty())
    n["path"].fail(std::string("source '") + to_string(c.source) + "' needs a path");
  if (c.pool_slots < 0 || c.pool_slots > 64) at("pool_slots").fail("must be 0 (automatic) .. 64");
}

void parse_process(ProcessConfig& p, const Node& entry) {
  entry.expect_map();
  entry.allow_keys({"name", "camera", "tracker", "period_ms", "offset_ms", "priority", "class", "cost_scale", "extra_work_ms",
                    "wcet_ms", "after", "program"});
  p.where = where(entry);
  p.name = entry.need("name").str();
  p.where_name = where(entry["name"]);
  const Node n = entry.named("processes." + p.name);
  p.camera = n.need("camera").str();
  p.where_camera = where(n["camera"]);
  p.tracker = n.need("tracker").str();
  p.where_tracker = where(n["tracker"]);
  p.period = n.need("period_ms").ms();
  p.where_period = where(n["period_ms"]);
  p.offset = Duration::zero();
  p.where_offset = p.where;
  if (auto v = n["offset_ms"]) {
    p.offset = v.ms();
    p.where_offset = where(v);
  }
  p.priority = n.need("priority").integer();
  p.where_priority = where(n["priority"]);
  p.klass = is_hard_tracker(p.tracker) ? TaskClass::hard : TaskClass::soft;
  if (auto v = n["class"]) p.klass = v.choice<TaskClass>({{"hard", TaskClass::hard}, {"soft", TaskClass::soft}});
  if (auto v = n["cost_scale"]) p.cost_scale = v.number(0, 1e6);
  if (auto v = n["extra_work_ms"]) p.extra_work = v.ms();
  if (auto v = n["wcet_ms"]) {
    p.wcet = v.ms();
    p.where_wcet = where(v);
  }
  if (auto v = n["after"]) {
    p.where_after = where(v);
    for (const auto& e : v.elements()) p.after.push_back(e.str());
  }
  if (auto v = n["program"])
    for (const auto& e : v.elements()) p.program.push_back(e.str());
}

void parse_policy(PolicyConfig& p, const Node& n) {
  n.expect_map();
  n.allow_keys({"soft_scheduling", "overload", "restart_soft", "restart_backoff_ms", "max_restarts", "restart_window_ms",
                "rt_cpus", "soft_cpus", "lock_memory", "strict_rt", "watchdog_ms", "admission"});
  if (auto v = n["soft_scheduling"])
    p.soft_scheduling = v.choice<SoftScheduling>({{"normal", SoftScheduling::normal}, {"fifo", SoftScheduling::fifo}});
  if (auto v = n["overload"])
    p.overload = v.choice<OverloadPolicy>({{"skip", OverloadPolicy::skip}, {"coalesce", OverloadPolicy::coalesce}});
  if (auto v = n["restart_soft"]) p.restart_soft = v.boolean();
  if (auto v = n["restart_backoff_ms"]) p.restart_backoff = v.ms();
  if (auto v = n["max_restarts"]) p.max_restarts = v.integer(0, 1000000);
  if (auto v = n["restart_window_ms"]) {
    p.restart_window = v.ms();
    if (p.restart_window < std::chrono::milliseconds(100)) v.fail("must be at least 100 ms");
  }
  for (const char* k : {"rt_cpus", "soft_cpus"}) {
    const auto v = n[k];
    if (!v) continue;
    auto& list = std::string(k) == "rt_cpus" ? p.rt_cpus : p.soft_cpus;
    (std::string(k) == "rt_cpus" ? p.where_rt_cpus : p.where_soft_cpus) = where(v);
    list.clear();
    for (const auto& e : v.elements()) list.push_back(e.integer(0, 1023));
  }
  if (auto v = n["lock_memory"]) p.lock_memory = v.boolean();
  if (auto v = n["strict_rt"]) p.strict_rt = v.boolean();
  if (auto v = n["watchdog_ms"]) p.watchdog = v.ms();
  if (auto v = n["admission"])
    p.admission = v.choice<PolicyConfig::Admission>(
        {{"refuse", PolicyConfig::Admission::refuse}, {"warn", PolicyConfig::Admission::warn}, {"off", PolicyConfig::Admission::off}});
}

void parse_emulation(EmulationConfig& e, const Node& n) {
  n.expect_map();
  n.allow_keys({"enabled", "ns_per_pixel", "per_activation_ms", "per_frame_grab_ms", "jitter", "seed"});
  if (auto v = n["enabled"]) e.enabled = v.boolean();
  if (auto v = n["ns_per_pixel"]) e.ns_per_pixel = v.number(0, 1e6);
  if (auto v = n["per_activation_ms"]) e.per_activation = v.ms();
  if (auto v = n["per_frame_grab_ms"]) e.per_frame_grab = v.ms();
  if (auto v = n["jitter"]) e.jitter = v.number(0, 1);
  if (auto v = n["seed"]) e.seed = v.u64();
}

void parse_team(RobotConfig::Team& t, const Node& n) {
  n.expect_map();
  n.allow_keys({"name", "domain", "profile", "interface", "period_ms", "lease_ms", "lease_periods", "max_clock_skew_ms"});
  t.enabled = true;
  t.name = n.need("name").str();
  if (t.name.empty() || t.name.size() > 31) n["name"].fail("'" + t.name + "' must have 1..31 characters");
  if (auto v = n["domain"]) t.domain = v.integer(0, 230);
  if (auto v = n["period_ms"]) t.period_ms = v.integer(10, 10000);
  if (auto v = n["lease_ms"]) t.lease_ms = v.integer(10, 60000);
  if (auto v = n["lease_periods"]) t.lease_periods = v.integer(1, 100);
  if (auto v = n["max_clock_skew_ms"]) t.max_clock_skew_ms = v.integer(1, 86'400'000);
  if (auto v = n["profile"]) t.profile = v.str();
  if (auto v = n["interface"]) t.interface = v.str();
}

void parse_sections(RobotConfig& cfg, const Node& root) {
  if (const auto n = root["rtdb"]) {
    n.expect_map();
    n.allow_keys({"conf"});
    if (auto v = n["conf"]) {
      cfg.rtdb_conf = v.str();
      cfg.where_rtdb_conf = where(v);
    }
  }
  if (const auto n = root["sim"]) {
    n.expect_map();
    n.allow_keys({"config", "seed"});
    if (auto v = n["seed"]) cfg.sim.seed = v.u64();
    if (auto v = n["config"]) {
      cfg.sim.config = v.str();
      cfg.where_sim_config = where(v);
    }
  }
  if (const auto n = root["display"]) {
    n.expect_map();
    n.allow_keys({"enabled", "snapshot_dir", "snapshot_every_ms", "camera"});
    if (auto v = n["enabled"]) cfg.display.enabled = v.boolean();
    if (auto v = n["snapshot_dir"]) cfg.display.snapshot_dir = v.str();
    if (auto v = n["snapshot_every_ms"]) cfg.display.snapshot_every = v.ms();
    if (auto v = n["camera"]) cfg.display.camera = v.str();
  }
  if (const auto n = root["experiment"]) {
    n.expect_map();
    n.allow_keys({"frames", "output_dir"});
    if (auto v = n["frames"]) cfg.experiment.frames = v.u64();
    if (auto v = n["output_dir"]) cfg.experiment.output_dir = v.str();
  }
  if (const auto n = root["trace"]) {
    n.expect_map();
    n.allow_keys({"file", "ring", "memory_records"});
    if (auto v = n["file"]) cfg.trace_file = v.str();
    if (auto v = n["memory_records"]) {
      const auto m = v.u64();
      if (m < 1024 || m > (1u << 24)) v.fail("must be in 1024..16777216");
      cfg.trace_memory = static_cast<std::size_t>(m);
    }
    if (auto v = n["ring"]) {
      const auto r = v.u64();
      if (r < 16 || r > (1u << 20) || (r & (r - 1)) != 0) v.fail("must be a power of two in 16..1048576");
      cfg.trace_ring = static_cast<std::size_t>(r);
    }
  }
}

void parse_root(RobotConfig& cfg, const Node& root) {
  root.expect_map("the robot config's sections");
  root.allow_keys({"base", "instance", "agent", "architecture", "cameras", "processes", "colours", "rtdb", "sim",
                   "policy", "emulate", "display", "experiment", "status_interval_ms", "trace", "gpio", "team", "pman"});
  if (auto v = root["instance"]) cfg.instance = v.str();
  if (auto v = root["agent"]) {
    cfg.agent = v.str();
    cfg.where_agent = where(v);
  }
  if (auto v = root["architecture"])
    cfg.architecture = v.choice<Architecture>({{"modular", Architecture::modular}, {"monolithic", Architecture::monolithic}});
  if (auto v = root["colours"]) {
    cfg.colours = v.str();
    cfg.where_colours = where(v);
  }
  if (const auto n = root["cameras"]) {
    n.expect_map("camera name: settings");
    for (const auto& [k, v] : n.entries()) {
      const auto name = k.str();
      auto it = std::find_if(cfg.cameras.begin(), cfg.cameras.end(), [&](const auto& c) { return c.name == name; });
      if (it == cfg.cameras.end()) {
        cfg.cameras.push_back(CameraConfig{});
        it = cfg.cameras.end() - 1;
        it->name = name;
      }
      parse_camera(*it, v);
    }
  }
  if (const auto n = root["processes"]) {
    n.expect_seq("a list of processes");
    cfg.processes.clear();
    for (const auto& e : n.elements()) {
      ProcessConfig p;
      parse_process(p, e);
      cfg.processes.push_back(std::move(p));
    }
  }
  if (const auto n = root["policy"]) parse_policy(cfg.policy, n);
  if (const auto n = root["emulate"]) parse_emulation(cfg.emulate, n);
  if (const auto n = root["gpio"]) {  // config/gpio.yaml's format (linux_side/hw)
    auto g = hw::parse_gpio_config(n);
    if (!g) throw config::ConfigError{g.error().code, g.error().message};
    cfg.gpio = std::move(*g);
  }
  if (const auto n = root["team"]) parse_team(cfg.team, n);  // also read by reflex-bridge through load_config
  if (const auto n = root["pman"]) {
    n.expect_map();
    n.allow_keys({"key"});
    cfg.pman.enabled = true;
    if (auto v = n["key"]) cfg.pman.key = static_cast<long>(v.integer(1, 0x7fffffff));
  }
  if (auto v = root["status_interval_ms"]) cfg.status_interval = v.ms();
  parse_sections(cfg, root);
}

Result<void> parse_into(RobotConfig& cfg, const config::Document& doc) {
  return config::guard(doc.file(), [&] { parse_root(cfg, doc.root()); });
}

/// Nothing but the struct's defaults: cameras and the process table come from the file
/// (config/robot.yaml holds DESIGN.md's table, the paper's Table 2).
RobotConfig defaults() { return RobotConfig{}; }

}  // namespace

const char* to_string(SourceKind k) noexcept {
  switch (k) {
    case SourceKind::synthetic: return "synthetic";
    case SourceKind::raw: return "raw";
    case SourceKind::video: return "video";
    case SourceKind::v4l2: return "v4l2";
  }
  return "?";
}
const char* to_string(TaskClass k) noexcept { return k == TaskClass::hard ? "hard" : "soft"; }
const char* to_string(SoftScheduling k) noexcept { return k == SoftScheduling::fifo ? "fifo" : "normal"; }
const char* to_string(OverloadPolicy k) noexcept { return k == OverloadPolicy::skip ? "skip" : "coalesce"; }
const char* to_string(Architecture k) noexcept { return k == Architecture::modular ? "modular" : "monolithic"; }

const CameraConfig* RobotConfig::camera(std::string_view n) const noexcept {
  for (const auto& c : cameras)
    if (c.name == n) return &c;
  return nullptr;
}
int RobotConfig::camera_index(std::string_view n) const noexcept {
  for (std::size_t i = 0; i < cameras.size(); ++i)
    if (cameras[i].name == n) return static_cast<int>(i);
  return -1;
}
int RobotConfig::process_index(std::string_view n) const noexcept {
  for (std::size_t i = 0; i < processes.size(); ++i)
    if (processes[i].name == n) return static_cast<int>(i);
  return -1;
}

std::vector<std::string> known_trackers() {
  std::vector<std::string> k;
  for (const auto& n : vision::tracker_kinds()) k.emplace_back(n);
  return k;
}

bool is_hard_tracker(std::string_view kind) noexcept {
  const auto* d = vision::find_tracker(kind);
  return d && d->bounded;
}

namespace {

Unexpected<Error> err(const Where& w, const std::string& key, const std::string& what) {
  return fail(Errc::invalid_argument, w.str() + ": " + key + ": " + what);
}

std::string fmt_ms(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

bool name_ok(const std::string& n, std::size_t max) {
  return !n.empty() && n.size() <= max &&
         std::all_of(n.begin(), n.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-'; });
}

/// Cameras, counts and names: what every other check relies on.
Result<void> validate_shape(const RobotConfig& cfg) {
  const Where top{cfg.file, 0};
  if (cfg.cameras.empty()) return err(top, "cameras", "at least one camera is needed");
  if (cfg.cameras.size() > static_cast<std::size_t>(kMaxCameras))
    return err(cfg.cameras[kMaxCameras].where, "cameras", "at most " + std::to_string(kMaxCameras) + " cameras");
  for (const auto& c : cfg.cameras)
    if (!name_ok(c.name, 15))
      return err(c.where, "cameras." + c.name, "a camera name is 1..15 letters, digits, '_' or '-' (it names shm regions)");
  if (cfg.processes.empty()) return err(top, "processes", "the process table is empty");
  if (cfg.processes.size() > static_cast<std::size_t>(kMaxProcesses))
    return err(cfg.processes[kMaxProcesses].where, "processes", "at most " + std::to_string(kMaxProcesses) + " processes");
  if (!name_ok(cfg.instance, 40)) return err(top, "instance", "must be 1..40 letters, digits, '_' or '-'");
  if (!name_ok(cfg.agent, 31)) return err(top, "agent", "'" + cfg.agent + "' must be 1..31 letters, digits, '_' or '-'");
  return {};
}

/// One row of the process table against its camera and the tracker table.
Result<void> validate_process(const RobotConfig& cfg, const ProcessConfig& p) {
  const std::string k = "processes." + p.name;
  if (p.name.empty() || p.name.size() > 15)
    return err(p.where_name, k + ".name", "'" + p.name + "' must be 1..15 characters (it is an RTDB task name)");
  const auto* cam = cfg.camera(p.camera);
  if (!cam) {
    std::string list;
    for (const auto& c : cfg.cameras) list += (list.empty() ? "" : ", ") + c.name;
    return err(p.where_camera, k + ".camera", "unknown camera '" + p.camera + "' (cameras: " + list + ")");
  }
  if (p.tracker == kExternalTracker) {
    if (p.klass == TaskClass::hard) return err(p.where_tracker, k + ".tracker", "an external process cannot be a hard task");
    if (!cfg.pman.enabled) return err(p.where_tracker, k + ".tracker", "an external process attaches to the PMAN table: add `pman: {key: ...}`");
    if (cfg.architecture != Architecture::modular)
      return err(p.where_tracker, k + ".tracker", "external processes need the modular architecture");
  } else if (!p.program.empty()) {
    return err(p.where_tracker, k + ".program", "only an external process (tracker: external) has a program");
  } else if (!vision::find_tracker(p.tracker)) {
    std::string list;
    for (const auto& t : known_trackers()) list += (list.empty() ? "" : ", ") + t;
    return err(p.where_tracker, k + ".tracker", "unknown tracker '" + p.tracker + "' (known: " + list + ")");
  }
  const auto cp = cam->period();
  const double pms = to_ms(p.period), cms = to_ms(cp);
  // Periods are in whole frames: compare in frames with a tolerance for non-integer ms periods.
  const double frames = pms / cms;
  if (p.period <= Duration::zero() || frames < 0.999 || std::fabs(frames - std::round(frames)) > 1e-3)
    return err(p.where_period, k + ".period_ms",
               fmt_ms(pms) + " is not a multiple of the camera period (" + fmt_ms(cms) + " ms, camera '" + p.camera + "')");
  const double off_frames = to_ms(p.offset) / cms;
  if (std::fabs(off_frames - std::round(off_frames)) > 1e-3)
    return err(p.where_offset, k + ".offset_ms", fmt_ms(to_ms(p.offset)) + " is not a multiple of the camera period (" + fmt_ms(cms) + " ms)");
  if (p.offset >= p.period)
    return err(p.where_offset, k + ".offset_ms", fmt_ms(to_ms(p.offset)) + " must be smaller than the period (" + fmt_ms(pms) + ")");
  if (p.priority < kMinPriority || p.priority > kMaxPriority)
    return err(p.where_priority, k + ".priority",
               std::to_string(p.priority) + " is out of range " + std::to_string(kMinPriority) + ".." + std::to_string(kMaxPriority));
  if (p.klass == TaskClass::hard && !is_hard_tracker(p.tracker))
    return err(p.where_tracker, k + ".tracker", "'" + p.tracker + "' has unbounded run time and cannot be a hard task (hard: obstacles_*)");
  if (p.klass == TaskClass::hard && p.period != cp)
    return err(p.where_period, k + ".period_ms", "a hard task runs on every frame: period must be " + fmt_ms(cms));
  for (const auto& a : p.after) {
    const int q = cfg.process_index(a);
    if (q < 0) return err(p.where_after, k + ".after", "unknown process '" + a + "'");
    const auto& pred = cfg.processes[static_cast<std::size_t>(q)];
    if (&pred == &p) return err(p.where_after, k + ".after", "a process cannot wait for itself");
    if (pred.camera != p.camera || pred.klass != TaskClass::soft || p.klass != TaskClass::soft)
      return err(p.where_after, k + ".after", "'" + a + "': precedences are between soft processes of one camera (one dispatcher)");
  }
  return {};
}

/// Names unique, one hard task per camera, every soft priority below every hard one.
Result<void> validate_table(const RobotConfig& cfg) {
  std::set<std::string> names;
  const ProcessConfig* highest_soft = nullptr;
  const ProcessConfig* lowest_hard = nullptr;
  for (const auto& p : cfg.processes) {
    if (auto r = validate_process(cfg, p); !r) return r;
    if (!names.insert(p.name).second) return err(p.where_name, "processes." + p.name + ".name", "duplicate process name '" + p.name + "'");
    if (p.klass == TaskClass::hard) {
      for (const auto& q : cfg.processes)
        if (&q != &p && q.klass == TaskClass::hard && q.camera == p.camera && &q < &p)
          return err(p.where_camera, "processes." + p.name + ".camera",
                     "camera '" + p.camera + "' already has the hard task " + q.name + " (one hard task per camera)");
      if (!lowest_hard || p.priority < lowest_hard->priority) lowest_hard = &p;
    } else if (!highest_soft || p.priority > highest_soft->priority) {
      highest_soft = &p;
    }
  }
  if (lowest_hard && highest_soft && highest_soft->priority >= lowest_hard->priority)
    return err(highest_soft->where_priority, "processes." + highest_soft->name + ".priority",
               std::to_string(highest_soft->priority) + " must be below every hard task's priority (" + lowest_hard->name +
                   ": " + std::to_string(lowest_hard->priority) + ")");
  return {};
}

/// A camera paced by its GPIO frame trigger (`pacing: trigger`) needs the trigger line
/// (gpio.frame_trigger.<camera>) and a source the capture loop paces; a trigger line needs a
/// camera that takes its frames from it.
Result<void> validate_triggers(const RobotConfig& cfg) {
  const Where top{cfg.file, 0};
  for (const auto& cam : cfg.cameras) {
    if (!cam.trigger_paced) continue;
    if (!cfg.gpio.frame_trigger.count(cam.name))
      return err(cam.where_pacing, "cameras." + cam.name + ".pacing", "trigger needs a line: gpio.frame_trigger." + cam.name);
    if (cam.source == SourceKind::v4l2)
      return err(cam.where_pacing, "cameras." + cam.name + ".pacing",
                 "trigger paces sources the capture loop paces (synthetic, raw, video); a triggered V4L2 camera paces itself");
  }
  for (const auto& [name, t] : cfg.gpio.frame_trigger) {
    (void)t;
    const auto* cam = cfg.camera(name);
    if (!cam) return err(top, "gpio.frame_trigger." + name, "unknown camera '" + name + "'");
    if (!cam->trigger_paced)
      return err(cam->where, "cameras." + name + ".pacing", "gpio.frame_trigger." + name + " is set: say `pacing: trigger`");
  }
  return {};
}

}  // namespace

Result<void> validate(const RobotConfig& cfg) {
  const Where top{cfg.file, 0};
  if (auto r = validate_shape(cfg); !r) return r;
  if (auto r = validate_table(cfg); !r) return r;
  for (std::size_t c = 0; c < cfg.cameras.size(); ++c) {
    const auto& cam = cfg.cameras[c];
    int readers = 0;
    for (const auto& p : cfg.processes) readers += p.camera == cam.name;
    if (readers == 0) return err(cam.where, "cameras." + cam.name, "no process uses this camera");
    // The frame pool's never-wait bound: a slot for the writer and one per possible reader, plus one.
    const auto need = readers + 3 + 2;
    if (cam.pool_slots != 0 && cam.pool_slots < need)
      return err(cam.where, "cameras." + cam.name + ".pool_slots",
                 std::to_string(cam.pool_slots) + " is below readers + 2 (" + std::to_string(need) + "): the capture would have to wait");
  }
  if (cfg.display.enabled && !cfg.camera(cfg.display.camera))
    return err(top, "display.camera", "unknown camera '" + cfg.display.camera + "'");
  for (const auto& [task, line] : cfg.gpio.activity) {
    (void)line;
    const int pi = cfg.process_index(task);
    if (pi < 0 || cfg.processes[static_cast<std::size_t>(pi)].klass != TaskClass::hard)
      return err(top, "gpio.activity." + task, "'" + task + "' is not a hard task of the process table (activity pins are driven by hard tasks)");
  }
  if (auto r = validate_triggers(cfg); !r) return r;
  if (cfg.trace_ring < 16 || (cfg.trace_ring & (cfg.trace_ring - 1)) != 0)
    return err(top, "trace.ring", "must be a power of two >= 16");
  return {};
}

namespace {

/// Overlays nest at most this deep (`base:` of a `base:` ...).
constexpr int kMaxBaseDepth = 8;

Result<RobotConfig> load_chain(const config::Document& doc, std::vector<std::string>& chain);

/// The config a document's `base:` names (path relative to the document's folder), loaded with
/// its own bases; a cycle or a chain deeper than kMaxBaseDepth is an error naming the chain.
Result<RobotConfig> load_base(const config::Document& doc, std::vector<std::string>& chain) {
  const auto b = doc.root()["base"];
  RobotConfig cfg = defaults();
  if (!b) return cfg;
  std::string base_path;
  auto r = config::guard(doc.file(), [&] { base_path = b.str(); });
  if (!r) return Unexpected<Error>{r.error()};
  base_path = (std::filesystem::path(doc.file()).parent_path() / base_path).lexically_normal().string();
  std::error_code ec;
  const auto canon = std::filesystem::weakly_canonical(base_path, ec).string();
  std::string names;
  for (const auto& c : chain) names += c + " -> ";
  if (std::find(chain.begin(), chain.end(), canon) != chain.end())
    return fail(Errc::invalid_argument, b.where().str() + ": base: " + names + canon + ": the bases form a cycle");
  if (chain.size() >= kMaxBaseDepth)
    return fail(Errc::invalid_argument, b.where().str() + ": base: more than " + std::to_string(kMaxBaseDepth) +
                                            " nested bases (" + names + canon + ")");
  auto bdoc = config::Document::load_file(base_path);
  if (!bdoc) return fail(bdoc.error().code, bdoc.error().message + " (base of " + doc.file() + ")");
  chain.push_back(canon);
  return load_chain(*bdoc, chain);
}

Result<RobotConfig> load_chain(const config::Document& doc, std::vector<std::string>& chain) {
  auto cfg = load_base(doc, chain);
  if (!cfg) return cfg;
  if (auto r = parse_into(*cfg, doc); !r) return Unexpected<Error>{r.error()};
  cfg->file = doc.file();
  return cfg;
}

Result<RobotConfig> load_document(const config::Document& doc) {
  std::error_code ec;
  std::vector<std::string> chain{std::filesystem::weakly_canonical(doc.file(), ec).string()};
  auto cfg = load_chain(doc, chain);
  if (!cfg) return cfg;
  if (auto r = validate(*cfg); !r) return Unexpected<Error>{r.error()};
  return cfg;
}

}  // namespace

Result<RobotConfig> parse_config(const std::string& text, const std::string& file) {
  auto doc = config::Document::parse(text, file);
  if (!doc) return Unexpected<Error>{doc.error()};
  return load_document(*doc);
}

Result<RobotConfig> load_config(const std::string& path) {
  auto doc = config::Document::load_file(path);
  if (!doc) return fail(doc.error().code, doc.error().message + (doc.error().code == Errc::not_found ? " (check --config)" : ""));
  return load_document(*doc);
}

Result<RobotConfig> apply_overlay(RobotConfig base, const std::string& path) {
  auto doc = config::Document::load_file(path);
  if (!doc) return Unexpected<Error>{doc.error()};
  if (auto r = parse_into(base, *doc); !r) return Unexpected<Error>{r.error()};
  if (auto r = validate(base); !r) return Unexpected<Error>{r.error()};
  return base;
}

std::string describe(const RobotConfig& cfg) {
  std::string out;
  char line[200];
  std::snprintf(line, sizeof line, "%-10s %-6s %-16s %9s %9s %8s %5s\n", "process", "camera", "tracker", "period_ms",
                "offset_ms", "priority", "class");
  out += line;
  for (const auto& p : cfg.processes) {
    std::snprintf(line, sizeof line, "%-10s %-6s %-16s %9.1f %9.1f %8d %5s\n", p.name.c_str(), p.camera.c_str(),
                  p.tracker.c_str(), to_ms(p.period), to_ms(p.offset), p.priority, to_string(p.klass));
    out += line;
  }
  return out;
}

}  // namespace reflex::pipeline
