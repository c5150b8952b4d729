// The dispatcher — the paper's process manager. One per camera, inside the RT executive: on the
// arrival of frame n it scans its targets (the camera's soft processes), and releases each one
// whose period and phase fall on n (release_rule.hpp): a Release record into the process's ring
// and a wake-up, or — when the process is still busy with an earlier release — what the overload
// policy says (skip: drop and count; coalesce: queue, the process folds them into the newest).
// The process side of the same protocol is DispatchInbox. Nothing here allocates, locks or logs
// after init; no clock is read but the one stamp per release.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "rt/dispatch/release_rule.hpp"
#include "shared/dispatch_slot.hpp"
#include "shared/spsc_ring.hpp"

namespace reflex::dispatch {

/// What happens to a release that finds its process still busy (the paper: the process is not
/// re-activated before it finished).
enum class OverloadPolicy : std::uint8_t {
  skip,      // counted as dropped; the process sees it in Release::skipped_before
  coalesce,  // queued (ring of kReleaseRingCapacity); the process runs once, on the newest frame
};

/// Bit i set: target i (in the order added).
using TargetSet = std::uint32_t;

/// One process the dispatcher releases.
struct Target {
  std::uint32_t period = 1;   // in frames of the dispatcher's camera, >= 1
  std::uint32_t phase = 0;    // first release on frame `phase`
  DispatchSlot* slot = nullptr;               // in shm: counters, done_seq, wake event
  SpscRing<Release>* ring = nullptr;          // producer handle of the process's release ring
};

struct FrameOutcome {
  TargetSet due = 0;       // targets whose period/phase fell on the frame
  TargetSet released = 0;  // of those, pushed and woken
  TargetSet dropped = 0;   // of those, dropped (busy with skip, or ring full)
};

class Dispatcher {
 public:
  static constexpr std::size_t kMaxTargets = 32;

  explicit Dispatcher(OverloadPolicy policy = OverloadPolicy::skip) noexcept : policy_(policy) {}

  /// [init-only] Add a target (its ring handle must outlive the dispatcher). False when full or
  /// the target is malformed (no slot/ring, period 0).
  bool add(const Target& t) noexcept {
    if (n_ == kMaxTargets || !t.slot || !t.ring || t.period == 0) return false;
    targets_[n_++] = State{t, 0};
    return true;
  }
  std::size_t size() const noexcept { return n_; }
  OverloadPolicy policy() const noexcept { return policy_; }

  /// [rt-safe] The targets due on frame n. Pure.
  TargetSet due(std::uint64_t n) const noexcept {
    TargetSet s = 0;
    for (std::size_t i = 0; i < n_; ++i)
      if (is_released(n, targets_[i].t.period, targets_[i].t.phase)) s |= TargetSet{1} << i;
    return s;
  }

  /// [rt-safe] Frame n arrived at `now`: release every due target per the overload policy.
  FrameOutcome on_frame(std::uint64_t n, TimePoint now) noexcept {
    FrameOutcome o;
    o.due = due(n);
    for (std::size_t i = 0; i < n_; ++i) {
      if (!(o.due & (TargetSet{1} << i))) continue;
      (release(targets_[i], now) ? o.released : o.dropped) |= TargetSet{1} << i;
    }
    return o;
  }

 private:
  struct State {
    Target t;
    std::uint32_t skipped_since_push;  // releases dropped since the last push (dispatcher-local)
  };

  bool release(State& s, TimePoint now) noexcept {
    auto& slot = *s.t.slot;
    slot.released.fetch_add(1, std::memory_order_relaxed);
    const auto pushed = slot.pushed_seq.load(std::memory_order_relaxed);  // we are its only writer
    // Acquire pairs with the process's release store of done_seq: it finished that release.
    const bool busy = pushed > slot.done_seq.load(std::memory_order_acquire);
    if (busy && policy_ == OverloadPolicy::skip) return drop(s);
    Release r;
    r.at = now;
    r.seq = pushed + 1;
    r.skipped_before = s.skipped_since_push;
    if (!s.t.ring->try_push(r)) return drop(s);
    s.skipped_since_push = 0;
    // Release pairs with the process's acquire load in DispatchInbox: the ring entry is visible.
    slot.pushed_seq.store(r.seq, std::memory_order_release);
    slot.wake.signal();
    return true;
  }
  bool drop(State& s) noexcept {
    s.t.slot->dropped.fetch_add(1, std::memory_order_relaxed);
    ++s.skipped_since_push;
    return false;
  }

  std::array<State, kMaxTargets> targets_{};
  std::size_t n_ = 0;
  OverloadPolicy policy_;
};

/// The process side: take the newest pending release (folding older ones into it, the paper's
/// "link to the most recent image frame"), mark it done. One per soft process.
class DispatchInbox {
 public:
  DispatchInbox(DispatchSlot& slot, SpscRing<Release> ring) noexcept : slot_(&slot), ring_(ring) {}

  /// [init-only] A (re)started process: drop what a predecessor left and be idle for the
  /// dispatcher (done_seq caught up with pushed_seq).
  void reset() noexcept {
    Release r;
    while (ring_.try_pop(r)) {
    }
    slot_->done_seq.store(slot_->pushed_seq.load(std::memory_order_acquire), std::memory_order_release);
  }
  /// [rt-safe] The newest pending release, and how many older ones were folded into it.
  bool take_newest(Release& out, std::uint32_t& folded) noexcept {
    if (!ring_.try_pop(out)) return false;
    folded = 0;
    for (Release newer; ring_.try_pop(newer); ++folded) out = newer;
    return true;
  }
  /// [rt-safe] The release `seq` is complete: the dispatcher may release again without dropping.
  void done(std::uint64_t seq) noexcept { slot_->done_seq.store(seq, std::memory_order_release); }
  ShmEvent& wake() noexcept { return slot_->wake; }

 private:
  DispatchSlot* slot_;
  SpscRing<Release> ring_;
};

}  // namespace reflex::dispatch
