// V4l2Source: negotiation, mmap streaming, sequence/timestamp bookkeeping, controls, and the
// ENODEV -> lost -> reopen-with-back-off cycle. Every kernel call goes through V4l2Io.
#include "linux_side/capture/v4l2_source.hpp"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace reflex::capture {
namespace {

class SystemIo final : public V4l2Io {
 public:
  int open(const char* path, int& fd) noexcept override {
    fd = ::open(path, O_RDWR | O_NONBLOCK | O_CLOEXEC);
    return fd < 0 ? errno : 0;
  }
  int ioctl(int fd, unsigned long request, void* arg) noexcept override {
    return ::ioctl(fd, request, arg) < 0 ? errno : 0;
  }
  int mmap(int fd, std::size_t length, std::int64_t offset, void*& addr) noexcept override {
    addr = ::mmap(nullptr, length, PROT_READ | PROT_WRITE, MAP_SHARED, fd, static_cast<off_t>(offset));
    if (addr == MAP_FAILED) {
      addr = nullptr;
      return errno;
    }
    return 0;
  }
  void munmap(void* addr, std::size_t length) noexcept override { ::munmap(addr, length); }
  int poll(int fd, int timeout_ms, short& revents) noexcept override {
    pollfd p{fd, POLLIN, 0};
    const int r = ::poll(&p, 1, timeout_ms);
    if (r < 0) return errno;
    revents = r == 0 ? short{0} : p.revents;
    return 0;
  }
  void close(int fd) noexcept override { ::close(fd); }
};

constexpr V4l2ControlName kControls[] = {
    {"brightness", V4L2_CID_BRIGHTNESS},
    {"contrast", V4L2_CID_CONTRAST},
    {"saturation", V4L2_CID_SATURATION},
    {"hue", V4L2_CID_HUE},
    {"gain", V4L2_CID_GAIN},
    {"sharpness", V4L2_CID_SHARPNESS},
    {"gamma", V4L2_CID_GAMMA},
    {"auto_white_balance", V4L2_CID_AUTO_WHITE_BALANCE},
    {"white_balance", V4L2_CID_WHITE_BALANCE_TEMPERATURE},
    {"auto_exposure", V4L2_CID_EXPOSURE_AUTO},         // 1 = manual, 3 = aperture priority (UVC)
    {"exposure", V4L2_CID_EXPOSURE_ABSOLUTE},          // 100 us units (UVC)
    {"power_line_frequency", V4L2_CID_POWER_LINE_FREQUENCY},
};

std::string fourcc_str(std::uint32_t f) {
  std::string s(4, ' ');
  for (int i = 0; i < 4; ++i) s[static_cast<std::size_t>(i)] = static_cast<char>((f >> (8 * i)) & 0xff);
  return s;
}

std::string cstr(const std::uint8_t* p, std::size_t n) {
  return std::string(reinterpret_cast<const char*>(p), strnlen(reinterpret_cast<const char*>(p), n));
}

}  // namespace

std::shared_ptr<V4l2Io> system_v4l2_io() {
  static const auto io = std::make_shared<SystemIo>();
  return io;
}

std::span<const V4l2ControlName> known_v4l2_controls() noexcept { return kControls; }

const char* to_string(CameraState s) noexcept {
  switch (s) {
    case CameraState::closed: return "closed";
    case CameraState::streaming: return "streaming";
    case CameraState::lost: return "lost";
  }
  return "?";
}

int V4l2Source::xioctl(unsigned long req, void* arg) noexcept {
  int r;
  do {
    r = io_->ioctl(fd_, req, arg);
  } while (r == EINTR);
  return r;
}

