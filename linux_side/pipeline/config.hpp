// Robot configuration of the vision pipeline (config/robot.yaml): cameras, the process table of
// the paper's Table 2, policies, workload emulation. load_config() parses with yaml-cpp and
// validates everything before anything starts; every error names file, line and key.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "linux_side/hw/gpio.hpp"
#include "rt/dispatch/dispatcher.hpp"
#include "shared/clock.hpp"
#include "shared/error.hpp"

namespace reflex::pipeline {

/// Where a value came from, for error messages: "config/robot.yaml:14".
struct Where {
  std::string file;
  int line = 0;  // 1-based; 0 = not given (default value)
  std::string str() const { return line ? file + ":" + std::to_string(line) : file; }
};

enum class SourceKind : std::uint8_t { synthetic, raw, video, v4l2 };
enum class TaskClass : std::uint8_t { hard, soft };
enum class SoftScheduling : std::uint8_t { normal, fifo };
/// What happens to a release that finds its soft process still busy: the dispatcher's own policy.
using dispatch::OverloadPolicy;
enum class Architecture : std::uint8_t { modular, monolithic };

const char* to_string(SourceKind) noexcept;
const char* to_string(TaskClass) noexcept;
const char* to_string(SoftScheduling) noexcept;
const char* to_string(OverloadPolicy) noexcept;
const char* to_string(Architecture) noexcept;

/// A V4L2 camera control from `cameras.<name>.controls` (set at start, read back; see V4l2Source).
struct CameraControl {
  std::string name;                 // "exposure", "gain", "white_balance", "brightness", ...
  std::int32_t value = 0;
  Where where;
};

struct CameraConfig {
  std::string name;                 // "front", "omni"
  SourceKind source = SourceKind::synthetic;
  std::string source_path;          // raw: recording dir; video: file; v4l2: device
  bool loop = true;                 // raw/video: start over at the end
  int width = 320;
  int height = 240;
  double fps = 20.0;
  int pool_slots = 0;               // 0: readers + 2 (the frame pool's never-wait bound)
  std::string calibration;          // OpenCV calibration file; empty: config/cameras/<name>.yaml
  std::vector<CameraControl> controls;  // v4l2: camera controls, in file order
  Duration capture_wcet{};          // declared cost of its capture process per frame (0: measured at start-up)
  // `pacing: trigger`: frames are taken at the edges of gpio.frame_trigger.<name> (an external
  // trigger, e.g. the motion controller's or a strobe's) instead of the frame-rate timer, and
  // stamped with the edge's kernel timestamp: latency then starts at the trigger.
  bool trigger_paced = false;
  Where where, where_path, where_calibration, where_pacing;
  /// Frame period as an exact Duration (rounded to ns).
  Duration period() const noexcept {
    return Duration(static_cast<std::int64_t>(1e9 / fps + 0.5));
  }
};

struct ProcessConfig {
  std::string name;                 // "Ball_Fr"
  std::string camera;               // "front"
  std::string tracker;              // tracker kind, e.g. "ball_front"
  Duration period{};
  Duration offset{};
  int priority = 0;                 // SCHED_FIFO priority (hard: always; soft: with soft_scheduling fifo)
  TaskClass klass = TaskClass::soft;
  // Emulated cost multiplier (1 = the global cost model).
  double cost_scale = 1.0;
  // Test hook: extra busy time per activation, to provoke overload (0 = none).
  Duration extra_work{};
  Duration wcet{};                  // declared worst-case execution time (0: measured at start-up)
  // Precedences (CAMBADA PMAN's PMAN_prec_add): each time it is due, released only after these
  // processes of the same camera completed a release since its last one.
  std::vector<std::string> after;
  // tracker "external": a CAMBADA PMAN process that reflex did not write, activated by this row's
  // dispatcher under its PMAN name (this row's name). `program`: the command to start it (empty:
  // it is started by someone else and attaches by itself). Needs the `pman:` table.
  std::vector<std::string> program;
  Where where, where_name, where_camera, where_tracker, where_period, where_offset, where_priority, where_wcet,
      where_after;
};

/// The tracker kind of a process reflex hosts but did not write (a CAMBADA PMAN program).
inline constexpr char kExternalTracker[] = "external";

/// Workload emulation: make each task spend the time its work cost on the paper's 833 MHz PIII.
struct EmulationConfig {
  bool enabled = false;
  double ns_per_pixel = 0;          // busy time per pixel the task visited
  Duration per_activation{};        // fixed overhead per activation
  Duration per_frame_grab{};        // monolithic: grabbing/converting a frame
  double jitter = 0;                // +- relative random variation of the cost (0..1)
  std::uint64_t seed = 1;
};

struct PolicyConfig {
  SoftScheduling soft_scheduling = SoftScheduling::normal;
  OverloadPolicy overload = OverloadPolicy::skip;
  bool restart_soft = true;
  Duration restart_backoff = std::chrono::milliseconds(200);
  int max_restarts = 20;            // crashes of one soft process tolerated per restart_window...
  Duration restart_window = std::chrono::seconds(60);  // ...beyond them it is given up on, the rest runs on
  std::vector<int> rt_cpus;         // CPUs for the RT executive (and FIFO soft processes); empty: any
  std::vector<int> soft_cpus;       // CPUs for the soft processes; empty: any
  bool lock_memory = true;
  bool strict_rt = false;           // fail instead of running best-effort without privileges
  Duration watchdog{};              // hard task watchdog (0: 2 camera periods)
  /// Admission at start-up: a hard-task set whose worst-case response (fixed priorities, each
  /// task's declared or measured cost, the capture processes' too) exceeds a period is refused,
  /// or only warned about.
  enum class Admission : std::uint8_t { refuse, warn, off } admission = Admission::refuse;
  Where where_rt_cpus, where_soft_cpus;
};

struct DisplayConfig {
  bool enabled = false;
  std::string snapshot_dir = "build/snapshots";
  Duration snapshot_every = std::chrono::seconds(2);
  std::string camera = "front";
};

struct SimConfig {
  std::string config = "config/sim.yaml";  // the synthetic field's own config (linux_side/sim)
  std::uint64_t seed = 0;                  // 0: the seed of that file; else overrides it
};

struct ExperimentConfig {
  std::uint64_t frames = 0;         // frames per architecture (0: not an experiment config)
  std::string output_dir = "build/experiment-paper";
};

struct RobotConfig {
  std::string file;                 // path it was loaded from
  std::string instance = "reflex";  // shm name prefix, so tests can run side by side
  std::string agent = "robot1";
  Architecture architecture = Architecture::modular;
  std::vector<CameraConfig> cameras;
  std::vector<ProcessConfig> processes;
  std::string colours;              // colour calibration file
  std::string rtdb_conf;            // rtdb.conf
  SimConfig sim;
  PolicyConfig policy;
  EmulationConfig emulate;
  DisplayConfig display;
  ExperimentConfig experiment;
  Duration status_interval = std::chrono::seconds(1);
  std::string trace_file;           // empty: no trace file
  std::size_t trace_ring = 4096;    // records per process trace ring (power of two)
  std::size_t trace_memory = 1u << 18;  // activation records the supervisor keeps in memory (the file gets all)
  hw::GpioConfig gpio;              // `gpio:` (config/gpio.yaml's format); empty: no GPIO
  Where where_agent, where_colours, where_rtdb_conf, where_sim_config;  // for start-up checks
  // `team: {name, domain, profile, interface, period_ms, lease_ms}`: when present the supervisor
  // also runs reflex-bridge for this agent (it reads the same section; linux_side/team).
  struct Team {
    bool enabled = false;
    std::string name, profile, interface;  // empty: the bridge's defaults / environment
    int domain = -1, period_ms = 0, lease_ms = 0;  // -1 / 0: the bridge's defaults
    int lease_periods = 0, max_clock_skew_ms = 0;  // 0: the bridge's defaults (3 periods, 30 s)
  } team;
  // `pman: {key}`: the process table published as a CAMBADA PMAN table (key as PMAN_init2's; PMAN's
  // `reflex-pman show`, PMAN_query, and PMAN_msgupd for on-line period / phase / deadline changes),
  // and the table external processes attach to.
  struct Pman {
    bool enabled = false;
    long key = 0x9011;  // SHMEM_OCAM_PMAN_KEY
  } pman;

