// The capture process ("ReadXC" of the paper's Fig. 4), one per camera: reads frames from the
// camera's source, paced at the camera's frame rate by an absolute-time periodic timer started
// at the supervisor's common start time (so the cameras are in phase), writes each frame
// straight into a free slot of the camera's frame pool, stamps it and publishes it — which
// signals "frame N ready" to the RT executive (or the monolithic loop).
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <thread>

#include "linux_side/pipeline/capture_loop.hpp"
#include "linux_side/pipeline/role.hpp"
#include "linux_side/pipeline/sim_truth.hpp"
#include "linux_side/pipeline/sources.hpp"
#include "rt/periodic.hpp"
#include "rt/sched.hpp"

namespace reflex::pipeline {

namespace {

/// The capture thread stamps frames: above every vision task so that stamps are taken on time,
/// on the RT CPU when one is configured. Best-effort without privileges.
void capture_scheduling(const RobotConfig& cfg, const std::string& who) {
  int top = 0;
  for (const auto& p : cfg.processes) top = std::max(top, p.priority);
  rt::RtSetup rs;
  rs.priority = std::min(top + 1, kMaxPriority + 1);
  rs.cpus = cfg.policy.rt_cpus;
  rs.lock_memory = cfg.policy.lock_memory;
  auto st = rt::apply(rs);
  if (st)
    for (const auto& w : st->warnings) std::fprintf(stderr, "%s: best-effort: %s\n", who.c_str(), w.c_str());
}

/// Frames from the source into the pool until stop, the frame budget or the source's end. A
/// source that keeps failing (not a camera being reopened: a recording or file that cannot be
/// read) for two seconds of frames is given up on: false, said, and the run stops.
bool capture_frames(RoleContext& ctx, int cam, capture::FrameSource& src, RawRecorder* rec, SimTruthWriter* truth,
                    hw::FrameTrigger* trigger) {
  auto& h = ctx.shm().header();
  auto& cb = ctx.shm().camera(static_cast<std::size_t>(cam));
  auto& pool = ctx.pool();
  // Paced sources: released by the timer; cameras (self-paced): the loop waits in next().
  CapturePacer pacer(src, h.start_time, ctx.cfg.cameras[static_cast<std::size_t>(cam)].period(), trigger);
  publish_source_state(src, cb);
  std::uint64_t published = 0;
  unsigned failing = 0, truth_failures = 0;
  const auto give_up = static_cast<unsigned>(2 * ctx.cfg.cameras[static_cast<std::size_t>(cam)].fps);
  while (!ctx.stopping()) {
    if (h.frame_budget && published >= h.frame_budget) break;
    if (!pacer.wait()) {  // triggered, and no edge for two periods
      if (pacer.trigger_timeouts() == 1) std::fprintf(stderr, "%s: no frame-trigger edge for two frame periods\n", ctx.who.c_str());
      continue;
    }
    auto slot = pool.try_acquire();
    if (!slot) {
      cb.acquire_failures.fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    auto meta = src.next(slot->data, pacer.next_timeout());
    publish_source_state(src, cb);
    if (!meta) {
      (void)pool.abandon(slot->index);
      if (meta.error().code == Errc::not_found) {  // end of a recording / video
        std::fprintf(stderr, "%s: %s\n", ctx.who.c_str(), meta.error().message.c_str());
        break;
      }
      cb.source_errors.fetch_add(1, std::memory_order_relaxed);
      if (failing++ == 0) std::fprintf(stderr, "%s: %s\n", ctx.who.c_str(), meta.error().message.c_str());
      if (!pacer.self_paced() && failing > give_up) {
        std::fprintf(stderr, "%s: %u frames in a row failed: giving up on the source\n", ctx.who.c_str(), failing);
        return false;
      }
      pacer.after_error(src);
      continue;
    }
    if (failing) std::fprintf(stderr, "%s: the source delivers again after %u failed frames\n", ctx.who.c_str(), failing);
    failing = 0;
    FrameInfo info;
    info.source_sequence = meta->sequence;
    // The camera's own stamp (V4L2: the driver's); a paced source's frame is "exposed" at its release.
    info.capture_time = pacer.self_paced() ? meta->capture_time : pacer.last_release();
    info.bytes_used = meta->bytes_used;
    info.dropped_before = meta->dropped_before + pacer.missed_edges();
    if (rec) (void)rec->write(slot->data.data(), meta->bytes_used, meta->sequence, info.capture_time);
    (void)pool.publish(slot->index, info);
    ++published;
    if (truth && !truth->frame(meta->sequence, *synthetic_truth(src)) && truth_failures++ == 0)
      std::fprintf(stderr, "%s: writing SIM_TRUTH / POSE into the RTDB failed\n", ctx.who.c_str());
    cb.last_frame.store(meta->sequence, std::memory_order_relaxed);
    cb.frames.fetch_add(1, std::memory_order_release);
  }
  return true;
}

}  // namespace

int run_capture(const RoleArgs& a) {
  const auto& cfg = a.cfg;
  const int cam = cfg.camera_index(a.camera);
  if (cam < 0) {
    std::fprintf(stderr, "capture: unknown camera '%s'\n", a.camera.c_str());
    return 2;
  }
  const std::string who = "capture " + a.camera;
  // The first synthetic camera's capture publishes the field's truth (one writer per robot).
  int first_synthetic = -1;
  for (std::size_t c = 0; c < cfg.cameras.size() && first_synthetic < 0; ++c)
    if (cfg.cameras[c].source == SourceKind::synthetic) first_synthetic = static_cast<int>(c);
  const bool writes_truth = first_synthetic == cam;
  auto ctx = RoleContext::open(a, who, RoleNeeds{cam, true, writes_truth, false});
  if (!ctx) return role_failed(who, ctx.error());
  auto src = make_source(cfg, cam);
  if (!src) return role_failed(who, src.error());
  if (auto s = (*src)->start(); !s) return role_failed(who, s.error());
  std::unique_ptr<RawRecorder> rec;
  if (!a.record_dir.empty()) {
    auto r = RawRecorder::create(a.record_dir, a.camera, (*src)->format());
    if (!r) return role_failed(who, r.error());
    rec = std::move(*r);
  }
  std::unique_ptr<SimTruthWriter> truth;
  if (writes_truth && synthetic_truth(**src))
    truth = std::make_unique<SimTruthWriter>((*ctx)->db(), cfg.cameras[static_cast<std::size_t>(cam)].period(), who.c_str());
  // `pacing: trigger`: this process owns the camera's trigger line (the executive does not request it).
  std::unique_ptr<hw::FrameTrigger> trigger;
  if (const auto& c = cfg.cameras[static_cast<std::size_t>(cam)]; c.trigger_paced) {
    auto t = hw::FrameTrigger::create(hw::make_libgpiod_backend(), cfg.gpio.frame_trigger.at(c.name), c.name);
    if (!t) return role_failed(who, t.error());
    trigger = std::move(*t);
  }
  capture_scheduling(cfg, who);
  auto& h = (*ctx)->shm().header();
  auto& cb = (*ctx)->shm().camera(static_cast<std::size_t>(cam));
  cb.capture_pid = static_cast<std::int32_t>(::getpid());
  while (!h.go.load(std::memory_order_acquire)) {
    if ((*ctx)->stopping()) return 0;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  const bool ok = capture_frames(**ctx, cam, **src, rec.get(), truth.get(), trigger.get());
  cb.finished.store(1, std::memory_order_release);
  (*src)->stop();
  return ok ? 0 : 1;
}

}  // namespace reflex::pipeline
