// Helpers of the fault tests on top of the integration tests' VisionRun: the regions an
// instance has in /dev/shm, waiting for a condition with a bound, a process's pid by name.
#pragma once

#include <dirent.h>
#include <signal.h>

#include <chrono>
#include <fstream>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "tests/integration/vision_run.hpp"

namespace reflex::testing {

/// /dev/shm entries of an instance ("<instance>.pipeline", "<instance>.frames.front", ...).
inline std::vector<std::string> instance_regions(const std::string& instance) {
  std::vector<std::string> out;
  if (DIR* d = ::opendir("/dev/shm")) {
    while (const dirent* e = ::readdir(d))
      if (std::string(e->d_name).rfind(instance + ".", 0) == 0) out.push_back(e->d_name);
    ::closedir(d);
  }
  return out;
}

/// Poll `cond` every 20 ms for at most `limit`.
inline bool eventually(const std::function<bool()>& cond, std::chrono::milliseconds limit = std::chrono::seconds(30)) {
  const auto until = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < until) {
    if (cond()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return cond();
}

/// The pids whose command is `comm` and whose parent is `parent` (0: any parent).
inline std::vector<pid_t> pids_named(const std::string& comm, pid_t parent = 0) {
  std::vector<pid_t> out;
  if (DIR* d = ::opendir("/proc")) {
    while (const dirent* e = ::readdir(d)) {
      const std::string n = e->d_name;
      if (n.empty() || n.find_first_not_of("0123456789") != std::string::npos) continue;
      std::ifstream f("/proc/" + n + "/stat");
      std::string stat;
      std::getline(f, stat);
      const auto l = stat.find('('), r = stat.rfind(')');
      if (l == std::string::npos || r == std::string::npos) continue;
      if (stat.substr(l + 1, r - l - 1) != comm) continue;
      std::istringstream rest(stat.substr(r + 2));
      std::string state;
      pid_t ppid = 0;
      rest >> state >> ppid;
      if (parent == 0 || ppid == parent) out.push_back(static_cast<pid_t>(std::stol(n)));
    }
    ::closedir(d);
  }
  return out;
}

}  // namespace reflex::testing
