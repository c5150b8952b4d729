// SignalWait (see signal_wait.hpp).
#include "linux_side/pipeline/signal_wait.hpp"

#include <poll.h>
#include <sys/signalfd.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <thread>

namespace reflex::pipeline {

std::atomic<bool> g_stop{false};
std::atomic<int> g_stop_signal{0};

namespace {
void on_signal(int sig) {
  g_stop_signal.store(sig, std::memory_order_relaxed);
  g_stop.store(true, std::memory_order_relaxed);
}
}  // namespace

void catch_stop_signals() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  for (int s : {SIGINT, SIGTERM, SIGHUP}) ::sigaction(s, &sa, nullptr);
}

// The dispositions are installed explicitly BEFORE the signals are blocked: a background job of a
// non-interactive shell inherits SIGINT as SIG_IGN, and an ignored signal is discarded even while
// blocked for a signalfd.
SignalWait::SignalWait() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGINT, &sa, &old_int_);
  ::sigaction(SIGTERM, &sa, &old_term_);
  ::sigaction(SIGHUP, &sa, &old_hup_);
  std::signal(SIGPIPE, SIG_IGN);
  sigemptyset(&set_);
  for (int s : {SIGINT, SIGTERM, SIGHUP, SIGCHLD}) sigaddset(&set_, s);
  ::sigprocmask(SIG_BLOCK, &set_, &old_mask_);
  fd_ = ::signalfd(-1, &set_, SFD_CLOEXEC | SFD_NONBLOCK);
}

SignalWait::~SignalWait() {
  if (fd_ >= 0) ::close(fd_);
  ::sigprocmask(SIG_SETMASK, &old_mask_, nullptr);
  ::sigaction(SIGINT, &old_int_, nullptr);
  ::sigaction(SIGTERM, &old_term_, nullptr);
  ::sigaction(SIGHUP, &old_hup_, nullptr);
}

void SignalWait::wait_until(std::chrono::steady_clock::time_point until) {
  const auto left = until - std::chrono::steady_clock::now();
  const auto ms = std::chrono::ceil<std::chrono::milliseconds>(left).count();
  if (ms > 0) {
    pollfd p{fd_, POLLIN, 0};
    if (fd_ >= 0) (void)::poll(&p, 1, static_cast<int>(std::min<long long>(ms, 60'000)));
    else std::this_thread::sleep_for(std::chrono::milliseconds(std::min<long long>(ms, 20)));  // no signalfd: poll
  }
  signalfd_siginfo si;
  while (fd_ >= 0 && ::read(fd_, &si, sizeof si) == static_cast<ssize_t>(sizeof si))
    if (si.ssi_signo != SIGCHLD) on_signal(static_cast<int>(si.ssi_signo));
}

void SignalWait::restore_in_child() const noexcept {
  if (fd_ >= 0) ::close(fd_);
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  std::signal(SIGHUP, SIG_DFL);
  ::sigprocmask(SIG_SETMASK, &old_mask_, nullptr);
}

}  // namespace reflex::pipeline
