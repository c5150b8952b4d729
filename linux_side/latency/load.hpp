// The --load stressor: CPU and/or memory load on the CPUs that are not measured, so latency is
// measured the way OSADL does (idle numbers flatter every kernel). Uses stress-ng when installed
// (or when asked), otherwise a built-in one: one forked child per CPU, pinned, spinning on
// arithmetic (cpu) and/or rewriting a 64 MiB buffer (vm, to thrash caches and the memory bus).
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

#include "shared/error.hpp"

namespace reflex::latency {

class Load {
 public:
  /// [non-rt] Start `spec` ("cpu", "vm", "cpu,vm") on `cpus` with `tool` (auto|stress-ng|builtin).
  static Result<Load> start(const std::string& spec, const std::vector<int>& cpus, const std::string& tool);
  Load(Load&& o) noexcept : pids_(std::move(o.pids_)), desc_(std::move(o.desc_)) { o.pids_.clear(); }
  Load& operator=(Load&&) = delete;
  Load(const Load&) = delete;
  ~Load() { stop(); }
  /// [non-rt] Stop and reap the stressor processes (idempotent).
  void stop() noexcept;
  /// For the report: "stress-ng --cpu 1 --vm 1 --taskset 0" or "builtin cpu,vm on CPUs 0".
  const std::string& description() const noexcept { return desc_; }

 private:
  Load() = default;
  std::vector<pid_t> pids_;
  std::string desc_;
};

/// [non-rt] The CPUs not in `used` (all CPUs when `used` covers every one).
std::vector<int> other_cpus(const std::vector<int>& used);

}  // namespace reflex::latency
