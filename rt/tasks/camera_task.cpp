// The RT executive of the modular architecture (reflex-vision's `executive` role): one
// event-released executive task per camera — the "reflex_camera" module — released by the
// camera pool's frame-ready event, watchdog two frame periods. On each frame the task
//   1. attaches the newest frame (its arrival in the pool is the activation's release),
//   2. runs the camera's Dispatcher (the paper's process manager: the soft processes due on this
//      frame get a release in their ring and a wake-up, or are dropped per the overload policy),
//   3. runs the camera's hard task (Avoid_Fr / Avoid_Om: a bounded obstacle scan, activity pin,
//      obstacle alarm) and writes its RTDB item, and detaches.
// The executive records the activation (one ActivationRecord) into the hard process's log in the
// pipeline region. Nothing on this path allocates, locks or logs. Each camera task gets its own
// CPU where there are CPUs (policy.rt_cpus, or every online CPU): two hard tasks never queue
// behind each other on one CPU while another is free.
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>

#include "linux_side/pipeline/role.hpp"
#include "rt/executive/executive.hpp"
#include "rt/tasks/camera_task.hpp"
#include "rt/tasks/hard_gpio.hpp"
#include "rt/tasks/placement.hpp"
#include "rt/tasks/task_runner.hpp"

namespace reflex::tasks {

using namespace reflex::pipeline;

namespace {

/// The state of one camera's executive task, built at init, handed to the module explicitly.
struct CameraWork {
  FramePool* pool = nullptr;
  ReaderId reader = 0;
  const CameraBlock* camera = nullptr;
  const PipelineHeader* header = nullptr;
  std::unique_ptr<CameraDispatch> dispatch;
  std::unique_ptr<TaskRunner> hard;  // this camera's hard task (at most one), or none
  HardTaskGpio gpio;
  std::uint64_t last_frame = 0, last_pool_seq = 0;
  bool have_last = false;
};

int camera_init(exec::TaskContext& ctx) {
  if (!ctx.host) return EINVAL;  // hosted by run_executive only: it hands every task its CameraWork
  ctx.state = ctx.host;
  return 0;
}

/// [rt-safe] A watchdog release while the camera is not streaming (before the cameras start,
/// after the source ended or the run stops) is no missed frame.
bool camera_idle(const CameraWork& w) noexcept {
  return !w.header->go.load(std::memory_order_acquire) || w.header->stop.load(std::memory_order_acquire) ||
         w.camera->finished.load(std::memory_order_acquire) || w.camera->frames.load(std::memory_order_acquire) == 0;
}

void camera_body(exec::TaskContext& ctx, const exec::Activation& act) {
  auto& w = *static_cast<CameraWork*>(ctx.state);
  auto& r = *ctx.record;
  if (act.kind == ActivationKind::watchdog) {
    if (camera_idle(w)) r.flags = static_cast<std::uint16_t>(r.flags | kActIdle);
    return;
  }
  const auto cpu0 = CostModel::thread_cpu();
  auto f = w.pool->attach_newest(w.reader, w.last_pool_seq + 1);
  if (!f) {
    // A completion woke us (a predecessor finished): release the successors it was holding.
    if (w.dispatch) (void)w.dispatch->dispatcher.poll(Clock::now());
    // Woken with nothing new (a stop signal, or the frame was already seen): idle, not an activation.
    r.flags = static_cast<std::uint16_t>(r.flags | (camera_idle(w) || f.error() == PoolError::no_new_frame ? kActIdle : kActNoFrame));
    return;
  }
  const std::uint64_t n = f->info.source_sequence;
  r.frames_skipped = w.have_last && n > w.last_frame + 1 ? static_cast<std::uint32_t>(n - w.last_frame - 1) : 0;
  w.last_frame = n;
  w.last_pool_seq = f->sequence;
  w.have_last = true;
  r.release = f->info.arrival_time;  // the frame's arrival released this activation
  r.frame_capture = f->info.capture_time;
  r.frame_arrival = f->info.arrival_time;
  r.frame_seq = n;
  if (w.dispatch) (void)w.dispatch->dispatcher.on_frame(n, Clock::now());
  if (w.hard) {
    const auto res = run_hard_task(
        w.gpio, [&]() noexcept { return w.hard->run(*f, cpu0); },
        [&]() noexcept -> const vision::ObstacleScanResult& { return w.hard->last().obstacles; });
    r.payload.pixels = res.pixels;
    r.payload.found = res.found;
    if (res.rtdb_failed) r.flags = static_cast<std::uint16_t>(r.flags | kActRtdbError);
    const float near = nearest_obstacle_m(w.hard->last().obstacles);
    r.payload.nearest_m = std::isfinite(near) ? near : -1.f;
  }
  (void)w.pool->detach(w.reader);
}

}  // namespace

}  // namespace reflex::tasks

