// Pieces of the capture process's loop ("ReadXC", capture.cpp) kept apart so tests drive them with
// the fake V4L2 driver: CapturePacer paces sources the loop must pace (synthetic, recordings,
// video files) with the absolute-time timer — or, for a camera with `pacing: trigger`, with the
// edges of its GPIO frame trigger, each frame stamped with its edge's kernel timestamp — and lets
// self-paced sources (V4L2 cameras) block in next() instead — a timer in front of a camera would
// add up to one period of latency. The
// camera's state and loss counters go into its CameraBlock (and from there into VISION_HEALTH).
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <thread>

#include "linux_side/capture/frame_source.hpp"
#include "linux_side/capture/v4l2_source.hpp"
#include "linux_side/hw/gpio.hpp"
#include "shared/pipeline_layout.hpp"
#include "linux_side/rtdb/include/reflex_items.h"
#include "rt/periodic.hpp"

namespace reflex::pipeline {

class CapturePacer {
 public:
  /// Frame k of a paced source is released at start + k * period.
  /// With `trigger` (not owned; a paced source only): frame k is released by the trigger's k-th edge.
  CapturePacer(const capture::FrameSource& src, TimePoint start, Duration period,
               hw::FrameTrigger* trigger = nullptr) noexcept
      : self_paced_(src.self_paced()), period_(period), timer_(start, period, rt::OverrunPolicy::skip),
        trigger_(self_paced_ ? nullptr : trigger) {}
  /// [non-rt] Before asking the source for a frame: wait for the next release (paced sources), or
  /// return at once (self-paced: the source's next() waits for the frame itself). False: no
  /// trigger edge within two periods (no frame now; the caller checks for stop and asks again).
  bool wait() noexcept {
    if (self_paced_) return true;
    if (trigger_) return wait_edge();
    last_release_ = timer_.wait_next().release;
    ++timer_waits_;
    return true;
  }
  /// The release of the frame wait() just waited for (paced sources): the frame's capture time
  /// (the trigger edge's kernel timestamp when triggered).
  TimePoint last_release() const noexcept { return last_release_; }
  /// Edges that came while the loop was busy (frames of the trigger not taken), since the last frame.
  std::uint32_t missed_edges() const noexcept { return missed_; }
  /// wait() calls that saw no edge within two periods.
  std::uint64_t trigger_timeouts() const noexcept { return timeouts_; }
  bool triggered() const noexcept { return trigger_ != nullptr; }
  /// How long next() may block: two periods for a camera (a late frame is still taken), none
  /// for a paced source (its frame is ready when its release is).
  Duration next_timeout() const noexcept { return self_paced_ ? 2 * period_ : period_; }
  /// [non-rt] After a failed next(): a lost camera returns at once while it reopens with
  /// back-off, so the loop waits a period instead of spinning. Paced sources: nothing (the timer).
  void after_error(const capture::FrameSource& src) noexcept {
    if (!self_paced_) return;
    const auto* v = dynamic_cast<const capture::V4l2Source*>(&src);
    if (v && v->state() == capture::CameraState::lost) std::this_thread::sleep_for(period_);
  }
  bool self_paced() const noexcept { return self_paced_; }
  std::uint64_t timer_waits() const noexcept { return timer_waits_; }

 private:
  bool wait_edge() noexcept {
    const auto w = trigger_->wait(seen_, monotonic_now() + 2 * period_);
    if (w.status != exec::WaitStatus::signalled) {
      ++timeouts_;
      return false;
    }
    // Edges queued while the loop was busy: take the newest (the frame is now, not then); the
    // others are frames of the trigger not taken.
    std::uint64_t seq = w.seq;
    for (auto more = trigger_->wait(seq, monotonic_now()); more.status == exec::WaitStatus::signalled;
         more = trigger_->wait(seq, monotonic_now()))
      seq = more.seq;
    missed_ = static_cast<std::uint32_t>(std::min<std::uint64_t>(seq - seen_ - 1, UINT32_MAX));
    seen_ = seq;
    last_release_ = trigger_->last_edge();
    return true;
  }

  bool self_paced_;
  Duration period_;
  rt::PeriodicTimer timer_;
  hw::FrameTrigger* trigger_;
  TimePoint last_release_{};
  std::uint64_t timer_waits_ = 0, seen_ = 0, timeouts_ = 0;
  std::uint32_t missed_ = 0;
};

/// [non-rt] The source's state and loss counters into its camera block (V4L2: CameraState and
/// the driver's sequence gaps / disconnects; other sources: streaming while they deliver).
inline void publish_source_state(const capture::FrameSource& src, CameraBlock& cb) noexcept {
  std::uint32_t state = REFLEX_CAMSTATE_STREAMING;
  if (const auto* v = dynamic_cast<const capture::V4l2Source*>(&src)) {
    const auto c = v->counters();
    cb.dropped.store(c.dropped, std::memory_order_relaxed);
    cb.lost.store(c.disconnects, std::memory_order_relaxed);
    switch (v->state()) {
      case capture::CameraState::streaming: state = REFLEX_CAMSTATE_STREAMING; break;
      case capture::CameraState::lost: state = REFLEX_CAMSTATE_LOST; break;
      case capture::CameraState::closed: state = REFLEX_CAMSTATE_OFF; break;
    }
  }
  cb.state.store(state, std::memory_order_relaxed);
}

/// [non-rt] One camera's VISION_HEALTH entry from its block. `capture_running`: false once its
/// capture process is gone (a camera that failed at start-up or died shows OFF, not its last state).
inline void fill_camera_health(const CameraBlock& cb, const char* name, bool capture_running,
                               ReflexCameraHealth& out) noexcept {
  out = ReflexCameraHealth{};
  std::size_t i = 0;
  for (; i + 1 < sizeof out.name && name[i]; ++i) out.name[i] = name[i];
  auto state = cb.state.load(std::memory_order_relaxed);
  if (cb.finished.load(std::memory_order_acquire)) state = REFLEX_CAMSTATE_ENDED;
  else if (!capture_running) state = REFLEX_CAMSTATE_OFF;
  out.state = state;
  out.frames = cb.frames.load(std::memory_order_relaxed);
  out.dropped = cb.dropped.load(std::memory_order_relaxed);
  out.lost = cb.lost.load(std::memory_order_relaxed);
  out.source_errors = cb.source_errors.load(std::memory_order_relaxed);
}

}  // namespace reflex::pipeline
