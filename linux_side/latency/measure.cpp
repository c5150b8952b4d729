// reflex-latency's measuring threads (see measure.hpp).
#include "linux_side/latency/measure.hpp"

#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <ctime>
#include <latch>
#include <optional>
#include <thread>

#include "rt/periodic.hpp"
#include "rtai_lxrt.h"
#include "rt/sched.hpp"

namespace reflex::latency {

namespace {

std::string rfc2822_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, "%a, %d %b %Y %H:%M:%S +0000", &tm);
  return buf;
}

// The live part of a thread's numbers, read by the display while the thread runs.
struct alignas(64) Live {
  std::atomic<unsigned long> cycles{0};
  std::atomic<long> min{0}, act{0}, max{0};
  std::atomic<long long> sum{0};
  std::atomic<bool> done{false};
};

// --api=rtai: the measuring thread becomes an RTAI task (RTAI priority 0 is the highest: Linux FIFO
// priority p is RTAI 99 - p) and, with a priority, hard real time. Null (and `err` set) on failure.
RT_TASK* rtai_enter(const Options& o, int cpu, std::optional<Error>& err) {
  const int mask = cpu >= 0 ? (1 << cpu) : 0xFF;
  RT_TASK* task = rt_task_init_schmod(0, o.priority > 0 ? 99 - o.priority : 99, 0, 0,
                                      o.priority > 0 ? SCHED_FIFO : SCHED_OTHER, mask);
  if (!task) err = Error{Errc::permission_denied, "rt_task_init_schmod failed (see its message above)"};
  else if (o.priority > 0) rt_make_hard_real_time();
  return task;
}

// --api=rtai's measuring loop: the task's own periodic timer, RTAI counts (TSC ticks). RTAI's
// semantics: make_periodic(start) waits until `start` and the first release is start + period, so
// start = the common origin (in counts) gives the core loop's first release. Overruns are skipped
// (the release measured is the newest passed one), as the core loop does. No allocation.
template <class Record>
void rtai_measure(RT_TASK* task, long interval_us, std::int64_t origin_ns, const std::atomic<bool>& halt,
                  unsigned long loops, const unsigned long& cycles, std::uint64_t& overruns, Record&& record) {
  const RTIME period = nano2count(static_cast<RTIME>(interval_us) * 1000);
  const RTIME now_c = rt_get_time();
  const std::int64_t now_ns = monotonic_now().time_since_epoch().count();
  const RTIME start = now_c + nano2count(origin_ns - now_ns);
  rt_task_set_overrun_policy(task, RT_OVERRUN_SKIP);
  rt_task_make_periodic(task, start, period);
  while (!halt.load(std::memory_order_relaxed) && (loops == 0 || cycles < loops)) {
    const RTIME release = next_period();
    unsigned long missed = 0;
    rt_task_wait_period_overruns(&missed);
    const RTIME now = rt_get_time();  // the task body starts here
    RTIME rel = release;
    if (missed > 1) rel += static_cast<RTIME>(missed - 1) * period;  // skip: released for the newest passed one
    overruns += missed > 1 ? missed - 1 : 0;
    record(Duration(count2nano(now - rel)));
  }
}

}  // namespace

double ThreadResult::overhead_p99_ns() const {
  const long b = percentile_us(overhead_hist, 0, 0.99);
  return b < 0 ? overhead.max_ns() : static_cast<double>(b) * 10.0;
}

HistogramDump RunResult::histogram() const {
  HistogramDump h;
  h.buckets = static_cast<std::size_t>(histogram_us);
  for (const auto& t : threads) {
    std::vector<std::uint64_t> c(t.fine.begin(), t.fine.begin() + static_cast<long>(std::min(h.buckets, t.fine.size())));
    c.resize(h.buckets, 0);
    std::uint64_t total = 0;
    for (auto v : c) total += v;
    h.counts.push_back(std::move(c));
    h.total.push_back(total);
    h.min_us.push_back(t.summary.min_us);
    h.avg_us.push_back(t.summary.avg_us);
    h.max_us.push_back(t.summary.max_us);
    h.overflows.push_back(t.overflow_count);
    h.overflow_cycles.push_back(t.overflow_cycles);
    h.overflow_others.push_back(t.overflow_count - t.overflow_cycles.size());
  }
  return h;
}

