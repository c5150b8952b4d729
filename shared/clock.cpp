// Clock calibration: measured once per boot against CLOCK_MONOTONIC and shared through the shm
// region "/reflex.clock" so every process converts TSC counts identically.
#include "shared/clock.hpp"

#include <cpuid.h>
#include <time.h>
#include <x86intrin.h>

#include <algorithm>
#include <cmath>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <mutex>
#include <new>
#include <stdexcept>
#include <thread>

#include "shared/latest_cell.hpp"
#include "shared/shm_region.hpp"

namespace reflex {

namespace {

ClockCalibration g_cal;
std::atomic<bool> g_ready{false};
std::once_flag g_once;

// The conversion in force, replaced as a whole by resync(). From tsc_anchor to slew_end_tsc the
// rate is mult_slew (base rate nudged to remove the offset measured at the last resync); after
// slew_end_tsc it is the base rate again, so an offset correction never outlives its horizon.
struct Params {
  std::uint64_t tsc_anchor;
  std::int64_t ns_anchor;
  std::uint64_t mult_slew;
  std::uint64_t slew_end_tsc;
  std::int64_t slew_end_ns;
  std::uint64_t mult_base;
};

struct SharedCalibration {
  char boot_id[40];
  ClockCalibration first;                       // the first calibration: the long baseline starts here
  std::atomic<std::uint32_t> resync_lock;       // 0 free, 1 a resync is writing params (try-lock only)
  std::atomic<std::uint32_t> steps;             // re-anchors after a TSC jump (was reserved: same layout)
  std::atomic<std::int64_t> last_resync_ns;     // CLOCK_MONOTONIC of the last resync
  alignas(64) unsigned char params[SeqCellRaw::bytes_for(sizeof(Params))];
};
static_assert(std::atomic<std::int64_t>::is_always_lock_free);

bool resync_shared(SharedCalibration* s, bool force);  // below, with Clock::resync

constexpr std::uint32_t kSharedVersion = 2;
constexpr const char* kName = "/reflex.clock";
constexpr std::int64_t kSlewHorizonNs = 1'000'000'000;  // remove a measured offset over 1 s
constexpr double kMaxSlew = 200e-6;                      // never change the rate by more than 200 ppm
// |Clock - CLOCK_MONOTONIC| beyond this is no drift but a jump of the TSC (a VM migrated, or its
// TSC offset changed: this VM's shared calibration was found 6.6 h off): step, do not slew (at
// 200 ppm that would take years).
constexpr std::int64_t kStepNs = 50'000'000;

// The shared region stays mapped for the whole process lifetime (RT threads may read Clock until
// the very end), so it lives in static storage that is never destroyed — not on the heap, where
// it would be a leak, and not a static object, whose destructor would unmap it under them.
alignas(shm::Region) unsigned char g_region_storage[sizeof(shm::Region)];
void keep_mapped(shm::Region&& r) { new (g_region_storage) shm::Region(std::move(r)); }
SeqCellRaw* g_params = nullptr;   // in g_region, or in g_local_params when sharing failed
alignas(64) unsigned char g_local_params[SeqCellRaw::bytes_for(sizeof(Params))];
SharedCalibration* g_shared = nullptr;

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

Params params_from(const ClockCalibration& c) {
  return Params{c.tsc_anchor, c.mono_anchor_ns, c.mult, c.tsc_anchor, c.mono_anchor_ns, c.mult};
}

std::int64_t convert(const Params& p, std::uint64_t tsc) noexcept {
  if (tsc < p.slew_end_tsc) {
    const std::int64_t dt = static_cast<std::int64_t>(tsc - p.tsc_anchor);
    return p.ns_anchor + static_cast<std::int64_t>((static_cast<__int128>(dt) * static_cast<__int128>(p.mult_slew)) >> 32);
  }
  const std::int64_t dt = static_cast<std::int64_t>(tsc - p.slew_end_tsc);
  return p.slew_end_ns + static_cast<std::int64_t>((static_cast<__int128>(dt) * static_cast<__int128>(p.mult_base)) >> 32);
}

void use_local(const ClockCalibration& c) {
  g_params = SeqCellRaw::init(g_local_params, sizeof(Params));
  const Params p = params_from(c);
  g_params->write(&p, sizeof p);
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
  auto valid = [&](const SharedCalibration* s) {
    return std::strncmp(s->boot_id, boot.c_str(), sizeof s->boot_id) == 0 && s->first.source == ClockSource::tsc &&
           s->first.mult != 0;
  };
  for (int attempt = 0; attempt < 3; ++attempt) {
    auto r = shm::Region::open(kName, "reflex.clock", kSharedVersion, sizeof(SharedCalibration));
    if (r) {
      auto* s = static_cast<SharedCalibration*>(r->payload());
      if (valid(s)) {
        keep_mapped(std::move(*r));
        g_shared = s;
        g_params = reinterpret_cast<SeqCellRaw*>(s->params);
        return s->first;
      }
    }
    if (!r && r.error().code == Errc::permission_denied) break;
    if (r || r.error().code != Errc::not_found) (void)shm::Region::unlink(kName);  // another boot's, version or broken
    ClockCalibration c = calibrate_tsc();
    shm::CreateOptions o;
    o.mode = 0660;
    o.reclaim_stale = false;  // the calibration outlives its creator on purpose
    auto w = shm::Region::create(kName, "reflex.clock", kSharedVersion, sizeof(SharedCalibration), o);
    if (w) {
      auto* s = static_cast<SharedCalibration*>(w->payload());
      std::snprintf(s->boot_id, sizeof s->boot_id, "%s", boot.c_str());
      s->first = c;
      s->last_resync_ns.store(c.mono_anchor_ns, std::memory_order_relaxed);
      g_params = SeqCellRaw::init(s->params, sizeof(Params));
      const Params p = params_from(c);
      g_params->write(&p, sizeof p);
      keep_mapped(std::move(*w));
      g_shared = s;
      return c;
    }
    if (w.error().code == Errc::permission_denied || attempt == 2) {
      use_local(c);  // cannot share: keep our own calibration
      return c;
    }
    // lost a creation race (already_exists / stale): loop and open the winner's
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ClockCalibration c = calibrate_tsc();
  use_local(c);
  return c;
}

}  // namespace

void Clock::init() {
  std::call_once(g_once, [] {
    g_cal = load_or_calibrate();
    g_ready.store(true, std::memory_order_release);
    // A shared calibration that no longer agrees with CLOCK_MONOTONIC (the TSC jumped since it
    // was made) is re-anchored now, said once, and counted in the region.
    if (g_cal.source == ClockSource::tsc && g_shared != nullptr) {
      const auto off = std::chrono::abs(offset_from_monotonic());
      if (off > std::chrono::nanoseconds(kStepNs) && resync_shared(g_shared, true))
        std::fprintf(stderr, "reflex: the shared TSC calibration was %.3f s off CLOCK_MONOTONIC (the TSC jumped); re-anchored\n",
                     std::chrono::duration<double>(off).count());
    }
  });
  resync();
}

namespace {

// Re-anchor the shared conversion at (tsc, mono) with the first calibration's rate, and restart
// the long baseline there. Under the resync lock.
void step_locked(SharedCalibration* s, std::uint64_t tsc, std::int64_t mono) {
  s->first.tsc_anchor = tsc;
  s->first.mono_anchor_ns = mono;
  const Params q = params_from(s->first);  // as a fresh calibration at this point would start
  g_params->write(&q, sizeof q);
  s->steps.fetch_add(1, std::memory_order_relaxed);
}

/// One resync of the shared conversion (at most 5 Hz unless forced); true if it had to step.
bool resync_shared(SharedCalibration* s, bool force) {
  if (!force && mono_ns() - s->last_resync_ns.load(std::memory_order_relaxed) < 200'000'000) return false;  // at most 5 Hz
  std::uint64_t tsc = 0;
  std::int64_t mono = 0;
  sample(tsc, mono);
  std::uint32_t expected = 0;
  if (!s->resync_lock.compare_exchange_strong(expected, 1, std::memory_order_acquire)) return false;
  Params p{};
  g_params->read(&p, sizeof p);
  const std::int64_t now_ns = convert(p, tsc);  // what Clock says now: continuity point
  const double err_ns = static_cast<double>(mono - now_ns);  // > 0: Clock is behind CLOCK_MONOTONIC
  const bool jump = std::abs(err_ns) > static_cast<double>(kStepNs) || tsc <= s->first.tsc_anchor;
  if (jump) {
    step_locked(s, tsc, mono);
  } else {
    // Base rate over the longest baseline we have (the first calibration to now): tracks the
    // kernel's slewing of CLOCK_MONOTONIC and shrinks the calibration error as uptime grows.
    const double ns_per_tick = static_cast<double>(mono - s->first.mono_anchor_ns) /
                               static_cast<double>(tsc - s->first.tsc_anchor);
    const double slew = std::clamp(err_ns / static_cast<double>(kSlewHorizonNs), -kMaxSlew, kMaxSlew);
    Params q{};
    q.tsc_anchor = tsc;
    q.ns_anchor = now_ns;
    q.mult_base = static_cast<std::uint64_t>(ns_per_tick * 4294967296.0);
    q.mult_slew = static_cast<std::uint64_t>(ns_per_tick * (1.0 + slew) * 4294967296.0);
    q.slew_end_tsc = tsc + static_cast<std::uint64_t>(static_cast<double>(kSlewHorizonNs) / ns_per_tick);
    q.slew_end_ns = now_ns + static_cast<std::int64_t>(static_cast<double>(kSlewHorizonNs) * (1.0 + slew));
    g_params->write(&q, sizeof q);
  }
  s->last_resync_ns.store(mono, std::memory_order_relaxed);
  s->resync_lock.store(0, std::memory_order_release);
  return jump;
}

}  // namespace

void Clock::resync() {
  if (!g_ready.load(std::memory_order_acquire)) init();
  if (g_cal.source != ClockSource::tsc || g_shared == nullptr) return;
  (void)resync_shared(g_shared, false);
}

Duration Clock::offset_from_monotonic() noexcept {
  return now() - monotonic_now();
}

const ClockCalibration& Clock::calibration() noexcept {
  if (!g_ready.load(std::memory_order_acquire)) init();
  return g_cal;
}

Clock::time_point Clock::now() noexcept {
  if (!g_ready.load(std::memory_order_acquire)) [[unlikely]]
    init();
  if (g_cal.source == ClockSource::tsc) {
    Params p;
    g_params->read(&p, sizeof p);  // seqlock read: a few ns, never blocks the resync writer
    return time_point(duration(convert(p, __rdtsc())));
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
  Params p;
  g_params->read(&p, sizeof p);
  return TimePoint(Duration(convert(p, t.count)));
}

}  // namespace reflex
