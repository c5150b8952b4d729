// FakeGpio: libgpiod's lookup and request rules over in-memory chips.
#include "linux_side/hw/gpio_fake.hpp"

#include <cerrno>

namespace reflex::hw {

FakeGpio::FakeGpio(std::vector<Chip> chips) : chips_(std::move(chips)) {}

Result<unsigned> FakeGpio::find_chip(const std::string& spec) const {
  for (unsigned i = 0; i < chips_.size(); ++i) {
    const auto& c = chips_[i];
    if (spec == c.name || spec == "/dev/" + c.name || spec == c.label || spec == std::to_string(i)) return i;
  }
  return fail(Errc::not_found, "gpio chip '" + spec + "' not found (by path, name, number or label) — list the "
                               "chips with `gpiodetect` and set the chip in the config");
}

Result<GpioLine> FakeGpio::request(const std::string& chip, unsigned offset, bool active_low, bool output,
                                   bool initial, const std::string& consumer) {
  auto c = find_chip(chip);
  if (!c) return Unexpected<Error>{c.error()};
  if (offset >= chips_[*c].lines)
    return fail(Errc::invalid_argument, "gpio chip '" + chip + "' has lines 0.." + std::to_string(chips_[*c].lines - 1) +
                                            ", not " + std::to_string(offset));
  std::lock_guard lock(mu_);
  auto& l = lines_[{*c, offset}];
  if (!l.consumer.empty())
    return fail(Errc::busy, "gpio " + chip + " line " + std::to_string(offset) + " is busy (used by '" + l.consumer +
                                "') — free it or pick another line in the config");
  l.consumer = consumer;
  l.output = output;
  l.active_low = active_low;
  if (output) l.level = initial != active_low;
  // The handle encodes chip and line; nothing is looked up on the hot path.
  return GpioLine{reinterpret_cast<void*>(static_cast<std::uintptr_t>((*c << 16) | offset) + 1), offset};
}

Result<GpioLine> FakeGpio::request_output(const std::string& chip, unsigned offset, bool active_low, bool initial,
                                          const std::string& consumer) {
  return request(chip, offset, active_low, true, initial, consumer);
}

Result<GpioLine> FakeGpio::request_edges(const std::string& chip, unsigned offset, bool active_low, Edge,
                                         const std::string& consumer) {
  return request(chip, offset, active_low, false, false, consumer);
}

int FakeGpio::set(GpioLine line, bool value) noexcept {
  if (fail_sets > 0) {
    --fail_sets;
    return EIO;
  }
  const auto h = reinterpret_cast<std::uintptr_t>(line.handle) - 1;
  const auto chip = static_cast<unsigned>(h >> 16), off = static_cast<unsigned>(h & 0xffff);
  // Several hard tasks may write at once: each claims its slot (read the log after they stop).
  const std::size_t i = n_claimed_.fetch_add(1, std::memory_order_acq_rel);
  if (i < kMaxWrites) {
    writes_[i] = {chip, off, value, i};
    n_writes_.fetch_add(1, std::memory_order_release);
  }
  return 0;
}

bool FakeGpio::level(unsigned chip, unsigned line) const {
  std::lock_guard lock(mu_);
  auto it = lines_.find({chip, line});
  if (it == lines_.end()) return false;
  bool v = it->second.level;
  for (std::size_t i = 0; i < n_writes_.load(std::memory_order_acquire); ++i)
    if (writes_[i].chip == chip && writes_[i].line == line) v = writes_[i].value != it->second.active_low;
  return v;
}

void FakeGpio::inject_edge(unsigned chip, unsigned line, TimePoint when) {
  {
    std::lock_guard lock(mu_);
    lines_[{chip, line}].edges.push_back(when);
  }
  cv_.notify_all();
}

EdgeWait FakeGpio::wait_edge(GpioLine line, TimePoint deadline, TimePoint& when) noexcept {
  const auto h = reinterpret_cast<std::uintptr_t>(line.handle) - 1;
  const Key k{static_cast<unsigned>(h >> 16), static_cast<unsigned>(h & 0xffff)};
  std::unique_lock lock(mu_);
  auto& l = lines_[k];
  const auto sys_deadline = std::chrono::steady_clock::now() + (deadline - monotonic_now());
  if (!cv_.wait_until(lock, sys_deadline, [&] { return !l.edges.empty(); })) return EdgeWait::timed_out;
  when = l.edges.front();
  l.edges.pop_front();
  return EdgeWait::event;
}

void FakeGpio::release_line(GpioLine line) noexcept {
  const auto h = reinterpret_cast<std::uintptr_t>(line.handle) - 1;
  std::lock_guard lock(mu_);
  auto it = lines_.find({static_cast<unsigned>(h >> 16), static_cast<unsigned>(h & 0xffff)});
  if (it != lines_.end()) it->second.consumer.clear();
}

}  // namespace reflex::hw
