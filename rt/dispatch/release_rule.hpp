// The one activation rule of reflex: a process with period P and phase F (both in ticks — camera
// frames for the vision dispatcher, PMAN_tick calls for the PMAN layer) is released on tick t iff
// t >= F and (t - F) is a multiple of P. The paper's process manager and CAMBADA's PMAN use the
// same rule; every dispatcher in reflex calls this function and nothing else decides "due".
#pragma once

#include <cstdint>

namespace reflex::dispatch {

/// [rt-safe] Is a process of period `period` (>= 1; 0 is treated as 1) and phase `phase`
/// released on tick `tick`? Pure integer arithmetic: no clock, no state.
constexpr bool is_released(std::uint64_t tick, std::uint64_t period, std::uint64_t phase) noexcept {
  if (period == 0) period = 1;
  return tick >= phase && (tick - phase) % period == 0;
}

static_assert(is_released(0, 1, 0) && is_released(7, 1, 0));
static_assert(is_released(1, 4, 1) && is_released(5, 4, 1) && !is_released(3, 4, 1));
static_assert(!is_released(0, 4, 1) && !is_released(2, 16, 4) && is_released(20, 16, 4));

}  // namespace reflex::dispatch