  const CameraConfig* camera(std::string_view name) const noexcept;
  int camera_index(std::string_view name) const noexcept;
  int process_index(std::string_view name) const noexcept;
};

/// The tracker kinds the pipeline knows (the vision library's registry), by process-table name.
std::vector<std::string> known_trackers();
bool is_hard_tracker(std::string_view kind) noexcept;

inline constexpr int kMaxCameras = 4;
inline constexpr int kMaxProcesses = 16;
inline constexpr int kMinPriority = 1;
inline constexpr int kMaxPriority = 98;  // 99 is left to watchdogs / the kernel's own threads

/// [non-rt] Parse and validate a robot config. Relative paths inside it are kept as written
/// (resolved against the working directory, like the command line's own --config).
Result<RobotConfig> load_config(const std::string& path);
/// [non-rt] Parse and validate a config held in a string (`file` names it in messages).
Result<RobotConfig> parse_config(const std::string& text, const std::string& file);
/// [non-rt] Apply an overlay file (e.g. config/experiments/paper.yaml) on top of `base`:
/// present keys replace, a `processes` list replaces the whole table; then re-validate.
Result<RobotConfig> apply_overlay(RobotConfig base, const std::string& path);
/// [non-rt] The checks of load_config on an already built config (after command-line overrides).
Result<void> validate(const RobotConfig& cfg);

/// [non-rt] Human-readable one-table summary of the process table.
std::string describe(const RobotConfig& cfg);

}  // namespace reflex::pipeline
