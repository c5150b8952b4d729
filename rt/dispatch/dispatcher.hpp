// The dispatcher — the paper's process manager. One per camera, inside the RT executive: on the
// arrival of frame n it scans its targets (the camera's soft processes), and releases each one
// whose period and phase fall on n (release_rule.hpp): a Release record into the process's ring
// and a wake-up, or — when the process is still busy with an earlier release — what the overload
// policy says (skip: drop and count; coalesce: queue, the process folds them into the newest).
// The process side of the same protocol is DispatchInbox. Nothing here allocates, locks or logs
// after init; no clock is read but the one stamp per release.
//
// What CAMBADA's PMAN adds, on the same pieces PMAN is built from: precedence constraints between
// targets (precedence.hpp: a due target waits until each predecessor has completed a release since
// its own last one; poll() releases it as soon as they have), and on-line changes of period, phase
// and deadline (timing_change.hpp), taken from the target's TimingMailbox at each frame and applied
// at once or at the target's next activation. Both are counted in the DispatchSlot (held,
// timing_changes) and traced through the Release flags the process records (kActHeld,
// kActTimingChanged).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "rt/dispatch/precedence.hpp"
#include "rt/dispatch/release_rule.hpp"
#include "rt/dispatch/timing_change.hpp"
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
  std::uint32_t deadline_us = 0;              // relative to the release; 0: none given (the process decides)
  TimingMailbox* timing = nullptr;            // on-line timing changes (null: none)
};

struct FrameOutcome {
  TargetSet due = 0;       // targets whose period/phase fell on the frame
  TargetSet released = 0;  // pushed and woken (due ones, and held ones whose predecessors finished)
  TargetSet dropped = 0;   // due but dropped (busy with skip, or ring full)
  TargetSet held = 0;      // due but waiting for a predecessor
};

class Dispatcher {
 public:
  static constexpr std::size_t kMaxTargets = 32;

  explicit Dispatcher(OverloadPolicy policy = OverloadPolicy::skip) noexcept : policy_(policy) {}

  /// [init-only] Add a target (its ring handle must outlive the dispatcher). False when full or
  /// the target is malformed (no slot/ring, period 0).
  bool add(const Target& t) noexcept {
    if (n_ == kMaxTargets || !t.slot || !t.ring || t.period == 0) return false;
    State st{};
    st.t = t;
    st.timing = Timing{t.period, t.phase, t.deadline_us};
    st.done_seen = t.slot->done_seq.load(std::memory_order_acquire);
    if (t.timing) st.mailbox_seen = t.timing->seq.load(std::memory_order_acquire);
    targets_[n_++] = st;
    return true;
  }
  /// [init-only] Target `succ` waits, each time it is due, until target `pred` has completed a
  /// release since succ's last one. False for an index out of range or a cycle.
  bool add_precedence(std::size_t pred, std::size_t succ) noexcept {
    if (pred >= n_ || succ >= n_) return false;
    return prec_.add(static_cast<int>(pred), static_cast<int>(succ));
  }
  std::size_t size() const noexcept { return n_; }
  OverloadPolicy policy() const noexcept { return policy_; }
  /// [rt-safe] Target i's current timing (after the on-line changes applied so far).
  Timing timing(std::size_t i) const noexcept { return targets_[i].timing; }
  /// [rt-safe] The targets waiting for a predecessor.
  TargetSet held() const noexcept { return held_; }

  /// [rt-safe] The targets due on frame n under their current timing. Pure.
  TargetSet due(std::uint64_t n) const noexcept {
    TargetSet s = 0;
    for (std::size_t i = 0; i < n_; ++i)
      if (is_released(n, targets_[i].timing.period, targets_[i].timing.phase)) s |= TargetSet{1} << i;
    return s;
  }

