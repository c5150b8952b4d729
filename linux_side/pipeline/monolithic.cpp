// The monolithic baseline (the paper's Frontvision / Omnivision, section 3 and Fig. 2): one
// process per camera that waits for a frame, grabs the newest, scans it for every object of that
// camera in sequence (obstacles, ball, goals, posts, lines — each tracker of the table), writes
// the same RTDB items, and only then waits for the next frame: frames that arrive meanwhile are
// lost. Same sources, trackers, cost model and RTDB items as the modular architecture.
#include <cstdio>

#include "linux_side/pipeline/roles.hpp"
#include "linux_side/pipeline/runtime.hpp"
#include "linux_side/pipeline/work.hpp"
#include "rt/sched.hpp"
#include "shared/frame_pool.hpp"

namespace reflex::pipeline {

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
  auto shm = PipelineShm::open(cfg);
  if (!shm) {
    std::fprintf(stderr, "%s: %s\n", rp.name.c_str(), shm.error().message.c_str());
    return 1;
  }
  auto pool = FramePool::open(shm_names(cfg).pools[static_cast<std::size_t>(cam)]);
  if (!pool) {
    std::fprintf(stderr, "%s: %s\n", rp.name.c_str(), pool.error().message.c_str());
    return 1;
  }
  auto reader = pool->register_reader();
  if (!reader) {
    std::fprintf(stderr, "%s: %s\n", rp.name.c_str(), reader.error().message.c_str());
    return 1;
  }
  auto db = open_rtdb(cfg, false);
  if (!db) {
    std::fprintf(stderr, "%s: %s\n", rp.name.c_str(), db.error().message.c_str());
    return 1;
  }
  std::unique_ptr<VisionAssets> own_assets;
  auto assets = role_assets(a, own_assets);
  if (!assets) {
    std::fprintf(stderr, "%s: %s\n", rp.name.c_str(), assets.error().message.c_str());
    return 1;
  }
  std::vector<std::unique_ptr<TaskRunner>> runners;
  for (int ci : rp.members) {
    auto r = TaskRunner::create(cfg, ci, **assets, &*db);
    if (!r) {
      std::fprintf(stderr, "%s: %s\n", rp.name.c_str(), r.error().message.c_str());
      return 1;
    }
    runners.push_back(std::move(*r));
  }
  rt::RtSetup rs;
  rs.priority = cfg.policy.soft_scheduling == SoftScheduling::fifo ? rp.priority : 0;
  rs.cpus = cfg.policy.soft_cpus;
  rs.lock_memory = cfg.policy.lock_memory && rs.priority > 0;
  auto st = rt::apply(rs);
  if (st) for (const auto& w : st->warnings) std::fprintf(stderr, "%s: best-effort: %s\n", rp.name.c_str(), w.c_str());

  auto& h = shm->header();
  auto& b = shm->process(bi);
  auto trace = shm->trace_ring(bi);
  b.ready.store(1, std::memory_order_release);
  std::uint64_t last_seq = 0, last_frame = 0;
  bool have_last = false;
  while (!g_child_stop.load(std::memory_order_relaxed) && !h.stop.load(std::memory_order_acquire)) {
    if (pool->wait_newer(last_seq, Clock::now() + std::chrono::milliseconds(200)) == WaitResult::timed_out) continue;
    const auto start = Clock::now();
    const auto cpu0 = CostModel::thread_cpu();
    auto f = pool->attach_newest(*reader, last_seq + 1);
    if (!f) continue;
    last_seq = f->sequence;
    const auto n = f->info.source_sequence;
    b.busy.store(1, std::memory_order_relaxed);
    if (cfg.emulate.enabled) CostModel::spin_cpu_until(cpu0, cfg.emulate.per_frame_grab);
    std::uint32_t pixels = 0;
    bool found = false;
    for (std::size_t k = 0; k < runners.size(); ++k) {
      const auto res = runners[k]->run(*f, CostModel::thread_cpu());
      pixels += res.pixels;
      if (cfg.processes[static_cast<std::size_t>(rp.members[k])].tracker.rfind("ball", 0) == 0) found = res.found;
    }
    (void)pool->detach(*reader);
    report::TraceRecord r;
    r.release = f->info.capture_time;
    r.start = start;
    r.end = Clock::now();
    r.capture = f->info.capture_time;
    r.frame_seq = n;
    r.frames_skipped = have_last && n > last_frame + 1 ? static_cast<std::uint32_t>(n - last_frame - 1) : 0;
    r.pixels = pixels;
    r.process = static_cast<std::uint16_t>(bi);
    r.flags = report::kTraceMonolithic;
    r.found = found;
    last_frame = n;
    have_last = true;
    b.busy.store(0, std::memory_order_relaxed);
    b.activations.fetch_add(1, std::memory_order_relaxed);
    b.skipped_frames.fetch_add(r.frames_skipped, std::memory_order_relaxed);
    b.last_frame.store(n, std::memory_order_relaxed);
    const auto resp = r.end - r.release;
    b.last_response_ns.store(resp.count(), std::memory_order_relaxed);
    if (resp > rp.period) b.deadline_misses.fetch_add(1, std::memory_order_relaxed);
    const auto last = b.last_start_ns.load(std::memory_order_relaxed);
    const auto now_ns = start.time_since_epoch().count();
    if (last != 0 && now_ns - last > b.max_interval_ns.load(std::memory_order_relaxed))
      b.max_interval_ns.store(now_ns - last, std::memory_order_relaxed);
    b.last_start_ns.store(now_ns, std::memory_order_relaxed);
    if (!trace.try_push(r)) b.trace_dropped.fetch_add(1, std::memory_order_relaxed);
  }
  (void)pool->unregister_reader(*reader);
  return 0;
}

}  // namespace reflex::pipeline
