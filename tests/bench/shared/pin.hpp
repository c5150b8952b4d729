// Pinning helper for the shared/ benchmarks: put the calling thread on one CPU (the benchmark
// thread on CPU 0, its peer on CPU 1) so producer and consumer really run on different cores.
#pragma once

#include <pthread.h>
#include <sched.h>

#include <thread>

namespace reflex::bench {

inline constexpr int kMainCpu = 0;
inline constexpr int kPeerCpu = 1;

/// [non-rt] false if the machine has fewer CPUs or affinity is refused (the run goes on unpinned).
inline bool pin_this_thread(int cpu) {
  if (cpu >= static_cast<int>(std::thread::hardware_concurrency())) return false;
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return ::pthread_setaffinity_np(::pthread_self(), sizeof set, &set) == 0;
}

/// Spin-wait hint.
inline void relax() noexcept {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

}  // namespace reflex::bench
