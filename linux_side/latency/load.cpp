// --load implementation (see load.hpp).
#include "linux_side/latency/load.hpp"

#include <sched.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <vector>

extern char** environ;

namespace reflex::latency {

namespace {

bool have_stress_ng() { return ::access("/usr/bin/stress-ng", X_OK) == 0 || ::access("/usr/local/bin/stress-ng", X_OK) == 0; }

std::string cpulist(const std::vector<int>& cpus) {
  std::string s;
  for (int c : cpus) s += (s.empty() ? "" : ",") + std::to_string(c);
  return s;
}

[[noreturn]] void builtin_child(int cpu, bool cpu_load, bool vm_load) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  ::sched_setaffinity(0, sizeof set, &set);
  constexpr std::size_t kBytes = 64u << 20;
  auto* buf = vm_load ? static_cast<volatile unsigned char*>(std::malloc(kBytes)) : nullptr;
  volatile double x = 1.0;
  for (unsigned pass = 0;; ++pass) {
    if (cpu_load)
      for (int i = 0; i < 200000; ++i) x = x * 1.0000001 + 0.5;
    if (buf)
      for (std::size_t i = 0; i < kBytes; i += 64) buf[i] = static_cast<unsigned char>(pass + i);
  }
}

}  // namespace

std::vector<int> other_cpus(const std::vector<int>& used) {
  const long n = sysconf(_SC_NPROCESSORS_ONLN);
  std::vector<int> out;
  for (int c = 0; c < n; ++c)
    if (std::find(used.begin(), used.end(), c) == used.end()) out.push_back(c);
  if (out.empty())
    for (int c = 0; c < n; ++c) out.push_back(c);
  return out;
}

Result<Load> Load::start(const std::string& spec, const std::vector<int>& cpus, const std::string& tool) {
  const bool cpu_load = spec.find("cpu") != std::string::npos;
  const bool vm_load = spec.find("vm") != std::string::npos;
  if (cpus.empty()) return fail(Errc::invalid_argument, "--load: no CPU to load");
  Load l;
  const bool use_stress = tool == "stress-ng" || (tool == "auto" && have_stress_ng());
  if (tool == "stress-ng" && !have_stress_ng())
    return fail(Errc::not_found, "--load-tool stress-ng: stress-ng is not installed (apt-get install stress-ng, or --load-tool builtin)");
  if (use_stress) {
    const std::string n = std::to_string(cpus.size());
    std::vector<std::string> args{"stress-ng", "--quiet", "--taskset", cpulist(cpus), "--timeout", "0"};
    if (cpu_load) { args.push_back("--cpu"); args.push_back(n); }
    if (vm_load) { args.push_back("--vm"); args.push_back(n); args.push_back("--vm-bytes"); args.push_back("64M"); }
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_t pid = 0;
    posix_spawnattr_t attr;
    posix_spawnattr_init(&attr);
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);  // its own group: stop() ends its workers too
    posix_spawnattr_setpgroup(&attr, 0);
    const int rc = posix_spawnp(&pid, "stress-ng", nullptr, &attr, argv.data(), environ);
    posix_spawnattr_destroy(&attr);
    if (rc != 0) return Unexpected<Error>{errno_error(Errc::io, "posix_spawn(stress-ng)", rc)};
    l.pids_.push_back(pid);
    for (std::size_t i = 0; i < args.size(); ++i) l.desc_ += (i ? " " : "") + args[i];
    return l;
  }
  for (int c : cpus) {
    const pid_t pid = ::fork();
    if (pid < 0) {
      l.stop();
      return Unexpected<Error>{errno_error(Errc::io, "fork (builtin load)")};
    }
    if (pid == 0) builtin_child(c, cpu_load, vm_load);
    l.pids_.push_back(pid);
  }
  l.desc_ = "builtin " + spec + " on CPUs " + cpulist(cpus);
  return l;
}

void Load::stop() noexcept {
  for (pid_t p : pids_) {
    ::kill(-p, SIGTERM);  // stress-ng's process group (no-op for builtin children, not group leaders)
    ::kill(p, SIGTERM);
  }
  for (pid_t p : pids_) {
    int st = 0;
    ::waitpid(p, &st, 0);
  }
  pids_.clear();
}

}  // namespace reflex::latency
