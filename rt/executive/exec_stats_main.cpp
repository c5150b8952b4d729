// reflex-exec-stats: print a running executive's per-task stats (table, or --json), optionally
// every --watch seconds, and optionally drain its trace rings (--trace; one trace reader at a time).
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <thread>

#include "rt/executive/executive.hpp"
#include "rt/executive/stats_reader.hpp"

using namespace reflex;
using namespace reflex::exec;

namespace {
nlohmann::json stats_json(const OnlineStats& s) {
  return {{"count", s.count()}, {"min_ns", s.min_ns()}, {"max_ns", s.max_ns()}, {"mean_ns", s.mean_ns()}, {"stddev_ns", s.stddev_ns()}};
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"reflex-exec-stats: per-task statistics of a running reflex executive"};
  std::string name = "reflex.exec";
  bool json = false;
  double watch = 0;
  std::size_t trace = 0;
  app.add_option("--name", name, "the executive's shm_name")->capture_default_str();
  app.add_flag("--json", json, "print JSON instead of a table");
  app.add_option("--watch", watch, "repeat every SECONDS until the executive stops");
  app.add_option("--trace", trace, "also drain and print up to N trace records per task");
  CLI11_PARSE(app, argc, argv);

  auto rd = ExecStatsReader::open(name);
  if (!rd) {
    std::fprintf(stderr, "reflex-exec-stats: %s\n", rd.error().message.c_str());
    return 1;
  }
  for (;;) {
    std::vector<std::string> names;
    std::vector<ActivationStats> st;
    for (std::size_t i = 0; i < rd->task_count(); ++i) {
      names.push_back(rd->info(i).name + (rd->info(i).hosted ? " (hosted)" : ""));
      st.emplace_back();
      (void)rd->read(i, st.back());
    }
    if (json) {
      nlohmann::json j;
      j["executive"] = name;
      j["pid"] = rd->pid();
      j["running"] = rd->running();
      j["best_effort"] = rd->best_effort();
      j["tasks"] = nlohmann::json::array();
      for (std::size_t i = 0; i < names.size(); ++i) {
        const auto& in = rd->info(i);
        nlohmann::json t{{"name", in.name},           {"module", in.module},
                         {"priority", in.priority},   {"cpu", in.cpu},
                         {"release", in.event ? "event" : "periodic"},
                         {"period_ns", in.period.count()}, {"best_effort", in.best_effort},
                         {"activations", st[i].activations}, {"overruns", st[i].overruns},
                         {"misses", st[i].deadline_misses}, {"watchdog", st[i].watchdog},
                         {"hosted", in.hosted},
                         {"trace_dropped", st[i].trace_dropped}, {"last_frame", st[i].last_frame},
                         {"response", stats_json(st[i].response)}, {"latency", stats_json(st[i].latency)},
                         {"inter_activation", stats_json(st[i].interval)}};
        if (trace) {
          t["trace"] = nlohmann::json::array();
          ActivationRecord r;
          for (std::size_t k = 0; k < trace && rd->try_pop_trace(i, r); ++k)
            t["trace"].push_back({{"index", r.index}, {"kind", r.kind}, {"flags", r.flags},
                                  {"release_ns", r.release.time_since_epoch().count()},
                                  {"start_ns", r.start.time_since_epoch().count()},
                                  {"end_ns", r.end.time_since_epoch().count()}, {"frame_seq", r.frame_seq}});
        }
        j["tasks"].push_back(t);
      }
      std::cout << j.dump(2) << std::endl;
    } else {
      std::printf("executive %s (pid %d)%s%s\n", name.c_str(), rd->pid(), rd->running() ? "" : " [stopped]",
                  rd->best_effort() ? " [BEST-EFFORT: not every task got SCHED_FIFO/mlockall/its CPU]" : "");
      std::fputs(format_stats_table(names, st).c_str(), stdout);
      for (std::size_t i = 0; i < names.size() && trace; ++i) {
        ActivationRecord r;
        for (std::size_t k = 0; k < trace && rd->try_pop_trace(i, r); ++k)
          std::printf("  %-14s #%llu release=%.6fs start+%.1fus end+%.1fus frame=%llu flags=%u\n", names[i].c_str(),
                      static_cast<unsigned long long>(r.index), static_cast<double>(r.release.time_since_epoch().count()) / 1e9,
                      to_us(r.start - r.release), to_us(r.end - r.release),
                      static_cast<unsigned long long>(r.frame_seq), r.flags);
      }
      std::fflush(stdout);
    }
    if (watch <= 0 || !rd->running() || !rd->creator_alive()) break;
    std::this_thread::sleep_for(std::chrono::duration<double>(watch));
  }
  return 0;
}
