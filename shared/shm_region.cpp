// ShmRegion implementation: shm_open + ftruncate + mmap, header validation, stale detection.
#include "shared/shm_region.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <sstream>
#include <thread>

namespace reflex::shm {

Result<std::string> normalise_name(std::string_view name) {
  std::string n(name);
  if (n.empty() || n == "/") return fail(Errc::invalid_argument, "shm region name is empty");
  if (n[0] != '/') n.insert(n.begin(), '/');
  if (n.find('/', 1) != std::string::npos)
    return fail(Errc::invalid_argument, "shm region name '" + std::string(name) + "' may not contain '/'");
  if (n.size() > 200) return fail(Errc::invalid_argument, "shm region name '" + std::string(name) + "' is too long");
  return n;
}

namespace {

// Fields 3.. of /proc/<pid>/stat (after "pid (comm) "), or empty if the process does not exist.
std::string stat_fields(pid_t pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/stat");
  std::string s;
  if (!std::getline(f, s)) return {};
  auto rp = s.rfind(')');  // comm may contain spaces and parentheses
  if (rp == std::string::npos || rp + 2 > s.size()) return {};
  return s.substr(rp + 2);
}

}  // namespace

std::uint64_t process_starttime(pid_t pid) {
  std::istringstream in(stat_fields(pid));
  std::string field;
  // fields after comm start at field 3 (state); starttime is field 22
  for (int i = 3; i <= 22; ++i) {
    if (!(in >> field)) return 0;
  }
  return std::strtoull(field.c_str(), nullptr, 10);
}

bool process_alive(pid_t pid, std::uint64_t starttime) {
  if (pid <= 0) return false;
  if (::kill(pid, 0) != 0 && errno == ESRCH) return false;
  const std::string f = stat_fields(pid);
  // A zombie (killed, not yet reaped) or dead task holds nothing any more: it is gone for us.
  if (!f.empty() && (f[0] == 'Z' || f[0] == 'X')) return false;
  if (starttime != 0) {
    auto now = process_starttime(pid);
    if (now != 0 && now != starttime) return false;  // pid reused by another process
  }
  return true;
}

namespace {

std::string kind_of(const RegionHeader& h) {
  return std::string(h.kind, strnlen(h.kind, sizeof h.kind));
}

std::string hint(const std::string& n) {
  return " (stop the program that uses it, or remove /dev/shm" + n + ")";
}

}  // namespace

RegionInfo Region::inspect(std::string_view name) {
  RegionInfo info;
  auto n = normalise_name(name);
  if (!n) return info;
  int fd = ::shm_open(n->c_str(), O_RDONLY, 0);
  if (fd < 0) return info;
  info.exists = true;
  struct stat st {};
  if (::fstat(fd, &st) == 0 && static_cast<std::size_t>(st.st_size) >= sizeof(RegionHeader)) {
    void* p = ::mmap(nullptr, sizeof(RegionHeader), PROT_READ, MAP_SHARED, fd, 0);
    if (p != MAP_FAILED) {
      auto* h = static_cast<const RegionHeader*>(p);
      info.creator_pid = h->creator_pid;
      info.layout_version = h->layout_version;
      info.kind = kind_of(*h);
      info.payload_size = h->payload_size;
      info.stale = !process_alive(h->creator_pid, h->creator_starttime);
      ::munmap(p, sizeof(RegionHeader));
    }
  } else {
    info.stale = true;  // too small to carry a header: a creator died before ftruncate
  }
  ::close(fd);
  return info;
}

Result<void> Region::unlink(std::string_view name) {
  auto n = normalise_name(name);
  if (!n) return Unexpected<Error>{n.error()};
  if (::shm_unlink(n->c_str()) != 0 && errno != ENOENT)
    return Unexpected<Error>{errno_error(Errc::io, "shm_unlink(" + *n + ")")};
  return {};
}

Result<Region> Region::create(std::string_view name, std::string_view kind, std::uint32_t layout_version,
                              std::size_t payload_size, const CreateOptions& opts) {
  auto n = normalise_name(name);
  if (!n) return Unexpected<Error>{n.error()};
  if (kind.size() >= sizeof(RegionHeader::kind)) return fail(Errc::invalid_argument, "layout kind too long");
  const unsigned mode = opts.mode & 0770u;  // never world-accessible
  const std::size_t total = sizeof(RegionHeader) + ((payload_size + kCacheLine - 1) / kCacheLine) * kCacheLine;

  int fd = -1;
  for (int attempt = 0; attempt < 2; ++attempt) {
    fd = ::shm_open(n->c_str(), O_CREAT | O_EXCL | O_RDWR, static_cast<mode_t>(mode));
    if (fd >= 0) break;
    if (errno != EEXIST) return Unexpected<Error>{errno_error(
        errno == EACCES ? Errc::permission_denied : Errc::io, "shm_open(" + *n + ", O_CREAT)")};
    auto info = inspect(*n);
    if (info.stale && info.creator_pid == 0) {
      // No header yet: either a creator died between shm_open and writing it, or one is doing
      // that right now. Give a live creator a moment (init-only path) before calling it stale.
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      info = inspect(*n);
    }
    if (info.stale && opts.reclaim_stale && attempt == 0) {
      ::shm_unlink(n->c_str());
      continue;
    }
    if (info.stale)
      return fail(Errc::stale, "shm region " + *n + " is left over from a crashed run (creator pid " +
                                   std::to_string(info.creator_pid) + " is gone)" + hint(*n));
    return fail(Errc::already_exists, "shm region " + *n + " is in use by running pid " +
                                          std::to_string(info.creator_pid) + hint(*n));
  }
  if (fd < 0) return fail(Errc::already_exists, "shm region " + *n + " could not be created");

  auto cleanup = [&](Error e) -> Result<Region> {
    ::close(fd);
    ::shm_unlink(n->c_str());
    return Unexpected<Error>{std::move(e)};
  };
  // The umask may have cleared group bits; set exactly what was asked.
  if (::fchmod(fd, static_cast<mode_t>(mode)) != 0) return cleanup(errno_error(Errc::io, "fchmod(" + *n + ")"));
  if (opts.group && ::fchown(fd, static_cast<uid_t>(-1), *opts.group) != 0)
    return cleanup(errno_error(Errc::permission_denied, "fchown(" + *n + ", group " + std::to_string(*opts.group) + ")"));
  if (::ftruncate(fd, static_cast<off_t>(total)) != 0)
    return cleanup(errno_error(Errc::no_space, "ftruncate(" + *n + ", " + std::to_string(total) + ")"));
  void* p = ::mmap(nullptr, total, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  if (p == MAP_FAILED) return cleanup(errno_error(Errc::no_space, "mmap(" + *n + ")"));
  ::close(fd);

  auto* h = static_cast<RegionHeader*>(p);  // fresh pages are zero
  h->header_version = 1;
  h->layout_version = layout_version;
  std::memcpy(h->kind, kind.data(), kind.size());
  h->payload_size = total - sizeof(RegionHeader);
  h->creator_pid = ::getpid();
  h->creator_starttime = process_starttime(::getpid());
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  h->created_unix_ns = static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
  h->magic = kRegionMagic;
  // Pairs with the acquire load in open(): everything above is visible once ready == 1.
  h->ready.store(1, std::memory_order_release);
  return Region(*n, static_cast<std::byte*>(p), total, true);
}

Result<Region> Region::open(std::string_view name, std::string_view kind, std::uint32_t layout_version,
                            std::size_t payload_size) {
  auto n = normalise_name(name);
  if (!n) return Unexpected<Error>{n.error()};
  int fd = ::shm_open(n->c_str(), O_RDWR, 0);
  if (fd < 0) {
    if (errno == ENOENT) return fail(Errc::not_found, "shm region " + *n + " does not exist (is its creator running?)");
    if (errno == EACCES)
      return Unexpected<Error>{errno_error(Errc::permission_denied,
          "shm_open(" + *n + ") — run as the region's owner or a member of its group")};
    return Unexpected<Error>{errno_error(Errc::io, "shm_open(" + *n + ")")};
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    ::close(fd);
    return Unexpected<Error>{errno_error(Errc::io, "fstat(" + *n + ")")};
  }
  const auto total = static_cast<std::size_t>(st.st_size);
  if (total < sizeof(RegionHeader)) {
    ::close(fd);
    return fail(Errc::stale, "shm region " + *n + " has no header (its creator died while creating it)" + hint(*n));
  }
  void* p = ::mmap(nullptr, total, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  ::close(fd);
  if (p == MAP_FAILED) return Unexpected<Error>{errno_error(Errc::io, "mmap(" + *n + ")")};
  auto* h = static_cast<RegionHeader*>(p);
  auto bad = [&](Errc c, std::string msg) -> Result<Region> {
    ::munmap(p, total);
    return fail(c, std::move(msg));
  };
  // A creator may still be initialising: wait briefly (init-only path) for ready.
  if (wait_initialised(h->ready, *n) != InitWait::ready || h->magic != kRegionMagic)
    return bad(Errc::stale, "shm region " + *n + " was never completely initialised" + hint(*n));
  if (h->header_version != 1)
    return bad(Errc::version_mismatch, "shm region " + *n + " has header version " + std::to_string(h->header_version) +
                                           ", this program understands version 1");
  if (kind_of(*h) != kind)
    return bad(Errc::version_mismatch, "shm region " + *n + " holds '" + kind_of(*h) + "', expected '" +
                                           std::string(kind) + "'");
  if (h->layout_version != layout_version)
    return bad(Errc::version_mismatch, "shm region " + *n + " has layout version " +
                                           std::to_string(h->layout_version) + ", this program expects version " +
                                           std::to_string(layout_version) + " of '" + std::string(kind) +
                                           "' (built from another reflex version)" + hint(*n));
  const std::size_t want = ((payload_size + kCacheLine - 1) / kCacheLine) * kCacheLine;
  if (h->payload_size != want || total != sizeof(RegionHeader) + want)
    return bad(Errc::size_mismatch, "shm region " + *n + " has a payload of " + std::to_string(h->payload_size) +
                                        " bytes, this program expects " + std::to_string(want) +
                                        " (configured with other sizes)" + hint(*n));
  return Region(*n, static_cast<std::byte*>(p), total, false);
}

Region::Region(Region&& o) noexcept
    : name_(std::move(o.name_)), base_(std::exchange(o.base_, nullptr)), size_(std::exchange(o.size_, 0)),
      creator_(o.creator_) {}

Region& Region::operator=(Region&& o) noexcept {
  if (this != &o) {
    if (base_) ::munmap(base_, size_);
    name_ = std::move(o.name_);
    base_ = std::exchange(o.base_, nullptr);
    size_ = std::exchange(o.size_, 0);
    creator_ = o.creator_;
  }
  return *this;
}

Region::~Region() {
  if (base_) ::munmap(base_, size_);
}

InitWait wait_initialised(const std::atomic<std::uint32_t>& flag, std::string_view name, Duration limit) {
  const auto until = std::chrono::steady_clock::now() + limit;
  for (int i = 0; flag.load(std::memory_order_acquire) == 0; ++i) {
    if (std::chrono::steady_clock::now() >= until) return InitWait::timed_out;
    if (i % 10 == 9 && Region::inspect(name).stale) return flag.load(std::memory_order_acquire) ? InitWait::ready : InitWait::creator_gone;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return InitWait::ready;
}

}  // namespace reflex::shm
