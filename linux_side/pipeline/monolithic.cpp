// The monolithic baseline (the paper's Frontvision / Omnivision, section 3 and Fig. 2): one
// process per camera that waits for a frame, grabs the newest, scans it for every object of that
// camera in sequence (obstacles, ball, goals, posts, lines — each tracker of the table), writes
// the same RTDB items, and only then waits for the next frame: frames that arrive meanwhile are
// lost. Same sources, trackers, cost model and RTDB items as the modular architecture.
#include <cstdio>

#include "linux_side/pipeline/role.hpp"
#include "linux_side/vision/tracker_registry.hpp"
#include "rt/sched.hpp"
#include "rt/tasks/task_runner.hpp"

namespace reflex::pipeline {

namespace {

struct MonolithicLoop {
  RoleContext& ctx;
  const RuntimeProcess& rp;
  std::size_t block;
  std::vector<std::unique_ptr<tasks::TaskRunner>> runners;
  std::vector<bool> is_ball;  // which runners' "found" the record reports (the ball)
  ActivationLog log;
  std::uint64_t last_seq = 0, last_frame = 0, index = 0;
  bool have_last = false;

  /// [rt-safe] One iteration: every tracker of the camera in turn on the newest frame.
  void iterate() noexcept {
    const auto& cfg = ctx.cfg;
    const auto start = Clock::now();
    const auto cpu0 = tasks::CostModel::thread_cpu();
    auto f = ctx.pool().attach_newest(ctx.reader(), last_seq + 1);
    if (!f) return;
    last_seq = f->sequence;
    const auto n = f->info.source_sequence;
    auto& b = ctx.shm().process(block);
    b.busy.store(1, std::memory_order_relaxed);
    if (cfg.emulate.enabled) tasks::CostModel::spin_cpu_until(cpu0, cfg.emulate.per_frame_grab);
    ActivationRecord r;
    for (std::size_t k = 0; k < runners.size(); ++k) {
      const auto res = runners[k]->run(*f, tasks::CostModel::thread_cpu());
      r.payload.pixels += res.pixels;
      if (is_ball[k]) r.payload.found = res.found;
    }
    (void)ctx.pool().detach(ctx.reader());
    r.release = f->info.arrival_time;
    r.start = start;
    r.end = Clock::now();
    r.deadline = r.release + rp.period;
    r.frame_capture = f->info.capture_time;
    r.frame_arrival = f->info.arrival_time;
    r.frame_seq = n;
    r.index = index++;
    r.kind = static_cast<std::uint8_t>(ActivationKind::event);
    r.frames_skipped = have_last && n > last_frame + 1 ? static_cast<std::uint32_t>(n - last_frame - 1) : 0;
    r.process = static_cast<std::uint16_t>(block);
    r.flags = kActMonolithic;
    last_frame = n;
    have_last = true;
    b.busy.store(0, std::memory_order_relaxed);
    log.record(r);
  }
};

}  // namespace

int run_monolithic(const RoleArgs& a) {
  const auto& cfg = a.cfg;
  const int cam = cfg.camera_index(a.camera);
  const auto table = runtime_table(cfg);
  std::size_t bi = table.size();
  for (std::size_t i = 0; i < table.size(); ++i)
    if (table[i].camera == cam && table[i].kind == RuntimeKind::monolithic) bi = i;
  if (cam < 0 || bi == table.size()) {
    std::fprintf(stderr, "monolithic: unknown camera '%s'\n", a.camera.c_str());
    return 2;
  }
  const auto& rp = table[bi];
  auto ctx = RoleContext::open(a, rp.name, RoleNeeds{cam, false, true, true});
  if (!ctx) return role_failed(rp.name, ctx.error());
  auto& c = **ctx;
  MonolithicLoop loop{c, rp, bi, {}, {}, c.shm().take_over_log(bi)};
  for (int ci : rp.members) {
    auto r = tasks::TaskRunner::create(cfg, ci, c.assets(), &c.db());
    if (!r) return role_failed(rp.name, r.error());
    loop.runners.push_back(std::move(*r));
    const auto* d = vision::find_tracker(cfg.processes[static_cast<std::size_t>(ci)].tracker);
    loop.is_ball.push_back(d && d->output == vision::TrackerOutput::ball);
  }
  rt::RtSetup rs;
  rs.priority = cfg.policy.soft_scheduling == SoftScheduling::fifo ? rp.priority : 0;
  rs.cpus = cfg.policy.soft_cpus;
  rs.lock_memory = cfg.policy.lock_memory && rs.priority > 0;
  auto st = rt::apply(rs);
  if (st) for (const auto& w : st->warnings) std::fprintf(stderr, "%s: best-effort: %s\n", rp.name.c_str(), w.c_str());
  c.shm().process(bi).ready.store(1, std::memory_order_release);
  while (!c.stopping()) {
    if (c.pool().wait_newer(loop.last_seq, Clock::now() + std::chrono::milliseconds(200)) == WaitResult::timed_out) continue;
    loop.iterate();
  }
  return 0;
}

}  // namespace reflex::pipeline
