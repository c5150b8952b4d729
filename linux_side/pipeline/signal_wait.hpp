// SIGINT / SIGTERM / SIGHUP / SIGCHLD of the supervisor through a signalfd, so its one thread
// sleeps in poll() until a signal, a child's exit or its next deadline. [non-rt].
#pragma once

#include <signal.h>

#include <atomic>
#include <chrono>

namespace reflex::pipeline {

/// Set by SIGINT / SIGTERM / SIGHUP (and request_stop()): the supervisor stops cleanly.
extern std::atomic<bool> g_stop;
/// The last stop signal received (0: none, or request_stop()).
extern std::atomic<int> g_stop_signal;

/// From the first line of main: SIGINT / SIGTERM / SIGHUP only set g_stop, so a stop asked for
/// while the config is read or preflight builds the vision assets (seconds on a loaded machine)
/// ends the run at the start of the supervisor, with a summary, instead of killing it silently.
void catch_stop_signals();

class SignalWait {
 public:
  SignalWait();
  ~SignalWait();
  SignalWait(const SignalWait&) = delete;
  SignalWait& operator=(const SignalWait&) = delete;

  /// Sleep until a signal arrives or `until` (steady clock) passes. Stop signals set g_stop;
  /// SIGCHLD just wakes (the caller reaps).
  void wait_until(std::chrono::steady_clock::time_point until);
  /// In a forked child: close the signalfd, default dispositions and the mask the supervisor was
  /// started with.
  void restore_in_child() const noexcept;

 private:
  int fd_ = -1;
  sigset_t set_{}, old_mask_{};
  struct sigaction old_int_ {}, old_term_ {}, old_hup_ {};
};

}  // namespace reflex::pipeline
