// Executive implementation. Ownership: Executive::Impl owns the shm region, the per-task state
// (context, scratch, ring and cell handles) and the threads. Each task thread is the only writer
// of its stats cell and the only producer of its trace ring; Impl only reads them.
#include "rt/executive/executive.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <atomic>
#include <cstring>
#include <latch>
#include <optional>
#include <sstream>
#include <thread>

#include "shared/layout.hpp"
#include "shared/shm_region.hpp"

namespace reflex::exec {

namespace {

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s.empty() ? "(none)" : s;
}

}  // namespace

struct Task {
  TaskConfig cfg;
  const ModuleDesc* mod = nullptr;
  EventSource* event = nullptr;
  std::vector<std::byte> scratch;
  TaskContext ctx;
  bool inited = false;
  std::uint16_t slot = 0;
  std::optional<ActivationLog> log;                // written by the task thread only
  std::optional<ActivationLog> reader;             // stats readers and try_pop_trace
  std::uint16_t process = 0;                       // ActivationRecord::process
  std::uint64_t event_base = 0;                    // event counter when the thread became ready
  std::thread thread;
  std::optional<Error> thread_error;               // set by the thread before it counts down `ready`
  bool best_effort = false;
};

struct Executive::Impl {
  ExecutiveConfig cfg;
  std::optional<rt::Hygiene> hygiene;
  std::optional<shm::Region> region;
  std::vector<std::unique_ptr<Task>> tasks;
  std::atomic<bool> stop{false};
  std::atomic<std::uint32_t> go{0};  // 0: wait, 1: run, 2: abort before the first activation
  TimePoint origin{};
  std::optional<std::latch> ready;
  bool started = false;

  ExecHeader* header() const noexcept { return static_cast<ExecHeader*>(region->payload()); }

  void thread_main(Task& t);
  void run_periodic(Task& t);
  void run_event(Task& t);
  void activate(Task& t, const Activation& a, bool overrun) noexcept;
  Result<void> create_region(std::size_t cap);
  Result<void> init_modules();
};

Executive::Executive(std::unique_ptr<Impl> impl) noexcept : impl_(std::move(impl)) {}

namespace {

/// One task's config checked and completed (its CPU, its deadline), its module and event found.
Result<std::unique_ptr<Task>> make_task(const ExecutiveConfig& cfg, std::size_t i, const EventMap& events, long ncpu) {
  TaskConfig tc = cfg.tasks[i];
  const std::string where = cfg.source + ": executive.tasks[" + std::to_string(i) + "] (" + tc.name + ")";
  if (tc.name.empty() || tc.name.size() >= kNameLen)
    return fail(Errc::invalid_argument, where + ".name: must be 1.." + std::to_string(kNameLen - 1) + " characters");
  for (std::size_t j = 0; j < i; ++j)
    if (cfg.tasks[j].name == tc.name) return fail(Errc::invalid_argument, where + ".name: duplicate task name");
  auto t = std::make_unique<Task>();
  t->mod = ModuleRegistry::find(tc.module);
  if (!t->mod)
    return fail(Errc::not_found, where + ".module: \"" + tc.module + "\" is not a registered module (registered: " +
                                     join(ModuleRegistry::names()) + "; link the module's object into this program)");
  if (tc.priority < 1 || tc.priority > 99)
    return fail(Errc::invalid_argument, where + ".priority: " + std::to_string(tc.priority) + " is outside SCHED_FIFO's 1..99");
  if (tc.cpu < 0) tc.cpu = cfg.rt_cpu;
  if (tc.cpu >= ncpu) return fail(Errc::invalid_argument, where + ".cpu: CPU " + std::to_string(tc.cpu) + " does not exist");
  if (tc.release == ReleaseKind::periodic) {
    if (tc.period <= Duration::zero()) return fail(Errc::invalid_argument, where + ".period_ms: must be > 0 for a periodic task");
    if (tc.deadline == Duration::zero()) tc.deadline = tc.period;
  } else {
    auto it = events.find(tc.event);
    if (it == events.end() || it->second == nullptr) {
      std::vector<std::string> names;
      for (const auto& [k, v] : events) names.push_back(k);
      return fail(Errc::not_found, where + ".event: \"" + tc.event + "\" is not an event source of this program (known: " +
                                       join(names) + ")");
    }
    t->event = it->second;
    if (tc.deadline == Duration::zero()) tc.deadline = tc.watchdog;
  }
  t->cfg = std::move(tc);
  t->slot = static_cast<std::uint16_t>(i);
  return t;
}

}  // namespace