namespace {

// What the measuring threads and the supervising one share for one run.
struct RunShared {
  const Options& o;
  RunResult& res;
  std::vector<Live>& live;
  std::vector<std::optional<Error>>& errors;
  std::latch ready;
  std::atomic<std::uint32_t> go{0};  // 0 wait, 1 measure, 2 abandon (another thread failed)
  std::atomic<std::int64_t> origin_ns{0};
  std::atomic<bool> halt{false};
};

// One sample: latency as the task body sees it (no allocation: fixed arrays, reserved vectors).
struct Recorder {
  ThreadResult& t;
  Live& lv;
  std::uint64_t hmax;
  long long sum = 0;
  long mn = 0, mx = 0;
  unsigned long cycles = 0;
  void operator()(Duration lat) noexcept {
    const long us = static_cast<long>(lat.count() / 1000);
    if (cycles == 0 || us < mn) mn = us;
    if (cycles == 0 || us > mx) mx = us;
    sum += us;
    if (us >= 0 && static_cast<std::size_t>(us) < t.fine.size()) ++t.fine[static_cast<std::size_t>(us)];
    else ++t.fine_overflow;
    if (hmax && static_cast<std::uint64_t>(std::max(0L, us)) >= hmax) {
      if (t.overflow_cycles.size() < hmax) t.overflow_cycles.push_back(cycles);  // reserved: no allocation
      ++t.overflow_count;
    }
    ++cycles;
    lv.cycles.store(cycles, std::memory_order_relaxed);
    lv.act.store(us, std::memory_order_relaxed);
    lv.min.store(mn, std::memory_order_relaxed);
    lv.max.store(mx, std::memory_order_relaxed);
    lv.sum.store(sum, std::memory_order_relaxed);
  }
};

// Per-thread results laid out before any thread starts (the measuring loop allocates nothing).
Result<void> prepare_threads(const Options& o, RunResult& res) {
  const auto n = static_cast<std::size_t>(o.threads);
  res.threads.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    auto& t = res.threads[i];
    t.summary.index = static_cast<int>(i);
    t.summary.priority = o.priority;
    t.summary.interval_us = o.interval_us + static_cast<long>(i) * o.distance_us;
    if (o.affinity) t.cpu = o.cpus.empty() ? static_cast<int>(i) : o.cpus[i % o.cpus.size()];
    t.fine.assign(kFineBuckets, 0);
    t.overhead_hist.assign(1000, 0);
    t.overflow_cycles.reserve(static_cast<std::size_t>(o.histogram_us));
  }
  const long ncpu = sysconf(_SC_NPROCESSORS_ONLN);
  for (auto& t : res.threads)
    if (t.cpu >= ncpu) return fail(Errc::invalid_argument, "-a: CPU " + std::to_string(t.cpu) + " does not exist");
  return {};
}

// The measuring thread's real-time setup (priority, CPU, RTAI task with --api=rtai); errors go
// to `err`. Returns the RTAI task or null.
RT_TASK* enter_rt(const Options& o, ThreadResult& t, std::optional<Error>& err) {
  RT_TASK* rtai_task = o.api == "rtai" ? rtai_enter(o, t.cpu, err) : nullptr;
  rt::RtSetup s;
  s.priority = o.priority;
  if (t.cpu >= 0) s.cpus = {t.cpu};
  s.lock_memory = false;  // process-wide, done by Hygiene::enter
  s.strict = o.strict;
  if (rtai_task) s.priority = 0;  // already done by the RTAI layer; apply() only reports
  auto st = rt::apply(s);
  if (st && rtai_task && o.priority > 0) {
    sched_param sp{};
    int pol = 0;
    pthread_getschedparam(pthread_self(), &pol, &sp);
    if (pol != SCHED_FIFO) st->warnings.push_back("rt_make_hard_real_time did not get SCHED_FIFO (see its message above)");
  }
  if (!st) {
    err = st.error();
  } else {
    t.warnings = st->warnings;
    t.best_effort = st->best_effort();
  }
  t.summary.tid = static_cast<int>(::syscall(SYS_gettid));
  return rtai_task;
}

