// Clock calibration: measured once per boot against CLOCK_MONOTONIC and shared through the shm
// region "/reflex.clock" so every process converts TSC counts identically.
#include "shared/clock.hpp"

#include <cpuid.h>
#include <time.h>
#include <x86intrin.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "shared/shm_region.hpp"

namespace reflex {

namespace {

ClockCalibration g_cal;
std::atomic<bool> g_ready{false};
std::once_flag g_once;

struct SharedCalibration {
  char boot_id[40];
  ClockCalibration cal;
};

std::int64_t mono_ns() noexcept {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

std::string boot_id() {
  std::ifstream f("/proc/sys/kernel/random/boot_id");
  std::string s;
  std::getline(f, s);
  return s;
}

// One (tsc, mono) pair whose TSC reads bracket the clock_gettime call most tightly.
void sample(std::uint64_t& tsc, std::int64_t& mono) {
  std::uint64_t best = ~0ull;
  for (int i = 0; i < 15; ++i) {
    std::uint64_t a = __rdtsc();
    std::int64_t m = mono_ns();
    std::uint64_t b = __rdtsc();
    if (b - a < best) {
      best = b - a;
      tsc = a + (b - a) / 2;
      mono = m;
    }
  }
}

ClockCalibration calibrate_tsc() {
  ClockCalibration c;
  std::uint64_t t0 = 0, t1 = 0;
  std::int64_t m0 = 0, m1 = 0;
  sample(t0, m0);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  sample(t1, m1);
  const double hz = static_cast<double>(t1 - t0) * 1e9 / static_cast<double>(m1 - m0);
  c.source = ClockSource::tsc;
  c.shift = 32;
  c.mult = static_cast<std::uint64_t>((1e9 * 4294967296.0) / hz);
  c.tsc_anchor = t1;
  c.mono_anchor_ns = m1;
  c.tsc_hz = hz;
  return c;
}

ClockCalibration load_or_calibrate() {
  const char* env = std::getenv("REFLEX_CLOCK");
  const std::string want = env ? env : "";
  if (want == "monotonic" || !Tsc::invariant()) {
    if (want == "tsc") {
      std::fprintf(stderr, "reflex: REFLEX_CLOCK=tsc but this CPU has no invariant TSC\n");
      std::abort();
    }
    ClockCalibration c;
    c.source = ClockSource::monotonic;
    c.tsc_hz = 1e9;
    return c;
  }
  const std::string boot = boot_id();
  constexpr const char* kName = "/reflex.clock";
  constexpr std::uint32_t kVersion = 1;
  auto valid = [&](const SharedCalibration* s) {
    return std::strncmp(s->boot_id, boot.c_str(), sizeof s->boot_id) == 0 && s->cal.source == ClockSource::tsc &&
           s->cal.mult != 0;
  };
  for (int attempt = 0; attempt < 3; ++attempt) {
    if (auto r = shm::Region::open(kName, "reflex.clock", kVersion, sizeof(SharedCalibration))) {
      auto* s = static_cast<const SharedCalibration*>(r->payload());
      if (valid(s)) return s->cal;
      (void)shm::Region::unlink(kName);  // another boot's or a broken one
    }
    ClockCalibration c = calibrate_tsc();
    shm::CreateOptions o;
    o.mode = 0660;
    o.reclaim_stale = false;  // the calibration outlives its creator on purpose
    if (auto r = shm::Region::create(kName, "reflex.clock", kVersion, sizeof(SharedCalibration), o)) {
      auto* s = static_cast<SharedCalibration*>(r->payload());
      std::snprintf(s->boot_id, sizeof s->boot_id, "%s", boot.c_str());
      s->cal = c;
      return c;
    } else if (r.error().code == Errc::permission_denied || attempt == 2) {
      return c;  // cannot share: keep our own calibration
    }
    // lost a creation race (already_exists / stale): loop and open the winner's
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return calibrate_tsc();
}

}  // namespace

void Clock::init() {
  std::call_once(g_once, [] {
    g_cal = load_or_calibrate();
    g_ready.store(true, std::memory_order_release);
  });
}

const ClockCalibration& Clock::calibration() noexcept {
  if (!g_ready.load(std::memory_order_acquire)) init();
  return g_cal;
}

Clock::time_point Clock::now() noexcept {
  if (!g_ready.load(std::memory_order_acquire)) [[unlikely]]
    init();
  if (g_cal.source == ClockSource::tsc) {
    const std::int64_t dt = static_cast<std::int64_t>(__rdtsc() - g_cal.tsc_anchor);
    const __int128 ns = (static_cast<__int128>(dt) * static_cast<__int128>(g_cal.mult)) >> g_cal.shift;
    return time_point(duration(g_cal.mono_anchor_ns + static_cast<std::int64_t>(ns)));
  }
  return time_point(duration(mono_ns()));
}

std::string Clock::describe() {
  const auto& c = calibration();
  char buf[96];
  if (c.source == ClockSource::tsc)
    std::snprintf(buf, sizeof buf, "tsc %.3f GHz (invariant, shared calibration)", c.tsc_hz / 1e9);
  else
    std::snprintf(buf, sizeof buf, "CLOCK_MONOTONIC");
  return buf;
}

TimePoint monotonic_now() noexcept { return TimePoint(Duration(mono_ns())); }

Tsc::Ticks Tsc::read() noexcept {
  if (Clock::source() == ClockSource::tsc) return Ticks{__rdtsc()};
  return Ticks{static_cast<std::uint64_t>(mono_ns())};
}

bool Tsc::invariant() noexcept {
  unsigned a = 0, b = 0, c = 0, d = 0;
  if (__get_cpuid(0x80000000u, &a, &b, &c, &d) == 0 || a < 0x80000007u) return false;
  __get_cpuid(0x80000007u, &a, &b, &c, &d);
  return (d & (1u << 8)) != 0;
}

Duration Tsc::to_duration(std::uint64_t ticks) noexcept {
  const auto& c = Clock::calibration();
  if (c.source != ClockSource::tsc) return Duration(static_cast<std::int64_t>(ticks));
  return Duration(static_cast<std::int64_t>((static_cast<unsigned __int128>(ticks) * c.mult) >> c.shift));
}

std::uint64_t Tsc::from_duration(Duration d) noexcept {
  const auto& c = Clock::calibration();
  if (c.source != ClockSource::tsc) return static_cast<std::uint64_t>(d.count());
  return static_cast<std::uint64_t>((static_cast<unsigned __int128>(d.count()) << c.shift) / c.mult);
}

TimePoint Tsc::to_time(Ticks t) noexcept {
  const auto& c = Clock::calibration();
  if (c.source != ClockSource::tsc) return TimePoint(Duration(static_cast<std::int64_t>(t.count)));
  const std::int64_t dt = static_cast<std::int64_t>(t.count - c.tsc_anchor);
  const __int128 ns = (static_cast<__int128>(dt) * static_cast<__int128>(c.mult)) >> c.shift;
  return TimePoint(Duration(c.mono_anchor_ns + static_cast<std::int64_t>(ns)));
}

}  // namespace reflex
