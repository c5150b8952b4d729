// GPIO for the robot: the obstacle alarm output (hard obstacle tasks -> motion controller, bypassing
// the RTDB), activity pins (high while a task runs, for a logic analyser), and a frame-trigger
// input (edges as a frame-arrival source for hardware-triggered cameras). Everything is requested
// at start-up (missing chip / busy line = an error naming it); after that every call is one ioctl
// or ppoll/read and never allocates, so hard tasks call them directly.
#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "linux_side/config/yaml_reader.hpp"
#include "linux_side/hw/gpio_backend.hpp"
#include "rt/executive/event_source.hpp"
#include "shared/clock.hpp"
#include "shared/error.hpp"


namespace reflex::hw {

struct LineSpec {
  std::string chip;      // "gpiochip0", a label, "/dev/gpiochip0" or a number
  unsigned line = 0;     // offset on that chip
  bool active_low = false;
};

struct GpioConfig {
  struct Alarm {
    LineSpec line;
    float distance_m = 0.5f;   // raise when an obstacle is nearer than this
    float release_m = 0.55f;   // lower again only beyond this (hysteresis: no chatter at the edge)
  };
  struct Trigger {
    LineSpec line;
    Edge edge = Edge::rising;
  };
  std::optional<Alarm> obstacle_alarm;
  std::map<std::string, LineSpec> activity;   // task name (Avoid_Fr, ...) -> pin
  std::map<std::string, Trigger> frame_trigger;  // camera name -> input line
  bool empty() const { return !obstacle_alarm && activity.empty() && frame_trigger.empty(); }
};

/// [init-only] The `gpio:` section of a config (node may be absent: no GPIO). Errors name
/// file:line: key, e.g. "config/robot.yaml:52: gpio.obstacle_alarm.line: missing".
Result<GpioConfig> parse_gpio_config(const config::Node& gpio);
/// [init-only] The `gpio:` section of a YAML file (none: an empty config).
Result<GpioConfig> load_gpio_config(const std::string& file);

enum class GpioError : std::uint8_t { ok, io };

/// Output driven by the hard obstacle tasks. Several tasks (Avoid_Fr, Avoid_Om) may report; the
/// line is high while any reporter sees an obstacle nearer than distance_m.
class ObstacleAlarm {
 public:
  static constexpr unsigned kMaxReporters = 8;
  /// [init-only] Request the line (low) and size everything.
  static Result<std::unique_ptr<ObstacleAlarm>> create(std::shared_ptr<GpioBackend> gpio, const GpioConfig::Alarm& cfg,
                                                       unsigned reporters = 2);
  ~ObstacleAlarm();
  /// [rt-safe] Reporter `who` (0..reporters-1, e.g. 0 = front, 1 = omni) saw its nearest obstacle
  /// at `nearest_m` (infinity or <= 0: none) in this activation. Drives the line in this call when
  /// the combined state changes (one ioctl); returns whether the alarm is raised now.
  Expected<bool, GpioError> report(unsigned who, float nearest_m) noexcept;
  bool raised() const noexcept { return raised_.load(std::memory_order_relaxed); }
  std::uint64_t raises() const noexcept { return raises_.load(std::memory_order_relaxed); }

 private:
  ObstacleAlarm() = default;
  std::shared_ptr<GpioBackend> gpio_;
  GpioLine line_{};
  GpioConfig::Alarm cfg_;
  unsigned reporters_ = 0;
  std::atomic<std::uint32_t> near_mask_{0};  // bit per reporter: currently near
  std::atomic<std::uint32_t> errors_{0};
  std::atomic<bool> raised_{false};
  std::atomic<std::uint64_t> raises_{0};
};

/// An output held high from a task's start to its end, for measuring jitter and latency with a
/// logic analyser or oscilloscope independently of reflex's own clocks.
class ActivityPin {
 public:
  static Result<std::unique_ptr<ActivityPin>> create(std::shared_ptr<GpioBackend> gpio, const LineSpec& line,
                                                     const std::string& task);
  ~ActivityPin();
  /// [rt-safe] Raise at the start of the body.
  GpioError begin() noexcept { return gpio_->set(line_, true) == 0 ? GpioError::ok : GpioError::io; }
  /// [rt-safe] Lower at the end of the body.
  GpioError end() noexcept { return gpio_->set(line_, false) == 0 ? GpioError::ok : GpioError::io; }

  /// RAII: begin() now, end() at scope exit.
  class Scope {
   public:
    explicit Scope(ActivityPin* p) noexcept : p_(p) {
      if (p_) (void)p_->begin();
    }
    ~Scope() {
      if (p_) (void)p_->end();
    }
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;

   private:
    ActivityPin* p_;
  };

 private:
  ActivityPin() = default;
  std::shared_ptr<GpioBackend> gpio_;
  GpioLine line_{};
};

/// A frame-trigger input as an executive EventSource: the counter moves on every edge, and the
/// last edge's kernel timestamp is the frame's arrival time. One waiter (the camera's hard task).
class FrameTrigger final : public exec::EventSource {
 public:
  static Result<std::unique_ptr<FrameTrigger>> create(std::shared_ptr<GpioBackend> gpio,
                                                      const GpioConfig::Trigger& cfg, const std::string& camera);
  ~FrameTrigger() override;
  /// [rt-safe, blocking] Returns at the next edge after `last` was seen, or at `deadline`.
  exec::EventWait wait(std::uint64_t last, TimePoint deadline) noexcept override;
  std::uint64_t current() const noexcept override { return count_.load(std::memory_order_acquire); }
  /// [rt-safe] Kernel timestamp of the latest edge.
  TimePoint last_edge() const noexcept { return TimePoint(Duration(last_edge_ns_.load(std::memory_order_relaxed))); }
  std::uint64_t errors() const noexcept { return errors_.load(std::memory_order_relaxed); }

 private:
  FrameTrigger() = default;
  std::shared_ptr<GpioBackend> gpio_;
  GpioLine line_{};
  std::atomic<std::uint64_t> count_{0};
  std::atomic<std::int64_t> last_edge_ns_{0};
  std::atomic<std::uint64_t> errors_{0};
};

/// Everything of a GpioConfig, requested together at start-up (all or nothing).
struct GpioSet {
  std::unique_ptr<ObstacleAlarm> alarm;
  std::map<std::string, std::unique_ptr<ActivityPin>> activity;     // by task name
  std::map<std::string, std::unique_ptr<FrameTrigger>> triggers;    // by camera name
  /// [init-only] nullptr if the task has no pin (ActivityPin::Scope accepts nullptr).
  ActivityPin* pin(const std::string& task) const {
    auto it = activity.find(task);
    return it == activity.end() ? nullptr : it->second.get();
  }
  /// [init-only] Request every line of cfg ("reflex" + role as consumer names).
  static Result<GpioSet> open(const GpioConfig& cfg, std::shared_ptr<GpioBackend> gpio = make_libgpiod_backend());
};

}  // namespace reflex::hw
