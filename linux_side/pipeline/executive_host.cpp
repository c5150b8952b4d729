// The RT executive process of the modular architecture: hosts, as rt/executive modules, one
// event-released hard task per camera ("reflex_camera": released by the camera pool's
// frame-ready event, watchdog = two frame periods). On each frame arrival the task
// 1. attaches the newest frame, 2. runs the dispatcher (the paper's process manager) for the
// camera's soft processes — pushes an activation record into each activated process's ring and
// wakes it, or counts the release as skipped per the overload policy — and then 3. runs the
// camera's hard task (Avoid_Fr / Avoid_Om: a bounded obstacle scan) and writes its RTDB item,
// traces the activation and detaches. Nothing on this path allocates, locks or logs.
#include <csignal>
#include <cstdio>
#include <thread>

#include "linux_side/pipeline/dispatcher.hpp"
#include "linux_side/pipeline/hard_gpio.hpp"
#include "linux_side/pipeline/roles.hpp"
#include "linux_side/pipeline/runtime.hpp"
#include "linux_side/pipeline/work.hpp"
#include "rt/executive/executive.hpp"
#include "shared/frame_pool.hpp"

namespace reflex::pipeline {

namespace {

struct SoftTarget {
  std::size_t block = 0;                 // runtime process index
  SpscRing<ActivationRecord> ring;       // producer handle
  std::uint32_t skipped_since_push = 0;  // releases dropped since the last push (dispatcher-local)
};

struct CameraWork {
  int camera = 0;
  FramePool* pool = nullptr;
  ReaderId reader = 0;
  PipelineShm* shm = nullptr;
  const DispatchTable* table = nullptr;
  OverloadPolicy policy = OverloadPolicy::skip;
  std::vector<std::pair<std::size_t, std::unique_ptr<TaskRunner>>> hard;  // runtime block + work
  std::vector<SpscRing<report::TraceRecord>> hard_trace;
  std::vector<HardTaskGpio> hard_gpio;  // per hard task: activity pin, obstacle alarm (config `gpio:`)
  std::array<int, kMaxProcesses> soft_of_config{};  // config index -> position in `soft`, -1
  std::vector<SoftTarget> soft;
  std::uint64_t last_frame = 0;
  std::uint64_t last_pool_seq = 0;
  bool have_last = false;
};

struct Host {
  std::vector<std::unique_ptr<CameraWork>> cameras;
  hw::GpioSet gpio;  // requested at init; empty without a `gpio:` section
};
Host* g_host = nullptr;

int camera_init(exec::TaskContext& ctx) {
  if (!g_host) return 22;
  const int c = std::stoi(ctx.param("camera", "-1"));
  if (c < 0 || static_cast<std::size_t>(c) >= g_host->cameras.size()) return 22;
  ctx.state = g_host->cameras[static_cast<std::size_t>(c)].get();
  return 0;
}

void camera_body(exec::TaskContext& ctx, const exec::Activation& act) {
  auto& w = *static_cast<CameraWork*>(ctx.state);
  auto& shm = *w.shm;
  if (act.kind == exec::ActivationKind::watchdog) {
    for (auto& [b, r] : w.hard) shm.process(b).watchdog.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  const auto start = Clock::now();
  const auto cpu0 = CostModel::thread_cpu();
  auto f = w.pool->attach_newest(w.reader, w.last_pool_seq + 1);
  if (!f) {
    for (auto& [b, r] : w.hard) shm.process(b).no_frame.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  const std::uint64_t n = f->info.source_sequence;
  const std::uint32_t gap = w.have_last && n > w.last_frame + 1 ? static_cast<std::uint32_t>(n - w.last_frame - 1) : 0;
  w.last_frame = n;
  w.last_pool_seq = f->sequence;
  w.have_last = true;
  ctx.user_value = n;

  // The dispatcher: this camera's soft processes whose period/offset fall on frame n.
  const ActivationSet set = dispatch_class(*w.table, static_cast<unsigned>(w.camera), n, false);
  for (std::uint32_t i = 0; i < w.table->count; ++i) {
    if (!(set & (ActivationSet{1} << i)) || w.soft_of_config[i] < 0) continue;
    auto& t = w.soft[static_cast<std::size_t>(w.soft_of_config[i])];
    auto& b = shm.process(t.block);
    b.released.fetch_add(1, std::memory_order_relaxed);
    const auto pushed = b.pushed_seq.load(std::memory_order_relaxed);
    const bool busy = pushed > b.done_seq.load(std::memory_order_acquire);
    if (busy && w.policy == OverloadPolicy::skip) {
      b.skipped_activations.fetch_add(1, std::memory_order_relaxed);
      ++t.skipped_since_push;
      continue;
    }
    ActivationRecord rec;
    rec.release = Clock::now();
    rec.seq = pushed + 1;
    rec.frame = n;
    rec.skipped_before = t.skipped_since_push;
    if (!t.ring.try_push(rec)) {
      b.skipped_activations.fetch_add(1, std::memory_order_relaxed);
      ++t.skipped_since_push;
      continue;
    }
    t.skipped_since_push = 0;
    b.pushed_seq.store(rec.seq, std::memory_order_release);
    b.wake.signal();
  }

  // The hard task(s) of this camera.
  for (std::size_t k = 0; k < w.hard.size(); ++k) {
    auto& [bi, runner] = w.hard[k];
    const auto t0 = k == 0 ? start : Clock::now();
    const auto cpu = k == 0 ? cpu0 : CostModel::thread_cpu();
    const auto res = run_hard_task(
        w.hard_gpio[k], [&]() noexcept { return runner->run(*f, cpu); },
        [&]() noexcept -> const vision::ObstacleScanResult& { return runner->last().obstacles; });
    const auto end = Clock::now();
    auto& b = shm.process(bi);
    report::TraceRecord r;
    r.release = f->info.capture_time;
    r.start = t0;
    r.end = end;
    r.capture = f->info.capture_time;
    r.frame_seq = n;
    r.frames_skipped = gap;
    r.pixels = res.pixels;
    r.process = static_cast<std::uint16_t>(bi);
    r.found = res.found;
    if (act.missed) r.flags |= report::kTraceOverrun;
    if (!w.hard_trace[k].try_push(r)) b.trace_dropped.fetch_add(1, std::memory_order_relaxed);
    b.activations.fetch_add(1, std::memory_order_relaxed);
    b.skipped_frames.fetch_add(gap, std::memory_order_relaxed);
    const auto resp = end - r.release;
    if (resp > b.period) b.deadline_misses.fetch_add(1, std::memory_order_relaxed);
    const auto last = b.last_start_ns.load(std::memory_order_relaxed);
    const auto now_ns = t0.time_since_epoch().count();
    if (last != 0 && now_ns - last > b.max_interval_ns.load(std::memory_order_relaxed))
      b.max_interval_ns.store(now_ns - last, std::memory_order_relaxed);
    b.last_start_ns.store(now_ns, std::memory_order_relaxed);
    b.last_response_ns.store(resp.count(), std::memory_order_relaxed);
    b.last_frame.store(n, std::memory_order_relaxed);
  }
  (void)w.pool->detach(w.reader);
}

}  // namespace

}  // namespace reflex::pipeline

REFLEX_RT_MODULE(reflex_camera, reflex::pipeline::camera_init, nullptr, reflex::pipeline::camera_body);

namespace reflex::pipeline {

int run_executive(const RoleArgs& a) {
  const auto& cfg = a.cfg;
  auto shm = PipelineShm::open(cfg);
  if (!shm) {
    std::fprintf(stderr, "executive: %s\n", shm.error().message.c_str());
    return 1;
  }
  const auto names = shm_names(cfg);
  const auto table = runtime_table(cfg);
  const auto dtable = make_dispatch_table(cfg);
  auto db = open_rtdb(cfg, false);
  if (!db) {
    std::fprintf(stderr, "executive: %s\n", db.error().message.c_str());
    return 1;
  }
  std::unique_ptr<VisionAssets> own_assets;
  auto assets = role_assets(a, own_assets);
  if (!assets) {
    std::fprintf(stderr, "executive: %s\n", assets.error().message.c_str());
    return 1;
  }
  std::vector<std::unique_ptr<FramePool>> pools;
  Host host;
  // GPIO (config `gpio:`): every line requested now, before any task starts (missing chip or
  // busy line: this process fails, and with it the start-up).
  if (!cfg.gpio.empty()) {
    auto g = hw::GpioSet::open(cfg.gpio);
    if (!g) {
      std::fprintf(stderr, "executive: %s: %s\n", cfg.file.c_str(), g.error().message.c_str());
      return 1;
    }
    host.gpio = std::move(*g);
    std::size_t hard_tasks = 0;
    for (const auto& r : table) hard_tasks += r.kind == RuntimeKind::hard;
    if (host.gpio.alarm && hard_tasks > 2) {  // GpioSet sizes the alarm for Avoid_Fr + Avoid_Om
      std::fprintf(stderr, "executive: %s: gpio.obstacle_alarm: %zu hard tasks, the alarm takes 2 reporters\n",
                   cfg.file.c_str(), hard_tasks);
      return 1;
    }
  }
  unsigned alarm_reporter = 0;
  std::vector<std::unique_ptr<exec::ShmEventSource>> sources;
  exec::EventMap events;
  exec::ExecutiveConfig ec;
  ec.shm_name = names.exec;
  ec.rt_cpu = cfg.policy.rt_cpus.empty() ? -1 : cfg.policy.rt_cpus.front();
  ec.lock_memory = cfg.policy.lock_memory;
  ec.strict = cfg.policy.strict_rt;
  ec.source = cfg.file;
  for (std::size_t c = 0; c < cfg.cameras.size(); ++c) {
    auto pool = FramePool::open(names.pools[c]);
    if (!pool) {
      std::fprintf(stderr, "executive: %s\n", pool.error().message.c_str());
      return 1;
    }
    pools.push_back(std::make_unique<FramePool>(std::move(*pool)));
    auto id = pools.back()->register_reader();
    if (!id) {
      std::fprintf(stderr, "executive: %s\n", id.error().message.c_str());
      return 1;
    }
    auto w = std::make_unique<CameraWork>();
    w->camera = static_cast<int>(c);
    w->pool = pools.back().get();
    w->reader = *id;
    w->shm = &*shm;
    w->table = &dtable;
    w->policy = cfg.policy.overload;
    w->soft_of_config.fill(-1);
    int prio = 0;
    std::string task_name;
    for (std::size_t i = 0; i < table.size(); ++i) {
      if (table[i].camera != static_cast<int>(c)) continue;
      const int ci = table[i].members.front();
      if (table[i].kind == RuntimeKind::hard) {
        auto r = TaskRunner::create(cfg, ci, **assets, &*db);
        if (!r) {
          std::fprintf(stderr, "executive: %s\n", r.error().message.c_str());
          return 1;
        }
        w->hard.emplace_back(i, std::move(*r));
        w->hard_gpio.push_back(HardTaskGpio{host.gpio.pin(table[i].name), host.gpio.alarm.get(), alarm_reporter++});
        w->hard_trace.push_back(shm->trace_ring(i));
        prio = std::max(prio, table[i].priority);
        task_name += (task_name.empty() ? "" : "+") + table[i].name;
      } else if (table[i].kind == RuntimeKind::soft) {
        w->soft_of_config[static_cast<std::size_t>(ci)] = static_cast<int>(w->soft.size());
        w->soft.push_back(SoftTarget{i, shm->activation_ring(i), 0});
        prio = std::max(prio, table[i].priority + 1);
      }
    }
    sources.push_back(std::make_unique<exec::ShmEventSource>(pools.back()->frame_event()));
    const auto ev = "frame." + cfg.cameras[c].name;
    events[ev] = sources.back().get();
    exec::TaskConfig t;
    t.name = task_name.empty() ? "Dispatch_" + cfg.cameras[c].name : task_name;
    t.module = "reflex_camera";
    t.release = exec::ReleaseKind::event;
    t.event = ev;
    t.period = cfg.cameras[c].period();
    t.watchdog = cfg.policy.watchdog > Duration::zero() ? cfg.policy.watchdog : 2 * t.period;
    t.deadline = t.period;
    t.priority = std::min(prio, 98);
    t.params["camera"] = std::to_string(c);
    ec.tasks.push_back(std::move(t));
    host.cameras.push_back(std::move(w));
  }
  g_host = &host;
  auto ex = exec::Executive::create(std::move(ec), events);
  if (!ex) {
    std::fprintf(stderr, "executive: %s\n", ex.error().message.c_str());
    return 1;
  }
  if (auto s = (*ex)->start(); !s) {
    std::fprintf(stderr, "executive: %s\n", s.error().message.c_str());
    return 1;
  }
  if ((*ex)->best_effort()) std::fprintf(stderr, "executive: running BEST-EFFORT:\n%s", (*ex)->hygiene().to_text().c_str());
  for (std::size_t i = 0; i < table.size(); ++i)
    if (table[i].kind == RuntimeKind::hard) shm->process(i).ready.store(1, std::memory_order_release);
  // Idle until the supervisor's stop (it signals every process's wake event) or SIGTERM (noticed
  // within the timeout): a blocking wait, not a polling loop.
  auto& h = shm->header();
  std::size_t wake_block = 0;
  for (std::size_t i = 0; i < table.size(); ++i)
    if (table[i].kind == RuntimeKind::hard) {
      wake_block = i;
      break;
    }
  auto& wake = shm->process(wake_block).wake;
  while (!g_child_stop.load(std::memory_order_relaxed) && !h.stop.load(std::memory_order_acquire)) {
    const auto seen = wake.value();
    if (h.stop.load(std::memory_order_acquire)) break;
    (void)wake.wait(seen, Clock::now() + std::chrono::milliseconds(250));
  }
  (*ex)->stop();
  for (auto& w : host.cameras) (void)w->pool->unregister_reader(w->reader);
  g_host = nullptr;
  return 0;
}

}  // namespace reflex::pipeline
