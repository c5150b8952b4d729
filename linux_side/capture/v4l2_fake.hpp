// FakeV4l2: a V4l2Io that behaves like a V4L2 capture driver, for tests and for running the
// capture path without a camera. It answers QUERYCAP, S_FMT (nearest supported size, its own
// pixel formats), S_PARM, REQBUFS/QUERYBUF/mmap, QBUF/DQBUF/STREAMON/OFF and controls the way
// uvcvideo does, and plays a scripted stream: frames, skipped sequence numbers, EAGAIN wake-ups,
// timeouts and an unplug (ENODEV) — deterministically and without sleeping.
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <string>
#include <vector>

#include "linux_side/capture/v4l2_io.hpp"

// <linux/videodev2.h> stays out of this header.
struct v4l2_capability;
struct v4l2_format;
struct v4l2_streamparm;
struct v4l2_requestbuffers;
struct v4l2_buffer;

namespace reflex::capture {

class FakeV4l2 final : public V4l2Io {
 public:
  struct Size {
    std::uint32_t width, height;
  };
  struct Control {
    std::int32_t minimum = 0, maximum = 255, step = 1, value = 128;
  };
  enum class Event : std::uint8_t {
    frame,    // poll -> POLLIN, DQBUF returns the next sequence number
    eagain,   // poll -> POLLIN, DQBUF -> EAGAIN (spurious wake-up)
    timeout,  // poll -> 0 (nothing within the timeout)
    unplug,   // poll -> POLLERR, DQBUF -> ENODEV; the device node is gone until replug()
    corrupt,  // poll -> POLLIN, DQBUF returns a buffer flagged V4L2_BUF_FLAG_ERROR
  };

  explicit FakeV4l2(std::string path = "/dev/video0");

  // --- what the "driver" offers (set before opening) ---
  std::string path;
  std::string driver = "fakecam";
  std::vector<std::uint32_t> pixel_formats;   // first is the fallback (default: YUYV)
  std::vector<Size> sizes;                    // S_FMT picks the nearest (default: 320x240, 640x480)
  double max_fps = 30.0;                      // S_PARM grants min(asked, max_fps)
  bool has_rate_control = true;               // false: S_PARM -> ENOTTY
  std::uint32_t min_buffers = 2, max_buffers = 8;
  bool busy = false;                          // S_FMT / REQBUFS -> EBUSY (another process streams)
  bool present = true;                        // false: open -> ENOENT
  bool capture_capable = true;                // false: QUERYCAP without VIDEO_CAPTURE (metadata node)
  std::map<std::uint32_t, Control> controls;  // V4L2_CID_* -> range and value

  // --- the stream script ---
  void push(Event e, int count = 1);
  void skip_sequence(std::uint32_t n) { pending_skip_ += n; }  // the next frame's sequence jumps by n
  void replug() { present = true; }

  // --- what was asked of it (for assertions) ---
  std::uint32_t asked_width = 0, asked_height = 0, asked_buffers = 0;
  int opens = 0, closes = 0, stream_ons = 0, stream_offs = 0, open_fds = 0, mapped = 0;
  std::uint32_t sequence_next = 0;

  int open(const char* p, int& fd) noexcept override;
  int ioctl(int fd, unsigned long request, void* arg) noexcept override;
  int mmap(int fd, std::size_t length, std::int64_t offset, void*& addr) noexcept override;
  void munmap(void* addr, std::size_t length) noexcept override;
  int poll(int fd, int timeout_ms, short& revents) noexcept override;
  void close(int fd) noexcept override;

 private:
  // The larger requests, one each, answered as uvcvideo answers them.
  int querycap(v4l2_capability* c) noexcept;
  int s_fmt(v4l2_format* f) noexcept;
  int s_parm(v4l2_streamparm* p) noexcept;
  int reqbufs(v4l2_requestbuffers* rb) noexcept;
  int dqbuf(v4l2_buffer* b) noexcept;
  int fd_ = -1;
  int next_fd_ = 100;
  bool gone_ = false;  // unplugged while this fd was open: every call on it -> ENODEV
  bool streaming_ = false;
  std::uint32_t width_ = 0, height_ = 0, format_ = 0;
  std::uint32_t fps_num_ = 1, fps_den_ = 30;
  std::vector<std::vector<std::uint8_t>> bufs_;
  std::deque<std::uint32_t> queued_;
  std::deque<Event> script_;
  std::uint32_t pending_skip_ = 0;
};

}  // namespace reflex::capture
