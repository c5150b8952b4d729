// V4l2Source: a V4L2 camera as a FrameSource — YUYV negotiated at the configured size and rate
// (what the driver granted is reported, never assumed), memory-mapped streaming with N buffers,
// driver timestamps and sequence numbers (gaps counted as drops), camera controls set and read
// back. Unplugging (ENODEV) is survived: the source reports it, shows state `lost` and reopens
// with back-off from next(), so the rest of the system keeps running. All kernel calls go through
// V4l2Io (linux_side/capture/v4l2_io.hpp) so tests drive it with a fake driver.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "linux_side/capture/frame_source.hpp"
#include "linux_side/capture/v4l2_io.hpp"
#include "shared/clock.hpp"
#include "shared/error.hpp"

namespace reflex::capture {

/// A camera control from the config: name (see known_v4l2_controls()) and the value to set.
struct V4l2ControlSetting {
  std::string name;   // "exposure", "gain", "white_balance", "brightness", ...
  std::int32_t value = 0;
};

/// What became of one configured control after start().
struct V4l2ControlReport {
  std::string name;
  std::uint32_t id = 0;          // V4L2_CID_*, 0 if the name is unknown to reflex
  bool applied = false;          // set without error
  std::int32_t requested = 0;
  std::int32_t readback = 0;     // VIDIOC_G_CTRL after the set (driver may clamp/round)
  std::string problem;           // empty if applied and read back equal; else what to fix
};

struct V4l2Config {
  std::string device;                 // /dev/videoN or /dev/v4l/by-id/...
  FrameFormat format;                 // asked for (YUYV; width, height, fps)
  unsigned buffers = 4;               // mmap buffers requested (driver may grant more/fewer)
  std::vector<V4l2ControlSetting> controls;
  Duration reconnect_backoff = std::chrono::milliseconds(200);     // first retry after ENODEV
  Duration reconnect_backoff_max = std::chrono::seconds(5);        // doubling, capped here
};

enum class CameraState : std::uint8_t {
  closed = 0,     // opened and negotiated, not streaming
  streaming = 1,  // frames flowing
  lost = 2,       // unplugged or failed mid-stream: reopening with back-off
};
const char* to_string(CameraState s) noexcept;

/// Counters for the health item and logs (owned by the thread that calls next()).
struct V4l2Counters {
  std::uint64_t frames = 0;        // frames delivered
  std::uint64_t dropped = 0;       // frames lost by the driver (sequence gaps)
  std::uint64_t eagain = 0;        // DQBUF said EAGAIN after poll (spurious wake-ups)
  std::uint64_t timeouts = 0;      // next() returned timed_out
  std::uint64_t disconnects = 0;   // ENODEV (or another fatal streaming error) seen
  std::uint64_t reconnects = 0;    // successful reopen + restart after a loss
};

class V4l2Source final : public FrameSource {
 public:
  /// [init-only] Open cfg.device, check it is a streaming capture device, negotiate the format
  /// and rate, map cfg.buffers buffers and apply the controls. Errors name the device and the fix
  /// (missing, busy, not a camera, no YUYV at that size).
  static Result<std::unique_ptr<V4l2Source>> open(V4l2Config cfg,
                                                  std::shared_ptr<V4l2Io> io = system_v4l2_io());
  ~V4l2Source() override;
  V4l2Source(const V4l2Source&) = delete;
  V4l2Source& operator=(const V4l2Source&) = delete;

  FrameFormat format() const override { return granted_; }
  Result<void> start() override;
  /// [non-rt] Next frame into dst. Errc::timed_out when none came within `timeout` (or after an
  /// EAGAIN); Errc::io with the reason while the camera is lost (it is then reopened with
  /// back-off on later calls; the frame after a reconnect has dropped_before = 0).
  Result<FrameMeta> next(std::span<std::uint8_t> dst, Duration timeout) override;
  void stop() override;
  bool self_paced() const override { return true; }
  std::string describe() const override;

  /// What the driver granted (may differ from what was asked: the log says both).
  const FrameFormat& requested() const noexcept { return cfg_.format; }
  unsigned buffer_count() const noexcept { return static_cast<unsigned>(buffers_.size()); }
  std::string driver() const { return driver_; }
  std::string card() const { return card_; }
  const std::vector<V4l2ControlReport>& controls() const noexcept { return controls_; }
  /// [rt-safe] Current state, for the health item.
  CameraState state() const noexcept { return state_.load(std::memory_order_relaxed); }
  V4l2Counters counters() const noexcept { return counters_; }
  /// Last problem reported (device lost, reconnect failures), empty if none.
  std::string last_error() const { return last_error_; }

 private:
  struct Buffer {
    void* addr = nullptr;
    std::size_t length = 0;
  };
  V4l2Source(V4l2Config cfg, std::shared_ptr<V4l2Io> io) : cfg_(std::move(cfg)), io_(std::move(io)) {}
  int xioctl(unsigned long req, void* arg) noexcept;
  Result<void> open_device();
  Result<void> negotiate();
  Result<void> map_buffers();
  void apply_controls();
  Result<void> stream_on();
  void release() noexcept;  // unmap, close (no ioctls that could fail on a gone device matter)
  Result<FrameMeta> lose(int err, const char* what);
  Result<FrameMeta> try_reconnect();

  V4l2Config cfg_;
  std::shared_ptr<V4l2Io> io_;
  int fd_ = -1;
  FrameFormat granted_;
  std::uint32_t stride_ = 0;
  std::string driver_, card_;
  std::vector<Buffer> buffers_;
  std::vector<V4l2ControlReport> controls_;
  std::atomic<CameraState> state_{CameraState::closed};
  bool want_streaming_ = false;
  bool have_sequence_ = false;
  std::uint32_t last_sequence_ = 0;
  V4l2Counters counters_{};
  std::string last_error_;
  TimePoint next_retry_{};
  Duration backoff_{};
};

/// Control names reflex knows, with their V4L2 ids ("exposure" = V4L2_CID_EXPOSURE_ABSOLUTE, ...).
struct V4l2ControlName {
  const char* name;
  std::uint32_t id;
};
std::span<const V4l2ControlName> known_v4l2_controls() noexcept;

}  // namespace reflex::capture
