// The capture process ("ReadXC" of the paper's Fig. 4), one per camera: reads frames from the
// camera's source, paced at the camera's frame rate by an absolute-time periodic timer started
// at the supervisor's common start time (so the cameras are in phase), writes each frame
// straight into a free slot of the camera's frame pool, stamps it and publishes it — which
// signals "frame N ready" to the RT executive (or the monolithic loop).
#include <sys/prctl.h>

#include <csignal>
#include <cstdio>
#include <thread>

#include "linux_side/pipeline/capture_loop.hpp"
#include "linux_side/pipeline/roles.hpp"
#include "linux_side/pipeline/runtime.hpp"
#include "linux_side/pipeline/sources.hpp"
#include "rt/periodic.hpp"
#include "rt/sched.hpp"
#include "shared/frame_pool.hpp"

namespace reflex::pipeline {

std::atomic<bool> g_child_stop{false};

namespace {
void on_term(int) { g_child_stop.store(true, std::memory_order_relaxed); }
}  // namespace

Result<const VisionAssets*> role_assets(const RoleArgs& a, std::unique_ptr<VisionAssets>& own) {
  if (a.assets) return a.assets;
  auto l = VisionAssets::load(a.cfg);
  if (!l) return Unexpected<Error>{l.error()};
  own = std::move(*l);
  return own.get();
}

void child_signals() {
  std::signal(SIGINT, SIG_IGN);
  std::signal(SIGTERM, on_term);
  ::prctl(PR_SET_PDEATHSIG, SIGTERM);
}

int run_capture(const RoleArgs& a) {
  const auto& cfg = a.cfg;
  const int cam = cfg.camera_index(a.camera);
  if (cam < 0) {
    std::fprintf(stderr, "capture: unknown camera '%s'\n", a.camera.c_str());
    return 2;
  }
  const auto& cc = cfg.cameras[static_cast<std::size_t>(cam)];
  auto shm = PipelineShm::open(cfg);
  if (!shm) {
    std::fprintf(stderr, "capture %s: %s\n", a.camera.c_str(), shm.error().message.c_str());
    return 1;
  }
  auto pool = FramePool::open(shm_names(cfg).pools[static_cast<std::size_t>(cam)]);
  if (!pool) {
    std::fprintf(stderr, "capture %s: %s\n", a.camera.c_str(), pool.error().message.c_str());
    return 1;
  }
  if (auto w = pool->become_writer(); !w) {
    std::fprintf(stderr, "capture %s: %s\n", a.camera.c_str(), w.error().message.c_str());
    return 1;
  }
  auto src = make_source(cfg, cam);
  if (!src) {
    std::fprintf(stderr, "capture %s: %s\n", a.camera.c_str(), src.error().message.c_str());
    return 1;
  }
  if (auto s = (*src)->start(); !s) {
    std::fprintf(stderr, "capture %s: %s\n", a.camera.c_str(), s.error().message.c_str());
    return 1;
  }
  std::unique_ptr<RawRecorder> rec;
  if (!a.record_dir.empty()) {
    auto r = RawRecorder::create(a.record_dir, cc.name, (*src)->format());
    if (!r) {
      std::fprintf(stderr, "capture %s: %s\n", a.camera.c_str(), r.error().message.c_str());
      return 1;
    }
    rec = std::move(*r);
  }
  // The capture thread stamps frames: above every vision task so that stamps are taken on time,
  // on the RT CPU when one is configured. Best-effort without privileges.
  int top = 0;
  for (const auto& p : cfg.processes) top = std::max(top, p.priority);
  rt::RtSetup rs;
  rs.priority = std::min(top + 1, kMaxPriority + 1);
  rs.cpus = cfg.policy.rt_cpus;
  rs.lock_memory = cfg.policy.lock_memory;
  auto st = rt::apply(rs);
  if (st) for (const auto& w : st->warnings) std::fprintf(stderr, "capture %s: best-effort: %s\n", a.camera.c_str(), w.c_str());

  auto& h = shm->header();
  auto& cb = shm->camera(static_cast<std::size_t>(cam));
  cb.capture_pid = static_cast<std::int32_t>(::getpid());
  while (!h.go.load(std::memory_order_acquire)) {
    if (g_child_stop.load() || h.stop.load(std::memory_order_acquire)) return 0;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  // Paced sources: released by the timer; cameras (self-paced): the loop waits in next().
  CapturePacer pacer(**src, h.start_time, cc.period());
  publish_source_state(**src, cb);
  std::uint64_t published = 0;
  while (!g_child_stop.load(std::memory_order_relaxed) && !h.stop.load(std::memory_order_acquire)) {
    if (h.frame_budget && published >= h.frame_budget) break;
    pacer.wait();
    auto slot = pool->try_acquire();
    if (!slot) {
      cb.acquire_failures.fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    auto meta = (*src)->next(slot->data, pacer.next_timeout());
    publish_source_state(**src, cb);
    if (!meta) {
      (void)pool->abandon(slot->index);
      cb.source_errors.fetch_add(1, std::memory_order_relaxed);
      if (meta.error().code == Errc::not_found) {  // end of a recording / video
        std::fprintf(stderr, "capture %s: %s\n", a.camera.c_str(), meta.error().message.c_str());
        break;
      }
      pacer.after_error(**src);
      continue;
    }
    FrameInfo info;
    info.source_sequence = meta->sequence;
    info.capture_time = Clock::now();  // arrival in the pool: what "frame ready" latency counts from
    info.bytes_used = meta->bytes_used;
    info.dropped_before = meta->dropped_before;
    if (rec) (void)rec->write(slot->data.data(), meta->bytes_used, meta->sequence, info.capture_time);
    (void)pool->publish(slot->index, info);
    ++published;
    cb.last_frame.store(meta->sequence, std::memory_order_relaxed);
    cb.frames.fetch_add(1, std::memory_order_release);
  }
  cb.finished.store(1, std::memory_order_release);
  (*src)->stop();
  return 0;
}

}  // namespace reflex::pipeline
