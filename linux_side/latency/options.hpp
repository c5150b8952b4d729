// reflex-latency's command line: cyclictest 2.4's common options with the same meanings (-p -i -l
// -D -t -a -m -h -q -d -S --json=FILE) plus reflex's own (--load, --plot, --strict). Parsing is
// separate from running so tests and scripts can check it.
#pragma once

#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "shared/error.hpp"

namespace reflex::latency {

struct Options {
  int priority = 0;                      // -p: SCHED_FIFO priority; 0 = SCHED_OTHER (cyclictest's default)
  long interval_us = 1000;               // -i: base interval of thread 0
  long distance_us = 500;                // -d: thread i runs at interval + i*distance
  unsigned long loops = 0;               // -l: 0 = until -D or SIGINT
  std::chrono::seconds duration{0};      // -D: 0 = no limit
  int threads = 1;                       // -t [N]: N threads; -t alone: one per online CPU
  bool affinity = false;                 // -a [CPUSET]: pin threads (round-robin over cpus, or thread N on CPU N)
  std::vector<int> cpus;                 //   empty with affinity: thread N on CPU N
  bool mlockall = false;                 // -m
  int histogram_us = 0;                  // -h N: histogram of N 1-us buckets, printed at the end
  bool quiet = false;                    // -q: print only the summary at the end
  std::string json_file;                 // --json=FILE: cyclictest-compatible JSON (+ a "reflex" object)
  // reflex's own
  bool strict = false;                   // --strict: fail instead of running best-effort
  std::string load;                      // --load[=cpu,vm]: stressor on the other CPUs while measuring
  std::vector<int> load_cpus;            // --load-cpus CPUSET: where the stressor runs (default: CPUs not measured)
  std::string load_tool = "auto";        // --load-tool auto|stress-ng|builtin
  std::string plot_file;                 // --plot FILE.png: OSADL-style latency plot (log counts)
  std::string api = "core";              // --api core|rtai: measuring threads on rt/periodic (and
                                         //   its wake-up stamp) or on the RTAI API (rt_task_wait_period)
  std::string cmdline;                   // as given, for the JSON
};

/// [non-rt] Parse argv (argv[0] included). Unsupported cyclictest options are refused by name.
/// A help request comes back as Errc::ok with the help text as message.
Result<Options> parse_options(int argc, const char* const* argv);
Result<Options> parse_options(const std::vector<std::string>& args);

/// [non-rt] "3-5,0" -> {3,4,5,0}.
Result<std::vector<int>> parse_cpuset(const std::string& s);
/// [non-rt] cyclictest -D: "10" (s), "10s", "5m", "2h", "1d".
Result<std::chrono::seconds> parse_duration(const std::string& s);

}  // namespace reflex::latency