REFLEX_RT_MODULE(reflex_camera, reflex::tasks::camera_init, nullptr, reflex::tasks::camera_body);

namespace reflex::tasks {

namespace {

struct Host {
  std::vector<std::unique_ptr<FramePool>> pools;
  std::vector<std::unique_ptr<CameraWork>> cameras;
  std::vector<std::unique_ptr<exec::ShmEventSource>> sources;
  hw::GpioSet gpio;  // requested at init; empty without a `gpio:` section
};

/// GPIO (config `gpio:`): every line requested now, before any task starts (missing chip or busy
/// line: this process fails, and with it the start-up).
Result<void> open_gpio(const RobotConfig& cfg, const std::vector<RuntimeProcess>& table, Host& host) {
  if (cfg.gpio.empty()) return {};
  auto lines = cfg.gpio;
  lines.frame_trigger.clear();  // a trigger line belongs to its camera's capture process (pacing: trigger)
  if (lines.empty()) return {};
  auto g = hw::GpioSet::open(lines);
  if (!g) return fail(g.error().code, cfg.file + ": " + g.error().message);
  host.gpio = std::move(*g);
  const auto hard = std::count_if(table.begin(), table.end(), [](const auto& r) { return r.kind == RuntimeKind::hard; });
  if (host.gpio.alarm && hard > 2)  // GpioSet sizes the alarm for Avoid_Fr + Avoid_Om
    return fail(Errc::invalid_argument, cfg.file + ": gpio.obstacle_alarm: " + std::to_string(hard) +
                                            " hard tasks, the alarm takes 2 reporters");
  return {};
}

/// The executive task of camera c: its dispatcher, its hard task (and GPIO), its log.
Result<exec::TaskConfig> camera_task(RoleContext& ctx, const std::vector<RuntimeProcess>& table, std::size_t c,
                                     Host& host, unsigned& alarm_reporter, int cpu) {
  const auto& cfg = ctx.cfg;
  auto pool = FramePool::open(shm_names(cfg).pools[c]);
  if (!pool) return Unexpected<Error>{pool.error()};
  host.pools.push_back(std::make_unique<FramePool>(std::move(*pool)));
  auto id = host.pools.back()->register_reader();
  if (!id) return Unexpected<Error>{id.error()};
  auto w = std::make_unique<CameraWork>();
  w->pool = host.pools.back().get();
  w->reader = *id;
  w->camera = &ctx.shm().camera(c);
  w->header = &ctx.shm().header();
  auto d = make_camera_dispatch(cfg, table, ctx.shm(), static_cast<int>(c));
  if (!d) return Unexpected<Error>{d.error()};
  w->dispatch = std::move(*d);
  exec::TaskConfig t;
  int prio = 0;
  for (std::size_t i = 0; i < table.size(); ++i) {
    if (table[i].camera != static_cast<int>(c)) continue;
    if (table[i].kind == RuntimeKind::soft) prio = std::max(prio, table[i].priority + 1);
    if (table[i].kind != RuntimeKind::hard) continue;
    auto r = TaskRunner::create(cfg, table[i].members.front(), ctx.assets(), &ctx.db());
    if (!r) return Unexpected<Error>{r.error()};
    w->hard = std::move(*r);
    w->gpio = HardTaskGpio{host.gpio.pin(table[i].name), host.gpio.alarm.get(), alarm_reporter++};
    prio = std::max(prio, table[i].priority);
    t.name = table[i].name;
    t.log = ctx.shm().take_over_log(i);
    t.record_process = static_cast<int>(i);
  }
  host.sources.push_back(std::make_unique<exec::ShmEventSource>(w->pool->frame_event()));
  if (t.name.empty()) t.name = "Dispatch_" + cfg.cameras[c].name;
  t.module = "reflex_camera";
  t.release = exec::ReleaseKind::event;
  t.event = "frame." + cfg.cameras[c].name;
  t.period = cfg.cameras[c].period();
  t.watchdog = cfg.policy.watchdog > Duration::zero() ? cfg.policy.watchdog : 2 * t.period;
  t.deadline = t.period;
  t.priority = std::min(prio, 98);
  t.cpu = cpu;
  t.host = w.get();
  host.cameras.push_back(std::move(w));
  return t;
}

/// Idle until the supervisor's stop (it signals every process's wake event) or SIGTERM.
void wait_for_stop(RoleContext& ctx, const std::vector<RuntimeProcess>& table) {
  std::size_t wake_block = 0;
  for (std::size_t i = 0; i < table.size(); ++i)
    if (table[i].kind == RuntimeKind::hard) {
      wake_block = i;
      break;
    }
  auto& wake = ctx.shm().process(wake_block).dispatch.wake;
  while (!ctx.stopping()) {
    const auto seen = wake.value();
    if (ctx.stopping()) break;
    (void)wake.wait(seen, Clock::now() + std::chrono::milliseconds(250));
  }
}

}  // namespace

int run_executive_role(const RoleArgs& a) {
  const std::string who = "executive";
  auto ctx = RoleContext::open(a, who, RoleNeeds{-1, false, true, true});
  if (!ctx) return role_failed(who, ctx.error());
  const auto& cfg = a.cfg;
  const auto table = runtime_table(cfg);
  Host host;
  if (auto g = open_gpio(cfg, table, host); !g) return role_failed(who, g.error());
  exec::ExecutiveConfig ec;
  ec.shm_name = shm_names(cfg).exec;
  ec.lock_memory = cfg.policy.lock_memory;
  ec.strict = cfg.policy.strict_rt;
  ec.source = cfg.file;
  const auto cpus = hard_task_cpus(cfg, cfg.cameras.size(), ::sysconf(_SC_NPROCESSORS_ONLN));
  ec.rt_cpu = cpus.front();
  unsigned alarm_reporter = 0;
  exec::EventMap events;
  for (std::size_t c = 0; c < cfg.cameras.size(); ++c) {
    auto t = camera_task(**ctx, table, c, host, alarm_reporter, cpus[c]);
    if (!t) return role_failed(who, t.error());
    events[t->event] = host.sources.back().get();
    ec.tasks.push_back(std::move(*t));
  }
  auto ex = exec::Executive::create(std::move(ec), events);
  if (!ex) return role_failed(who, ex.error());
  if (auto s = (*ex)->start(); !s) return role_failed(who, s.error());
  if ((*ex)->best_effort()) std::fprintf(stderr, "executive: running BEST-EFFORT:\n%s", (*ex)->hygiene().to_text().c_str());
  for (std::size_t i = 0; i < table.size(); ++i)
    if (table[i].kind == RuntimeKind::hard) (*ctx)->shm().process(i).ready.store(1, std::memory_order_release);
  wait_for_stop(**ctx, table);
  (*ex)->stop();
  for (std::size_t c = 0; c < host.cameras.size(); ++c) (void)host.pools[c]->unregister_reader(host.cameras[c]->reader);
  return 0;
}

}  // namespace reflex::tasks