// The core measuring loop (clock_nanosleep on absolute releases, as cyclictest).
// No allocation, no lock, no log.
void measure_core(RunShared& sh, ThreadResult& t, Recorder& record) {
  const Duration interval = std::chrono::microseconds(t.summary.interval_us);
  rt::PeriodicTimer timer(TimePoint(Duration(sh.origin_ns.load(std::memory_order_relaxed))) + interval, interval,
                          rt::OverrunPolicy::catch_up);
  while (!sh.halt.load(std::memory_order_relaxed) && (sh.o.loops == 0 || record.cycles < sh.o.loops)) {
    const rt::WaitResult w = timer.wait_next();
    const TimePoint body = monotonic_now();  // the task body starts here
    const auto ovh = body - w.woke;
    t.overhead.add(ovh);
    const auto ob = static_cast<std::size_t>(std::max<std::int64_t>(0, ovh.count()) / 10);
    if (ob < t.overhead_hist.size()) ++t.overhead_hist[ob];
    record(body - w.release);
    // cyclictest: after a late wake-up, the next sleep is for a release still in the future.
    t.overruns += timer.skip_passed(monotonic_now());
  }
}

// One measuring thread, from its setup to its summary.
void measuring_thread(RunShared& sh, std::size_t i) {
  auto& t = sh.res.threads[i];
  auto& lv = sh.live[i];
  RT_TASK* rtai_task = enter_rt(sh.o, t, sh.errors[i]);
  rt::prefault_stack(64 * 1024);
  sh.ready.count_down();
  std::uint32_t g;
  while ((g = sh.go.load(std::memory_order_acquire)) == 0) sh.go.wait(0, std::memory_order_acquire);
  if (g != 1) {
    if (rtai_task) rt_task_delete(rtai_task);
    return;
  }
  Recorder record{t, lv, static_cast<std::uint64_t>(sh.o.histogram_us)};
  if (rtai_task != nullptr) {
    rtai_measure(rtai_task, t.summary.interval_us, sh.origin_ns.load(std::memory_order_relaxed), sh.halt, sh.o.loops,
                 record.cycles, t.overruns, record);
    rt_task_delete(rtai_task);
  } else {
    measure_core(sh, t, record);
  }
  // cyclictest: the first thread to reach -l loops ends the whole run.
  if (sh.o.loops != 0 && record.cycles >= sh.o.loops) sh.halt.store(true, std::memory_order_relaxed);
  t.summary.cycles = record.cycles;
  t.summary.min_us = record.mn;
  t.summary.max_us = record.mx;
  t.summary.act_us = lv.act.load(std::memory_order_relaxed);
  const auto c = static_cast<long long>(record.cycles);
  t.summary.avg_us = c ? static_cast<long>(record.sum / c) : 0;
  t.avg_exact_us = c ? static_cast<double>(record.sum) / static_cast<double>(c) : 0.0;
  lv.done.store(true, std::memory_order_release);
}