Result<std::unique_ptr<V4l2Source>> V4l2Source::open(V4l2Config cfg, std::shared_ptr<V4l2Io> io) {
  if (cfg.device.empty()) return fail(Errc::invalid_argument, "v4l2: no device path configured (cameras.<name>.path)");
  if (cfg.buffers < 2 || cfg.buffers > 32)
    return fail(Errc::invalid_argument, "v4l2 " + cfg.device + ": buffers " + std::to_string(cfg.buffers) +
                                            " out of range 2..32");
  if (cfg.format.format != vision::PixelFormat::yuyv)
    return fail(Errc::unsupported, "v4l2 " + cfg.device + ": only YUYV capture is supported");
  std::unique_ptr<V4l2Source> s(new V4l2Source(std::move(cfg), std::move(io)));
  s->backoff_ = s->cfg_.reconnect_backoff;
  if (auto r = s->open_device(); !r) return Unexpected<Error>{r.error()};
  if (auto r = s->negotiate(); !r) return Unexpected<Error>{r.error()};
  if (auto r = s->map_buffers(); !r) return Unexpected<Error>{r.error()};
  s->apply_controls();
  return s;
}

V4l2Source::~V4l2Source() {
  stop();
  release();
}

Result<void> V4l2Source::open_device() {
  const auto& dev = cfg_.device;
  if (int e = io_->open(dev.c_str(), fd_); e != 0) {
    fd_ = -1;
    switch (e) {
      case ENOENT:
      case ENODEV:
      case ENXIO:
        return fail(Errc::not_found, dev + ": no such camera (" + std::strerror(e) +
                                         ") — check the cable and `v4l2-ctl --list-devices`; prefer a "
                                         "/dev/v4l/by-id/ path, it survives re-enumeration");
      case EACCES:
      case EPERM:
        return fail(Errc::permission_denied, dev + ": " + std::strerror(e) +
                                                 " — run as root or add the user to group 'video'");
      case EBUSY:
        return fail(Errc::busy, dev + ": device busy — another process streams from it (`fuser " + dev + "`)");
      default: return Unexpected<Error>{errno_error(Errc::io, dev + ": open", e)};
    }
  }
  v4l2_capability cap{};
  if (int e = xioctl(VIDIOC_QUERYCAP, &cap); e != 0) {
    release();
    return Unexpected<Error>{errno_error(Errc::unsupported, dev + ": VIDIOC_QUERYCAP (not a V4L2 device?)", e)};
  }
  driver_ = cstr(cap.driver, sizeof cap.driver);
  card_ = cstr(cap.card, sizeof cap.card);
  const std::uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
  if (!(caps & V4L2_CAP_VIDEO_CAPTURE)) {
    release();
    return fail(Errc::unsupported, dev + " (" + driver_ + "): not a video capture node — UVC cameras expose "
                                         "a second /dev/video node for metadata; use the other one");
  }
  if (!(caps & V4L2_CAP_STREAMING)) {
    release();
    return fail(Errc::unsupported, dev + " (" + driver_ + "): no streaming I/O (mmap) support");
  }
  return {};
}

