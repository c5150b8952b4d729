// HealthMonitor (see health.hpp).
#include "linux_side/pipeline/health.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "linux_side/pipeline/capture_loop.hpp"
#include "shared/layout.hpp"

namespace reflex::pipeline {

namespace {
std::uint32_t sat32(std::uint64_t v) { return static_cast<std::uint32_t>(std::min<std::uint64_t>(v, UINT32_MAX)); }
std::uint32_t us32(double ns) { return sat32(static_cast<std::uint64_t>(std::max(0.0, ns) / 1000)); }
const char* kind_name(RuntimeKind k) {
  return k == RuntimeKind::hard ? "hard" : k == RuntimeKind::soft ? "soft" : "monolithic";
}
}  // namespace

HealthMonitor::HealthMonitor(const RobotConfig& cfg, const std::vector<RuntimeProcess>& table, PipelineShm& shm,
                             rtdb::Rtdb& db)
    : cfg_(cfg), table_(table), shm_(shm), db_(db), snap_(table.size()) {
  for (std::size_t i = 0; i < table.size(); ++i) logs_.push_back(shm.log(i));
  health_item_ = db.item_id("VISION_HEALTH");
  ball_items_[0] = db.item_id("BALL_OM");
  ball_items_[1] = db.item_id("BALL_FR");
  obstacle_items_[0] = db.item_id("OBSTACLES_FR");
  obstacle_items_[1] = db.item_id("OBSTACLES_OM");
}

void HealthMonitor::sample(const Children& kids) {
  for (std::size_t i = 0; i < table_.size(); ++i) {
    auto& s = snap_[i];
    const auto& b = shm_.process(i);
    ProcessSnapshot n;
    n.stats_ok = logs_[i].read_stats(n.stats);
    if (!n.stats_ok) n.stats = s.stats;  // a writer stuck mid-write: keep the last good copy
    n.released = b.dispatch.released.load(std::memory_order_relaxed);
    n.dropped = b.dispatch.dropped.load(std::memory_order_relaxed);
    n.held = b.dispatch.held.load(std::memory_order_relaxed);
    n.timing_changes = b.dispatch.timing_changes.load(std::memory_order_relaxed);
    n.restarts = b.restarts.load(std::memory_order_relaxed);
    n.state = b.ready.load(std::memory_order_acquire) ? REFLEX_TASKSTATE_RUNNING : REFLEX_TASKSTATE_STARTING;
    if (const auto* k = kids.process_child(static_cast<int>(i))) {
      if (k->given_up) n.state = REFLEX_TASKSTATE_DEAD;
      else if (k->pid == 0 && !k->exited) n.state = REFLEX_TASKSTATE_RESTARTING;
    }
    if (table_[i].kind == RuntimeKind::hard) watch_stall(i, n, s);
    s = n;
  }
}

/// The executive's heartbeat is its hard tasks' activations: frames keep arriving but a hard
/// task has not run for kStallFrames of them — the executive is hung or stopped. Said once per
/// episode, counted, shown as STALLED; its end is said too.
void HealthMonitor::watch_stall(std::size_t i, ProcessSnapshot& n, const ProcessSnapshot& old) {
  constexpr std::uint64_t kStallFrames = 4;
  const auto& cam = shm_.camera(static_cast<std::size_t>(table_[i].camera));
  const auto frames = cam.frames.load(std::memory_order_acquire);
  n.seen_activations = old.seen_activations;
  n.frames_at_progress = old.frames_at_progress;
  n.stalled = old.stalled;
  n.stalled_since = old.stalled_since;
  if (n.stats.activations != old.seen_activations || n.state != REFLEX_TASKSTATE_RUNNING || cam.finished.load()) {
    if (n.stalled)
      std::fprintf(stderr, "\nreflex-vision: %s runs again after %.1f s stalled\n", table_[i].name.c_str(),
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - n.stalled_since).count());
    n.seen_activations = n.stats.activations;
    n.frames_at_progress = frames;
    n.stalled = false;
    return;
  }
  if (!n.stalled && frames >= n.frames_at_progress + kStallFrames) {
    n.stalled = true;
    n.stalled_since = std::chrono::steady_clock::now();
    ++exec_stalls_;
    std::fprintf(stderr, "\nreflex-vision: the RT executive has not run %s for %llu frames of camera %s (hung or stopped?): "
                 "its obstacle scan is missing\n", table_[i].name.c_str(),
                 static_cast<unsigned long long>(frames - n.frames_at_progress), cfg_.cameras[static_cast<std::size_t>(table_[i].camera)].name.c_str());
  }
  if (n.stalled) n.state = REFLEX_TASKSTATE_STALLED;
}

