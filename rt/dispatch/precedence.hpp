// Precedence constraints between the processes of one dispatch table (CAMBADA PMAN's
// PMAN_prec_add): a process that is due is released only once every one of its predecessors has
// finished an instance since its own last release; otherwise it waits (pending) and is released
// by the predecessor's completion. The state per process is two bit masks over table indices
// (< 64), so it lives in shared memory as PMAN's PROC_pred_mask / PROC_pred_met do, or in a
// dispatcher's own table (PrecedenceTable). Everything is [rt-safe]: integer operations, no state
// beyond the masks.
#pragma once

#include <array>
#include <cstdint>

namespace reflex::dispatch {

inline constexpr int kMaxPrecedenceIndex = 64;

/// [rt-safe] The bit of table index `i` (0 for an index out of range).
constexpr std::uint64_t precedence_bit(int i) noexcept {
  return (i >= 0 && i < kMaxPrecedenceIndex) ? (std::uint64_t{1} << i) : 0;
}

/// [rt-safe] May a due process be released: has every predecessor in `required` finished since
/// its last release (`met`)?
constexpr bool precedences_met(std::uint64_t required, std::uint64_t met) noexcept { return (met & required) == required; }

/// [rt-safe] Predecessor `pred` finished an instance: the new `met` of a successor.
constexpr std::uint64_t predecessor_finished(std::uint64_t met, int pred) noexcept { return met | precedence_bit(pred); }

/// [rt-safe] A released process waits for all its predecessors again.
constexpr std::uint64_t after_release(std::uint64_t /*met*/) noexcept { return 0; }

/// [rt-safe] Would `succ` waiting for `pred` close a cycle, given `required[k]` = the predecessors
/// of k (a cycle never releases: every process in it waits for another)?
template <std::size_t N>
constexpr bool closes_cycle(const std::array<std::uint64_t, N>& required, int pred, int succ) noexcept {
  if (pred == succ) return true;
  // Is succ an ancestor of pred (pred already waits, directly or not, for succ)?
  std::uint64_t seen = 0, frontier = precedence_bit(pred);
  while (frontier) {
    const int k = __builtin_ctzll(frontier);
    frontier &= frontier - 1;
    if (k == succ) return true;
    if ((seen & precedence_bit(k)) || static_cast<std::size_t>(k) >= N) continue;
    seen |= precedence_bit(k);
    frontier |= required[static_cast<std::size_t>(k)] & ~seen;
  }
  return false;
}

/// The same rules as a dispatcher-owned table of up to 64 processes.
class PrecedenceTable {
 public:
  enum class AddError : std::uint8_t { out_of_range, cycle };

  /// [init-only] `succ` waits for `pred`. False (with the reason) for an index out of range or a
  /// constraint that would close a cycle (including pred == succ).
  bool add(int pred, int succ, AddError* why = nullptr) noexcept {
    if (!precedence_bit(pred) || !precedence_bit(succ)) return fail(why, AddError::out_of_range);
    if (closes_cycle(required_, pred, succ)) return fail(why, AddError::cycle);
    required_[static_cast<std::size_t>(succ)] |= precedence_bit(pred);
    met_[static_cast<std::size_t>(succ)] = 0;
    return true;
  }
  /// [rt-safe] Process `p` finished an instance: every successor counts it.
  void finished(int p) noexcept {
    const std::uint64_t b = precedence_bit(p);
    for (std::size_t s = 0; s < required_.size(); ++s)
      if (required_[s] & b) met_[s] = predecessor_finished(met_[s], p);
  }
  /// [rt-safe] May due process `p` be released now?
  bool ready(int p) const noexcept { return !precedence_bit(p) || precedences_met(required_[idx(p)], met_[idx(p)]); }
  /// [rt-safe] Process `p` was released.
  void released(int p) noexcept {
    if (precedence_bit(p)) met_[idx(p)] = after_release(met_[idx(p)]);
  }
  std::uint64_t predecessors(int p) const noexcept { return precedence_bit(p) ? required_[idx(p)] : 0; }
  std::uint64_t met(int p) const noexcept { return precedence_bit(p) ? met_[idx(p)] : 0; }
  /// [init-only] Forget every constraint of `p` (as predecessor and as successor).
  void remove(int p) noexcept {
    if (!precedence_bit(p)) return;
    required_[idx(p)] = met_[idx(p)] = 0;
    for (std::size_t s = 0; s < required_.size(); ++s) {
      required_[s] &= ~precedence_bit(p);
      met_[s] &= ~precedence_bit(p);
    }
  }

 private:
  static std::size_t idx(int p) noexcept { return static_cast<std::size_t>(p); }
  static bool fail(AddError* why, AddError e) noexcept {
    if (why) *why = e;
    return false;
  }
  std::array<std::uint64_t, kMaxPrecedenceIndex> required_{};
  std::array<std::uint64_t, kMaxPrecedenceIndex> met_{};
};

}  // namespace reflex::dispatch
