// The supervisor (see supervisor.hpp): one thread, asleep in poll() on a signalfd until a signal,
// a child's exit or its next deadline (the 100 ms tick, a restart back-off, the end of
// --duration). A run is: prepare the regions, start the children, wait until they are ready,
// release the cameras, tick until told to stop, stop the children, summarise, remove the regions.
#include "linux_side/pipeline/supervisor.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <cstdio>
#include <memory>
#include <optional>

#include "linux_side/pipeline/children.hpp"
#include "linux_side/pipeline/collector.hpp"
#include "linux_side/pipeline/health.hpp"
#include "linux_side/pipeline/pman_publish.hpp"
#include "linux_side/pipeline/summary.hpp"
#include "shared/frame_pool.hpp"

namespace reflex::pipeline {

namespace {

constexpr auto kTick = std::chrono::milliseconds(100);

/// The shared memory of one run; removed when the run ends (or its preparation fails).
struct Regions {
  ShmNames names;
  std::optional<PipelineShm> shm;
  std::vector<std::unique_ptr<FramePool>> pools;
  std::optional<rtdb::Rtdb> db;
  bool db_created = false;
  std::unique_ptr<PmanPublisher> pman;  // robot.yaml `pman:`: the table published under CAMBADA's API

  ~Regions() {
    pman.reset();
    pools.clear();
    for (const auto& p : names.pools) (void)shm::Region::unlink(p);
    if (shm) (void)shm::Region::unlink(names.pipeline);
    (void)shm::Region::unlink(names.exec);
    if (db && db_created) (void)rtdb::Rtdb::remove(db->region_name());
  }
};

Result<void> create_regions(const RobotConfig& cfg, const std::vector<RuntimeProcess>& table, Regions& r) {
  r.names = shm_names(cfg);
  // Refuse to start over a running instance (a stale one, whose supervisor died, is reclaimed).
  const auto info = shm::Region::inspect(r.names.pipeline);
  if (info.exists && !info.stale)
    return fail(Errc::busy, "instance '" + cfg.instance + "' is already running (supervisor pid " +
                                std::to_string(info.creator_pid) + "): stop it first, or set another `instance:`");
  if (info.exists) {  // a dead instance: its children, regions and stale RTDB values go
    (void)kill_orphans(r.names.pipeline);
    (void)shm::Region::unlink(r.names.pipeline);
    for (const auto& p : r.names.pools) (void)shm::Region::unlink(p);
    (void)shm::Region::unlink(r.names.exec);
    const char* env = std::getenv("REFLEX_RTDB_NAME");
    const std::string db = !r.names.rtdb.empty() ? r.names.rtdb : (env && *env) ? std::string(env) : "reflex.rtdb." + cfg.agent;
    if (const auto di = shm::Region::inspect(db); di.exists && di.stale) {
      std::fprintf(stderr, "reflex-vision: removed the RTDB region %s of a dead run (its values were stale)\n", db.c_str());
      (void)rtdb::Rtdb::remove(db);
    }
  }
  auto shm = PipelineShm::create(cfg, table);
  if (!shm) return fail(shm.error().code, "creating " + r.names.pipeline + ": " + shm.error().message);
  r.shm.emplace(std::move(*shm));
  for (std::size_t c = 0; c < cfg.cameras.size(); ++c) {
    const auto& cc = cfg.cameras[c];
    FramePoolConfig pc;
    pc.max_readers = pool_readers(cfg, static_cast<int>(c));
    pc.slots = cc.pool_slots > 0 ? static_cast<std::uint32_t>(cc.pool_slots) : pc.max_readers + 2;
    pc.width = static_cast<std::uint32_t>(cc.width);
    pc.height = static_cast<std::uint32_t>(cc.height);
    pc.stride = static_cast<std::uint32_t>(cc.width * 2);
    pc.fourcc = static_cast<std::uint32_t>(vision::PixelFormat::yuyv);
    auto p = FramePool::create(r.names.pools[c], pc);
    if (!p) return fail(p.error().code, "frame pool of camera '" + cc.name + "': " + p.error().message);
    r.pools.push_back(std::make_unique<FramePool>(std::move(*p)));
  }
  auto db = open_rtdb(cfg, true);
  if (!db) return fail(db.error().code, "RTDB: " + db.error().message);
  r.db_created = db->created();
  r.db.emplace(std::move(*db));
  if (cfg.pman.enabled && cfg.architecture == Architecture::modular) {
    auto p = PmanPublisher::create(cfg, table, *r.shm);
    if (!p) return Unexpected<Error>{p.error()};
    r.pman = std::move(*p);
  }
  return {};
}

report::Trace trace_header(const RobotConfig& cfg, const std::vector<RuntimeProcess>& table) {
  report::Trace t;
  t.architecture = to_string(cfg.architecture);
  t.note = cfg.file + (cfg.emulate.enabled ? " emulation on" : "") + " seed " + std::to_string(cfg.sim.seed);
  for (const auto& c : cfg.cameras) t.cameras.push_back({c.name, c.period()});
  for (const auto& r : table)
    t.processes.push_back({r.name, r.camera, r.tracker, r.period, r.offset, r.priority, r.kind == RuntimeKind::hard});
  return t;
}

/// One run of the supervisor, in its phases.
class Run {
 public:
  Run(const RunOptions& o, const std::vector<RuntimeProcess>& table, Regions& reg, const VisionAssets* assets)
      : o_(o), cfg_(o.cfg), table_(table), reg_(reg), kids_(o, *reg.shm, reg.pools, assets, sig_),
        collector_(trace_header(cfg_, table), logs(*reg.shm, table.size()), cfg_.trace_memory),
        health_(cfg_, table, *reg.shm, *reg.db) {}

