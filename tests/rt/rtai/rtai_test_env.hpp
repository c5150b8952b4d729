// Test helper: every RTAI test binary gets its own registry namespace (so parallel runs never
// share objects) and removes it at exit. Include from exactly one source per test binary.
#pragma once

#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

#include "rtai_lxrt.h"

namespace rtai_test {

class NamespaceEnv : public ::testing::Environment {
 public:
  void SetUp() override {
    // REFLEX_RTAI_TEST_NAMESPACE: a test that starts this binary again names the namespace to use.
    const char* given = std::getenv("REFLEX_RTAI_TEST_NAMESPACE");
    const std::string ns = given && *given ? given : "reflex-rtai-test-" + std::to_string(::getpid());
    ::setenv("REFLEX_RTAI_NAMESPACE", ns.c_str(), 1);
    ASSERT_STREQ(reflex_rtai_namespace(), ns.c_str());
    pid_ = given && *given ? 0 : ::getpid();  // a given namespace is the starter's to remove
  }
  void TearDown() override {
    if (::getpid() == pid_) reflex_rtai_unlink();
  }

 private:
  pid_t pid_ = 0;
};

inline ::testing::Environment* const g_env = ::testing::AddGlobalTestEnvironment(new NamespaceEnv);

/// Counts for `v` milliseconds.
inline RTIME ms(long long v) { return nano2count(v * 1'000'000); }

/// Poll `pred` (yielding) until it holds or a generous bound passes; only for waiting until another
/// thread or process reached a state (blocked, ready), never to measure time.
template <class P>
bool eventually(P pred, int seconds = 20) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
  while (!pred()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  return true;
}

/// The scheduler state letter of a /proc stat file ('S' sleeping, 'R' running, ...).
inline char stat_state(const char* path) {
  FILE* f = std::fopen(path, "r");
  if (!f) return '?';
  char buf[512] = {};
  const size_t n = std::fread(buf, 1, sizeof buf - 1, f);
  std::fclose(f);
  const char* p = std::strrchr(buf, ')');  // comm may contain spaces
  return (n > 0 && p && p[1] == ' ') ? p[2] : '?';
}

/// ... of thread `tid` of this process, and of (the main thread of) process `pid`.
inline char thread_state(pid_t tid) {
  char path[64];
  std::snprintf(path, sizeof path, "/proc/self/task/%d/stat", static_cast<int>(tid));
  return stat_state(path);
}
inline char process_state(pid_t pid) {
  char path[64];
  std::snprintf(path, sizeof path, "/proc/%d/stat", static_cast<int>(pid));
  return stat_state(path);
}

/// Runs `body` in a forked child; returns its exit code, or -1 (signal). With pid_out, returns
/// at once and the caller waits (wait_child).
template <class F>
int in_child(F body, pid_t* pid_out = nullptr) {
  const pid_t pid = ::fork();
  if (pid == 0) ::_exit(body());
  if (pid_out) {
    *pid_out = pid;
    return 0;
  }
  int st = 0;
  if (::waitpid(pid, &st, 0) != pid) return -1;
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

inline int wait_child(pid_t pid) {
  int st = 0;
  if (::waitpid(pid, &st, 0) != pid) return -1;
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

/// True if a thread of this process may use SCHED_FIFO (tried on a scratch thread).
inline bool fifo_permitted() {
  bool ok = false;
  std::thread t([&] {
    sched_param sp{};
    sp.sched_priority = 10;
    ok = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) == 0;
  });
  t.join();
  return ok;
}

}  // namespace rtai_test
