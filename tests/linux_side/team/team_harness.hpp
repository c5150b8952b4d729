// Test harness for the team tests: start reflex-bridge processes (optionally inside a network
// namespace) with their stdout (JSON status lines) collected by a thread, wait for conditions
// with a deadline (polling, never sleeping as synchronisation), and unique names per test run so
// parallel test runs never share a DDS domain, team or RTDB region.
#pragma once

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace reflex::team::test {

inline std::string bin_dir() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  std::string p(buf, n > 0 ? static_cast<std::size_t>(n) : 0);
  return p.substr(0, p.rfind('/'));
}

inline std::string source_dir() { return REFLEX_SOURCE_DIR; }

/// A child process whose stdout lines are kept; the latest JSON object line is parsed on demand.
class Child {
 public:
  Child(std::vector<std::string> argv, std::vector<std::string> env) {
    int fds[2];
    if (pipe(fds) != 0) return;
    pid_ = fork();
    if (pid_ == 0) {
      dup2(fds[1], STDOUT_FILENO);
      close(fds[0]);
      close(fds[1]);
      for (auto& e : env) putenv(e.data());
      std::vector<char*> a;
      for (auto& s : argv) a.push_back(s.data());
      a.push_back(nullptr);
      execvp(a[0], a.data());
      _exit(127);
    }
    close(fds[1]);
    fd_ = fds[0];
    reader_ = std::thread([this] {
      std::string partial;
      char buf[8192];
      for (;;) {
        const ssize_t n = read(fd_, buf, sizeof buf);
        if (n <= 0) break;
        partial.append(buf, static_cast<std::size_t>(n));
        for (std::size_t nl; (nl = partial.find('\n')) != std::string::npos;) {
          std::string line = partial.substr(0, nl);
          partial.erase(0, nl + 1);
          std::lock_guard lk(mu_);
          if (!line.empty() && line[0] == '{') last_json_ = std::move(line);
          ++lines_;
        }
      }
    });
  }
  ~Child() {
    stop(SIGTERM);
    if (reader_.joinable()) reader_.join();
    if (fd_ >= 0) close(fd_);
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  pid_t pid() const { return pid_; }
  bool running() const { return pid_ > 0; }
  /// Send `sig` and reap the process.
  int stop(int sig) {
    if (pid_ <= 0) return -1;
    kill(pid_, sig);
    int st = 0;
    waitpid(pid_, &st, 0);
    pid_ = -1;
    return st;
  }
  std::optional<nlohmann::json> status() const {
    std::lock_guard lk(mu_);
    if (last_json_.empty()) return std::nullopt;
    try {
      return nlohmann::json::parse(last_json_);
    } catch (...) {
      return std::nullopt;
    }
  }

 private:
  pid_t pid_ = -1;
  int fd_ = -1;
  std::thread reader_;
  mutable std::mutex mu_;
  std::string last_json_;
  std::uint64_t lines_ = 0;
};

/// Poll `cond` every 20 ms until it holds or `timeout` passes. Returns whether it held.
inline bool wait_for(const std::function<bool()>& cond, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (cond()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // polling interval, not synchronisation
  }
  return cond();
}

/// Unique per test process: DDS domain (so parallel runs never discover each other) and a tag.
inline int unique_domain(int base) { return base + static_cast<int>(getpid() % 40); }
inline std::string unique_tag() { return std::to_string(getpid()); }

/// The RTDB shm region of `agent` in test team `team` (each test removes the ones it made).
inline std::string test_region(const std::string& team, const std::string& agent) {
  return "reflex.test." + team + "." + agent;
}

/// What a test's reflex-bridge is started with.
struct BridgeArgs {
  std::string team, agent;
  int domain = 0;
  std::string profile, conf;       // Cyclone XML profile, rtdb.conf
  int status_ms = 100;             // one JSON status line per interval
  std::vector<std::string> extra;  // appended as given (--interface eth0, --no-adapt, ...)
};

/// The command line of a reflex-bridge for `a`, its RTDB at test_region(a.team, a.agent),
/// printing JSON status lines (what Child::status() reads).
inline std::vector<std::string> bridge_argv(const BridgeArgs& a) {
  std::vector<std::string> argv = {bin_dir() + "/reflex-bridge", "--agent", a.agent, "--team", a.team,
                                   "--domain", std::to_string(a.domain), "--profile", a.profile,
                                   "--rtdb-conf", a.conf, "--rtdb-name", test_region(a.team, a.agent),
                                   "--json", "--status-ms", std::to_string(a.status_ms)};
  argv.insert(argv.end(), a.extra.begin(), a.extra.end());
  return argv;
}

/// The JSON entry of agent `name` in a bridge status, or null.
inline nlohmann::json agent_entry(const nlohmann::json& status, const std::string& name) {
  for (const auto& a : status["agents"])
    if (a["name"] == name) return a;
  return nullptr;
}

}  // namespace reflex::team::test