  Result<RunOutcome> run();

 private:
  static std::vector<ActivationLog> logs(PipelineShm& shm, std::size_t n) {
    std::vector<ActivationLog> v;
    for (std::size_t i = 0; i < n; ++i) v.push_back(shm.log(i));
    return v;
  }
  void wait_ready(SteadyTime t_end);
  void tick(SteadyTime now);
  bool finished(SteadyTime now);
  void stop_children();
  void print_status(bool final_line);
  double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(); }

  const RunOptions& o_;
  const RobotConfig& cfg_;
  const std::vector<RuntimeProcess>& table_;
  Regions& reg_;
  SignalWait sig_;
  Children kids_;
  TraceCollector collector_;
  HealthMonitor health_;
  SummaryInputs sum_;
  SteadyTime t0_ = std::chrono::steady_clock::now(), budget_done_{};
  SteadyTime next_tick_{}, last_status_{}, last_sample_{}, last_resync_{};
};

/// Until every process is initialised: crashes during start-up are restarted like later ones (a
/// process given up on is not waited for); a stop signal, --duration or 30 s end the wait with
/// the names of the processes still starting.
void Run::wait_ready(SteadyTime t_end) {
  const auto t_ready = std::chrono::steady_clock::now();
  for (;;) {
    std::string waiting;
    for (std::size_t i = 0; i < table_.size(); ++i) {
      const auto* k = kids_.process_child(static_cast<int>(i));
      if (reg_.shm->process(i).ready.load(std::memory_order_acquire) == 0 && !(k && k->given_up))
        waiting += (waiting.empty() ? "" : ", ") + table_[i].name;
    }
    if (waiting.empty()) return;
    kids_.reap(false);
    const auto now = std::chrono::steady_clock::now();
    kids_.restart_due(now);
    if (!kids_.fatal().empty()) return;
    if (g_stop.load()) sum_.fatal = "stopped during start-up (signal " + std::to_string(g_stop_signal.load()) + ")";
    else if (now >= t_end) sum_.fatal = "--duration ended during start-up";
    else if (now - t_ready > std::chrono::seconds(30)) sum_.fatal = "processes did not get ready within 30 s";
    if (!sum_.fatal.empty()) {
      sum_.fatal += "; still starting: " + waiting;
      return;
    }
    sig_.wait_until(std::min({now + std::chrono::milliseconds(5), kids_.next_restart(), t_end}));
  }
}

void Run::print_status(bool final_line) {
  static const bool tty = ::isatty(2);
  const auto s = health_.status_line(seconds());
  if (tty && !final_line) std::fprintf(stderr, "\r%s\033[K", s.c_str());
  else std::fprintf(stderr, "%s\n", s.c_str());
}

/// The 100 ms tick: collect, sample, health, status, ball samples, clock steering.
void Run::tick(SteadyTime now) {
  collector_.drain();
  if (reg_.pman) reg_.pman->tick();  // PMAN_msgupd on the published table -> the dispatchers
  health_.sample(kids_);
  health_.write_rtdb(kids_);
  if (now - last_sample_ >= std::chrono::milliseconds(500)) {
    sample_balls(*reg_.db, sum_.ball_samples);
    last_sample_ = now;
  }
  // Keep the shared TSC conversion steered onto CLOCK_MONOTONIC: every process stamps with it.
  if (now - last_resync_ >= std::chrono::seconds(1)) {
    Clock::resync();
    ++sum_.clock_resyncs;
    last_resync_ = now;
  }
  if (o_.status_line && now - last_status_ >= cfg_.status_interval) {
    print_status(false);
    last_status_ = now;
  }
}

/// Every camera finished (its frame budget spent, or its recording / video ended) and the last
/// frames had time to be processed.
bool Run::finished(SteadyTime now) {
  bool done = true;
  for (std::size_t c = 0; c < cfg_.cameras.size(); ++c) done &= reg_.shm->camera(c).finished.load() != 0;
  if (done && budget_done_ == SteadyTime{}) budget_done_ = now;
  return done && now - budget_done_ > std::chrono::milliseconds(1500);  // the slowest process may still be busy
}

/// Everyone finishes its current work (the waiters are woken so they notice); SIGTERM after
/// 1.5 s, SIGKILL after 3 s.
void Run::stop_children() {
  auto& h = reg_.shm->header();
  h.stop.store(1, std::memory_order_release);
  for (std::size_t i = 0; i < table_.size(); ++i) reg_.shm->process(i).dispatch.wake.signal();
  for (auto& p : reg_.pools) p->frame_event().signal();
  const auto t_stop = std::chrono::steady_clock::now();
  for (;;) {
    kids_.reap(true);
    collector_.drain();
    if (!kids_.any_alive()) break;
    const auto waited = std::chrono::steady_clock::now() - t_stop;
    if (waited > std::chrono::seconds(3)) kids_.signal_all(SIGKILL);
    else if (waited > std::chrono::milliseconds(1500)) kids_.signal_all(SIGTERM);
    sig_.wait_until(std::chrono::steady_clock::now() + std::chrono::milliseconds(10));
  }
  collector_.drain();
  collector_.close();
  health_.sample(kids_);
  health_.write_rtdb(kids_);
}

Result<RunOutcome> Run::run() {
  if (!o_.trace_file.empty()) {
    std::string err;
    if (!collector_.open_file(o_.trace_file, err)) std::fprintf(stderr, "reflex-vision: %s\n", err.c_str());
  }
  kids_.plan(table_);
  kids_.spawn_all();
  // --duration is the running time once every process is ready; the start-up itself may not
  // take longer than it either.
  const auto run_for = std::chrono::duration_cast<std::chrono::steady_clock::duration>(o_.duration);
  const bool bounded = o_.duration > Duration::zero();
  wait_ready(bounded ? t0_ + run_for : SteadyTime::max());
  auto& h = reg_.shm->header();
  h.frame_budget = o_.frame_budget;
  h.start_time = Clock::now() + std::chrono::milliseconds(50);
  h.go.store(1, std::memory_order_release);
  t0_ = std::chrono::steady_clock::now();
  next_tick_ = last_status_ = last_sample_ = last_resync_ = t0_;
  const auto t_end = bounded ? t0_ + run_for : SteadyTime::max();
  while (sum_.fatal.empty() && kids_.fatal().empty() && !g_stop.load()) {
    sig_.wait_until(std::min({next_tick_, t_end, kids_.next_restart()}));
    kids_.reap(false);
    const auto now = std::chrono::steady_clock::now();
    kids_.restart_due(now);
    if (now >= next_tick_) {
      tick(now);
      next_tick_ = std::max(next_tick_ + kTick, now);  // a stall: no catch-up burst
    }
    if (now >= t_end || finished(now)) break;
  }
  if (sum_.fatal.empty()) sum_.fatal = kids_.fatal();
  stop_children();
  if (o_.status_line) print_status(true);
  sum_.duration_s = seconds();
  sum_.stop_signal = g_stop_signal.load();
  return summarise(o_, table_, *reg_.shm, reg_.pools, *reg_.db, kids_, health_, collector_, sum_);
}

}  // namespace

void request_stop() noexcept { g_stop.store(true, std::memory_order_relaxed); }

Result<RunOutcome> run_supervisor(const RunOptions& o) {
  const auto table = runtime_table(o.cfg);
  // g_stop is not cleared: a stop signal that came during preflight (or during the experiment's
  // first run) ends this run at its start, said in its summary.
  // The vision assets (colour LUT, per-camera ground tables), built once: forked children
  // inherit them instead of each rebuilding them.
  std::unique_ptr<VisionAssets> own;
  const VisionAssets* assets = o.assets;
  if (!assets) {
    auto a = VisionAssets::load(o.cfg);
    if (!a) return Unexpected<Error>{a.error()};
    own = std::move(*a);
    assets = own.get();
  }
  Regions reg;
  if (auto r = create_regions(o.cfg, table, reg); !r) return Unexpected<Error>{r.error()};
  Run run(o, table, reg, assets);
  return run.run();
}

}  // namespace reflex::pipeline