std::uint64_t HealthMonitor::hard_misses() const noexcept {
  std::uint64_t n = 0;
  for (std::size_t i = 0; i < table_.size(); ++i)
    if (table_[i].kind == RuntimeKind::hard) n += snap_[i].stats.deadline_misses;
  return n;
}

std::uint64_t HealthMonitor::hard_frames_skipped() const noexcept {
  std::uint64_t n = 0;
  for (std::size_t i = 0; i < table_.size(); ++i)
    if (table_[i].kind == RuntimeKind::hard) n += snap_[i].stats.skipped_frames;
  return n;
}

std::uint64_t HealthMonitor::rtdb_errors() const noexcept {
  std::uint64_t n = 0;
  for (const auto& s : snap_) n += s.stats.rtdb_errors;
  return n;
}

void HealthMonitor::write_rtdb(const Children& kids) {
  if (health_item_ < 0) return;
  ReflexVisionHealth vh{};
  vh.task_count = static_cast<std::uint32_t>(std::min<std::size_t>(table_.size(), REFLEX_MAX_VISION_TASKS));
  for (std::uint32_t i = 0; i < vh.task_count; ++i) {
    const auto& s = snap_[i].stats;
    auto& t = vh.tasks[i];
    copy_name(t.name, table_[i].name);
    t.activations = sat32(s.activations);
    t.overruns = sat32(s.overruns + s.coalesced + snap_[i].dropped);
    t.skipped_frames = sat32(s.skipped_frames);
    t.deadline_misses = sat32(s.deadline_misses);
    t.max_interval_us = us32(s.interval.max_ns());
    t.last_response_us = us32(static_cast<double>(s.last_response.count()));
    t.worst_response_us = us32(s.response.max_ns());
    t.watchdog = sat32(s.watchdog);
    t.hard = table_[i].kind == RuntimeKind::hard;
    t.state = snap_[i].state;
    t.restarts = static_cast<std::uint16_t>(std::min<std::uint32_t>(snap_[i].restarts, UINT16_MAX));
    vh.frame_seq = std::max<std::uint64_t>(vh.frame_seq, s.last_frame);
    if (t.state == REFLEX_TASKSTATE_DEAD) vh.degraded |= REFLEX_DEGRADED_TRACKER_DEAD;
    if (s.trace_dropped) vh.degraded |= REFLEX_DEGRADED_TRACE;
    if (s.rtdb_errors) vh.degraded |= REFLEX_DEGRADED_RTDB_WRITES;
    if (t.state == REFLEX_TASKSTATE_STALLED) vh.degraded |= REFLEX_DEGRADED_EXEC_STALLED;
  }
  vh.hard_misses = sat32(hard_misses() + hard_frames_skipped());
  vh.exec_stalls = sat32(exec_stalls_);
  if (vh.hard_misses) vh.degraded |= REFLEX_DEGRADED_HARD_MISS;
  // The cameras: state (a camera whose capture process is gone shows OFF), frames, losses.
  vh.camera_count = static_cast<std::uint32_t>(std::min<std::size_t>(cfg_.cameras.size(), REFLEX_MAX_VISION_CAMERAS));
  for (std::uint32_t c = 0; c < vh.camera_count; ++c) {
    fill_camera_health(shm_.camera(c), cfg_.cameras[c].name.c_str(), kids.capture_running(static_cast<int>(c)), vh.cameras[c]);
    if (vh.cameras[c].state == REFLEX_CAMSTATE_LOST || vh.cameras[c].state == REFLEX_CAMSTATE_OFF) vh.degraded |= REFLEX_DEGRADED_CAMERA;
  }
  (void)db_.put(health_item_, vh);
}

