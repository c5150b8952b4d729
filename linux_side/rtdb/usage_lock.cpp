// UsageLock: flock(2) on the region's /dev/shm file (see usage_lock.hpp).
#include "linux_side/rtdb/usage_lock.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <thread>
#include <utility>

namespace reflex::rtdb {

namespace {

Result<int> open_region(std::string_view region_name) {
  auto n = shm::normalise_name(region_name);
  if (!n) return Unexpected<Error>{n.error()};
  const int fd = ::shm_open(n->c_str(), O_RDWR | O_CLOEXEC, 0);
  if (fd < 0) {
    if (errno == ENOENT) return fail(Errc::not_found, "shm region " + *n + " does not exist");
    return Unexpected<Error>{errno_error(errno == EACCES ? Errc::permission_denied : Errc::io, "shm_open(" + *n + ")")};
  }
  return fd;
}

}  // namespace

Result<UsageLock> UsageLock::shared(std::string_view region_name) {
  auto fd = open_region(region_name);
  if (!fd) return Unexpected<Error>{fd.error()};
  for (int i = 0; i < 200; ++i) {
    if (::flock(*fd, LOCK_SH | LOCK_NB) == 0) return UsageLock(*fd);
    if (errno != EWOULDBLOCK) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));  // a cleaner holds it for a moment
  }
  const int e = errno;
  ::close(*fd);
  return Unexpected<Error>{errno_error(Errc::busy, "flock(" + std::string(region_name) + ", LOCK_SH)", e)};
}

Result<UsageLock> UsageLock::try_exclusive(std::string_view region_name) {
  auto fd = open_region(region_name);
  if (!fd) return Unexpected<Error>{fd.error()};
  if (::flock(*fd, LOCK_EX | LOCK_NB) == 0) return UsageLock(*fd);
  const int e = errno;
  ::close(*fd);
  if (e == EWOULDBLOCK) return fail(Errc::busy, "shm region " + std::string(region_name) + " is in use");
  return Unexpected<Error>{errno_error(Errc::io, "flock(" + std::string(region_name) + ", LOCK_EX)", e)};
}

bool UsageLock::held_by_others(std::string_view region_name) {
  auto ex = try_exclusive(region_name);
  return !ex && ex.error().code == Errc::busy;
}

std::vector<pid_t> UsageLock::users(std::string_view region_name) {
  std::vector<pid_t> v;
  auto n = shm::normalise_name(region_name);
  if (!n) return v;
  const std::string target = "/dev/shm" + *n;
  DIR* proc = ::opendir("/proc");
  if (!proc) return v;
  while (const dirent* d = ::readdir(proc)) {
    if (!std::isdigit(static_cast<unsigned char>(d->d_name[0]))) continue;
    const std::string fds = std::string("/proc/") + d->d_name + "/fd";
    DIR* fd = ::opendir(fds.c_str());
    if (!fd) continue;
    while (const dirent* f = ::readdir(fd)) {
      char link[512];
      const auto len = ::readlink((fds + "/" + f->d_name).c_str(), link, sizeof link - 1);
      if (len <= 0) continue;
      link[len] = '\0';
      if (target == link) {
        v.push_back(static_cast<pid_t>(std::atoi(d->d_name)));
        break;
      }
    }
    ::closedir(fd);
  }
  ::closedir(proc);
  std::sort(v.begin(), v.end());
  return v;
}

UsageLock::UsageLock(UsageLock&& o) noexcept : fd_(std::exchange(o.fd_, -1)) {}

UsageLock& UsageLock::operator=(UsageLock&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(o.fd_, -1);
  }
  return *this;
}

UsageLock::~UsageLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock
}

RegionIdentity UsageLock::identity() const {
  unsigned char buf[sizeof(shm::RegionHeader)];
  RegionIdentity id;
  if (fd_ < 0 || ::pread(fd_, buf, sizeof buf, 0) != static_cast<ssize_t>(sizeof buf)) return id;
  std::memcpy(&id.magic, buf + offsetof(shm::RegionHeader, magic), sizeof id.magic);
  std::memcpy(&id.creator_pid, buf + offsetof(shm::RegionHeader, creator_pid), sizeof id.creator_pid);
  std::memcpy(&id.creator_starttime, buf + offsetof(shm::RegionHeader, creator_starttime), sizeof id.creator_starttime);
  std::memcpy(&id.created_unix_ns, buf + offsetof(shm::RegionHeader, created_unix_ns), sizeof id.created_unix_ns);
  return id;
}

bool UsageLock::still_named(std::string_view region_name) const {
  auto n = shm::normalise_name(region_name);
  struct stat a {}, b {};
  return n && fd_ >= 0 && ::fstat(fd_, &a) == 0 && ::stat(("/dev/shm" + *n).c_str(), &b) == 0 && a.st_ino == b.st_ino &&
         a.st_dev == b.st_dev;
}

}  // namespace reflex::rtdb
