// FakeV4l2: the ioctl semantics of a UVC-like capture driver over in-process buffers.
#include "linux_side/capture/v4l2_fake.hpp"

#include <linux/videodev2.h>
#include <poll.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>

namespace reflex::capture {

FakeV4l2::FakeV4l2(std::string p) : path(std::move(p)) {
  pixel_formats = {V4L2_PIX_FMT_YUYV};
  sizes = {{320, 240}, {640, 480}};
  controls[V4L2_CID_BRIGHTNESS] = {0, 255, 1, 128};
  controls[V4L2_CID_GAIN] = {0, 100, 1, 0};
  controls[V4L2_CID_EXPOSURE_ABSOLUTE] = {3, 2047, 1, 250};
  controls[V4L2_CID_WHITE_BALANCE_TEMPERATURE] = {2800, 6500, 10, 4600};  // rounds to its step
}

void FakeV4l2::push(Event e, int count) {
  for (int i = 0; i < count; ++i) script_.push_back(e);
}

int FakeV4l2::open(const char* p, int& fd) noexcept {
  if (!present || path != p) return ENOENT;
  if (fd_ >= 0) return EBUSY;  // one opener at a time is enough for the tests
  fd_ = fd = next_fd_++;
  gone_ = false;
  ++opens;
  ++open_fds;
  return 0;
}

void FakeV4l2::close(int fd) noexcept {
  if (fd != fd_) return;
  fd_ = -1;
  streaming_ = false;
  queued_.clear();
  bufs_.clear();  // the last close frees the driver's buffers
  ++closes;
  --open_fds;
}

int FakeV4l2::querycap(v4l2_capability* c) noexcept {
  *c = {};
  std::strncpy(reinterpret_cast<char*>(c->driver), driver.c_str(), sizeof c->driver - 1);
  std::strncpy(reinterpret_cast<char*>(c->card), "Fake Camera", sizeof c->card - 1);
  c->device_caps = (capture_capable ? V4L2_CAP_VIDEO_CAPTURE : V4L2_CAP_META_CAPTURE) | V4L2_CAP_STREAMING;
  c->capabilities = c->device_caps | V4L2_CAP_DEVICE_CAPS;
  return 0;
}

int FakeV4l2::s_fmt(v4l2_format* f) noexcept {
  if (f->type != V4L2_BUF_TYPE_VIDEO_CAPTURE) return EINVAL;
  if (busy || !bufs_.empty()) return EBUSY;
  asked_width = f->fmt.pix.width;
  asked_height = f->fmt.pix.height;
  // Nearest supported size (as uvcvideo does), and the asked format only if offered.
  const Size* best = &sizes.front();
  auto dist = [&](const Size& s) {
    return std::labs(static_cast<long>(s.width) - static_cast<long>(asked_width)) +
           std::labs(static_cast<long>(s.height) - static_cast<long>(asked_height));
  };
  for (const auto& s : sizes)
    if (dist(s) < dist(*best)) best = &s;
  width_ = best->width;
  height_ = best->height;
  const bool offered = std::find(pixel_formats.begin(), pixel_formats.end(), f->fmt.pix.pixelformat) !=
                       pixel_formats.end();
  format_ = offered ? f->fmt.pix.pixelformat : pixel_formats.front();
  f->fmt.pix.width = width_;
  f->fmt.pix.height = height_;
  f->fmt.pix.pixelformat = format_;
  f->fmt.pix.field = V4L2_FIELD_NONE;
  f->fmt.pix.bytesperline = format_ == V4L2_PIX_FMT_YUYV ? width_ * 2 : 0;
  f->fmt.pix.sizeimage = width_ * height_ * 2;
  return 0;
}

int FakeV4l2::s_parm(v4l2_streamparm* p) noexcept {
  if (!has_rate_control) return ENOTTY;
  auto& t = p->parm.capture.timeperframe;
  double asked = t.numerator ? static_cast<double>(t.denominator) / t.numerator : max_fps;
  const double fps = std::min(asked, max_fps);
  fps_num_ = 1000;
  fps_den_ = static_cast<std::uint32_t>(fps * 1000.0 + 0.5);
  t.numerator = fps_num_;
  t.denominator = fps_den_;
  p->parm.capture.capability = V4L2_CAP_TIMEPERFRAME;
  return 0;
}

int FakeV4l2::reqbufs(v4l2_requestbuffers* rb) noexcept {
  if (rb->memory != V4L2_MEMORY_MMAP) return EINVAL;
  if (busy || streaming_) return EBUSY;
  asked_buffers = rb->count;
  const std::uint32_t n = rb->count == 0 ? 0 : std::clamp(rb->count, min_buffers, max_buffers);
  bufs_.assign(n, std::vector<std::uint8_t>(static_cast<std::size_t>(width_) * height_ * 2));
  rb->count = n;
  return 0;
}

int FakeV4l2::dqbuf(v4l2_buffer* b) noexcept {
  if (!streaming_) return EINVAL;
  if (script_.empty()) return EAGAIN;
  const Event e = script_.front();
  if (e == Event::eagain || e == Event::timeout) {
    script_.pop_front();
    return EAGAIN;
  }
  if (e == Event::unplug) {
    script_.pop_front();
    gone_ = true;
    present = false;
    return ENODEV;
  }
  if (queued_.empty()) return EAGAIN;  // the application holds every buffer
  script_.pop_front();
  const std::uint32_t idx = queued_.front();
  queued_.pop_front();
  sequence_next += pending_skip_;
  pending_skip_ = 0;
  const std::uint32_t seq = sequence_next++;
  auto& buf = bufs_[idx];
  std::fill(buf.begin(), buf.end(), static_cast<std::uint8_t>(seq & 0xff));
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  *b = {};
  b->type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  b->memory = V4L2_MEMORY_MMAP;
  b->index = idx;
  b->sequence = seq;
  b->bytesused = static_cast<std::uint32_t>(buf.size());
  b->flags = V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC | V4L2_BUF_FLAG_DONE |
             (e == Event::corrupt ? V4L2_BUF_FLAG_ERROR : 0u);
  b->timestamp.tv_sec = ts.tv_sec;
  b->timestamp.tv_usec = ts.tv_nsec / 1000;
  return 0;
}

int FakeV4l2::ioctl(int fd, unsigned long request, void* arg) noexcept {
  if (fd != fd_) return EBADF;
  if (gone_) return ENODEV;
  switch (request) {
    case VIDIOC_QUERYCAP: return querycap(static_cast<v4l2_capability*>(arg));
    case VIDIOC_S_FMT: return s_fmt(static_cast<v4l2_format*>(arg));
    case VIDIOC_S_PARM: return s_parm(static_cast<v4l2_streamparm*>(arg));
    case VIDIOC_REQBUFS: return reqbufs(static_cast<v4l2_requestbuffers*>(arg));
    case VIDIOC_QUERYBUF: {
      auto* b = static_cast<v4l2_buffer*>(arg);
      if (b->index >= bufs_.size()) return EINVAL;
      b->length = static_cast<std::uint32_t>(bufs_[b->index].size());
      b->m.offset = b->index * 0x100000u;
      return 0;
    }
    case VIDIOC_QBUF: {
      auto* b = static_cast<v4l2_buffer*>(arg);
      if (b->index >= bufs_.size()) return EINVAL;
      if (std::find(queued_.begin(), queued_.end(), b->index) != queued_.end()) return EINVAL;
      queued_.push_back(b->index);
      return 0;
    }
    case VIDIOC_STREAMON:
      if (queued_.empty()) return EINVAL;
      streaming_ = true;
      ++stream_ons;
      return 0;
    case VIDIOC_STREAMOFF:
      streaming_ = false;
      queued_.clear();
      ++stream_offs;
      return 0;
    case VIDIOC_DQBUF: return dqbuf(static_cast<v4l2_buffer*>(arg));
    case VIDIOC_QUERYCTRL: {
      auto* q = static_cast<v4l2_queryctrl*>(arg);
      auto it = controls.find(q->id);
      if (it == controls.end()) return EINVAL;
      q->type = V4L2_CTRL_TYPE_INTEGER;
      q->minimum = it->second.minimum;
      q->maximum = it->second.maximum;
      q->step = it->second.step;
      q->default_value = it->second.value;
      q->flags = 0;
      return 0;
    }
    case VIDIOC_S_CTRL: {
      auto* c = static_cast<v4l2_control*>(arg);
      auto it = controls.find(c->id);
      if (it == controls.end()) return EINVAL;
      auto& k = it->second;
      if (c->value < k.minimum || c->value > k.maximum) return ERANGE;
      const std::int32_t steps = (c->value - k.minimum + k.step / 2) / k.step;  // drivers round to step
      k.value = k.minimum + steps * k.step;
      return 0;
    }
    case VIDIOC_G_CTRL: {
      auto* c = static_cast<v4l2_control*>(arg);
      auto it = controls.find(c->id);
      if (it == controls.end()) return EINVAL;
      c->value = it->second.value;
      return 0;
    }
    default: return ENOTTY;
  }
}

int FakeV4l2::mmap(int fd, std::size_t length, std::int64_t offset, void*& addr) noexcept {
  if (fd != fd_) return EBADF;
  if (gone_) return ENODEV;
  const auto idx = static_cast<std::size_t>(offset / 0x100000);
  if (idx >= bufs_.size() || length > bufs_[idx].size()) return EINVAL;
  addr = bufs_[idx].data();
  ++mapped;
  return 0;
}

void FakeV4l2::munmap(void* addr, std::size_t) noexcept {
  if (addr) --mapped;
}

int FakeV4l2::poll(int fd, int, short& revents) noexcept {
  if (fd != fd_) return EBADF;
  revents = 0;
  if (gone_) {
    revents = POLLERR | POLLHUP;
    return 0;
  }
  if (script_.empty() || script_.front() == Event::timeout) {
    if (!script_.empty()) script_.pop_front();
    return 0;  // nothing within the timeout (returned at once: tests never sleep)
  }
  revents = script_.front() == Event::unplug ? short(POLLERR) : short(POLLIN);
  return 0;
}

}  // namespace reflex::capture
