// The RT executive: one process hosting hard tasks (modules, see module.hpp), each in its own
// SCHED_FIFO thread pinned to its CPU, released by a PeriodicTimer or by an EventSource with a
// watchdog. The executive owns each activation: it stamps release, start and end, sets the
// deadline, lets the body add the frame and the vision payload, and records the one
// ActivationRecord (shared/activation.hpp) into the task's log. Guarantees: after start() the
// activation path (wait, body, stamps, stats, trace) makes no heap allocation, takes no lock and
// logs nothing; the stats and traces are readable from other processes while it runs.
#pragma once

#include <atomic>
#include <cstddef>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rt/executive/event_source.hpp"
#include "rt/executive/exec_layout.hpp"
#include "rt/executive/module.hpp"
#include "rt/hygiene/hygiene.hpp"
#include "rt/periodic.hpp"
#include "shared/error.hpp"

namespace reflex::exec {

enum class ReleaseKind : std::uint8_t { periodic = 0, event = 1 };

struct TaskConfig {
  std::string name;                 // instance name (<= 31 chars), e.g. "Avoid_Fr"
  std::string module;               // registered module name
  ReleaseKind release = ReleaseKind::periodic;
  Duration period{};                // periodic: release period (> 0); event: the nominal period, for people
  Duration offset{};                // periodic: first release = executive start + offset
  Duration deadline{};              // relative; 0 = period (periodic) / watchdog (event)
  Duration watchdog{};              // event: release anyway after this long without an event; 0 = none
  std::string event;                // event: the EventSource's name in the map given to create()
  int priority = 50;                // SCHED_FIFO 1..99
  int cpu = -1;                     // -1: the executive's rt_cpu
  rt::OverrunPolicy overrun = rt::OverrunPolicy::catch_up;
  std::size_t scratch_bytes = 0;    // preallocated, zeroed, TaskContext::scratch
  std::map<std::string, std::string> params;
  void* host = nullptr;             // handed to the module as TaskContext::host (the host's state for this task)
  std::optional<ActivationLog> log; // record into this log (the host's, e.g. in its own shm); none: the executive's region
  int record_process = -1;          // ActivationRecord::process of this task's records; -1: its index
};

/// Called in every task thread after its RT set-up and before its first activation (enter), and
/// after its last one (leave) — e.g. to mark the thread for an allocation hook.
struct RtThreadHooks {
  void (*enter)(const char* task) = nullptr;
  void (*leave)(const char* task) = nullptr;
};

struct ExecutiveConfig {
  std::string shm_name = "reflex.exec";  // stats + trace region (/dev/shm/<name>)
  int rt_cpu = -1;                  // -1: the last online CPU
  bool lock_memory = true;
  bool hold_dma_latency = true;
  bool strict = false;              // refuse to run degraded
  std::size_t trace_capacity = 1024;  // records per task ring (power of two)
  Duration start_delay = std::chrono::milliseconds(5);  // from start() to the common time origin
  std::vector<TaskConfig> tasks;
  RtThreadHooks hooks;
  std::string source = "<config>";  // where the config came from, for messages
};

using EventMap = std::map<std::string, EventSource*>;

class Executive {
 public:
  /// [init-only] Resolve modules by name, run their init entries, create the shm region. Fails
  /// with a message naming the task and what to fix (unknown module, bad period, ...).
  static Result<std::unique_ptr<Executive>> create(ExecutiveConfig cfg, const EventMap& events = {});
  ~Executive();
  Executive(const Executive&) = delete;
  Executive& operator=(const Executive&) = delete;

  /// [init-only] Start every task thread and release them on a common time origin. In strict mode a
  /// thread that cannot get SCHED_FIFO / its CPU makes this fail (and stops the others).
  Result<void> start();
  /// [non-rt] Ask the tasks to stop and join them (returns within about one period/watchdog).
  void stop();

  const rt::HygieneReport& hygiene() const noexcept;
  bool best_effort() const noexcept;
  std::size_t task_count() const noexcept;
  const TaskConfig& task_config(std::size_t i) const noexcept;
  /// [rt-safe] Latest published stats of task i (its thread lives in this process, so a
  /// consistent copy is always had within the log's bounded retries; zeros if not).
  ActivationStats stats(std::size_t i) const noexcept;
  /// [non-rt] Consumer side of task i's trace ring — at most ONE consumer per ring, in this or
  /// another process (then do not call this here).
  bool try_pop_trace(std::size_t i, ActivationRecord& out) noexcept;
  TimePoint origin() const noexcept;
  const std::string& shm_name() const noexcept;

  struct Impl;

 private:
  explicit Executive(std::unique_ptr<Impl> impl) noexcept;
  std::unique_ptr<Impl> impl_;
};

/// [non-rt] Load an executive config from YAML (`executive:` section, see executive.example.yaml).
/// Errors name file:line: key (e.g. `exec.yaml:7: executive.tasks[1].module: "foo" is not a
/// registered module (registered: noop, spin)`).
Result<ExecutiveConfig> load_config(const std::string& path);
/// [non-rt] Same, from text (`source` names it in messages).
Result<ExecutiveConfig> parse_config(const std::string& yaml_text, const std::string& source);

/// [non-rt] Text table of an executive's stats, for people.
std::string format_stats_table(const std::vector<std::string>& names, const std::vector<ActivationStats>& stats);

}  // namespace reflex::exec