Result<void> V4l2Source::negotiate() {
  const auto& dev = cfg_.device;
  v4l2_format f{};
  f.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  f.fmt.pix.width = static_cast<std::uint32_t>(cfg_.format.width);
  f.fmt.pix.height = static_cast<std::uint32_t>(cfg_.format.height);
  f.fmt.pix.pixelformat = V4L2_PIX_FMT_YUYV;
  f.fmt.pix.field = V4L2_FIELD_NONE;
  if (int e = xioctl(VIDIOC_S_FMT, &f); e != 0) {
    if (e == EBUSY) return fail(Errc::busy, dev + ": VIDIOC_S_FMT: device busy — another process streams from it");
    return Unexpected<Error>{errno_error(Errc::unsupported, dev + ": VIDIOC_S_FMT YUYV", e)};
  }
  if (f.fmt.pix.pixelformat != V4L2_PIX_FMT_YUYV)
    return fail(Errc::unsupported, dev + " (" + driver_ + "): no YUYV; the driver offers " +
                                       fourcc_str(f.fmt.pix.pixelformat) +
                                       " — list formats with `v4l2-ctl -d " + dev + " --list-formats-ext`");
  granted_.format = vision::PixelFormat::yuyv;
  granted_.width = static_cast<int>(f.fmt.pix.width);
  granted_.height = static_cast<int>(f.fmt.pix.height);
  stride_ = f.fmt.pix.bytesperline;
  if (stride_ != 0 && stride_ != f.fmt.pix.width * 2)
    return fail(Errc::unsupported, dev + ": padded rows (bytesperline " + std::to_string(stride_) + " for width " +
                                       std::to_string(f.fmt.pix.width) + ") are not supported");

  v4l2_streamparm p{};
  p.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  granted_.fps = cfg_.format.fps;
  // Ask for 1/fps as a fraction with millisecond-resolution denominator (20 fps -> 1000/20000).
  p.parm.capture.timeperframe.numerator = 1000;
  p.parm.capture.timeperframe.denominator = static_cast<std::uint32_t>(cfg_.format.fps * 1000.0 + 0.5);
  if (int e = xioctl(VIDIOC_S_PARM, &p); e == 0) {
    const auto& tpf = p.parm.capture.timeperframe;
    if (tpf.numerator != 0 && tpf.denominator != 0)
      granted_.fps = static_cast<double>(tpf.denominator) / static_cast<double>(tpf.numerator);
  } else if (e != ENOTTY && e != EINVAL) {
    return Unexpected<Error>{errno_error(Errc::io, dev + ": VIDIOC_S_PARM", e)};
  }  // else: the driver has no rate control; it runs at its own rate (reported as asked)
  if (granted_.width != cfg_.format.width || granted_.height != cfg_.format.height ||
      std::abs(granted_.fps - cfg_.format.fps) > 0.01) {
    std::fprintf(stderr, "v4l2 %s: asked %dx%d@%.2f, driver granted %dx%d@%.2f\n", dev.c_str(), cfg_.format.width,
                 cfg_.format.height, cfg_.format.fps, granted_.width, granted_.height, granted_.fps);
  }
  return {};
}

Result<void> V4l2Source::map_buffers() {
  const auto& dev = cfg_.device;
  v4l2_requestbuffers rb{};
  rb.count = cfg_.buffers;
  rb.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  rb.memory = V4L2_MEMORY_MMAP;
  if (int e = xioctl(VIDIOC_REQBUFS, &rb); e != 0) {
    if (e == EBUSY) return fail(Errc::busy, dev + ": VIDIOC_REQBUFS: device busy — another process holds its buffers");
    return Unexpected<Error>{errno_error(Errc::unsupported, dev + ": VIDIOC_REQBUFS (mmap)", e)};
  }
  if (rb.count < 2) return fail(Errc::no_space, dev + ": driver granted " + std::to_string(rb.count) + " buffers (need 2+)");
  buffers_.assign(rb.count, Buffer{});
  for (std::uint32_t i = 0; i < rb.count; ++i) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = i;
    if (int e = xioctl(VIDIOC_QUERYBUF, &b); e != 0)
      return Unexpected<Error>{errno_error(Errc::io, dev + ": VIDIOC_QUERYBUF " + std::to_string(i), e)};
    void* addr = nullptr;
    if (int e = io_->mmap(fd_, b.length, b.m.offset, addr); e != 0)
      return Unexpected<Error>{errno_error(Errc::no_space, dev + ": mmap buffer " + std::to_string(i), e)};
    buffers_[i] = {addr, b.length};
  }
  return {};
}

