// Helpers for the shared/ tests: unique shm names per test process, and a forked child whose exit
// status is the result (children use only async-signal-safe calls and _exit, so fork is safe in
// multi-threaded test binaries and under TSan).
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <string>

#include <gtest/gtest.h>

namespace reflex::test {

/// "reflex-test-<pid>-<tag>": unique per test process, so parallel ctest runs never collide.
inline std::string shm_name(const std::string& tag) {
  return "reflex-test-" + std::to_string(::getpid()) + "-" + tag;
}

/// Fork; the child runs fn() and _exit()s with its return value (0..255).
template <class Fn>
pid_t fork_child(Fn fn) {
  const pid_t pid = ::fork();
  if (pid == 0) ::_exit(fn());
  return pid;
}

/// Wait for a child; returns its exit code, or 128 + signal number if it was killed, -1 on error.
inline int wait_child(pid_t pid) {
  int st = 0;
  if (::waitpid(pid, &st, 0) != pid) return -1;
  if (WIFEXITED(st)) return WEXITSTATUS(st);
  if (WIFSIGNALED(st)) return 128 + WTERMSIG(st);
  return -1;
}

}  // namespace reflex::test