/// The shm region: header, then per task its activation log (unless the host gave one).
Result<void> Executive::Impl::create_region(std::size_t cap) {
  std::size_t own_logs = 0;
  for (const auto& t : tasks) own_logs += !t->cfg.log;
  const std::size_t payload = align64(sizeof(ExecHeader)) + own_logs * ActivationLog::bytes_for(cap);
  (void)shm::Region::unlink(cfg.shm_name);
  auto r = shm::Region::create(cfg.shm_name, kExecKind, kExecLayoutVersion, payload);
  if (!r) return Unexpected<Error>{r.error()};
  region.emplace(std::move(*r));
  auto* base = static_cast<std::byte*>(region->payload());
  auto* h = new (base) ExecHeader{};
  h->task_count = static_cast<std::uint32_t>(tasks.size());
  h->trace_capacity = static_cast<std::uint32_t>(cap);
  h->pid = static_cast<std::int32_t>(::getpid());
  h->best_effort = hygiene->report().best_effort() ? 1 : 0;
  h->strict = cfg.strict ? 1 : 0;
  std::size_t off = align64(sizeof(ExecHeader));
  for (auto& t : tasks) {
    auto& s = h->tasks[t->slot];
    copy_name(s.name, t->cfg.name);
    copy_name(s.module, t->cfg.module);
    s.priority = t->cfg.priority;
    s.cpu = t->cfg.cpu;
    s.release = static_cast<std::uint8_t>(t->cfg.release);
    s.period = t->cfg.period;
    s.deadline = t->cfg.deadline;
    s.watchdog = t->cfg.watchdog;
    t->process = static_cast<std::uint16_t>(t->cfg.record_process >= 0 ? t->cfg.record_process : t->slot);
    if (t->cfg.log) {  // the host's log: it collects and reads it
      t->log = t->cfg.log;
      t->reader = t->cfg.log;
      continue;
    }
    s.log_offset = off;
    s.log_bytes = ActivationLog::bytes_for(cap);
    auto log = ActivationLog::create(base + off, s.log_bytes, cap);
    if (!log) return fail(Errc::invalid_argument, "activation log layout: internal error");
    t->log.emplace(*log);
    t->reader.emplace(*log);
    off += s.log_bytes;
  }
  return {};
}

/// Module init entries, as insmod ran them: may allocate, may fail.
Result<void> Executive::Impl::init_modules() {
  for (auto& t : tasks) {
    t->scratch.assign(t->cfg.scratch_bytes, std::byte{0});
    t->ctx.task_name = t->cfg.name;
    t->ctx.module_name = t->mod->name;
    t->ctx.period = t->cfg.period;
    t->ctx.priority = t->cfg.priority;
    t->ctx.params = &t->cfg.params;
    t->ctx.host = t->cfg.host;
    t->ctx.scratch = std::span<std::byte>(t->scratch);
    if (t->mod->init) {
      const int rc = t->mod->init(t->ctx);
      if (rc != 0)
        return fail(Errc::invalid_argument, cfg.source + ": task " + t->cfg.name + ": module " + t->cfg.module +
                                                " init failed with code " + std::to_string(rc) +
                                                (rc > 0 ? std::string(" (") + std::strerror(rc) + ")" : ""));
    }
    t->inited = true;
  }
  return {};
}

Result<std::unique_ptr<Executive>> Executive::create(ExecutiveConfig cfg, const EventMap& events) {
  auto impl = std::make_unique<Impl>();
  const std::string& src = cfg.source;
  if (cfg.tasks.empty()) return fail(Errc::invalid_argument, src + ": executive.tasks: no tasks configured");
  if (cfg.tasks.size() > kMaxTasks)
    return fail(Errc::invalid_argument, src + ": executive.tasks: " + std::to_string(cfg.tasks.size()) +
                                            " tasks, at most " + std::to_string(kMaxTasks));
  const auto cap = cfg.trace_capacity;
  if (cap < 2 || (cap & (cap - 1)) != 0)
    return fail(Errc::invalid_argument, src + ": executive.trace_capacity: " + std::to_string(cap) + " is not a power of two >= 2");
  const long ncpu = sysconf(_SC_NPROCESSORS_ONLN);
  if (cfg.rt_cpu < 0) cfg.rt_cpu = static_cast<int>(ncpu - 1);
  if (cfg.rt_cpu >= ncpu)
    return fail(Errc::invalid_argument, src + ": executive.rt_cpu: CPU " + std::to_string(cfg.rt_cpu) +
                                            " does not exist (" + std::to_string(ncpu) + " online)");
  for (std::size_t i = 0; i < cfg.tasks.size(); ++i) {
    auto t = make_task(cfg, i, events, ncpu);
    if (!t) return Unexpected<Error>{t.error()};
    impl->tasks.push_back(std::move(*t));
  }
  // The one clock every record is stamped with: calibrated now, not lazily in a task thread.
  Clock::init();
  // Process-wide hygiene first: mlockall(MCL_FUTURE) then covers everything allocated below.
  rt::HygieneOptions ho;
  ho.setup.priority = 0;  // each task thread sets its own priority
  ho.setup.lock_memory = cfg.lock_memory;
  ho.hold_dma_latency = cfg.hold_dma_latency;
  ho.strict = cfg.strict;
  auto hy = rt::Hygiene::enter(ho);
  if (!hy) return Unexpected<Error>{hy.error()};
  impl->hygiene.emplace(std::move(*hy));
  impl->cfg = std::move(cfg);
  if (auto r = impl->create_region(cap); !r) return Unexpected<Error>{r.error()};
  if (auto r = impl->init_modules(); !r) return Unexpected<Error>{r.error()};
  return std::unique_ptr<Executive>(new Executive(std::move(impl)));
}