std::string HealthMonitor::ball_text() const {
  static const char* cams[2] = {"omni", "front"};
  for (int k = 0; k < 2; ++k) {
    if (ball_items_[k] < 0) continue;
    auto b = db_.get<ReflexBall>(db_.self(), ball_items_[k]);
    if (!b || !b->value.found || b->age > std::chrono::milliseconds(500)) continue;
    char buf[96];
    std::snprintf(buf, sizeof buf, "ball %s %.2f m (%.2f,%+.2f)", cams[k], double(b->value.distance_m),
                  double(b->value.ground_x), double(b->value.ground_y));
    return buf;
  }
  return "no ball";
}

std::string HealthMonitor::obstacle_text() const {
  static const char* cams[2] = {"front", "omni"};
  float best = INFINITY;
  int who = -1;
  for (int k = 0; k < 2; ++k) {
    if (obstacle_items_[k] < 0) continue;
    auto o = db_.get<ReflexObstacles>(db_.self(), obstacle_items_[k]);
    if (!o || o->age > std::chrono::milliseconds(500)) continue;
    const auto n = std::min<std::uint32_t>(o->value.sector_count, REFLEX_OBSTACLE_SECTORS);
    for (std::uint32_t i = 0; i < n; ++i)
      if (o->value.nearest_m[i] > 0 && o->value.nearest_m[i] < best) {
        best = o->value.nearest_m[i];
        who = k;
      }
  }
  if (who < 0) return "no obstacle";
  char buf[64];
  std::snprintf(buf, sizeof buf, "obstacle %.2f m %s", double(best), cams[who]);
  return buf;
}

std::string HealthMonitor::status_line(double seconds) const {
  std::uint64_t hard_act = 0, soft_dropped = 0;
  double worst_ms = 0;
  for (std::size_t i = 0; i < table_.size(); ++i) {
    const auto& s = snap_[i];
    if (table_[i].kind == RuntimeKind::hard) {
      hard_act += s.stats.activations;
      worst_ms = std::max(worst_ms, s.stats.response.max_ns() / 1e6);
    } else {
      soft_dropped += s.dropped + s.stats.coalesced;
    }
  }
  char buf[200];
  if (cfg_.architecture == Architecture::monolithic) {
    std::uint64_t act = 0, skipped = 0;
    for (const auto& s : snap_) act += s.stats.activations, skipped += s.stats.skipped_frames;
    std::snprintf(buf, sizeof buf, "[%6.1fs] %s | %s | monolithic %llu act, %llu frames skipped", seconds, ball_text().c_str(),
                  obstacle_text().c_str(), static_cast<unsigned long long>(act), static_cast<unsigned long long>(skipped));
    return buf;
  }
  std::snprintf(buf, sizeof buf, "[%6.1fs] %s | %s | hard %llu act, %llu missed, worst %.1f ms | soft %llu dropped", seconds,
                ball_text().c_str(), obstacle_text().c_str(), static_cast<unsigned long long>(hard_act),
                static_cast<unsigned long long>(hard_misses() + hard_frames_skipped()), worst_ms,
                static_cast<unsigned long long>(soft_dropped));
  return buf;
}

nlohmann::json HealthMonitor::processes_json() const {
  static const char* states[] = {"starting", "running", "restarting", "dead", "stalled"};
  nlohmann::json procs = nlohmann::json::array();
  for (std::size_t i = 0; i < table_.size(); ++i) {
    const auto& p = snap_[i];
    const auto& s = p.stats;
    procs.push_back({{"name", table_[i].name},
                     {"kind", kind_name(table_[i].kind)},
                     {"priority", table_[i].priority},
                     {"state", states[std::min<std::uint8_t>(p.state, 4)]},
                     {"released", table_[i].kind == RuntimeKind::soft ? p.released : s.activations},
                     {"activations", s.activations},
                     {"skipped_activations", p.dropped},
                     {"held_for_predecessors", p.held},
                     {"timing_changes", p.timing_changes},
                     {"coalesced", s.coalesced},
                     {"skipped_frames", s.skipped_frames},
                     {"deadline_misses", s.deadline_misses},
                     {"no_frame", s.no_frame},
                     {"watchdog", s.watchdog},
                     {"idle", s.idle},
                     {"rtdb_errors", s.rtdb_errors},
                     {"trace_dropped", s.trace_dropped},
                     {"restarts", p.restarts},
                     {"worst_response_ms", s.response.max_ns() / 1e6},
                     {"max_interval_ms", s.interval.max_ns() / 1e6}});
  }
  return procs;
}

}  // namespace reflex::pipeline
