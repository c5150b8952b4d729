// Robot config loading with yaml-cpp. Parsing fills a RobotConfig key by key (only keys present
// in the file, so an overlay parses into an existing config with the same code); every value
// keeps the file and line it came from, so validation errors after merging still point at the
// line to fix. Internally a ConfigError exception unwinds to the boundary, which returns Result.
#include "linux_side/pipeline/config.hpp"

#include <yaml-cpp/yaml.h>

#include "linux_side/capture/v4l2_source.hpp"
#include "linux_side/vision/tracker_registry.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace reflex::pipeline {

namespace {

struct ConfigError {
  std::string message;
};

class Parser {
 public:
  explicit Parser(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void error(const YAML::Node& n, const std::string& key, const std::string& what) const {
    throw ConfigError{where(n).str() + ": " + key + ": " + what};
  }
  Where where(const YAML::Node& n) const {
    const auto m = n.Mark();
    return Where{file_, m.line >= 0 ? m.line + 1 : 0};
  }

  void expect_map(const YAML::Node& n, const std::string& key) const {
    if (!n.IsMap()) error(n, key, "expected a mapping (key: value lines)");
  }
  void check_keys(const YAML::Node& n, const std::string& key, std::initializer_list<const char*> allowed) const {
    for (const auto& kv : n) {
      const auto k = kv.first.as<std::string>();
      if (std::find_if(allowed.begin(), allowed.end(), [&](const char* a) { return k == a; }) == allowed.end()) {
        std::string list;
        for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
        error(kv.first, key.empty() ? k : key + "." + k, "unknown key (expected one of: " + list + ")");
      }
    }
  }

  template <class T>
  T scalar(const YAML::Node& n, const std::string& key, const char* type) const {
    if (!n.IsScalar()) error(n, key, std::string("expected ") + type);
    try {
      return n.as<T>();
    } catch (const YAML::Exception&) {
      error(n, key, "'" + n.Scalar() + "' is not " + type);
    }
  }
  std::string str(const YAML::Node& n, const std::string& key) const { return scalar<std::string>(n, key, "a string"); }
  int integer(const YAML::Node& n, const std::string& key) const { return scalar<int>(n, key, "an integer"); }
  double number(const YAML::Node& n, const std::string& key) const { return scalar<double>(n, key, "a number"); }
  bool boolean(const YAML::Node& n, const std::string& key) const { return scalar<bool>(n, key, "true or false"); }
  std::uint64_t u64(const YAML::Node& n, const std::string& key) const {
    if (n.IsScalar() && !n.Scalar().empty() && n.Scalar()[0] == '-') error(n, key, "must not be negative");
    return scalar<std::uint64_t>(n, key, "a non-negative integer");
  }
  Duration ms(const YAML::Node& n, const std::string& key) const {
    const double v = number(n, key);
    if (!std::isfinite(v) || v < 0) error(n, key, "must be a non-negative number of milliseconds");
    return Duration(static_cast<std::int64_t>(std::llround(v * 1e6)));
  }
  std::vector<int> int_list(const YAML::Node& n, const std::string& key) const {
    if (!n.IsSequence()) error(n, key, "expected a list, e.g. [1]");
    std::vector<int> out;
    for (std::size_t i = 0; i < n.size(); ++i) out.push_back(integer(n[i], key + "[" + std::to_string(i) + "]"));
    return out;
  }
  template <class E>
  E choice(const YAML::Node& n, const std::string& key, std::initializer_list<std::pair<const char*, E>> opts) const {
    const auto s = str(n, key);
    std::string list;
    for (const auto& [name, v] : opts) {
      if (s == name) return v;
      list += std::string(list.empty() ? "" : ", ") + name;
    }
    error(n, key, "'" + s + "' is not one of: " + list);
  }

  void parse_root(RobotConfig& cfg, const YAML::Node& root);

 private:
  void parse_camera(CameraConfig& c, const YAML::Node& n, const std::string& key);
  void parse_process(ProcessConfig& p, const YAML::Node& n, const std::string& key);
  std::string file_;
};

void Parser::parse_camera(CameraConfig& c, const YAML::Node& n, const std::string& key) {
  expect_map(n, key);
  check_keys(n, key, {"source", "path", "loop", "width", "height", "fps", "pool_slots", "calibration", "controls"});
  c.where = where(n);
  if (n["source"]) {
    c.source = choice<SourceKind>(n["source"], key + ".source",
                                  {{"synthetic", SourceKind::synthetic}, {"raw", SourceKind::raw},
                                   {"video", SourceKind::video}, {"v4l2", SourceKind::v4l2}});
  }
  if (n["path"]) c.source_path = str(n["path"], key + ".path");
  if (n["loop"]) c.loop = boolean(n["loop"], key + ".loop");
  if (n["width"]) c.width = integer(n["width"], key + ".width");
  if (n["height"]) c.height = integer(n["height"], key + ".height");
  if (n["fps"]) c.fps = number(n["fps"], key + ".fps");
  if (n["pool_slots"]) c.pool_slots = integer(n["pool_slots"], key + ".pool_slots");
  if (n["calibration"]) c.calibration = str(n["calibration"], key + ".calibration");
  if (const auto cn = n["controls"]) {  // {exposure: 300, gain: 10, ...}: V4L2 controls by name
    expect_map(cn, key + ".controls");
    c.controls.clear();
    for (const auto& kv : cn) {
      const auto name = kv.first.as<std::string>();
      const auto k = key + ".controls." + name;
      const auto known = capture::known_v4l2_controls();
      if (std::none_of(known.begin(), known.end(), [&](const auto& kc) { return name == kc.name; })) {
        std::string list;
        for (const auto& kc : known) list += std::string(list.empty() ? "" : ", ") + kc.name;
        error(kv.first, k, "unknown camera control (known: " + list + ")");
      }
      c.controls.push_back(CameraControl{name, integer(kv.second, k), where(kv.second)});
    }
  }
  if (c.width <= 0 || c.width > 1280 || c.width % 2 != 0)
    error(n["width"] ? n["width"] : n, key + ".width", std::to_string(c.width) + " must be even and in 2..1280");
  if (c.height <= 0 || c.height > 960)
    error(n["height"] ? n["height"] : n, key + ".height", std::to_string(c.height) + " must be in 1..960");
  if (!(c.fps > 0 && c.fps <= 120)) error(n["fps"] ? n["fps"] : n, key + ".fps", "must be in (0, 120]");
  if (c.source != SourceKind::synthetic && c.source_path.empty())
    error(n, key + ".path", std::string("source '") + to_string(c.source) + "' needs a path");
  if (c.pool_slots < 0 || c.pool_slots > 64)
    error(n["pool_slots"], key + ".pool_slots", "must be 0 (automatic) .. 64");
}

void Parser::parse_process(ProcessConfig& p, const YAML::Node& n, const std::string& key) {
  expect_map(n, key);
  check_keys(n, key, {"name", "camera", "tracker", "period_ms", "offset_ms", "priority", "class", "cost_scale",
                      "extra_work_ms"});
  p.where = where(n);
  auto need = [&](const char* k) -> YAML::Node {
    if (!n[k]) error(n, key + "." + k, "missing");
    return n[k];
  };
  p.name = str(need("name"), key + ".name");
  p.where_name = where(n["name"]);
  const std::string pk = "processes." + p.name;
  p.camera = str(need("camera"), pk + ".camera");
  p.where_camera = where(n["camera"]);
  p.tracker = str(need("tracker"), pk + ".tracker");
  p.where_tracker = where(n["tracker"]);
  p.period = ms(need("period_ms"), pk + ".period_ms");
  p.where_period = where(n["period_ms"]);
  if (n["offset_ms"]) {
    p.offset = ms(n["offset_ms"], pk + ".offset_ms");
    p.where_offset = where(n["offset_ms"]);
  } else {
    p.where_offset = p.where;
  }
  p.priority = integer(need("priority"), pk + ".priority");
  p.where_priority = where(n["priority"]);
  p.klass = is_hard_tracker(p.tracker) ? TaskClass::hard : TaskClass::soft;
  if (n["class"]) {
    p.klass = choice<TaskClass>(n["class"], pk + ".class", {{"hard", TaskClass::hard}, {"soft", TaskClass::soft}});
  }
  if (n["cost_scale"]) {
    p.cost_scale = number(n["cost_scale"], pk + ".cost_scale");
    if (!(p.cost_scale >= 0)) error(n["cost_scale"], pk + ".cost_scale", "must be >= 0");
  }
  if (n["extra_work_ms"]) p.extra_work = ms(n["extra_work_ms"], pk + ".extra_work_ms");
}

void Parser::parse_root(RobotConfig& cfg, const YAML::Node& root) {
  if (!root.IsMap()) throw ConfigError{file_ + ": expected a mapping at the top level"};
  check_keys(root, "", {"base", "instance", "agent", "architecture", "cameras", "processes", "colours", "rtdb",
                        "sim", "policy", "emulate", "display", "experiment", "status_interval_ms", "trace", "gpio", "team"});
  if (root["instance"]) cfg.instance = str(root["instance"], "instance");
  if (root["agent"]) cfg.agent = str(root["agent"], "agent");
  if (root["architecture"]) {
    cfg.architecture = choice<Architecture>(root["architecture"], "architecture",
                                            {{"modular", Architecture::modular}, {"monolithic", Architecture::monolithic}});
  }
  if (root["colours"]) cfg.colours = str(root["colours"], "colours");
  if (const auto n = root["rtdb"]) {
    expect_map(n, "rtdb");
    check_keys(n, "rtdb", {"conf"});
    if (n["conf"]) cfg.rtdb_conf = str(n["conf"], "rtdb.conf");
  }
  if (const auto n = root["cameras"]) {
    expect_map(n, "cameras");
    for (const auto& kv : n) {
      const auto name = kv.first.as<std::string>();
      auto it = std::find_if(cfg.cameras.begin(), cfg.cameras.end(), [&](const auto& c) { return c.name == name; });
      if (it == cfg.cameras.end()) {
        cfg.cameras.push_back(CameraConfig{});
        it = cfg.cameras.end() - 1;
        it->name = name;
      }
      parse_camera(*it, kv.second, "cameras." + name);
    }
  }
  if (const auto n = root["processes"]) {
    if (!n.IsSequence()) error(n, "processes", "expected a list of processes");
    cfg.processes.clear();
    for (std::size_t i = 0; i < n.size(); ++i) {
      ProcessConfig p;
      parse_process(p, n[i], "processes[" + std::to_string(i) + "]");
      cfg.processes.push_back(std::move(p));
    }
  }
  if (const auto n = root["sim"]) {
    expect_map(n, "sim");
    check_keys(n, "sim", {"config", "seed"});
    if (n["seed"]) cfg.sim.seed = u64(n["seed"], "sim.seed");
    if (n["config"]) cfg.sim.config = str(n["config"], "sim.config");
  }
  if (const auto n = root["policy"]) {
    expect_map(n, "policy");
    check_keys(n, "policy", {"soft_scheduling", "overload", "restart_soft", "restart_backoff_ms", "max_restarts",
                             "rt_cpus", "soft_cpus", "lock_memory", "strict_rt", "watchdog_ms"});
    auto& p = cfg.policy;
    if (n["soft_scheduling"]) {
      p.soft_scheduling = choice<SoftScheduling>(n["soft_scheduling"], "policy.soft_scheduling",
                                                 {{"normal", SoftScheduling::normal}, {"fifo", SoftScheduling::fifo}});
    }
    if (n["overload"]) {
      p.overload = choice<OverloadPolicy>(n["overload"], "policy.overload",
                                          {{"skip", OverloadPolicy::skip}, {"coalesce", OverloadPolicy::coalesce}});
    }
    if (n["restart_soft"]) p.restart_soft = boolean(n["restart_soft"], "policy.restart_soft");
    if (n["restart_backoff_ms"]) p.restart_backoff = ms(n["restart_backoff_ms"], "policy.restart_backoff_ms");
    if (n["max_restarts"]) p.max_restarts = integer(n["max_restarts"], "policy.max_restarts");
    if (n["rt_cpus"]) p.rt_cpus = int_list(n["rt_cpus"], "policy.rt_cpus");
    if (n["soft_cpus"]) p.soft_cpus = int_list(n["soft_cpus"], "policy.soft_cpus");
    if (n["lock_memory"]) p.lock_memory = boolean(n["lock_memory"], "policy.lock_memory");
    if (n["strict_rt"]) p.strict_rt = boolean(n["strict_rt"], "policy.strict_rt");
    if (n["watchdog_ms"]) p.watchdog = ms(n["watchdog_ms"], "policy.watchdog_ms");
    for (const char* k : {"rt_cpus", "soft_cpus"}) {
      if (!n[k]) continue;
      const auto& v = std::string(k) == "rt_cpus" ? p.rt_cpus : p.soft_cpus;
      for (std::size_t i = 0; i < v.size(); ++i)
        if (v[i] < 0 || v[i] >= 1024) error(n[k][i], std::string("policy.") + k, "CPU id out of range");
    }
  }
  if (const auto n = root["emulate"]) {
    expect_map(n, "emulate");
    check_keys(n, "emulate", {"enabled", "ns_per_pixel", "per_activation_ms", "per_frame_grab_ms", "jitter", "seed"});
    auto& e = cfg.emulate;
    if (n["enabled"]) e.enabled = boolean(n["enabled"], "emulate.enabled");
    if (n["ns_per_pixel"]) {
      e.ns_per_pixel = number(n["ns_per_pixel"], "emulate.ns_per_pixel");
      if (!(e.ns_per_pixel >= 0 && e.ns_per_pixel < 1e6)) error(n["ns_per_pixel"], "emulate.ns_per_pixel", "must be in 0..1e6");
    }
    if (n["per_activation_ms"]) e.per_activation = ms(n["per_activation_ms"], "emulate.per_activation_ms");
    if (n["per_frame_grab_ms"]) e.per_frame_grab = ms(n["per_frame_grab_ms"], "emulate.per_frame_grab_ms");
    if (n["jitter"]) {
      e.jitter = number(n["jitter"], "emulate.jitter");
      if (!(e.jitter >= 0 && e.jitter <= 1)) error(n["jitter"], "emulate.jitter", "must be in 0..1");
    }
    if (n["seed"]) e.seed = u64(n["seed"], "emulate.seed");
  }
  if (const auto n = root["display"]) {
    expect_map(n, "display");
    check_keys(n, "display", {"enabled", "snapshot_dir", "snapshot_every_ms", "camera"});
    if (n["enabled"]) cfg.display.enabled = boolean(n["enabled"], "display.enabled");
    if (n["snapshot_dir"]) cfg.display.snapshot_dir = str(n["snapshot_dir"], "display.snapshot_dir");
    if (n["snapshot_every_ms"]) cfg.display.snapshot_every = ms(n["snapshot_every_ms"], "display.snapshot_every_ms");
    if (n["camera"]) cfg.display.camera = str(n["camera"], "display.camera");
  }
  if (const auto n = root["experiment"]) {
    expect_map(n, "experiment");
    check_keys(n, "experiment", {"frames", "output_dir"});
    if (n["frames"]) cfg.experiment.frames = u64(n["frames"], "experiment.frames");
    if (n["output_dir"]) cfg.experiment.output_dir = str(n["output_dir"], "experiment.output_dir");
  }
  if (const auto n = root["gpio"]) {  // config/gpio.yaml's format (linux_side/hw)
    auto g = hw::parse_gpio_config(n, file_);
    if (!g) throw ConfigError{g.error().message};
    cfg.gpio = std::move(*g);
  }
  if (const auto n = root["team"]) {  // the bridge's own section: its values are checked by it (main.cpp)
    expect_map(n, "team");
    check_keys(n, "team", {"name", "domain", "profile", "interface", "period_ms", "lease_ms"});
    if (!n["name"]) error(n, "team.name", "missing (the team this robot plays in)");
    cfg.team.enabled = true;
    cfg.team.name = str(n["name"], "team.name");
    auto ranged = [&](const char* key, int lo, int hi) {
      const auto& v = n[key];
      const int x = integer(v, std::string("team.") + key);
      if (x < lo || x > hi) error(v, std::string("team.") + key, std::to_string(x) + " is outside " + std::to_string(lo) + ".." + std::to_string(hi));
      return x;
    };
    if (n["domain"]) cfg.team.domain = ranged("domain", 0, 230);
    if (n["period_ms"]) cfg.team.period_ms = ranged("period_ms", 10, 10000);
    if (n["lease_ms"]) cfg.team.lease_ms = ranged("lease_ms", 10, 60000);
    if (n["profile"]) cfg.team.profile = str(n["profile"], "team.profile");
    if (n["interface"]) cfg.team.interface = str(n["interface"], "team.interface");
  }
  if (root["status_interval_ms"]) cfg.status_interval = ms(root["status_interval_ms"], "status_interval_ms");
  if (const auto n = root["trace"]) {
    expect_map(n, "trace");
    check_keys(n, "trace", {"file", "ring"});
    if (n["file"]) cfg.trace_file = str(n["file"], "trace.file");
    if (n["ring"]) {
      const auto r = u64(n["ring"], "trace.ring");
      if (r < 16 || r > (1u << 20) || (r & (r - 1)) != 0) error(n["ring"], "trace.ring", "must be a power of two in 16..1048576");
      cfg.trace_ring = static_cast<std::size_t>(r);
    }
  }
}

Result<YAML::Node> load_yaml(const std::string& text, const std::string& file) {
  try {
    return YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    return fail(Errc::parse, file + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
}

Result<std::string> read_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) return fail(Errc::not_found, path + ": cannot open the config file (check --config)");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Result<void> parse_text_into(RobotConfig& cfg, const std::string& text, const std::string& file) {
  auto root = load_yaml(text, file);
  if (!root) return Unexpected<Error>{root.error()};
  try {
    Parser(file).parse_root(cfg, *root);
  } catch (const ConfigError& e) {
    return fail(Errc::invalid_argument, e.message);
  } catch (const YAML::Exception& e) {
    return fail(Errc::parse, file + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  return {};
}

/// Nothing but the struct's defaults: cameras and the process table come from the file
/// (config/robot.yaml holds DESIGN.md's table, the paper's Table 2).
RobotConfig defaults() { return RobotConfig{}; }

bool valid_cpus(const std::vector<int>& v) {
  return std::all_of(v.begin(), v.end(), [](int c) { return c >= 0 && c < 1024; });
}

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

bool is_hard_tracker(std::string_view kind) noexcept { return kind.rfind("obstacles", 0) == 0; }

Result<void> validate(const RobotConfig& cfg) {
  const auto err = [](const Where& w, const std::string& key, const std::string& what) {
    return fail(Errc::invalid_argument, w.str() + ": " + key + ": " + what);
  };
  const Where top{cfg.file, 0};
  if (cfg.cameras.empty()) return err(top, "cameras", "at least one camera is needed");
  if (cfg.cameras.size() > static_cast<std::size_t>(kMaxCameras))
    return err(cfg.cameras[kMaxCameras].where, "cameras", "at most " + std::to_string(kMaxCameras) + " cameras");
  if (cfg.processes.empty()) return err(top, "processes", "the process table is empty");
  if (cfg.processes.size() > static_cast<std::size_t>(kMaxProcesses))
    return err(cfg.processes[kMaxProcesses].where, "processes", "at most " + std::to_string(kMaxProcesses) + " processes");
  if (cfg.instance.empty() || cfg.instance.find('/') != std::string::npos || cfg.instance.size() > 40)
    return err(top, "instance", "must be 1..40 characters without '/'");
  std::set<std::string> names;
  int lowest_hard = kMaxPriority + 1, highest_soft = 0;
  const ProcessConfig* highest_soft_p = nullptr;
  const ProcessConfig* lowest_hard_p = nullptr;
  for (const auto& p : cfg.processes) {
    const std::string k = "processes." + p.name;
    if (p.name.empty() || p.name.size() > 15)
      return err(p.where_name, k + ".name", "'" + p.name + "' must be 1..15 characters (it is an RTDB task name)");
    if (!names.insert(p.name).second) return err(p.where_name, k + ".name", "duplicate process name '" + p.name + "'");
    const auto* cam = cfg.camera(p.camera);
    if (!cam) {
      std::string list;
      for (const auto& c : cfg.cameras) list += (list.empty() ? "" : ", ") + c.name;
      return err(p.where_camera, k + ".camera", "unknown camera '" + p.camera + "' (cameras: " + list + ")");
    }
    const auto kt = known_trackers();
    if (std::find(kt.begin(), kt.end(), p.tracker) == kt.end()) {
      std::string list;
      for (const auto& t : kt) list += (list.empty() ? "" : ", ") + t;
      return err(p.where_tracker, k + ".tracker", "unknown tracker '" + p.tracker + "' (known: " + list + ")");
    }
    const auto cp = cam->period();
    const double pms = to_ms(p.period), cms = to_ms(cp);
    char buf[64];
    std::snprintf(buf, sizeof buf, "%g", pms);
    const std::string pstr = buf;
    std::snprintf(buf, sizeof buf, "%g", cms);
    const std::string cstr = buf;
    // Periods are in whole frames: compare in frames with a tolerance for non-integer ms periods.
    const double frames = pms / cms;
    if (p.period <= Duration::zero() || frames < 0.999 || std::fabs(frames - std::round(frames)) > 1e-3)
      return err(p.where_period, k + ".period_ms",
                 pstr + " is not a multiple of the camera period (" + cstr + " ms, camera '" + p.camera + "')");
    const double off_frames = to_ms(p.offset) / cms;
    std::snprintf(buf, sizeof buf, "%g", to_ms(p.offset));
    if (std::fabs(off_frames - std::round(off_frames)) > 1e-3)
      return err(p.where_offset, k + ".offset_ms",
                 std::string(buf) + " is not a multiple of the camera period (" + cstr + " ms)");
    if (p.offset >= p.period)
      return err(p.where_offset, k + ".offset_ms", std::string(buf) + " must be smaller than the period (" + pstr + ")");
    if (p.priority < kMinPriority || p.priority > kMaxPriority)
      return err(p.where_priority, k + ".priority",
                 std::to_string(p.priority) + " is out of range " + std::to_string(kMinPriority) + ".." +
                     std::to_string(kMaxPriority));
    if (p.klass == TaskClass::hard && !is_hard_tracker(p.tracker))
      return err(p.where_tracker, k + ".tracker",
                 "'" + p.tracker + "' has unbounded run time and cannot be a hard task (hard: obstacles_*)");
    if (p.klass == TaskClass::hard && p.period != cp)
      return err(p.where_period, k + ".period_ms", "a hard task runs on every frame: period must be " + cstr);
    if (p.klass == TaskClass::hard) {
      if (p.priority < lowest_hard) { lowest_hard = p.priority; lowest_hard_p = &p; }
    } else if (p.priority > highest_soft) {
      highest_soft = p.priority;
      highest_soft_p = &p;
    }
  }
  if (lowest_hard_p && highest_soft_p && highest_soft >= lowest_hard)
    return err(highest_soft_p->where_priority, "processes." + highest_soft_p->name + ".priority",
               std::to_string(highest_soft) + " must be below every hard task's priority (" + lowest_hard_p->name +
                   ": " + std::to_string(lowest_hard) + ")");
  for (const auto& c : cfg.cameras) {
    int readers = 0;
    for (const auto& p : cfg.processes) readers += p.camera == c.name;
    if (readers == 0) return err(c.where, "cameras." + c.name, "no process uses this camera");
  }
  if (!valid_cpus(cfg.policy.rt_cpus) || !valid_cpus(cfg.policy.soft_cpus))
    return err(top, "policy", "CPU ids must be in 0..1023");
  if (cfg.display.enabled && !cfg.camera(cfg.display.camera))
    return err(top, "display.camera", "unknown camera '" + cfg.display.camera + "'");
  for (const auto& [task, line] : cfg.gpio.activity) {
    (void)line;
    const int pi = cfg.process_index(task);
    if (pi < 0 || cfg.processes[static_cast<std::size_t>(pi)].klass != TaskClass::hard)
      return err(top, "gpio.activity." + task, "'" + task + "' is not a hard task of the process table (activity pins are driven by hard tasks)");
  }
  if (cfg.trace_ring < 16 || (cfg.trace_ring & (cfg.trace_ring - 1)) != 0)
    return err(top, "trace.ring", "must be a power of two >= 16");
  return {};
}

Result<RobotConfig> parse_config(const std::string& text, const std::string& file) {
  RobotConfig cfg = defaults();
  cfg.file = file;
  // A `base:` key names a config this one overlays (path relative to this file's folder).
  auto root = load_yaml(text, file);
  if (!root) return Unexpected<Error>{root.error()};
  if (root->IsMap() && (*root)["base"]) {
    const auto& b = (*root)["base"];
    if (!b.IsScalar())
      return fail(Errc::invalid_argument, file + ":" + std::to_string(b.Mark().line + 1) + ": base: expected a path");
    const auto base_path = (std::filesystem::path(file).parent_path() / b.Scalar()).lexically_normal().string();
    auto base = load_config(base_path);
    if (!base) return fail(base.error().code, base.error().message + " (base of " + file + ")");
    return apply_overlay(std::move(*base), file);
  }
  if (auto r = parse_text_into(cfg, text, file); !r) return Unexpected<Error>{r.error()};
  if (auto r = validate(cfg); !r) return Unexpected<Error>{r.error()};
  return cfg;
}

Result<RobotConfig> load_config(const std::string& path) {
  auto text = read_file(path);
  if (!text) return Unexpected<Error>{text.error()};
  return parse_config(*text, path);
}

Result<RobotConfig> apply_overlay(RobotConfig base, const std::string& path) {
  auto text = read_file(path);
  if (!text) return Unexpected<Error>{text.error()};
  if (auto r = parse_text_into(base, *text, path); !r) return Unexpected<Error>{r.error()};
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