void V4l2Source::apply_controls() {
  controls_.clear();
  for (const auto& c : cfg_.controls) {
    V4l2ControlReport r;
    r.name = c.name;
    r.requested = c.value;
    for (const auto& k : kControls)
      if (c.name == k.name) r.id = k.id;
    if (r.id == 0) {
      std::string names;
      for (const auto& k : kControls) names += std::string(names.empty() ? "" : ", ") + k.name;
      r.problem = "unknown control '" + c.name + "' (known: " + names + ")";
      controls_.push_back(std::move(r));
      continue;
    }
    v4l2_queryctrl q{};
    q.id = r.id;
    if (int e = xioctl(VIDIOC_QUERYCTRL, &q); e != 0 || (q.flags & V4L2_CTRL_FLAG_DISABLED)) {
      r.problem = "'" + c.name + "' is not offered by " + cfg_.device + " (" + driver_ + ")";
      controls_.push_back(std::move(r));
      continue;
    }
    if (c.value < q.minimum || c.value > q.maximum) {  // not set: the camera keeps its value
      r.problem = "'" + c.name + "' = " + std::to_string(c.value) + " outside the driver's range " +
                  std::to_string(q.minimum) + ".." + std::to_string(q.maximum) + " (not set)";
      controls_.push_back(std::move(r));
      continue;
    }
    v4l2_control ctl{r.id, c.value};
    if (int e = xioctl(VIDIOC_S_CTRL, &ctl); e != 0) {
      r.problem = "'" + c.name + "': VIDIOC_S_CTRL: " + std::strerror(e) +
                  (e == EACCES || e == EBUSY ? " (inactive: switch its auto mode off first)" : "");
      controls_.push_back(std::move(r));
      continue;
    }
    r.applied = true;
    v4l2_control back{r.id, 0};
    if (int e = xioctl(VIDIOC_G_CTRL, &back); e == 0) {
      r.readback = back.value;
      if (back.value != c.value && r.problem.empty())
        r.problem = "'" + c.name + "': asked " + std::to_string(c.value) + ", driver reads back " +
                    std::to_string(back.value);
    } else {
      r.problem = "'" + c.name + "': VIDIOC_G_CTRL: " + std::strerror(e);
    }
    controls_.push_back(std::move(r));
  }
}

Result<void> V4l2Source::stream_on() {
  for (std::uint32_t i = 0; i < buffers_.size(); ++i) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = i;
    if (int e = xioctl(VIDIOC_QBUF, &b); e != 0)
      return Unexpected<Error>{errno_error(Errc::io, cfg_.device + ": VIDIOC_QBUF " + std::to_string(i), e)};
  }
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (int e = xioctl(VIDIOC_STREAMON, &type); e != 0)
    return Unexpected<Error>{errno_error(e == ENOSPC ? Errc::no_space : Errc::io,
                                         cfg_.device + ": VIDIOC_STREAMON" +
                                             (e == ENOSPC ? " (USB bandwidth: lower the size/rate or use another "
                                                            "USB controller)"
                                                          : ""),
                                         e)};
  have_sequence_ = false;
  state_.store(CameraState::streaming, std::memory_order_relaxed);
  return {};
}

Result<void> V4l2Source::start() {
  want_streaming_ = true;
  if (state() == CameraState::streaming) return {};
  if (state() == CameraState::lost) return {};  // next() reopens it
  return stream_on();
}

void V4l2Source::stop() {
  want_streaming_ = false;
  if (state() != CameraState::streaming) return;
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  (void)xioctl(VIDIOC_STREAMOFF, &type);  // also dequeues every buffer
  state_.store(CameraState::closed, std::memory_order_relaxed);
}

void V4l2Source::release() noexcept {
  for (auto& b : buffers_)
    if (b.addr) io_->munmap(b.addr, b.length);
  buffers_.clear();
  if (fd_ >= 0) io_->close(fd_);
  fd_ = -1;
}

Result<FrameMeta> V4l2Source::lose(int err, const char* what) {
  ++counters_.disconnects;
  release();
  state_.store(CameraState::lost, std::memory_order_relaxed);
  backoff_ = cfg_.reconnect_backoff;
  next_retry_ = monotonic_now() + backoff_;
  last_error_ = cfg_.device + ": " + what + ": " + std::strerror(err) +
                (err == ENODEV ? " — camera unplugged; reopening with back-off" : " — reopening with back-off");
  return fail(Errc::io, last_error_);
}

