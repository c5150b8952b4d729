// team-bench-probe: the measuring side of tests/bench/team/run.sh (not a Google Benchmark: it
// drives running reflex-bridge processes through their RTDB regions).
//   latency: write an item in robot A's RTDB, poll robot B's RTDB until it appears. End to end =
//            visible - written (includes waiting for A's TDMA slot). Transport = end to end - the
//            age B reports at that instant (age at A's send + time since B's reception), i.e.
//            from A's DDS write to B's RTDB write — the part comparable with ddsperf.
//   fill:    write every shared item of an agent once (the bridges then publish them each period).
//   cold-pub / cold-sub: the honest reference — plain Cyclone (TeamDds: the team's type, QoS and
//            profile, no bridge), one RtdbItem every 100 ms (the team's rate, so every sample
//            finds cold caches and sleeping threads), received in a listener; one-way latency
//            from the CLOCK_MONOTONIC stamp in the payload (same host).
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
#include "linux_side/team/team_dds.hpp"

#include <atomic>
#include <mutex>
#include <time.h>

using namespace reflex;

namespace {
Result<rtdb::Rtdb> open(const std::string& conf, const std::string& agent, const std::string& region) {
  rtdb::OpenOptions o;
  o.config_path = conf;
  o.agent = agent;
  o.region_name = region;
  return rtdb::Rtdb::open(o);
}
std::int64_t mono_ns() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

struct ColdSub {
  std::mutex mu;
  std::vector<double> us;
};
void on_cold(dds_entity_t reader, void* arg) {
  auto* sub = static_cast<ColdSub*>(arg);
  team::take_each<reflex_team_RtdbItem>(reader, [&](const reflex_team_RtdbItem& s, const dds_sample_info_t& info, TimePoint, dds_time_t) {
    if (!info.valid_data || s.payload._length < sizeof(std::int64_t)) return;
    std::int64_t sent;
    std::memcpy(&sent, s.payload._buffer, sizeof sent);
    const double us = static_cast<double>(mono_ns() - sent) / 1000.0;
    std::lock_guard lk(sub->mu);
    sub->us.push_back(us);
  });
}
void nothing(dds_entity_t, void*) {}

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
  std::string team = "coldref", profile;
  int domain = 0, hz = 10;
  double wait_s = 20;
  auto* cpub = app.add_subcommand("cold-pub", "plain Cyclone writer, one RtdbItem per 1/hz");
  auto* csub = app.add_subcommand("cold-sub", "plain Cyclone reader (listener); prints one-way latency percentiles");
  for (auto* s : {cpub, csub}) {
    s->add_option("--team", team);
    s->add_option("--domain", domain);
    s->add_option("--profile", profile)->required();
    s->add_option("-n", n, "samples");
  }
  cpub->add_option("--hz", hz);
  csub->add_option("--wait-s", wait_s, "give up after this long");
  app.require_subcommand(1);
  CLI11_PARSE(app, argc, argv);

  if (*cpub || *csub) {
    team::TeamConfig cfg;
    cfg.agent = *cpub ? "coldpub" : "coldsub";
    cfg.team = team;
    cfg.domain = domain;
    cfg.profile = profile;
    team::TeamDdsOptions o;
    o.read = static_cast<bool>(*csub);
    o.write = static_cast<bool>(*cpub);
    o.waitset = false;
    auto dds = team::TeamDds::create(cfg, o);
    if (!dds) return std::fprintf(stderr, "%s\n", dds.error().message.c_str()), 1;
    if (*cpub) {
      // Wait for the reader to match, then one sample per period.
      const TimePoint give_up = Clock::now() + std::chrono::seconds(10);
      dds_publication_matched_status_t m{};
      while (Clock::now() < give_up && (dds_get_publication_matched_status((*dds)->item_writer(), &m), m.current_count == 0))
        std::this_thread::sleep_for(std::chrono::milliseconds(20));  // discovery
      std::this_thread::sleep_for(std::chrono::milliseconds(500));  // let the match settle
      std::vector<std::uint8_t> payload(48);
      reflex_team_RtdbItem s;
      std::memset(&s, 0, sizeof s);
      s.agent = 1;
      s.item = 3;
      std::snprintf(s.team, sizeof s.team, "%s", team.c_str());
      s.payload._buffer = payload.data();
      s.payload._length = s.payload._maximum = static_cast<std::uint32_t>(payload.size());
      for (int i = 0; i < n; ++i) {
        const std::int64_t now = mono_ns();
        std::memcpy(payload.data(), &now, sizeof now);
        s.version = static_cast<std::uint64_t>(i);
        dds_write((*dds)->item_writer(), &s);
        std::this_thread::sleep_for(std::chrono::microseconds(1'000'000 / std::max(hz, 1)));
      }
      return 0;
    }
    ColdSub sub;
    if (auto r = (*dds)->set_listeners(&sub, &on_cold, &nothing); !r) return std::fprintf(stderr, "%s\n", r.error().message.c_str()), 1;
    const TimePoint give_up = Clock::now() + std::chrono::duration_cast<Duration>(std::chrono::duration<double>(wait_s));
    for (;;) {
      {
        std::lock_guard lk(sub.mu);
        if (static_cast<int>(sub.us.size()) >= n) break;
      }
      if (Clock::now() > give_up) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));  // polling the count
    }
    (*dds)->clear_listeners();
    std::lock_guard lk(sub.mu);
    nlohmann::json j{{"n", sub.us.size()}, {"hz", hz},
                     {"one_way_us", {{"p50", pct(sub.us, 0.5)}, {"p90", pct(sub.us, 0.9)}, {"p99", pct(sub.us, 0.99)}, {"max", pct(sub.us, 1)}}}};
    std::printf("%s\n", j.dump().c_str());
    return 0;
  }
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