Executive::~Executive() {
  if (!impl_) return;
  stop();
  for (auto& t : impl_->tasks)
    if (t->inited && t->mod->cleanup) t->mod->cleanup(t->ctx);
  if (impl_->region) (void)shm::Region::unlink(impl_->cfg.shm_name);
}

Result<void> Executive::start() {
  auto& im = *impl_;
  if (im.started) return fail(Errc::busy, "executive already started");
  im.started = true;
  im.ready.emplace(static_cast<std::ptrdiff_t>(im.tasks.size()));
  for (auto& t : im.tasks) {
    Task* tp = t.get();
    t->thread = std::thread([&im, tp] { im.thread_main(*tp); });
  }
  im.ready->wait();
  bool degraded = im.hygiene->report().best_effort();
  for (auto& t : im.tasks) {
    if (t->thread_error) {
      im.go.store(2, std::memory_order_release);
      im.go.notify_all();
      for (auto& u : im.tasks) u->thread.join();
      return Unexpected<Error>{*t->thread_error};
    }
    degraded = degraded || t->best_effort;
  }
  im.header()->best_effort = degraded ? 1 : 0;
  im.origin = monotonic_now() + im.cfg.start_delay;
  im.header()->started = im.origin;
  im.header()->running = 1;
  // Release pairs with the threads' acquire load of go: they read origin after seeing 1.
  im.go.store(1, std::memory_order_release);
  im.go.notify_all();
  return {};
}

void Executive::stop() {
  auto& im = *impl_;
  if (!im.started) return;
  im.stop.store(true, std::memory_order_relaxed);
  for (auto& t : im.tasks)
    if (t->thread.joinable()) t->thread.join();
  im.header()->running = 0;
  im.started = false;
}

void Executive::Impl::thread_main(Task& t) {
  rt::RtSetup s;
  s.priority = t.cfg.priority;
  s.cpus = {t.cfg.cpu};
  s.lock_memory = false;  // process-wide, done in create()
  s.strict = cfg.strict;
  auto st = rt::apply(s);
  if (!st) {
    t.thread_error = Error{st.error().code, "task " + t.cfg.name + ": " + st.error().message};
  } else {
    t.best_effort = st->best_effort();
    rt::prefault_stack(64 * 1024);
  }
  header()->tasks[t.slot].best_effort = t.best_effort ? 1 : 0;
  // Events count from here: a signal made after start() returns is never missed.
  if (t.event) t.event_base = t.event->current();
  ready->count_down();
  // Acquire pairs with start()'s release store.
  std::uint32_t g;
  while ((g = go.load(std::memory_order_acquire)) == 0) go.wait(0, std::memory_order_acquire);
  if (g != 1 || t.thread_error) return;
  if (cfg.hooks.enter) cfg.hooks.enter(t.cfg.name.c_str());
  if (t.cfg.release == ReleaseKind::periodic)
    run_periodic(t);
  else
    run_event(t);
  if (cfg.hooks.leave) cfg.hooks.leave(t.cfg.name.c_str());
}

void Executive::Impl::activate(Task& t, const Activation& a, bool overrun) noexcept {
  ActivationRecord r{};
  r.release = a.release;
  r.start = a.start;
  r.index = a.index;
  r.kind = static_cast<std::uint8_t>(a.kind);
  r.event_seq = a.event_seq;
  r.skipped_activations = static_cast<std::uint32_t>(std::min<std::uint64_t>(a.missed, UINT32_MAX));
  r.process = t.process;
  if (overrun) r.flags = static_cast<std::uint16_t>(r.flags | kActOverrun);
  if (a.kind == ActivationKind::watchdog) r.flags = static_cast<std::uint16_t>(r.flags | kActWatchdog);
  t.ctx.record = &r;
  t.mod->body(t.ctx, a);
  t.ctx.record = nullptr;
  r.end = Clock::now();
  // The deadline counts from the release as the body left it (it may move it to the frame's arrival).
  if (t.cfg.deadline > Duration::zero()) r.deadline = r.release + t.cfg.deadline;
  t.log->record(r);
}

