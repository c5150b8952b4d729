// A soft tracker process (one per soft row of the process table: Ball_Fr, BGoal, ...). Woken by
// the dispatcher through its ShmEvent, it pops its activation ring (folding pending activations
// into the newest: the paper's "link to the most recent image frame"), attaches the newest frame,
// runs its tracker, writes its RTDB item, detaches and traces the activation. Normal priority by
// default; SCHED_FIFO at its table priority when policy.soft_scheduling is fifo (the paper).
#include <cstdio>

#include "linux_side/pipeline/roles.hpp"
#include "linux_side/pipeline/runtime.hpp"
#include "linux_side/pipeline/work.hpp"
#include "rt/sched.hpp"
#include "shared/frame_pool.hpp"

namespace reflex::pipeline {

namespace {

void note_interval(ProcessBlock& b, TimePoint start) {
  const auto last = b.last_start_ns.load(std::memory_order_relaxed);
  const auto now_ns = start.time_since_epoch().count();
  if (last != 0 && now_ns - last > b.max_interval_ns.load(std::memory_order_relaxed))
    b.max_interval_ns.store(now_ns - last, std::memory_order_relaxed);
  b.last_start_ns.store(now_ns, std::memory_order_relaxed);
}

}  // namespace

int run_soft(const RoleArgs& a) {
  const auto& cfg = a.cfg;
  const int ci = cfg.process_index(a.process);
  const auto table = runtime_table(cfg);
  std::size_t bi = table.size();
  for (std::size_t i = 0; i < table.size(); ++i)
    if (table[i].name == a.process && table[i].kind == RuntimeKind::soft) bi = i;
  if (ci < 0 || bi == table.size()) {
    std::fprintf(stderr, "soft: '%s' is not a soft process of the table\n", a.process.c_str());
    return 2;
  }
  const auto& pc = cfg.processes[static_cast<std::size_t>(ci)];
  const int cam = cfg.camera_index(pc.camera);
  auto shm = PipelineShm::open(cfg);
  if (!shm) {
    std::fprintf(stderr, "%s: %s\n", a.process.c_str(), shm.error().message.c_str());
    return 1;
  }
  auto pool = FramePool::open(shm_names(cfg).pools[static_cast<std::size_t>(cam)]);
  if (!pool) {
    std::fprintf(stderr, "%s: %s\n", a.process.c_str(), pool.error().message.c_str());
    return 1;
  }
  auto reader = pool->register_reader();
  if (!reader) {
    std::fprintf(stderr, "%s: %s\n", a.process.c_str(), reader.error().message.c_str());
    return 1;
  }
  auto db = open_rtdb(cfg, false);
  if (!db) {
    std::fprintf(stderr, "%s: %s\n", a.process.c_str(), db.error().message.c_str());
    return 1;
  }
  std::unique_ptr<VisionAssets> own_assets;
  auto assets = role_assets(a, own_assets);
  if (!assets) {
    std::fprintf(stderr, "%s: %s\n", a.process.c_str(), assets.error().message.c_str());
    return 1;
  }
  auto runner = TaskRunner::create(cfg, ci, **assets, &*db);
  if (!runner) {
    std::fprintf(stderr, "%s: %s\n", a.process.c_str(), runner.error().message.c_str());
    return 1;
  }
  rt::RtSetup rs;
  rs.priority = cfg.policy.soft_scheduling == SoftScheduling::fifo ? pc.priority : 0;
  rs.cpus = cfg.policy.soft_cpus;
  rs.lock_memory = cfg.policy.lock_memory && rs.priority > 0;
  rs.strict = cfg.policy.strict_rt && rs.priority > 0;
  auto st = rt::apply(rs);
  if (!st) {
    std::fprintf(stderr, "%s: %s\n", a.process.c_str(), st.error().message.c_str());
    return 1;
  }
  for (const auto& w : st->warnings) std::fprintf(stderr, "%s: best-effort: %s\n", a.process.c_str(), w.c_str());

  auto& h = shm->header();
  auto& b = shm->process(bi);
  auto ring = shm->activation_ring(bi);
  auto trace = shm->trace_ring(bi);
  const auto period_frames = static_cast<std::uint64_t>(std::max<std::int64_t>(
      1, std::llround(to_ms(pc.period) / to_ms(cfg.cameras[static_cast<std::size_t>(cam)].period()))));
  // A restarted process drops what its predecessor left and is idle for the dispatcher.
  ActivationRecord rec;
  while (ring.try_pop(rec)) {}
  b.done_seq.store(b.pushed_seq.load(std::memory_order_acquire), std::memory_order_release);
  b.busy.store(0, std::memory_order_relaxed);
  b.ready.store(1, std::memory_order_release);

  std::uint64_t last_frame = 0;
  bool have_last = false;
  while (!g_child_stop.load(std::memory_order_relaxed) && !h.stop.load(std::memory_order_acquire)) {
    const auto seen = b.wake.value();
    if (!ring.try_pop(rec)) {
      (void)b.wake.wait(seen, Clock::now() + std::chrono::milliseconds(200));
      continue;
    }
    std::uint32_t folded = 0;
    for (ActivationRecord newer; ring.try_pop(newer);) {
      rec = newer;
      ++folded;
    }
    b.busy.store(1, std::memory_order_relaxed);
    const auto start = Clock::now();
    const auto cpu0 = CostModel::thread_cpu();
    report::TraceRecord r;
    r.release = rec.release;
    r.start = start;
    r.process = static_cast<std::uint16_t>(bi);
    r.skipped_activations = rec.skipped_before + folded;
    if (folded) {
      r.flags |= report::kTraceCoalesced;
      b.coalesced.fetch_add(folded, std::memory_order_relaxed);
    }
    if (rec.skipped_before) r.flags |= report::kTraceOverrun;
    auto f = pool->attach_newest(*reader);
    if (f) {
      const auto n = f->info.source_sequence;
      const auto res = (*runner)->run(*f, cpu0);
      (void)pool->detach(*reader);
      r.capture = f->info.capture_time;
      r.frame_seq = n;
      r.pixels = res.pixels;
      r.found = res.found;
      if (have_last && n > last_frame + period_frames)
        r.frames_skipped = static_cast<std::uint32_t>(n - last_frame - period_frames);
      last_frame = n;
      have_last = true;
      b.last_frame.store(n, std::memory_order_relaxed);
    } else {
      r.flags |= report::kTraceNoFrame;
      b.no_frame.fetch_add(1, std::memory_order_relaxed);
    }
    r.end = Clock::now();
    b.done_seq.store(rec.seq, std::memory_order_release);
    b.busy.store(0, std::memory_order_relaxed);
    b.activations.fetch_add(1, std::memory_order_relaxed);
    b.skipped_frames.fetch_add(r.frames_skipped, std::memory_order_relaxed);
    const auto resp = r.end - r.release;
    b.last_response_ns.store(resp.count(), std::memory_order_relaxed);
    if (resp > pc.period) b.deadline_misses.fetch_add(1, std::memory_order_relaxed);
    note_interval(b, start);
    if (!trace.try_push(r)) b.trace_dropped.fetch_add(1, std::memory_order_relaxed);
  }
  (void)pool->unregister_reader(*reader);
  if ((*runner)->rtdb_errors() || (*runner)->track_errors())
    std::fprintf(stderr, "%s: %llu RTDB writes failed (last: %s), %llu frames rejected by the tracker\n", a.process.c_str(),
                 static_cast<unsigned long long>((*runner)->rtdb_errors()), rtdb::to_string((*runner)->last_rtdb_error()),
                 static_cast<unsigned long long>((*runner)->track_errors()));
  return 0;
}

}  // namespace reflex::pipeline
