// team-bench-probe: the measuring side of tests/bench/team/run.sh (not a Google Benchmark: it
// drives running reflex-bridge processes through their RTDB regions).
//   latency: write an item in robot A's RTDB, poll robot B's RTDB until it appears. End to end =
//            visible - written (includes waiting for A's TDMA slot). Transport = end to end - the
//            age B reports at that instant (age at A's send + time since B's reception), i.e.
//            from A's DDS write to B's RTDB write — the part comparable with ddsperf.
//   fill:    write every shared item of an agent once (the bridges then publish them each period).
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <thread>

#include "linux_side/rtdb/include/reflex_items.h"
#include "linux_side/rtdb/rtdb.hpp"

using namespace reflex;

namespace {
Result<rtdb::Rtdb> open(const std::string& conf, const std::string& agent, const std::string& region) {
  rtdb::OpenOptions o;
  o.config_path = conf;
  o.agent = agent;
  o.region_name = region;
  return rtdb::Rtdb::open(o);
}
double pct(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5))];
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"team-bench-probe: RTDB-to-RTDB latency through running bridges"};
  std::string conf, agent_a = "robot1", agent_b = "robot2", region_a, region_b, region, agent, item = "BALL_OM", csv;
  int n = 150, gap_ms = 100;
  auto* lat = app.add_subcommand("latency", "A's RTDB write -> visible in B's RTDB");
  lat->add_option("--conf", conf)->required();
  lat->add_option("--agent-a", agent_a);
  lat->add_option("--agent-b", agent_b);
  lat->add_option("--region-a", region_a)->required();
  lat->add_option("--region-b", region_b)->required();
  lat->add_option("--item", item);
  lat->add_option("-n", n, "samples");
  lat->add_option("--gap-ms", gap_ms, "random pause 0..gap between samples (spreads writes over the TDMA round)");
  lat->add_option("--csv", csv, "write the samples (us) here");
  auto* fill = app.add_subcommand("fill", "write every shared item of an agent once");
  fill->add_option("--conf", conf)->required();
  fill->add_option("--agent", agent)->required();
  fill->add_option("--region", region)->required();
  app.require_subcommand(1);
  CLI11_PARSE(app, argc, argv);

  if (*fill) {
    auto db = open(conf, agent, region);
    if (!db) return std::fprintf(stderr, "%s\n", db.error().message.c_str()), 1;
    for (const auto& it : db->items(db->self())) {
      std::vector<std::byte> b(it.size, std::byte{0x42});
      if (it.name == "VISION_HEALTH" && it.size == sizeof(ReflexVisionHealth)) {
        // A plausible health item (the paper's tasks); Ball_Fr with overruns and skipped frames, so
        // the monitor has something to highlight.
        ReflexVisionHealth h{};
        const char* names[] = {"Avoid_Fr", "Avoid_Om", "Ball_Om", "Ball_Fr", "KGoal", "Line"};
        const unsigned period_ms[] = {50, 50, 50, 50, 100, 400};
        h.task_count = 6;
        h.frame_seq = 1200;
        for (unsigned t = 0; t < 6; ++t) {
          std::snprintf(h.tasks[t].name, sizeof h.tasks[t].name, "%s", names[t]);
          h.tasks[t].activations = 1200 * 50 / period_ms[t];
          h.tasks[t].max_interval_us = period_ms[t] * 1000 + 3000;
          h.tasks[t].last_response_us = 4000;
        }
        h.tasks[3].overruns = 7;
        h.tasks[3].skipped_frames = 7;
        h.tasks[3].max_interval_us = 150000;
        std::memcpy(b.data(), &h, sizeof h);
      }
      (void)db->put_raw(it.id, b);
    }
    return 0;
  }
  auto a = open(conf, agent_a, region_a);
  auto b = open(conf, agent_b, region_b);
  if (!a || !b) return std::fprintf(stderr, "%s\n", (!a ? a.error() : b.error()).message.c_str()), 1;
  const int id = a->item_id(item);
  const int ag = a->self();
  const std::size_t size = a->item_size(ag, id);
  if (id < 0 || size < sizeof(std::uint64_t)) return std::fprintf(stderr, "item %s unusable\n", item.c_str()), 1;
  std::vector<std::byte> w(size), r(size);
  std::vector<double> e2e, transport;
  std::mt19937 rng(42);
  std::uniform_int_distribution<int> gap(0, std::max(gap_ms, 1) * 1000);
  int lost = 0;
  for (std::uint64_t seq = 1; seq <= static_cast<std::uint64_t>(n); ++seq) {
    std::memcpy(w.data(), &seq, sizeof seq);
    const TimePoint t0 = Clock::now();
    (void)a->put_raw(id, w);
    bool seen = false;
    while (Clock::now() - t0 < std::chrono::seconds(2)) {
      auto s = b->get_raw(ag, id, r);
      std::uint64_t got = 0;
      if (s) std::memcpy(&got, r.data(), sizeof got);
      if (s && got == seq) {
        const TimePoint t1 = Clock::now();
        e2e.push_back(to_us(t1 - t0));
        transport.push_back(to_us((t1 - t0) - s->age));
        seen = true;
        break;
      }
      std::this_thread::sleep_for(std::chrono::microseconds(1000));  // polling granularity cancels out of "transport"
    }
    lost += !seen;
    std::this_thread::sleep_for(std::chrono::microseconds(gap(rng)));
  }
  if (!csv.empty()) {
    std::ofstream f(csv);
    f << "e2e_us,transport_us\n";
    for (std::size_t i = 0; i < e2e.size(); ++i) f << e2e[i] << "," << transport[i] << "\n";
  }
  nlohmann::json j{{"n", e2e.size()}, {"lost", lost},
                   {"e2e_us", {{"p50", pct(e2e, 0.5)}, {"p90", pct(e2e, 0.9)}, {"p99", pct(e2e, 0.99)}, {"max", pct(e2e, 1)}}},
                   {"transport_us", {{"p50", pct(transport, 0.5)}, {"p90", pct(transport, 0.9)}, {"p99", pct(transport, 0.99)}, {"max", pct(transport, 1)}}}};
  std::printf("%s\n", j.dump().c_str());
  return 0;
}
