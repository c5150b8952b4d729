// Hard-task modules: the user-space counterpart of the RTAI kernel modules the original tasks
// were. A module has an init entry (may allocate: it runs before the task's thread goes real-time),
// a body run once per activation (must not allocate, lock or log), and a cleanup entry.
// REFLEX_RT_MODULE registers one at static-initialisation time; the executive loads it by name.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "shared/activation.hpp"
#include "shared/clock.hpp"

namespace reflex::exec {

using reflex::ActivationKind;

/// One activation as the body sees it.
struct Activation {
  std::uint64_t index = 0;      // 0, 1, 2, ... per task
  ActivationKind kind = ActivationKind::periodic;
  TimePoint release{};          // when the task was due (timer release, event stamp or watchdog deadline)
  TimePoint start{};            // when the body was entered
  std::uint64_t event_seq = 0;  // event tasks: the sequence that released it
  std::uint64_t missed = 0;     // periodic tasks: releases already passed when the wait began
};

/// Preallocated per-task state handed to every entry. Everything a body needs is sized here at
/// init; the executive never allocates for it after start.
struct TaskContext {
  std::string_view task_name;                  // instance name from the config (e.g. "Avoid_Fr")
  std::string_view module_name;
  Duration period{};
  int priority = 0;
  const std::map<std::string, std::string>* params = nullptr;  // config "params:", read at init
  std::span<std::byte> scratch;                // config scratch_bytes, zeroed, locked
  void* host = nullptr;                        // what the host program handed this task (TaskConfig::host)
  void* state = nullptr;                       // set by init, freed by cleanup
  /// The record of the current activation (valid inside the body only). The executive has set
  /// release, start, index, kind, event_seq and skipped_activations; the body may fill the
  /// frame fields, frame_seq, frames_skipped, payload and flags (e.g. kActNoFrame), and move
  /// `release` to when its event really happened (the frame's arrival in the pool): the
  /// deadline is then counted from there. The executive stamps the end and records it.
  ActivationRecord* record = nullptr;

  /// [init-only] A param or `fallback`.
  std::string param(const std::string& key, const std::string& fallback = "") const {
    if (!params) return fallback;
    auto it = params->find(key);
    return it == params->end() ? fallback : it->second;
  }
};

using ModuleInit = int (*)(TaskContext&);     // 0 = ok; otherwise an errno-style code (like insmod)
using ModuleCleanup = void (*)(TaskContext&);
using ModuleBody = void (*)(TaskContext&, const Activation&);

struct ModuleDesc {
  const char* name;
  ModuleInit init;        // may be nullptr
  ModuleCleanup cleanup;  // may be nullptr
  ModuleBody body;
};

/// The process-wide table of registered modules. Registration happens during static
/// initialisation only; lookups are [init-only].
class ModuleRegistry {
 public:
  static bool add(const ModuleDesc& d) noexcept;
  static const ModuleDesc* find(std::string_view name) noexcept;
  static std::vector<std::string> names();
  static constexpr std::size_t kMaxModules = 64;
};

}  // namespace reflex::exec

/// Register a hard-task module. Use at namespace scope in a .cpp that is linked into the host
/// executable (an OBJECT library or the executable itself: a static archive member nobody
/// references is dropped by the linker, and its module with it).
///   REFLEX_RT_MODULE(avoid_front, avoid_init, avoid_cleanup, avoid_body);
#define REFLEX_RT_MODULE(name, init_fn, cleanup_fn, body_fn)                                        \
  [[maybe_unused]] static const bool reflex_rt_module_registered_##name =                           \
      ::reflex::exec::ModuleRegistry::add(::reflex::exec::ModuleDesc{#name, init_fn, cleanup_fn, body_fn})
