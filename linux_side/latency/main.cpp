// reflex-latency: cyclictest-compatible wake-up latency harness on reflex's RT layer. Prints
// cyclictest 2.4's output (so its scripts and plots work unchanged), then reflex's own lines
// (percentiles, overruns, the layer's overhead, load, RT status — "# "-prefixed).
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>

#include "linux_side/latency/load.hpp"
#include "linux_side/latency/measure.hpp"
#include "linux_side/latency/options.hpp"
#include "linux_side/latency/report.hpp"

using namespace reflex;
using namespace reflex::latency;

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

std::string loadavg_line(const char* policy) {
  std::ifstream f("/proc/loadavg");
  std::string s;
  std::getline(f, s);
  return std::string("policy: ") + policy + ": loadavg: " + s;
}
// --load: the stressor on the CPUs not measured (or --load-cpus).
Result<Load> start_load(const Options& o) {
  std::vector<int> used;
  if (o.affinity) {
    if (o.cpus.empty())
      for (int i = 0; i < o.threads; ++i) used.push_back(i);
    else
      used = o.cpus;
  }
  const auto cpus = o.load_cpus.empty() ? other_cpus(used) : o.load_cpus;
  return Load::start(o.load, cpus, o.load_tool);
}

// --json and --plot files; 1 if one could not be written.
int write_files(const Options& o, const RunResult& res, const std::string& load_desc) {
  int rc = 0;
  if (!o.json_file.empty()) {
    std::ofstream f(o.json_file);
    f << to_json(o, res, load_desc, 0).dump(2) << "\n";
    if (!f) {
      std::fprintf(stderr, "reflex-latency: --json %s: cannot write\n", o.json_file.c_str());
      rc = 1;
    }
  }
  if (!o.plot_file.empty()) {
    if (auto p = write_plot(o, res, o.plot_file, load_desc); !p) {
      std::fprintf(stderr, "reflex-latency: %s\n", p.error().message.c_str());
      rc = 1;
    }
  }
  return rc;
}

}  // namespace

int main(int argc, char** argv) {
  auto opts = parse_options(argc, argv);
  if (!opts) {
    if (opts.error().code == Errc::ok) {
      std::fputs(opts.error().message.c_str(), stdout);
      return 0;
    }
    std::fprintf(stderr, "reflex-latency: %s\n", opts.error().message.c_str());
    return 2;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  std::optional<Load> load;
  if (!opts->load.empty()) {
    auto l = start_load(*opts);
    if (!l) {
      std::fprintf(stderr, "reflex-latency: %s\n", l.error().message.c_str());
      return 1;
    }
    load.emplace(std::move(*l));
  }
  const std::string load_desc = load ? load->description() : "";

  bool header = false;
  std::size_t shown = 0;
  auto print_header = [&](bool dma) {
    if (header) return;
    header = true;
    if (dma) std::printf("# /dev/cpu_dma_latency set to 0us\n");
  };
  const char* policy = opts->priority > 0 ? "fifo" : "other";
  const bool dma_expected = rt::inspect_system().dma_latency_present && ::geteuid() == 0;
  ProgressFn progress;
  if (!opts->quiet) {
    progress = [&](const std::vector<ThreadSummary>& v) {
      print_header(dma_expected);
      if (shown) std::printf("\033[%zuA", shown + 2);
      std::printf("%s\n\n", loadavg_line(policy).c_str());
      for (const auto& s : v) std::printf("%s\n", format_summary_line(s).c_str());
      shown = v.size();
      std::fflush(stdout);
    };
  }
  auto res = run(*opts, g_stop, progress);
  if (load) load->stop();
  if (!res) {
    std::fprintf(stderr, "reflex-latency: %s\n", res.error().message.c_str());
    return 1;
  }
  print_header(res->rt.dma_latency_held);
  if (!opts->quiet && opts->histogram_us == 0) {
    if (shown) std::printf("\033[%zuA", shown + 2);
    std::printf("%s\n\n", loadavg_line(policy).c_str());
    for (const auto& t : res->threads) std::printf("%s\n", format_summary_line(t.summary).c_str());
  } else {
    std::fputs(format_final(*opts, *res).c_str(), stdout);
  }
  std::fputs(format_extras(*opts, *res, load_desc).c_str(), stdout);
  std::fflush(stdout);
  return write_files(*opts, *res, load_desc);
}
