// RT hygiene for a whole process, in one place: what the system allows (RT throttling, memlock and
// rtprio limits, capabilities), /dev/cpu_dma_latency held at 0 while running, and rt::apply()
// (mlockall + pre-faulting, affinity, SCHED_FIFO). Guarantees: every degraded item is named with
// its fix in HygieneReport and makes best_effort() true; with strict, the first one is an error.
#pragma once

#include <sys/resource.h>

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rt/sched.hpp"
#include "shared/error.hpp"

namespace reflex::rt {

/// What the kernel and the process limits allow, read from /proc and getrlimit; no side effects.
struct SystemLimits {
  // RT throttling: SCHED_FIFO threads may use at most rt_runtime_us of every rt_period_us
  // (/proc/sys/kernel/sched_rt_{runtime,period}_us); -1 = unthrottled. The default 950000/1000000
  // leaves 5% to SCHED_OTHER so that a runaway FIFO loop cannot hang the machine.
  std::int64_t rt_runtime_us = -2;  // -2: could not read
  std::int64_t rt_period_us = -2;
  rlim_t memlock_soft = 0, memlock_hard = 0;  // RLIMIT_MEMLOCK bytes (RLIM_INFINITY = unlimited)
  rlim_t rtprio_soft = 0, rtprio_hard = 0;    // RLIMIT_RTPRIO: highest FIFO priority without CAP_SYS_NICE
  bool cap_sys_nice = false;                  // effective capability: SCHED_FIFO at any priority
  bool cap_ipc_lock = false;                  // effective capability: mlockall beyond RLIMIT_MEMLOCK
  bool dma_latency_present = false;           // /dev/cpu_dma_latency exists (PM QoS)
  std::string isolated_cpus;                  // /sys/devices/system/cpu/isolated ("" = none)
  std::string kernel_preempt;                 // e.g. "PREEMPT_DYNAMIC", "PREEMPT_RT" (uname -v)

  bool throttled() const noexcept { return rt_runtime_us >= 0; }
  /// Can this process get SCHED_FIFO at `priority`?
  bool fifo_allowed(int priority) const noexcept {
    return cap_sys_nice || (rtprio_soft == RLIM_INFINITY || static_cast<rlim_t>(priority) <= rtprio_soft);
  }
};

/// [non-rt] Read the limits above.
SystemLimits inspect_system();

/// Holds a PM QoS request on /dev/cpu_dma_latency while alive: writing 0 there keeps every CPU out
/// of deep C-states (wake-up from C6 costs tens to hundreds of microseconds). The kernel drops the
/// request when the file is closed, so the value only holds as long as this object lives.
class DmaLatencyHold {
 public:
  /// [init-only] Open the device and write `target` (0 = no C-state exit latency tolerated).
  static Result<DmaLatencyHold> acquire(std::chrono::microseconds target = std::chrono::microseconds{0});
  DmaLatencyHold(DmaLatencyHold&& o) noexcept : fd_(o.fd_), target_(o.target_) { o.fd_ = -1; }
  DmaLatencyHold& operator=(DmaLatencyHold&& o) noexcept;
  DmaLatencyHold(const DmaLatencyHold&) = delete;
  DmaLatencyHold& operator=(const DmaLatencyHold&) = delete;
  ~DmaLatencyHold();
  bool held() const noexcept { return fd_ >= 0; }
  std::chrono::microseconds target() const noexcept { return target_; }

 private:
  DmaLatencyHold(int fd, std::chrono::microseconds t) noexcept : fd_(fd), target_(t) {}
  int fd_ = -1;
  std::chrono::microseconds target_{0};
};

/// [non-rt] The value currently in force on /dev/cpu_dma_latency (the minimum of all requests).
std::optional<std::chrono::microseconds> read_dma_latency();

struct HygieneOptions {
  RtSetup setup;                  // for the calling thread (priority 0: leave the policy alone)
  bool hold_dma_latency = true;
  bool strict = false;            // fail on the first degraded item instead of reporting it
};

/// What enter() achieved; print it (to_text / to_json) in every tool's output.
struct HygieneReport {
  RtStatus status;                // of the calling thread
  SystemLimits limits;
  bool dma_latency_held = false;
  std::vector<std::string> notes; // facts worth knowing that do not degrade the run (throttling, isolcpus)
  bool strict = false;
  bool best_effort() const noexcept { return status.best_effort(); }
  /// [non-rt] "# rt: SCHED_FIFO 80, memory locked, pinned, cpu_dma_latency 0us held" + one line per
  /// warning and note, each prefixed with `prefix`.
  std::string to_text(const std::string& prefix = "# ") const;
  nlohmann::json to_json() const;
};

/// Process-wide RT set-up that lives as long as the run (it owns the cpu_dma_latency request).
class Hygiene {
 public:
  /// [init-only] Inspect, hold /dev/cpu_dma_latency, apply opts.setup to the calling thread.
  static Result<Hygiene> enter(const HygieneOptions& opts);
  const HygieneReport& report() const noexcept { return report_; }
  HygieneReport& report() noexcept { return report_; }

 private:
  Hygiene(HygieneReport r, std::optional<DmaLatencyHold> h) : report_(std::move(r)), dma_(std::move(h)) {}
  HygieneReport report_;
  std::optional<DmaLatencyHold> dma_;
};

/// [non-rt] Capability names missing for a full RT run, e.g. "CAP_SYS_NICE"; for messages.
std::string describe_missing_privileges(const SystemLimits& l, int priority, bool lock_memory);

}  // namespace reflex::rt
