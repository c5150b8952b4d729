// reflex-executive: the stock executive host — loads a YAML config (executive: section), runs the
// configured modules (those linked into this program: noop, spin) for --duration seconds or until
// SIGINT/SIGTERM, and prints its RT status and per-task stats (table, or --json).
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <csignal>
#include <cstdio>
#include <iostream>
#include <thread>

#include "rt/executive/executive.hpp"

using namespace reflex;
using namespace reflex::exec;

namespace {
volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"reflex-executive: host of hard RT task modules"};
  std::string config;
  double duration = 0;
  bool json = false, strict = false;
  app.add_option("--config", config, "YAML file with an executive: section")->required();
  app.add_option("--duration", duration, "run this many seconds (0: until SIGINT)");
  app.add_flag("--json", json, "print the final report as JSON");
  app.add_flag("--strict", strict, "refuse to run without SCHED_FIFO, mlockall, cpu_dma_latency");
  CLI11_PARSE(app, argc, argv);

  auto cfg = load_config(config);
  if (!cfg) {
    std::fprintf(stderr, "reflex-executive: %s\n", cfg.error().message.c_str());
    return 2;
  }
  if (strict) cfg->strict = true;
  // Event tasks need a source; the stock host has none (a program with capture links its own).
  auto ex = Executive::create(std::move(*cfg));
  if (!ex) {
    std::fprintf(stderr, "reflex-executive: %s\n", ex.error().message.c_str());
    return 1;
  }
  if (auto s = (*ex)->start(); !s) {
    std::fprintf(stderr, "reflex-executive: %s\n", s.error().message.c_str());
    return 1;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  if (!json) {
    // The process line is the main thread's (SCHED_OTHER by design); the tasks' threads follow.
    std::fputs((*ex)->hygiene().to_text().c_str(), stdout);
    for (std::size_t i = 0; i < (*ex)->task_count(); ++i) {
      const auto& t = (*ex)->task_config(i);
      std::printf("# task %s: module %s, SCHED_FIFO %d on CPU %d%s\n", t.name.c_str(), t.module.c_str(), t.priority, t.cpu,
                  (*ex)->best_effort() ? " (BEST-EFFORT: see the warnings)" : "");
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  while (!g_stop && (duration <= 0 || std::chrono::steady_clock::now() - t0 < std::chrono::duration<double>(duration)))
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  (*ex)->stop();
  std::vector<std::string> names;
  std::vector<ActivationStats> st;
  for (std::size_t i = 0; i < (*ex)->task_count(); ++i) {
    names.push_back((*ex)->task_config(i).name);
    st.push_back((*ex)->stats(i));
  }
  if (json) {
    nlohmann::json j{{"rt", (*ex)->hygiene().to_json()}, {"best_effort", (*ex)->best_effort()}, {"tasks", nlohmann::json::array()}};
    for (std::size_t i = 0; i < names.size(); ++i)
      j["tasks"].push_back({{"name", names[i]}, {"activations", st[i].activations}, {"overruns", st[i].overruns},
                            {"misses", st[i].deadline_misses}, {"response_mean_ns", st[i].response.mean_ns()},
                            {"response_max_ns", st[i].response.max_ns()}});
    std::cout << j.dump(2) << std::endl;
  } else {
    std::fputs(format_stats_table(names, st).c_str(), stdout);
    if ((*ex)->best_effort()) std::puts("# rt: BEST-EFFORT run (see the warnings above)");
  }
  return 0;
}
