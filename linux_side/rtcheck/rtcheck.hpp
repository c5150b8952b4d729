// reflex-rtcheck's checks: each inspects one property of the machine that matters for the hard
// tasks (kernel preemption, CPU isolation, IRQs, throttling, frequency, idle states, limits,
// clocks, swap, configured cameras and GPIO chips) and says ok / warn / fail with the fix. Every
// file is read under a root directory, so tests run the checks on crafted /proc and /sys trees.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "shared/error.hpp"

namespace reflex::rtcheck {

enum class Verdict : int { ok = 0, warn = 1, fail = 2 };
const char* to_string(Verdict v) noexcept;

struct Check {
  std::string item;    // "kernel.preempt_rt"
  Verdict verdict = Verdict::ok;
  std::string detail;  // what was found
  std::string fix;     // what to do (empty when ok)
};

/// What the configuration asks of the machine (from config/robot.yaml and config/gpio.yaml).
struct Needs {
  std::vector<int> rt_cpus;               // policy.rt_cpus
  int max_priority = 45;                  // highest SCHED_FIFO priority in the process table
  struct Camera {
    std::string name, source, path;       // source: synthetic | raw | video | v4l2
  };
  std::vector<Camera> cameras;
  std::vector<std::string> gpio_chips;    // chips named by the gpio: section
  std::string config_file, gpio_file;     // where they came from ("" = none)
};

/// [non-rt] Read what the robot config (and the gpio config, if any) asks for. Missing files give
/// an error naming them; a file without the relevant sections gives empty needs.
Result<Needs> load_needs(const std::string& robot_yaml, const std::string& gpio_yaml);

struct Options {
  std::filesystem::path root = "/";  // every /proc, /sys and /dev path is read under it
  Needs needs;
};

/// [non-rt] Run every check, in a fixed order.
std::vector<Check> run_checks(const Options& opt);
Verdict worst(const std::vector<Check>& checks) noexcept;

/// [non-rt] The table people read, and the JSON scripts read.
std::string format_table(const std::vector<Check>& checks);
std::string format_json(const std::vector<Check>& checks, const Options& opt);

}  // namespace reflex::rtcheck
