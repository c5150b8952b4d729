// The end of a run (see summary.hpp).
#include "linux_side/pipeline/summary.hpp"

#include <cstdio>

#include "linux_side/report/analysis.hpp"
#include "linux_side/rtdb/include/reflex_items.h"

namespace reflex::pipeline {

namespace {

nlohmann::json ball_json(rtdb::Rtdb& db, const char* item, bool full) {
  const int id = db.item_id(item);
  if (id < 0) return nullptr;
  auto b = db.get<ReflexBall>(db.self(), id);
  if (!b) return {{"error", rtdb::to_string(b.error())}};
  nlohmann::json j{{"found", b->value.found != 0}, {"frame_seq", b->value.frame_seq}, {"ground_x", b->value.ground_x},
                   {"ground_y", b->value.ground_y}, {"age_ms", to_ms(b->age)}};
  if (full) {
    j["distance_m"] = b->value.distance_m;
    j["version"] = b->version;
  }
  return j;
}

nlohmann::json cameras_json(const RobotConfig& cfg, PipelineShm& shm, const std::vector<std::unique_ptr<FramePool>>& pools,
                            const Children& kids) {
  nlohmann::json cams = nlohmann::json::array();
  for (std::size_t c = 0; c < cfg.cameras.size(); ++c) {
    const auto st = pools[c]->stats();
    std::size_t attached = 0;
    for (const auto& r : st.readers) attached += r.attached_slot >= 0;
    const auto& cb = shm.camera(c);
    cams.push_back({{"name", cfg.cameras[c].name},
                    {"frames", cb.frames.load()},
                    {"source_errors", cb.source_errors.load()},
                    {"acquire_failures", st.acquire_failures},
                    {"readers_registered_at_exit", st.readers.size()},
                    {"readers_attached_at_exit", attached},
                    {"readers_reclaimed", kids.reclaimed(static_cast<int>(c))},
                    {"dropped", cb.dropped.load()},
                    {"lost", cb.lost.load()}});
  }
  return cams;
}

void print_exit_table(const std::vector<RuntimeProcess>& table, const HealthMonitor& health, const TraceCollector& collector) {
  const auto rep = report::analyse(collector.trace());
  std::printf("\n%s", report::format_table3(rep).c_str());
  std::printf("%-12s %8s %8s %8s %8s %8s %8s\n", "Process", "released", "skipped", "coalesc", "no_frame", "missed", "restarts");
  const auto& snap = health.processes();
  for (std::size_t i = 0; i < table.size(); ++i) {
    const auto& s = snap[i];
    std::printf("%-12s %8llu %8llu %8llu %8llu %8llu %8u\n", table[i].name.c_str(),
                static_cast<unsigned long long>(table[i].kind == RuntimeKind::soft ? s.released : s.stats.activations),
                static_cast<unsigned long long>(s.dropped), static_cast<unsigned long long>(s.stats.coalesced),
                static_cast<unsigned long long>(s.stats.no_frame), static_cast<unsigned long long>(s.stats.deadline_misses),
                s.restarts);
  }
  if (collector.forgotten())
    std::printf("(the tables cover the newest %zu activations: %llu older ones are only in the trace file)\n",
                collector.trace().records.size(), static_cast<unsigned long long>(collector.forgotten()));
}

/// The exit code and the message that goes with it ("" for a clean run).
std::pair<int, std::string> verdict(const std::vector<RuntimeProcess>& table, const HealthMonitor& health,
                                    const Children& kids, const std::string& fatal) {
  if (!fatal.empty()) return {kExitFault, "stopped: " + fatal};
  const auto misses = health.hard_misses(), skipped = health.hard_frames_skipped();
  if (misses || skipped)
    return {kExitHardMiss, std::to_string(misses) + " hard-task deadline miss(es) and " + std::to_string(skipped) +
                               " frame(s) no hard task scanned" +
                               (health.exec_stalls() ? " (the RT executive stalled " + std::to_string(health.exec_stalls()) + " time(s))" : "") +
                               ": the obstacle detection was late or absent (see the table)"};
  std::string degraded;
  for (const auto& k : kids.list())
    if (k.given_up) degraded += (degraded.empty() ? "" : "; ") + k.label() + " was given up on (crashing)";
  std::uint64_t dropped = 0;
  for (std::size_t i = 0; i < table.size(); ++i) dropped += health.processes()[i].stats.trace_dropped;
  if (dropped) degraded += (degraded.empty() ? "" : "; ") + std::to_string(dropped) + " activation records lost (trace ring full)";
  if (const auto e = health.rtdb_errors()) degraded += (degraded.empty() ? "" : "; ") + std::to_string(e) + " RTDB writes failed";
  if (!degraded.empty()) return {kExitDegraded, "degraded: " + degraded};
  return {kExitOk, ""};
}

}  // namespace

void sample_balls(rtdb::Rtdb& db, nlohmann::json& samples) {
  for (const char* item : {"BALL_FR", "BALL_OM"}) {
    auto j = ball_json(db, item, false);
    if (j.is_null() || j.contains("error")) continue;
    j["item"] = item;
    samples.push_back(std::move(j));
  }
}

Result<RunOutcome> summarise(const RunOptions& o, const std::vector<RuntimeProcess>& table, PipelineShm& shm,
                             const std::vector<std::unique_ptr<FramePool>>& pools, rtdb::Rtdb& db, const Children& kids,
                             const HealthMonitor& health, const TraceCollector& collector, const SummaryInputs& in) {
  const auto& cfg = o.cfg;
  RunOutcome out;
  out.trace = collector.trace();
  nlohmann::json balls = nlohmann::json::object();
  for (const char* item : {"BALL_FR", "BALL_OM"})
    if (auto j = ball_json(db, item, true); !j.is_null()) balls[item] = j;
  const auto [code, message] = verdict(table, health, kids, in.fatal);
  out.exit_code = code;
  out.summary = {{"architecture", to_string(cfg.architecture)},
                 {"instance", cfg.instance},
                 {"config", cfg.file},
                 {"duration_s", in.duration_s},
                 {"processes", health.processes_json()},
                 {"cameras", cameras_json(cfg, shm, pools, kids)},
                 {"restarts", kids.restarts()},
                 {"clock_resyncs", in.clock_resyncs},
                 {"rtdb", {{"region", db.region_name()}, {"agent", cfg.agent}, {"agent_id", db.self()}}},
                 {"rtdb_ball", balls},
                 {"rtdb_ball_samples", in.ball_samples},
                 {"trace_records", collector.collected()},
                 {"trace_records_forgotten", collector.forgotten()},
                 {"hard_misses", health.hard_misses()},
                 {"hard_frames_skipped", health.hard_frames_skipped()},
                 {"exec_stalls", health.exec_stalls()},
                 {"rtdb_errors", health.rtdb_errors()},
                 {"stop_signal", in.stop_signal},
                 {"exit_code", code},
                 {"error", message}};
  if (o.print_table) print_exit_table(table, health, collector);
  if (!message.empty()) std::fprintf(stderr, "reflex-vision: %s\n", message.c_str());
  return out;
}

}  // namespace reflex::pipeline