  /// [rt-safe] Frame n arrived at `now`: take timing changes, release the held targets whose
  /// predecessors finished, then every due target per precedences and the overload policy.
  FrameOutcome on_frame(std::uint64_t n, TimePoint now) noexcept {
    FrameOutcome o;
    for (std::size_t i = 0; i < n_; ++i) take_timing(targets_[i]);
    o.released = poll(now);
    for (std::size_t i = 0; i < n_; ++i) {
      auto& st = targets_[i];
      const TargetSet bit = TargetSet{1} << i;
      const Activation a = activate(n, st.timing, st.pending);
      if (!a.released) continue;
      o.due |= bit;
      if (a.applied_change) note_change(st);
      if (held_ & bit) {  // due again while still waiting: this one is dropped
        (void)drop(st);
        o.dropped |= bit;
        continue;
      }
      if (!prec_.ready(static_cast<int>(i))) {
        held_ |= bit;
        st.flags_next |= kReleaseHeld;
        st.t.slot->held.fetch_add(1, std::memory_order_relaxed);
        o.held |= bit;
        continue;
      }
      (release(i, now) ? o.released : o.dropped) |= bit;
    }
    return o;
  }

  /// [rt-safe] Note completions; release the held targets whose predecessors have now finished.
  /// Call it between frames too (e.g. when woken) to release successors without a frame's delay.
  TargetSet poll(TimePoint now) noexcept {
    for (std::size_t i = 0; i < n_; ++i) {
      auto& st = targets_[i];
      // Acquire pairs with the process's release store of done_seq.
      const auto done = st.t.slot->done_seq.load(std::memory_order_acquire);
      if (done != st.done_seen) {
        st.done_seen = done;
        prec_.finished(static_cast<int>(i));
      }
    }
    TargetSet out = 0;
    for (std::size_t i = 0; i < n_; ++i) {
      const TargetSet bit = TargetSet{1} << i;
      if (!(held_ & bit) || !prec_.ready(static_cast<int>(i))) continue;
      held_ &= ~bit;
      if (release(i, now)) out |= bit;
    }
    return out;
  }

 private:
  struct State {
    Target t;
    Timing timing;                     // current period / phase / deadline
    PendingTiming pending;             // a change for the next activation
    std::uint32_t skipped_since_push;  // releases dropped since the last push (dispatcher-local)
    std::uint16_t flags_next;          // Release flags of the next push
    std::uint64_t done_seen;           // the process's done_seq last seen
    std::uint32_t mailbox_seen;        // the TimingMailbox seq last taken
  };

  // [rt-safe] A request in the target's mailbox: applied now or held for the next activation.
  void take_timing(State& st) noexcept {
    TimingMailbox* m = st.t.timing;
    if (!m) return;
    // Acquire pairs with post()'s final release store: the words of that request are visible.
    const auto s1 = m->seq.load(std::memory_order_acquire);
    if (s1 == st.mailbox_seen || (s1 & 1u)) return;
    TimingChange c;
    c.fields = static_cast<std::uint8_t>(m->fields.load(reflex::detail::kSeqWordLoad));
    c.value = Timing{m->period.load(reflex::detail::kSeqWordLoad), m->phase.load(reflex::detail::kSeqWordLoad),
                     m->deadline_us.load(reflex::detail::kSeqWordLoad)};
    const bool at_next = m->next.load(reflex::detail::kSeqWordLoad) != 0;
    // Acquire fence: the words were read before seq is read again (a writer in between shows).
    reflex::detail::seq_fence_acquire();
    if (m->seq.load(std::memory_order_relaxed) != s1) return;  // being rewritten: next frame
    st.mailbox_seen = s1;
    if (check(c) != TimingChangeError::none) return;
    if (at_next) {
      st.pending.hold(c);
    } else if (apply(st.timing, c)) {
      note_change(st);
    }
  }
  void note_change(State& st) noexcept {
    st.flags_next |= kReleaseTimingChanged;
    st.t.slot->timing_changes.fetch_add(1, std::memory_order_relaxed);
  }

  bool release(std::size_t i, TimePoint now) noexcept {
    State& s = targets_[i];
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
    r.flags = s.flags_next;
    r.period = static_cast<std::uint16_t>(s.timing.period > 0xffff ? 0xffff : s.timing.period);
    if (s.timing.deadline) r.deadline = now + std::chrono::microseconds(s.timing.deadline);
    if (!s.t.ring->try_push(r)) return drop(s);
    s.skipped_since_push = 0;
    s.flags_next = 0;
    prec_.released(static_cast<int>(i));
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
  PrecedenceTable prec_;
  TargetSet held_ = 0;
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
