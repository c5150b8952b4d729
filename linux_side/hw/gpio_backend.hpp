// GpioBackend: the thin seam between reflex's GPIO users (obstacle alarm, activity pins, frame
// trigger) and the GPIO character device. LibgpiodBackend drives it through libgpiod v1.6;
// FakeGpio (gpio_fake.hpp) records every write for tests. Line calls after a request are one
// ioctl each and never allocate, so the hard tasks may call set() and wait_edge().
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "shared/clock.hpp"
#include "shared/error.hpp"

namespace reflex::hw {

enum class Edge : std::uint8_t { rising, falling, both };

/// An opaque requested line owned by the backend (valid until release_line()).
struct GpioLine {
  void* handle = nullptr;
  unsigned offset = 0;
};

/// What wait_edge() saw.
enum class EdgeWait : std::uint8_t { event, timed_out, error };

class GpioBackend {
 public:
  virtual ~GpioBackend() = default;
  /// [init-only] Request `offset` of chip `chip` (a name "gpiochip0", a label "pinctrl-bcm2711",
  /// a path "/dev/gpiochip0" or a number "0") as an output at `initial` (logical, active-low aware).
  /// Errors name the chip/line and the fix (missing chip, offset out of range, line busy + owner).
  virtual Result<GpioLine> request_output(const std::string& chip, unsigned offset, bool active_low,
                                          bool initial, const std::string& consumer) = 0;
  /// [init-only] The same for an edge-event input.
  virtual Result<GpioLine> request_edges(const std::string& chip, unsigned offset, bool active_low, Edge edge,
                                         const std::string& consumer) = 0;
  /// [rt-safe] Drive a requested output (one ioctl). Returns 0 or an errno value.
  virtual int set(GpioLine line, bool value) noexcept = 0;
  /// [rt-safe, blocking] Wait until an edge is pending or `deadline` (absolute, Clock), then read
  /// one event; `when` is the kernel's timestamp of the edge (CLOCK_MONOTONIC on Linux >= 5.7).
  virtual EdgeWait wait_edge(GpioLine line, TimePoint deadline, TimePoint& when) noexcept = 0;
  /// [non-rt] Give the line back (outputs keep their last level, as the kernel does).
  virtual void release_line(GpioLine line) noexcept = 0;
};

/// [init-only] The libgpiod v1.6 backend (one chip handle per distinct chip spec, shared by lines).
std::shared_ptr<GpioBackend> make_libgpiod_backend();

}  // namespace reflex::hw