// The live numbers for the display (only fields fixed before the start are read from res).
std::vector<ThreadSummary> snapshot(const Options& o, const RunResult& res, const std::vector<Live>& live) {
  std::vector<ThreadSummary> v;
  for (std::size_t i = 0; i < live.size(); ++i) {
    ThreadSummary s;
    s.index = static_cast<int>(i);
    s.tid = res.threads[i].summary.tid;
    s.priority = o.priority;
    s.interval_us = o.interval_us + static_cast<long>(i) * o.distance_us;
    const auto c = live[i].cycles.load(std::memory_order_relaxed);
    s.cycles = c;
    s.min_us = live[i].min.load(std::memory_order_relaxed);
    s.act_us = live[i].act.load(std::memory_order_relaxed);
    s.max_us = live[i].max.load(std::memory_order_relaxed);
    s.avg_us = c ? static_cast<long>(live[i].sum.load(std::memory_order_relaxed) / static_cast<long long>(c)) : 0;
    v.push_back(s);
  }
  return v;
}

// Until every thread is done: end the run on a stop or after the duration, show progress.
void supervise(RunShared& sh, const std::atomic<bool>& stop, const ProgressFn& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  for (;;) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    bool all_done = true;
    for (auto& lv : sh.live) all_done = all_done && lv.done.load(std::memory_order_acquire);
    if (all_done) break;
    if (stop.load() || (sh.o.duration.count() > 0 && std::chrono::steady_clock::now() - t0 >= sh.o.duration))
      sh.halt.store(true, std::memory_order_relaxed);
    if (progress) progress(snapshot(sh.o, sh.res, sh.live));
  }
}

// The run's real-time verdict from every thread's setup.
void conclude(const Options& o, RunResult& res) {
  res.end_time = rfc2822_now();
  res.best_effort = res.rt.best_effort();
  for (auto& t : res.threads) {
    res.best_effort = res.best_effort || t.best_effort;
    for (auto& w : t.warnings) res.rt.status.warnings.push_back("T:" + std::to_string(t.summary.index) + ": " + w);
  }
  if (o.priority > 0) {
    bool all_fifo = true;
    for (auto& t : res.threads) all_fifo = all_fifo && !t.best_effort;
    res.rt.status.fifo = all_fifo;
    res.rt.status.priority = all_fifo ? o.priority : 0;
  }
  res.rt.status.pinned = o.affinity;
}

}  // namespace

Result<RunResult> run(const Options& o, const std::atomic<bool>& stop, const ProgressFn& progress) {
  RunResult res;
  res.histogram_us = o.histogram_us;
  rt::HygieneOptions ho;
  ho.setup.priority = 0;
  ho.setup.lock_memory = o.mlockall;
  ho.hold_dma_latency = true;
  ho.strict = o.strict;
  auto hy = rt::Hygiene::enter(ho);
  if (!hy) return Unexpected<Error>{hy.error()};
  res.rt = hy->report();
  if (auto p = prepare_threads(o, res); !p) return Unexpected<Error>{p.error()};

  const auto n = static_cast<std::size_t>(o.threads);
  std::vector<Live> live(n);
  std::vector<std::optional<Error>> errors(n);
  RunShared sh{o, res, live, errors, std::latch(static_cast<std::ptrdiff_t>(n) + 1)};
  std::vector<std::thread> threads;
  res.start_time = rfc2822_now();
  for (std::size_t i = 0; i < n; ++i) threads.emplace_back([&sh, i] { measuring_thread(sh, i); });
  if (o.api == "rtai") {
    rt_set_oneshot_mode();
    start_rt_timer(0);
  }
  sh.ready.count_down();
  sh.ready.wait();
  for (std::size_t i = 0; i < n; ++i) {
    if (errors[i]) {
      sh.go.store(2, std::memory_order_release);
      sh.go.notify_all();
      for (auto& th : threads) th.join();
      return Unexpected<Error>{*errors[i]};
    }
  }
  sh.origin_ns.store((monotonic_now() + std::chrono::milliseconds(1)).time_since_epoch().count(), std::memory_order_relaxed);
  sh.go.store(1, std::memory_order_release);
  sh.go.notify_all();
  supervise(sh, stop, progress);
  for (auto& th : threads) th.join();
  conclude(o, res);
  return res;
}

}  // namespace reflex::latency
