// RT hygiene implementation (see hygiene.hpp). Every system knob touched here is explained where
// it is touched; nothing here is called on a hard path.
#include "rt/hygiene/hygiene.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>

namespace reflex::rt {
namespace {

std::int64_t read_int_file(const char* path, std::int64_t fallback) {
  std::ifstream f(path);
  std::int64_t v = 0;
  if (f >> v) return v;
  return fallback;
}

std::string read_line(const char* path) {
  std::ifstream f(path);
  std::string s;
  std::getline(f, s);
  return s;
}

// Effective capability set from /proc/self/status ("CapEff:\t0000003fffffffff").
std::uint64_t effective_caps() {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind("CapEff:", 0) == 0) return std::stoull(line.substr(7), nullptr, 16);
  }
  return 0;
}

constexpr int kCapIpcLock = 14;  // linux/capability.h
constexpr int kCapSysNice = 23;

std::string rlim_str(rlim_t v) {
  if (v == RLIM_INFINITY) return "unlimited";
  return std::to_string(v);
}

}  // namespace

SystemLimits inspect_system() {
  SystemLimits l;
  l.rt_runtime_us = read_int_file("/proc/sys/kernel/sched_rt_runtime_us", -2);
  l.rt_period_us = read_int_file("/proc/sys/kernel/sched_rt_period_us", -2);
  rlimit r{};
  if (getrlimit(RLIMIT_MEMLOCK, &r) == 0) {
    l.memlock_soft = r.rlim_cur;
    l.memlock_hard = r.rlim_max;
  }
  if (getrlimit(RLIMIT_RTPRIO, &r) == 0) {
    l.rtprio_soft = r.rlim_cur;
    l.rtprio_hard = r.rlim_max;
  }
  const std::uint64_t caps = effective_caps();
  l.cap_sys_nice = (caps >> kCapSysNice) & 1u;
  l.cap_ipc_lock = (caps >> kCapIpcLock) & 1u;
  struct stat st{};
  l.dma_latency_present = ::stat("/dev/cpu_dma_latency", &st) == 0;
  l.isolated_cpus = read_line("/sys/devices/system/cpu/isolated");
  utsname u{};
  if (::uname(&u) == 0) {
    const std::string v = u.version;
    if (v.find("PREEMPT_RT") != std::string::npos) l.kernel_preempt = "PREEMPT_RT";
    else if (v.find("PREEMPT_DYNAMIC") != std::string::npos) l.kernel_preempt = "PREEMPT_DYNAMIC";
    else if (v.find("PREEMPT") != std::string::npos) l.kernel_preempt = "PREEMPT";
    else l.kernel_preempt = "none (voluntary/server)";
  }
  return l;
}

std::string describe_missing_privileges(const SystemLimits& l, int priority, bool lock_memory) {
  std::string out;
  auto add = [&](const std::string& s) { out += (out.empty() ? "" : ", ") + s; };
  if (priority > 0 && !l.fifo_allowed(priority))
    add("CAP_SYS_NICE or RLIMIT_RTPRIO >= " + std::to_string(priority) + " (now " + rlim_str(l.rtprio_soft) +
        "; systemd LimitRTPRIO=)");
  if (lock_memory && !l.cap_ipc_lock && l.memlock_soft != RLIM_INFINITY)
    add("CAP_IPC_LOCK or RLIMIT_MEMLOCK=unlimited (now " + rlim_str(l.memlock_soft) +
        " bytes; systemd LimitMEMLOCK=infinity)");
  return out;
}

// --- /dev/cpu_dma_latency -------------------------------------------------------------------

Result<DmaLatencyHold> DmaLatencyHold::acquire(std::chrono::microseconds target) {
  // PM QoS: the kernel keeps the request while this fd is open and keeps every CPU's C-state
  // exit latency below `target`; 0 means "stay in C0/C1", the setting cyclictest uses.
  const int fd = ::open("/dev/cpu_dma_latency", O_RDWR | O_CLOEXEC);
  if (fd < 0) {
    const int e = errno;
    if (e == EACCES || e == EPERM)
      return fail(Errc::permission_denied, std::string("open(/dev/cpu_dma_latency): ") + std::strerror(e) +
                                               " — run as root (the device is root-only, mode 0600)");
    return Unexpected<Error>{errno_error(e == ENOENT ? Errc::not_found : Errc::io, "open(/dev/cpu_dma_latency)", e)};
  }
  const auto v = static_cast<std::int32_t>(target.count());
  if (::write(fd, &v, sizeof v) != static_cast<ssize_t>(sizeof v)) {
    const int e = errno;
    ::close(fd);
    return Unexpected<Error>{errno_error(Errc::io, "write(/dev/cpu_dma_latency, " + std::to_string(v) + ")", e)};
  }
  return DmaLatencyHold(fd, target);
}