void Executive::Impl::run_periodic(Task& t) {
  rt::PeriodicTimer timer(origin + t.cfg.offset, t.cfg.period, t.cfg.overrun);
  std::uint64_t index = 0;
  while (!stop.load(std::memory_order_relaxed)) {
    const rt::WaitResult w = timer.wait_next();
    if (stop.load(std::memory_order_relaxed)) break;
    Activation a;
    a.index = index++;
    a.kind = ActivationKind::periodic;
    a.release = w.release;
    a.start = Clock::now();
    a.missed = w.missed;
    activate(t, a, w.late());
  }
}

void Executive::Impl::run_event(Task& t) {
  // Without a watchdog the wait still wakes every kStopPoll to notice stop(); those wake-ups
  // are not activations.
  constexpr Duration kStopPoll = std::chrono::milliseconds(50);
  const bool has_watchdog = t.cfg.watchdog > Duration::zero();
  std::uint64_t last = t.event_base;
  TimePoint watchdog_at = origin + (has_watchdog ? t.cfg.watchdog : Duration::zero());
  std::uint64_t index = 0;
  while (!stop.load(std::memory_order_relaxed)) {
    const TimePoint now0 = monotonic_now();
    TimePoint wake = now0 + kStopPoll;
    if (has_watchdog && watchdog_at < wake) wake = watchdog_at;
    const EventWait e = t.event->wait(last, wake);
    const TimePoint now = monotonic_now();
    if (stop.load(std::memory_order_relaxed)) break;
    Activation a;
    std::uint64_t coalesced = 0;
    if (e.status == WaitStatus::signalled) {
      // ShmEvent carries no stamp: the release is when the wait returned.
      coalesced = static_cast<std::uint32_t>(e.seq - last) - 1u;  // events that arrived while busy
      last = e.seq;
      a.kind = ActivationKind::event;
      a.release = now;
      a.event_seq = e.seq;
      if (has_watchdog) watchdog_at = now + t.cfg.watchdog;
    } else if (has_watchdog && now >= watchdog_at) {
      a.kind = ActivationKind::watchdog;
      a.release = watchdog_at;
      a.event_seq = last;
      watchdog_at += t.cfg.watchdog;
      if (watchdog_at <= now) watchdog_at = now + t.cfg.watchdog;  // do not fire a burst after a stall
    } else {
      continue;  // stop poll
    }
    a.index = index++;
    a.start = Clock::now();
    a.missed = coalesced;
    activate(t, a, coalesced != 0);
  }
}

const rt::HygieneReport& Executive::hygiene() const noexcept { return impl_->hygiene->report(); }
bool Executive::best_effort() const noexcept { return impl_->header()->best_effort != 0; }
std::size_t Executive::task_count() const noexcept { return impl_->tasks.size(); }
const TaskConfig& Executive::task_config(std::size_t i) const noexcept { return impl_->tasks[i]->cfg; }
ActivationStats Executive::stats(std::size_t i) const noexcept {
  ActivationStats s{};
  (void)impl_->tasks[i]->reader->read_stats(s);
  return s;
}
bool Executive::try_pop_trace(std::size_t i, ActivationRecord& out) noexcept { return impl_->tasks[i]->reader->try_pop(out); }
TimePoint Executive::origin() const noexcept { return impl_->origin; }
const std::string& Executive::shm_name() const noexcept { return impl_->cfg.shm_name; }

std::string format_stats_table(const std::vector<std::string>& names, const std::vector<ActivationStats>& stats) {
  std::ostringstream o;
  char buf[256];
  std::snprintf(buf, sizeof buf, "%-16s %8s %8s %8s %8s %10s %10s %10s %10s %10s\n", "task", "act", "overrun", "miss",
                "watchdog", "resp_avg", "resp_max", "lat_avg", "lat_max", "inter_avg");
  o << buf;
  for (std::size_t i = 0; i < names.size() && i < stats.size(); ++i) {
    const auto& s = stats[i];
    std::snprintf(buf, sizeof buf, "%-16s %8llu %8llu %8llu %8llu %8.3fms %8.3fms %8.3fms %8.3fms %8.3fms\n",
                  names[i].c_str(), static_cast<unsigned long long>(s.activations),
                  static_cast<unsigned long long>(s.overruns), static_cast<unsigned long long>(s.deadline_misses),
                  static_cast<unsigned long long>(s.watchdog), s.response.mean_ns() / 1e6, s.response.max_ns() / 1e6,
                  s.latency.mean_ns() / 1e6, s.latency.max_ns() / 1e6, s.interval.mean_ns() / 1e6);
    o << buf;
  }
  return o.str();
}

}  // namespace reflex::exec
