// V4l2Io: the thin seam between the V4L2 capture logic and the kernel — open, ioctl, mmap, munmap,
// poll, close and nothing else. SystemV4l2Io calls the real syscalls; tests substitute a fake that
// behaves like a driver (linux_side/capture/v4l2_fake.hpp). Errors are returned as errno values.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

namespace reflex::capture {

/// Return convention: 0 (or a value >= 0) on success, otherwise the errno value, never both.
class V4l2Io {
 public:
  virtual ~V4l2Io() = default;
  /// [non-rt] open(2) with O_RDWR | O_NONBLOCK | O_CLOEXEC. fd >= 0 in `fd`, else errno returned.
  virtual int open(const char* path, int& fd) noexcept = 0;
  /// [non-rt] ioctl(2); EINTR is retried by the caller.
  virtual int ioctl(int fd, unsigned long request, void* arg) noexcept = 0;
  /// [non-rt] mmap(2) of a driver buffer (PROT_READ|PROT_WRITE, MAP_SHARED).
  virtual int mmap(int fd, std::size_t length, std::int64_t offset, void*& addr) noexcept = 0;
  virtual void munmap(void* addr, std::size_t length) noexcept = 0;
  /// [non-rt] poll(2) for POLLIN on fd; `revents` gets the returned events (0 on timeout).
  virtual int poll(int fd, int timeout_ms, short& revents) noexcept = 0;
  virtual void close(int fd) noexcept = 0;
};

/// The real kernel interface (process-wide, stateless).
std::shared_ptr<V4l2Io> system_v4l2_io();

}  // namespace reflex::capture