DmaLatencyHold& DmaLatencyHold::operator=(DmaLatencyHold&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = o.fd_;
    target_ = o.target_;
    o.fd_ = -1;
  }
  return *this;
}

DmaLatencyHold::~DmaLatencyHold() {
  if (fd_ >= 0) ::close(fd_);  // the kernel drops our PM QoS request here
}

std::optional<std::chrono::microseconds> read_dma_latency() {
  const int fd = ::open("/dev/cpu_dma_latency", O_RDONLY | O_CLOEXEC);
  if (fd < 0) return std::nullopt;
  std::int32_t v = 0;
  const ssize_t n = ::read(fd, &v, sizeof v);
  ::close(fd);
  if (n != static_cast<ssize_t>(sizeof v)) return std::nullopt;
  return std::chrono::microseconds{v};
}

// --- Hygiene --------------------------------------------------------------------------------

Result<Hygiene> Hygiene::enter(const HygieneOptions& opts) {
  HygieneReport rep;
  rep.strict = opts.strict;
  rep.limits = inspect_system();
  std::optional<DmaLatencyHold> hold;
  if (opts.hold_dma_latency) {
    auto h = DmaLatencyHold::acquire();
    if (h) {
      hold.emplace(std::move(*h));
      rep.dma_latency_held = true;
    } else if (opts.strict) {
      return Unexpected<Error>{h.error()};
    } else {
      rep.status.warnings.push_back(h.error().message + " (deep C-states stay allowed: expect longer wake-ups)");
    }
  }
  RtSetup s = opts.setup;
  s.strict = opts.strict;
  auto st = apply(s);
  if (!st) return Unexpected<Error>{st.error()};
  for (auto& w : st->warnings) rep.status.warnings.push_back(std::move(w));
  st->warnings.clear();
  const auto warnings = std::move(rep.status.warnings);
  rep.status = *st;
  rep.status.warnings = warnings;

  if (rep.limits.throttled())
    rep.notes.push_back("RT throttling on: SCHED_FIFO may use " + std::to_string(rep.limits.rt_runtime_us) + " of every " +
                        std::to_string(rep.limits.rt_period_us) +
                        " us (/proc/sys/kernel/sched_rt_runtime_us; -1 disables it, at the risk of a runaway "
                        "FIFO loop starving the machine)");
  if (rep.limits.isolated_cpus.empty())
    rep.notes.push_back("no isolated CPUs (isolcpus= / nohz_full= on the kernel command line keep other work off the RT CPU)");
  else
    rep.notes.push_back("isolated CPUs: " + rep.limits.isolated_cpus);
  rep.notes.push_back("kernel preemption: " + rep.limits.kernel_preempt);
  return Hygiene(std::move(rep), std::move(hold));
}

std::string HygieneReport::to_text(const std::string& prefix) const {
  std::ostringstream o;
  o << prefix << "rt: " << (best_effort() ? "BEST-EFFORT" : "full") << " -";
  o << (status.fifo ? " SCHED_FIFO " + std::to_string(status.priority) : std::string(" SCHED_OTHER"));
  o << (status.memory_locked ? ", memory locked" : ", memory NOT locked");
  o << (status.pinned ? ", pinned" : ", not pinned");
  o << (dma_latency_held ? ", cpu_dma_latency 0us held" : ", cpu_dma_latency not held");
  o << (strict ? " (strict)" : "") << "\n";
  for (const auto& w : status.warnings) o << prefix << "rt warning: " << w << "\n";
  for (const auto& n : notes) o << prefix << "rt note: " << n << "\n";
  return o.str();
}

nlohmann::json HygieneReport::to_json() const {
  auto lim = [](rlim_t v) -> nlohmann::json {
    if (v == RLIM_INFINITY) return "unlimited";
    return static_cast<std::uint64_t>(v);
  };
  return nlohmann::json{
      {"best_effort", best_effort()},
      {"strict", strict},
      {"sched_fifo", status.fifo},
      {"priority", status.priority},
      {"memory_locked", status.memory_locked},
      {"pinned", status.pinned},
      {"cpu_dma_latency_held", dma_latency_held},
      {"warnings", status.warnings},
      {"notes", notes},
      {"limits",
       {{"sched_rt_runtime_us", limits.rt_runtime_us},
        {"sched_rt_period_us", limits.rt_period_us},
        {"memlock_soft", lim(limits.memlock_soft)},
        {"memlock_hard", lim(limits.memlock_hard)},
        {"rtprio_soft", lim(limits.rtprio_soft)},
        {"rtprio_hard", lim(limits.rtprio_hard)},
        {"cap_sys_nice", limits.cap_sys_nice},
        {"cap_ipc_lock", limits.cap_ipc_lock},
        {"isolated_cpus", limits.isolated_cpus},
        {"kernel_preempt", limits.kernel_preempt}}}};
}

}  // namespace reflex::rt
