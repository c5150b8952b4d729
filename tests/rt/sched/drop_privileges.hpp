// Test helper: run a function in a forked child that has lost its RT privileges (CAP_SYS_NICE and
// CAP_IPC_LOCK dropped, RLIMIT_RTPRIO 0, RLIMIT_MEMLOCK 64 KiB) and bring back what it printed.
#pragma once

#include <sys/capability.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <functional>
#include <string>

namespace reflex::rt_testing {

/// [non-rt] Drop the RT privileges of the calling process. Returns false if that failed.
inline bool drop_rt_privileges() {
  cap_t caps = cap_get_proc();
  if (!caps) return false;
  const cap_value_t drop[] = {CAP_SYS_NICE, CAP_IPC_LOCK};
  bool ok = cap_set_flag(caps, CAP_EFFECTIVE, 2, drop, CAP_CLEAR) == 0 &&
            cap_set_flag(caps, CAP_PERMITTED, 2, drop, CAP_CLEAR) == 0 &&
            cap_set_flag(caps, CAP_INHERITABLE, 2, drop, CAP_CLEAR) == 0 && cap_set_proc(caps) == 0;
  cap_free(caps);
  rlimit r{0, 0};
  ok = ok && setrlimit(RLIMIT_RTPRIO, &r) == 0;
  rlimit m{64 * 1024, 64 * 1024};
  ok = ok && setrlimit(RLIMIT_MEMLOCK, &m) == 0;
  return ok;
}

struct ChildResult {
  int exit_code = -1;
  std::string output;
};

/// [non-rt] fork; in the child drop privileges and run fn (it writes its report to the string it
/// returns); the child's exit code is 0 unless dropping failed (3).
inline ChildResult run_unprivileged(const std::function<std::string()>& fn) {
  int p[2];
  if (pipe(p) != 0) return {};
  const pid_t pid = fork();
  if (pid == 0) {
    close(p[0]);
    if (!drop_rt_privileges()) _exit(3);
    const std::string s = fn();
    const char* d = s.data();
    std::size_t left = s.size();
    while (left > 0) {
      const ssize_t n = write(p[1], d, left);
      if (n <= 0) break;
      d += n;
      left -= static_cast<std::size_t>(n);
    }
    close(p[1]);
    _exit(0);
  }
  close(p[1]);
  ChildResult r;
  char buf[4096];
  ssize_t n;
  while ((n = read(p[0], buf, sizeof buf)) > 0) r.output.append(buf, static_cast<std::size_t>(n));
  close(p[0]);
  int st = 0;
  waitpid(pid, &st, 0);
  r.exit_code = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  return r;
}

}  // namespace reflex::rt_testing
