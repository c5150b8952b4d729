// LibgpiodBackend: GpioBackend over libgpiod v1.6 (Debian 12's). Chips are looked up by path,
// name, number (gpiod_chip_open_lookup) or label (gpiod_chip_open_by_label); a busy line's error
// names its current consumer.
#include <gpiod.h>

#include <cerrno>
#include <cstring>
#include <map>
#include <mutex>

#include "linux_side/hw/gpio_backend.hpp"

namespace reflex::hw {
namespace {

class LibgpiodBackend final : public GpioBackend {
 public:
  ~LibgpiodBackend() override {
    for (auto& [spec, chip] : chips_) gpiod_chip_close(chip);
  }

  Result<GpioLine> request_output(const std::string& chip, unsigned offset, bool active_low, bool initial,
                                  const std::string& consumer) override {
    auto l = line(chip, offset);
    if (!l) return Unexpected<Error>{l.error()};
    const int flags = active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0;
    if (gpiod_line_request_output_flags(*l, consumer.c_str(), flags, initial ? 1 : 0) < 0)
      return Unexpected<Error>{request_error(chip, offset, *l, "output")};
    return GpioLine{*l, offset};
  }

  Result<GpioLine> request_edges(const std::string& chip, unsigned offset, bool active_low, Edge edge,
                                 const std::string& consumer) override {
    auto l = line(chip, offset);
    if (!l) return Unexpected<Error>{l.error()};
    const int flags = active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0;
    int r;
    switch (edge) {
      case Edge::rising: r = gpiod_line_request_rising_edge_events_flags(*l, consumer.c_str(), flags); break;
      case Edge::falling: r = gpiod_line_request_falling_edge_events_flags(*l, consumer.c_str(), flags); break;
      default: r = gpiod_line_request_both_edges_events_flags(*l, consumer.c_str(), flags); break;
    }
    if (r < 0) return Unexpected<Error>{request_error(chip, offset, *l, "edge-event input")};
    return GpioLine{*l, offset};
  }

  int set(GpioLine l, bool value) noexcept override {
    return gpiod_line_set_value(static_cast<gpiod_line*>(l.handle), value ? 1 : 0) < 0 ? errno : 0;
  }

  EdgeWait wait_edge(GpioLine l, TimePoint deadline, TimePoint& when) noexcept override {
    auto* line = static_cast<gpiod_line*>(l.handle);
    for (;;) {
      const auto left = deadline - monotonic_now();
      if (left < Duration::zero()) return EdgeWait::timed_out;
      const auto ns = left.count();
      const timespec ts{static_cast<time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
      const int r = gpiod_line_event_wait(line, &ts);  // ppoll
      if (r == 0) return EdgeWait::timed_out;
      if (r < 0) {
        if (errno == EINTR) continue;
        return EdgeWait::error;
      }
      gpiod_line_event ev{};
      if (gpiod_line_event_read(line, &ev) < 0) return EdgeWait::error;  // read(2) of one event
      when = Clock::from_monotonic_ns(static_cast<std::int64_t>(ev.ts.tv_sec) * 1'000'000'000 + ev.ts.tv_nsec);
      return EdgeWait::event;
    }
  }

  void release_line(GpioLine l) noexcept override {
    if (l.handle) gpiod_line_release(static_cast<gpiod_line*>(l.handle));
  }

 private:
  Result<gpiod_chip*> chip(const std::string& spec) {
    std::lock_guard lock(mu_);  // init-only: lines are requested before anything goes real-time
    if (auto it = chips_.find(spec); it != chips_.end()) return it->second;
    gpiod_chip* c = gpiod_chip_open_lookup(spec.c_str());
    if (!c) c = gpiod_chip_open_by_label(spec.c_str());
    if (!c) {
      const int e = errno;
      if (e == EACCES || e == EPERM)
        return fail(Errc::permission_denied, "gpio chip '" + spec + "': " + std::strerror(e) +
                                                 " — run as root or give the user access to /dev/gpiochip* "
                                                 "(group gpio, udev rule)");
      return fail(Errc::not_found, "gpio chip '" + spec + "' not found (by path, name, number or label) — list the "
                                   "chips with `gpiodetect` and set the chip in the config");
    }
    chips_.emplace(spec, c);
    return c;
  }

  Result<gpiod_line*> line(const std::string& spec, unsigned offset) {
    auto c = chip(spec);
    if (!c) return Unexpected<Error>{c.error()};
    const unsigned n = gpiod_chip_num_lines(*c);
    if (offset >= n)
      return fail(Errc::invalid_argument, "gpio chip '" + spec + "' (" + gpiod_chip_name(*c) + ", " +
                                              gpiod_chip_label(*c) + ") has lines 0.." + std::to_string(n - 1) +
                                              ", not " + std::to_string(offset) + " — see `gpioinfo " +
                                              gpiod_chip_name(*c) + "`");
    gpiod_line* l = gpiod_chip_get_line(*c, offset);
    if (!l) return Unexpected<Error>{errno_error(Errc::io, "gpio " + spec + ":" + std::to_string(offset), errno)};
    return l;
  }

  static Error request_error(const std::string& spec, unsigned offset, gpiod_line* l, const char* what) {
    const int e = errno;
    const std::string where = "gpio " + spec + " line " + std::to_string(offset);
    if (e == EBUSY || gpiod_line_is_used(l)) {
      const char* owner = gpiod_line_consumer(l);
      return Error{Errc::busy, where + " is busy (used by '" + std::string(owner ? owner : "the kernel") +
                                   "') — free it or pick another line in the config"};
    }
    return errno_error(Errc::io, where + ": request as " + what, e);
  }

  std::mutex mu_;
  std::map<std::string, gpiod_chip*> chips_;
};

}  // namespace

std::shared_ptr<GpioBackend> make_libgpiod_backend() { return std::make_shared<LibgpiodBackend>(); }

}  // namespace reflex::hw
