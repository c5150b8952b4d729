// RT hygiene implementation (see sched.hpp).
#include "rt/sched.hpp"

#include <malloc.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

namespace reflex::rt {

std::string privilege_hint(const std::string& what) {
  return what + ": " + std::strerror(EPERM) +
         " — run as root, or grant CAP_SYS_NICE and raise the limits (ulimit -r 99 -l unlimited; in systemd "
         "LimitRTPRIO=99 LimitMEMLOCK=infinity)";
}

Result<void> set_fifo(int priority) {
  if (priority < 1 || priority > 99)
    return fail(Errc::invalid_argument, "SCHED_FIFO priority " + std::to_string(priority) + " is outside 1..99");
  sched_param sp{};
  sp.sched_priority = priority;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
  if (rc == EPERM)
    return fail(Errc::permission_denied, privilege_hint("sched_setscheduler(SCHED_FIFO, " + std::to_string(priority) + ")"));
  if (rc != 0) return Unexpected<Error>{errno_error(Errc::io, "pthread_setschedparam(SCHED_FIFO)", rc)};
  return {};
}

Result<void> set_normal() {
  sched_param sp{};
  const int rc = pthread_setschedparam(pthread_self(), SCHED_OTHER, &sp);
  if (rc != 0) return Unexpected<Error>{errno_error(Errc::io, "pthread_setschedparam(SCHED_OTHER)", rc)};
  return {};
}

Result<void> pin_to_cpus(const std::vector<int>& cpus) {
  cpu_set_t set;
  CPU_ZERO(&set);
  const long n = sysconf(_SC_NPROCESSORS_ONLN);
  for (int c : cpus) {
    if (c < 0 || c >= n)
      return fail(Errc::invalid_argument, "CPU " + std::to_string(c) + " does not exist (this machine has " +
                                              std::to_string(n) + " online CPUs)");
    CPU_SET(c, &set);
  }
  const int rc = pthread_setaffinity_np(pthread_self(), sizeof set, &set);
  if (rc != 0) return Unexpected<Error>{errno_error(Errc::io, "pthread_setaffinity_np", rc)};
  return {};
}

Result<void> lock_memory() {
  if (::mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    const int e = errno;
    if (e == EPERM || e == ENOMEM)
      return fail(Errc::permission_denied,
                  std::string("mlockall(MCL_CURRENT|MCL_FUTURE): ") + std::strerror(e) +
                      " — run as root, or raise the memlock limit (ulimit -l unlimited; systemd LimitMEMLOCK=infinity)");
    return Unexpected<Error>{errno_error(Errc::io, "mlockall", e)};
  }
  // Keep freed memory in the arena instead of returning it to the kernel, and never serve
  // allocations with fresh mmaps: both would page-fault later on a hot path.
  ::mallopt(M_TRIM_THRESHOLD, -1);
  ::mallopt(M_MMAP_MAX, 0);
  return {};
}

void prefault_stack(std::size_t bytes) noexcept {
  // alloca grows this frame by `bytes`; touching one byte per page maps the whole range, which
  // mlockall(MCL_FUTURE) then keeps resident for the rest of the thread's life.
  auto* p = static_cast<volatile unsigned char*>(__builtin_alloca(bytes));
  const long page = sysconf(_SC_PAGESIZE);
  for (std::size_t i = 0; i < bytes; i += static_cast<std::size_t>(page)) p[i] = 0;
}

void prefault_heap(std::size_t bytes) noexcept {
  auto* p = static_cast<volatile unsigned char*>(std::malloc(bytes));
  if (!p) return;
  const long page = sysconf(_SC_PAGESIZE);
  for (std::size_t i = 0; i < bytes; i += static_cast<std::size_t>(page)) p[i] = 0;
  std::free(const_cast<unsigned char*>(p));
}

Result<RtStatus> apply(const RtSetup& s) {
  RtStatus st;
  if (s.lock_memory) {
    if (auto r = lock_memory(); !r) {
      if (s.strict) return Unexpected<Error>{r.error()};
      st.warnings.push_back(r.error().message);
    } else {
      st.memory_locked = true;
      prefault_stack();
      prefault_heap();
    }
  }
  if (!s.cpus.empty()) {
    if (auto r = pin_to_cpus(s.cpus); !r) {
      if (s.strict) return Unexpected<Error>{r.error()};
      st.warnings.push_back(r.error().message);
    } else {
      st.pinned = true;
    }
  }
  if (s.priority > 0) {
    if (auto r = set_fifo(s.priority); !r) {
      if (s.strict) return Unexpected<Error>{r.error()};
      st.warnings.push_back(r.error().message);
    } else {
      st.fifo = true;
      st.priority = s.priority;
    }
  }
  return st;
}

}  // namespace reflex::rt
