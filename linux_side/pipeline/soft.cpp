// A soft tracker process (one per soft row of the process table: Ball_Fr, BGoal, ...). Woken by
// its camera's dispatcher, it takes the newest pending release (folding older ones into it: the
// paper's "link to the most recent image frame"), attaches the newest frame, runs its tracker,
// writes its RTDB item, detaches and records the activation in its log. Normal priority by
// default; SCHED_FIFO at its table priority when policy.soft_scheduling is fifo (the paper).
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include "linux_side/pipeline/role.hpp"
#include "rt/dispatch/dispatcher.hpp"
#include "rt/sched.hpp"
#include "rt/tasks/task_runner.hpp"

namespace reflex::pipeline {

namespace {

struct SoftProcess {
  RoleContext& ctx;
  std::size_t block;
  const ProcessConfig& pc;
  tasks::TaskRunner& runner;
  dispatch::DispatchInbox inbox;
  ActivationLog log;
  std::uint64_t period_frames;
  std::uint64_t last_frame = 0, index = 0;
  bool have_last = false;
  bool notify = false;  // a successor waits for it: wake its dispatcher when done

  /// [rt-safe] One activation: the newest release, the newest frame, the tracker, the record.
  void activate(const Release& rel, std::uint32_t folded) noexcept {
    auto& b = ctx.shm().process(block);
    b.busy.store(1, std::memory_order_relaxed);
    ActivationRecord r;
    r.release = rel.at;
    r.start = Clock::now();
    // The dispatcher's deadline and period when it gives them (on-line changes), else the table's.
    r.deadline = rel.deadline != TimePoint{} ? rel.deadline : rel.at + pc.period;
    const std::uint64_t per = rel.period ? rel.period : period_frames;
    r.index = index++;
    r.kind = static_cast<std::uint8_t>(ActivationKind::dispatched);
    r.process = static_cast<std::uint16_t>(block);
    r.skipped_activations = rel.skipped_before + folded;
    if (folded) r.flags |= kActCoalesced;
    if (rel.skipped_before) r.flags |= kActOverrun;
    if (rel.flags & kReleaseHeld) r.flags |= kActHeld;
    if (rel.flags & kReleaseTimingChanged) r.flags |= kActTimingChanged;
    const auto cpu0 = tasks::CostModel::thread_cpu();
    auto f = ctx.pool().attach_newest(ctx.reader());
    if (f) {
      const auto n = f->info.source_sequence;
      const auto res = runner.run(*f, cpu0);
      (void)ctx.pool().detach(ctx.reader());
      r.frame_capture = f->info.capture_time;
      r.frame_arrival = f->info.arrival_time;
      r.frame_seq = n;
      r.payload.pixels = res.pixels;
      r.payload.found = res.found;
      if (res.rtdb_failed) r.flags |= kActRtdbError;
      if (have_last && n > last_frame + per)
        r.frames_skipped = static_cast<std::uint32_t>(n - last_frame - per);
      last_frame = n;
      have_last = true;
    } else {
      r.flags |= kActNoFrame;
    }
    r.end = Clock::now();
    inbox.done(rel.seq);
    if (notify) ctx.pool().frame_event().signal();  // the dispatcher releases held successors
    b.busy.store(0, std::memory_order_relaxed);
    log.record(r);
  }
};

/// Fault injection for the fault tests (REFLEX_FAULT, read at init only): "start-crash:NAME:N"
/// makes soft process NAME exit during its start-up while it has been restarted fewer than N
/// times; "start-hang:NAME" makes it never finish its start-up.
void injected_start_fault(const std::string& name, std::uint32_t restarts) {
  const char* f = std::getenv("REFLEX_FAULT");
  if (!f) return;
  const std::string spec = f;
  if (spec == "start-hang:" + name)
    for (;;) ::pause();
  const std::string crash = "start-crash:" + name + ":";
  if (spec.rfind(crash, 0) == 0 && restarts < std::strtoul(spec.c_str() + crash.size(), nullptr, 10)) {
    std::fprintf(stderr, "%s: REFLEX_FAULT: crashing during start-up\n", name.c_str());
    ::_exit(3);
  }
}

/// The process's scheduling: SCHED_FIFO at its priority with soft_scheduling: fifo.
Result<void> soft_scheduling(const RobotConfig& cfg, const ProcessConfig& pc, const std::string& who) {
  rt::RtSetup rs;
  rs.priority = cfg.policy.soft_scheduling == SoftScheduling::fifo ? pc.priority : 0;
  rs.cpus = cfg.policy.soft_cpus;
  rs.lock_memory = cfg.policy.lock_memory && rs.priority > 0;
  rs.strict = cfg.policy.strict_rt && rs.priority > 0;
  auto st = rt::apply(rs);
  if (!st) return Unexpected<Error>{st.error()};
  for (const auto& w : st->warnings) std::fprintf(stderr, "%s: best-effort: %s\n", who.c_str(), w.c_str());
  return {};
}

/// Does some process wait for `pc` (`after:`)?
bool has_successors(const RobotConfig& cfg, const ProcessConfig& pc) {
  for (const auto& q : cfg.processes)
    if (std::find(q.after.begin(), q.after.end(), pc.name) != q.after.end()) return true;
  return false;
}

}  // namespace

int run_external(const RoleArgs& a, std::size_t bi, const ProcessConfig& pc, bool notify);  // external.cpp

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
  if (pc.tracker == kExternalTracker) return run_external(a, bi, pc, has_successors(cfg, pc));
  auto ctx = RoleContext::open(a, a.process, RoleNeeds{cfg.camera_index(pc.camera), false, true, true});
  if (!ctx) return role_failed(a.process, ctx.error());
  auto& c = **ctx;
  auto runner = tasks::TaskRunner::create(cfg, ci, c.assets(), &c.db());
  if (!runner) return role_failed(a.process, runner.error());
  if (auto s = soft_scheduling(cfg, pc, a.process); !s) return role_failed(a.process, s.error());

  auto& b = c.shm().process(bi);
  injected_start_fault(a.process, b.restarts.load(std::memory_order_relaxed));
  SoftProcess sp{c, bi, pc, **runner, dispatch::DispatchInbox(b.dispatch, c.shm().release_ring(bi)),
                 c.shm().take_over_log(bi), frames_of(cfg, pc).period};
  sp.index = sp.log.own_stats().activations;
  sp.notify = has_successors(cfg, pc);
  sp.inbox.reset();  // a restarted process drops what its predecessor left and is idle
  b.busy.store(0, std::memory_order_relaxed);
  b.ready.store(1, std::memory_order_release);
  while (!c.stopping()) {
    const auto seen = sp.inbox.wake().value();
    Release rel;
    std::uint32_t folded = 0;
    if (!sp.inbox.take_newest(rel, folded)) {
      (void)sp.inbox.wake().wait(seen, Clock::now() + std::chrono::milliseconds(200));
      continue;
    }
    sp.activate(rel, folded);
  }
  if ((*runner)->rtdb_errors() || (*runner)->track_errors())
    std::fprintf(stderr, "%s: %llu RTDB writes failed (last: %s), %llu frames rejected by the tracker\n", a.process.c_str(),
                 static_cast<unsigned long long>((*runner)->rtdb_errors()), rtdb::to_string((*runner)->last_rtdb_error()),
                 static_cast<unsigned long long>((*runner)->track_errors()));
  return 0;
}

}  // namespace reflex::pipeline
