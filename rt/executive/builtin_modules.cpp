// Built-in modules of the stock reflex-executive: "noop" (does nothing: measures the executive
// itself) and "spin" (busy for params.spin_us microseconds: a stand-in CPU load).
#include "rt/executive/module.hpp"

#include <cerrno>
#include <string>

namespace {

int spin_init(reflex::exec::TaskContext& ctx) {
  // The parameter is parsed here, at init; the body only reads the preallocated state.
  static_assert(sizeof(std::uint64_t) <= sizeof(void*));
  const long us = std::stol(ctx.param("spin_us", "100"));
  if (us < 0) return EINVAL;
  ctx.state = reinterpret_cast<void*>(static_cast<std::uintptr_t>(us));
  return 0;
}

void spin_body(reflex::exec::TaskContext& ctx, const reflex::exec::Activation& a) {
  const auto us = static_cast<std::int64_t>(reinterpret_cast<std::uintptr_t>(ctx.state));
  const auto until = a.start + std::chrono::microseconds(us);
  while (reflex::Clock::now() < until) {
  }
  ctx.record->frame_seq = a.index;
}

void noop_body(reflex::exec::TaskContext& ctx, const reflex::exec::Activation& a) { ctx.record->frame_seq = a.event_seq; }

}  // namespace

REFLEX_RT_MODULE(noop, nullptr, nullptr, noop_body);
REFLEX_RT_MODULE(spin, spin_init, nullptr, spin_body);
