// Helpers for the reflex-vision integration tests: write a config overlay onto the shipped
// config/robot.yaml with a unique instance name, start reflex-vision as a child process with its
// JSON summary going to a file, wait for it, read the summary and the trace.
#pragma once

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <fcntl.h>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "linux_side/report/analysis.hpp"

namespace reflex::testing {

struct VisionRun {
  std::string dir, instance, config, trace;
  pid_t pid = 0;

  /// Overlay `yaml` (YAML lines) onto config/robot.yaml; instance "<tag>-<pid>".
  VisionRun(const std::string& tag, const std::string& yaml) {
    dir = ::testing::TempDir() + "/" + tag + "-" + std::to_string(::getpid());
    std::system(("mkdir -p '" + dir + "'").c_str());
    instance = "it-" + tag + "-" + std::to_string(::getpid());
    config = dir + "/robot.yaml";
    trace = dir + "/run.trace";
    std::ofstream(config) << "base: " << REFLEX_SOURCE_DIR << "/config/robot.yaml\ninstance: " << instance << "\n" << yaml;
  }

  ~VisionRun() {
    if (pid > 0 && ::waitpid(pid, nullptr, WNOHANG) == 0) {  // a failed test left it running
      ::kill(pid, SIGTERM);
      ::waitpid(pid, nullptr, 0);
    }
  }

  /// Frames published by camera `name` during the run.
  static double frames(const nlohmann::json& s, const std::string& name) {
    for (const auto& c : s["cameras"])
      if (c["name"] == name) return c["frames"].get<double>();
    return 0;
  }

  /// Start reflex-vision. ignore_sigint: exec it with SIGINT set to SIG_IGN, as a background job
  /// of a non-interactive shell inherits it.
  void start(std::vector<std::string> extra, bool ignore_sigint = false) {
    std::vector<std::string> args = {REFLEX_VISION_BIN, "--config", config, "--json", "--trace", trace};
    args.insert(args.end(), extra.begin(), extra.end());
    pid = ::fork();
    if (pid == 0) {
      const int out = ::open((dir + "/summary.json").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int err = ::open((dir + "/stderr.txt").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(out, 1);
      ::dup2(err, 2);
      if (ignore_sigint) std::signal(SIGINT, SIG_IGN);
      if (::chdir(REFLEX_SOURCE_DIR) != 0) ::_exit(126);
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
  }

  /// Wait for the run to end; returns its exit status (or -1).
  int wait() {
    int st = 0;
    const pid_t p = pid;
    pid = 0;
    if (::waitpid(p, &st, 0) != p) return -1;
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  }

  std::string text(const std::string& name) const {
    std::ifstream in(dir + "/" + name);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }

  nlohmann::json summary() const {
    try {
      return nlohmann::json::parse(text("summary.json"));
    } catch (...) {
      ADD_FAILURE() << "no JSON summary; stderr:\n" << text("stderr.txt");
      return {};
    }
  }

  static const nlohmann::json* process(const nlohmann::json& s, const std::string& name) {
    for (const auto& p : s["processes"])
      if (p["name"] == name) return &p;
    return nullptr;
  }

  report::Report report() const {
    auto t = report::read_trace(trace);
    EXPECT_TRUE(t.has_value()) << (t ? "" : t.error().message);
    return t ? report::analyse(*t) : report::Report{};
  }
};

/// A run that was not about hard-task timing may still end 3 on a loaded machine (a hard task
/// late or a frame unscanned is said and counted, never hidden): accept that, nothing else.
inline bool clean_or_late(int rc, const nlohmann::json& s) {
  if (rc == 0) return true;
  return rc == 3 && (s.value("hard_misses", 0) + s.value("hard_frames_skipped", 0)) > 0;
}

/// What a hypervisor stall may cost a hard task on this VM: with every vCPU busy (stress-ng on
/// each, other tenants beside) the whole VM stops ~100 ms at a time — the capture process
/// (SCHED_FIFO above the hard tasks) misses its release in the same gap — often enough to cost a
/// hard task up to 16 % of its frames in a 10 s run. What these tests guard against loses far
/// more: serialised hard tasks or a starved executive lose most frames, a wrong period half.
inline double stall_allowance(double frames) { return 0.20 * frames + 4; }

}  // namespace reflex::testing