Result<FrameMeta> V4l2Source::try_reconnect() {
  const auto now = monotonic_now();
  if (now < next_retry_)
    return fail(Errc::io, cfg_.device + ": camera lost, next reopen in " +
                              std::to_string(static_cast<long>(to_ms(next_retry_ - now))) + " ms");
  auto r = open_device();
  if (r) r = negotiate();
  if (r) r = map_buffers();
  if (r) apply_controls();
  if (r && want_streaming_) r = stream_on();
  if (!r) {
    release();
    backoff_ = std::min(backoff_ * 2, cfg_.reconnect_backoff_max);
    next_retry_ = now + backoff_;
    last_error_ = r.error().message;
    return fail(Errc::io, cfg_.device + ": reopen failed (" + r.error().message + "); retry in " +
                              std::to_string(static_cast<long>(to_ms(backoff_))) + " ms");
  }
  if (!want_streaming_) state_.store(CameraState::closed, std::memory_order_relaxed);
  ++counters_.reconnects;
  backoff_ = cfg_.reconnect_backoff;
  return fail(Errc::timed_out, cfg_.device + ": reopened after loss; streaming again");
}

Result<FrameMeta> V4l2Source::next(std::span<std::uint8_t> dst, Duration timeout) {
  if (state() == CameraState::lost) return try_reconnect();
  if (state() != CameraState::streaming) return fail(Errc::invalid_argument, cfg_.device + ": next() before start()");
  const auto deadline = monotonic_now() + timeout;
  for (;;) {
    const auto left = deadline - monotonic_now();
    const int ms = left <= Duration::zero() ? 0 : static_cast<int>((left + std::chrono::microseconds(999)) / std::chrono::milliseconds(1));
    short revents = 0;
    int e;
    do {
      e = io_->poll(fd_, ms, revents);
    } while (e == EINTR);
    if (e != 0) return lose(e, "poll");
    if (revents == 0) {
      ++counters_.timeouts;
      return fail(Errc::timed_out, cfg_.device + ": no frame within " + std::to_string(static_cast<long>(to_ms(timeout))) + " ms");
    }
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    e = xioctl(VIDIOC_DQBUF, &b);
    if (e == EAGAIN) {  // woken without a filled buffer: wait again for what is left of the timeout
      ++counters_.eagain;
      if (monotonic_now() >= deadline) {
        ++counters_.timeouts;
        return fail(Errc::timed_out, cfg_.device + ": no frame within the timeout (EAGAIN)");
      }
      continue;
    }
    if (e != 0) return lose(e, "VIDIOC_DQBUF");
    if (b.index >= buffers_.size()) return lose(EIO, "VIDIOC_DQBUF returned a bad buffer index");

    FrameMeta m;
    m.sequence = b.sequence;
    if (have_sequence_ && b.sequence != last_sequence_ + 1) {
      const std::uint32_t gap = b.sequence - last_sequence_ - 1;  // modular: wraps correctly
      m.dropped_before = gap;
      counters_.dropped += gap;
    }
    have_sequence_ = true;
    last_sequence_ = b.sequence;
    if ((b.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC &&
        (b.timestamp.tv_sec != 0 || b.timestamp.tv_usec != 0)) {
      m.capture_time = Clock::from_monotonic_ns(static_cast<std::int64_t>(b.timestamp.tv_sec) * 1'000'000'000 +
                                                static_cast<std::int64_t>(b.timestamp.tv_usec) * 1000);
    } else {
      m.capture_time = monotonic_now();
    }
    const auto& buf = buffers_[b.index];
    const std::size_t n = std::min({static_cast<std::size_t>(b.bytesused), buf.length, dst.size()});
    if (n) std::memcpy(dst.data(), buf.addr, n);
    m.bytes_used = static_cast<std::uint32_t>(n);
    const bool corrupt = (b.flags & V4L2_BUF_FLAG_ERROR) != 0;
    if (int qe = xioctl(VIDIOC_QBUF, &b); qe != 0) return lose(qe, "VIDIOC_QBUF");
    if (corrupt) {
      ++counters_.dropped;
      m.dropped_before = 0;
      continue;  // the driver flagged this frame as damaged: count it lost, wait for the next
    }
    ++counters_.frames;
    return m;
  }
}

std::string V4l2Source::describe() const {
  char b[64];
  std::snprintf(b, sizeof b, " %dx%d@%g, %zu buffers", granted_.width, granted_.height, granted_.fps, buffers_.size());
  return cfg_.device + " (" + driver_ + (card_.empty() ? "" : ": " + card_) + ")" + b;
}

}  // namespace reflex::capture
