// The supervisor (see supervisor.hpp). Child bookkeeping, the collector and the status line all
// run in this one thread: nothing here is on a hard path. It sleeps in poll() on a signalfd
// (SIGINT, SIGTERM, SIGCHLD) until a signal, a child's exit or its next deadline (the 100 ms
// collector tick, a restart back-off, the end of --duration) — no short polling sleeps.
#include "linux_side/pipeline/supervisor.hpp"

#include <poll.h>
#include <sys/prctl.h>
#include <sys/signalfd.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <thread>

#include "linux_side/pipeline/capture_loop.hpp"
#include "linux_side/pipeline/runtime.hpp"
#include "linux_side/pipeline/work.hpp"
#include "linux_side/report/analysis.hpp"
#include "linux_side/rtdb/include/reflex_items.h"
#include "shared/frame_pool.hpp"

namespace reflex::pipeline {

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true, std::memory_order_relaxed); }

/// SIGINT / SIGTERM / SIGCHLD through a signalfd. The dispositions are installed explicitly
/// BEFORE the signals are blocked: a background job of a non-interactive shell inherits SIGINT
/// as SIG_IGN, and an ignored signal is discarded even while blocked for a signalfd. Children
/// get the previous mask back before exec (restore_in_child()).
class SignalWait {
 public:
  SignalWait() {
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    ::sigaction(SIGINT, &sa, &old_int_);
    ::sigaction(SIGTERM, &sa, &old_term_);
    std::signal(SIGPIPE, SIG_IGN);
    sigemptyset(&set_);
    sigaddset(&set_, SIGINT);
    sigaddset(&set_, SIGTERM);
    sigaddset(&set_, SIGCHLD);
    ::sigprocmask(SIG_BLOCK, &set_, &old_mask_);
    fd_ = ::signalfd(-1, &set_, SFD_CLOEXEC | SFD_NONBLOCK);
  }
  ~SignalWait() {
    if (fd_ >= 0) ::close(fd_);
    ::sigprocmask(SIG_SETMASK, &old_mask_, nullptr);
    ::sigaction(SIGINT, &old_int_, nullptr);
    ::sigaction(SIGTERM, &old_term_, nullptr);
  }
  SignalWait(const SignalWait&) = delete;
  SignalWait& operator=(const SignalWait&) = delete;

  /// [non-rt] Sleep until a signal arrives or `until` (steady clock) passes. SIGINT/SIGTERM set
  /// the stop flag; SIGCHLD just wakes (the caller reaps).
  void wait_until(std::chrono::steady_clock::time_point until) {
    const auto left = until - std::chrono::steady_clock::now();
    const auto ms = std::chrono::ceil<std::chrono::milliseconds>(left).count();
    if (ms > 0) {
      pollfd p{fd_, POLLIN, 0};
      if (fd_ >= 0) (void)::poll(&p, 1, static_cast<int>(std::min<long long>(ms, 60'000)));
      else std::this_thread::sleep_for(std::chrono::milliseconds(std::min<long long>(ms, 20)));  // no signalfd: poll
    }
    signalfd_siginfo si;
    while (fd_ >= 0 && ::read(fd_, &si, sizeof si) == static_cast<ssize_t>(sizeof si))
      if (si.ssi_signo == SIGINT || si.ssi_signo == SIGTERM) g_stop.store(true, std::memory_order_relaxed);
  }
  /// [non-rt] In a forked child: close the signalfd, default SIGINT/SIGTERM, and the mask the
  /// supervisor was started with.
  void restore_in_child() const noexcept {
    if (fd_ >= 0) ::close(fd_);
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
    ::sigprocmask(SIG_SETMASK, &old_mask_, nullptr);
  }

 private:
  int fd_ = -1;
  sigset_t set_{}, old_mask_{};
  struct sigaction old_int_ {}, old_term_ {};
};

struct Child {
  std::string role;       // capture | executive | soft | monolithic | display
  std::string arg_flag;   // --camera / --process
  std::string arg;
  int block = -1;         // runtime process index (soft, monolithic), -1 otherwise
  int camera = -1;
  bool restartable = false;
  pid_t pid = 0;
  int restarts = 0;
  std::chrono::steady_clock::time_point restart_at{};
  bool exited = false;
  int status = 0;
};

/// The team bridge is its own program (Cyclone DDS allocates and runs its own threads: it never
/// shares a process with RT code): exec'd from the directory reflex-vision runs from.
std::string bridge_exe(const RunOptions& o) {
  const auto slash = o.self_exe.rfind('/');
  return (slash == std::string::npos ? std::string(".") : o.self_exe.substr(0, slash)) + "/reflex-bridge";
}

pid_t spawn_bridge(const RunOptions& o, const SignalWait& sig) {
  const auto& cfg = o.cfg;
  const auto& t = cfg.team;
  std::vector<std::string> args{bridge_exe(o), "--agent", cfg.agent, "--team", t.name, "--quiet"};
  if (t.domain >= 0) args.insert(args.end(), {"--domain", std::to_string(t.domain)});
  if (t.period_ms > 0) args.insert(args.end(), {"--period-ms", std::to_string(t.period_ms)});
  if (t.lease_ms > 0) args.insert(args.end(), {"--lease-ms", std::to_string(t.lease_ms)});
  if (!t.profile.empty()) args.insert(args.end(), {"--profile", t.profile});
  if (!t.interface.empty()) args.insert(args.end(), {"--interface", t.interface});
  if (!cfg.rtdb_conf.empty()) args.insert(args.end(), {"--rtdb-conf", cfg.rtdb_conf});
  if (const auto name = shm_names(cfg).rtdb; !name.empty()) args.insert(args.end(), {"--rtdb-name", name});
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    sig.restore_in_child();
    ::execv(argv[0], argv.data());
    std::fprintf(stderr, "reflex-vision: exec %s: %s\n", argv[0], std::strerror(errno));
    ::_exit(127);
  }
  return pid;
}

pid_t spawn(const RunOptions& o, const Child& c, const SignalWait& sig, const VisionAssets* assets) {
  if (c.role == "bridge") return spawn_bridge(o, sig);
  if (o.run_role) {
    // Fork only: the child runs the role with the supervisor's config and assets.
    std::fflush(nullptr);  // nothing buffered is written twice
    const pid_t pid = ::fork();
    if (pid == 0) {
      sig.restore_in_child();
      child_signals();
      const std::string comm = "rv-" + (c.arg.empty() ? c.role : c.arg);
      ::prctl(PR_SET_NAME, comm.c_str());
      RoleArgs ra{o.cfg, c.arg_flag == "--camera" ? c.arg : "", c.arg_flag == "--process" ? c.arg : "",
                  c.role == "capture" ? o.record_dir : "", assets};
      const int rc = o.run_role(c.role, ra);
      std::fflush(nullptr);
      ::_exit(rc);
    }
    return pid;
  }
  std::vector<std::string> args;
  args.push_back(o.self_exe);
  args.insert(args.end(), o.child_args.begin(), o.child_args.end());
  args.push_back("--role");
  args.push_back(c.role);
  if (!c.arg_flag.empty()) {
    args.push_back(c.arg_flag);
    args.push_back(c.arg);
  }
  if (c.role == "capture" && !o.record_dir.empty()) {
    args.push_back("--record");
    args.push_back(o.record_dir);
  }
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    sig.restore_in_child();
    ::execv(o.self_exe.c_str(), argv.data());
    std::fprintf(stderr, "reflex-vision: exec %s: %s\n", o.self_exe.c_str(), std::strerror(errno));
    ::_exit(127);
  }
  return pid;
}

std::string describe_exit(int status) {
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return std::string("killed by signal ") + strsignal(WTERMSIG(status));
  return "stopped";
}

}  // namespace

void request_stop() noexcept { g_stop.store(true, std::memory_order_relaxed); }

Result<RunOutcome> run_supervisor(const RunOptions& o) {
  const auto& cfg = o.cfg;
  const auto names = shm_names(cfg);
  const auto table = runtime_table(cfg);
  g_stop.store(false);

  // Refuse to start over a running instance (a stale one, whose supervisor died, is reclaimed).
  const auto info = shm::Region::inspect(names.pipeline);
  if (info.exists && !info.stale)
    return fail(Errc::busy, "instance '" + cfg.instance + "' is already running (supervisor pid " +
                                std::to_string(info.creator_pid) + "): stop it first, or set another `instance:`");
  if (info.exists) {
    (void)shm::Region::unlink(names.pipeline);
    for (const auto& p : names.pools) (void)shm::Region::unlink(p);
    (void)shm::Region::unlink(names.exec);
  }
  auto shm = PipelineShm::create(cfg, table);
  if (!shm) return fail(shm.error().code, "creating " + names.pipeline + ": " + shm.error().message);
  auto& h = shm->header();
  h.supervisor_pid = static_cast<std::int32_t>(::getpid());
  h.frame_budget = o.frame_budget;

  std::vector<std::unique_ptr<FramePool>> pools;
  for (std::size_t c = 0; c < cfg.cameras.size(); ++c) {
    const auto& cc = cfg.cameras[c];
    FramePoolConfig pc;
    pc.max_readers = pool_readers(cfg, static_cast<int>(c));
    pc.slots = cc.pool_slots > 0 ? static_cast<std::uint32_t>(cc.pool_slots) : pc.max_readers + 2;
    pc.width = static_cast<std::uint32_t>(cc.width);
    pc.height = static_cast<std::uint32_t>(cc.height);
    pc.stride = static_cast<std::uint32_t>(cc.width * 2);
    pc.fourcc = static_cast<std::uint32_t>(vision::PixelFormat::yuyv);
    auto p = FramePool::create(names.pools[c], pc);
    if (!p) {
      for (std::size_t k = 0; k < c; ++k) (void)shm::Region::unlink(names.pools[k]);
      (void)shm::Region::unlink(names.pipeline);
      return fail(p.error().code, "frame pool of camera '" + cc.name + "': " + p.error().message);
    }
    pools.push_back(std::make_unique<FramePool>(std::move(*p)));
  }
  auto cleanup_shm = [&] {
    for (const auto& p : names.pools) (void)shm::Region::unlink(p);
    (void)shm::Region::unlink(names.pipeline);
  };
  auto db = open_rtdb(cfg, true);
  if (!db) {
    cleanup_shm();
    return fail(db.error().code, "RTDB: " + db.error().message);
  }
  const bool db_created = db->created();
  const int health_item = db->item_id("VISION_HEALTH");

  // The vision assets (colour LUT, per-camera ground tables), built once here: forked children
  // inherit them instead of each rebuilding them.
  std::unique_ptr<VisionAssets> assets;
  if (o.run_role) {
    auto a = VisionAssets::load(cfg);
    if (!a) {
      cleanup_shm();
      if (db_created) (void)rtdb::Rtdb::remove(db->region_name());
      return fail(a.error().code, "vision assets: " + a.error().message);
    }
    assets = std::move(*a);
  }
  SignalWait sig;

  // The children: readers first (they register on the pools), capture last.
  std::vector<Child> kids;
  if (cfg.architecture == Architecture::modular) {
    kids.push_back(Child{"executive", "", "", -1, -1, false});
    for (std::size_t i = 0; i < table.size(); ++i)
      if (table[i].kind == RuntimeKind::soft)
        kids.push_back(Child{"soft", "--process", table[i].name, static_cast<int>(i), table[i].camera, cfg.policy.restart_soft});
  } else {
    for (std::size_t i = 0; i < table.size(); ++i)
      kids.push_back(Child{"monolithic", "--camera", cfg.cameras[static_cast<std::size_t>(table[i].camera)].name,
                           static_cast<int>(i), table[i].camera, false});
  }
  if (o.display || cfg.display.enabled)
    kids.push_back(Child{"display", "--camera", cfg.display.camera, -1, cfg.camera_index(cfg.display.camera), true});
  if (cfg.team.enabled) kids.push_back(Child{"bridge", "", "", -1, -1, true});  // restarted if it dies
  for (std::size_t c = 0; c < cfg.cameras.size(); ++c)
    kids.push_back(Child{"capture", "--camera", cfg.cameras[c].name, -1, static_cast<int>(c), false});
  for (auto& k : kids) {
    k.pid = spawn(o, k, sig, assets.get());
    if (k.block >= 0) shm->process(static_cast<std::size_t>(k.block)).pid.store(k.pid, std::memory_order_relaxed);
  }

  RunOutcome out;
  auto& trace = out.trace;
  trace.architecture = to_string(cfg.architecture);
  trace.note = cfg.file + (cfg.emulate.enabled ? " emulation on" : "") + " seed " + std::to_string(cfg.sim.seed);
  for (const auto& c : cfg.cameras) trace.cameras.push_back({c.name, c.period()});
  for (const auto& r : table)
    trace.processes.push_back({r.name, r.camera, r.tracker, r.period, r.offset, r.priority, r.kind == RuntimeKind::hard});
  std::FILE* tf = nullptr;
  if (!o.trace_file.empty()) {
    tf = std::fopen(o.trace_file.c_str(), "w");
    if (tf) std::fputs(report::trace_header(trace).c_str(), tf);
    else std::fprintf(stderr, "reflex-vision: cannot write trace %s: %s\n", o.trace_file.c_str(), std::strerror(errno));
  }
  std::vector<SpscRing<report::TraceRecord>> rings;
  for (std::size_t i = 0; i < table.size(); ++i) rings.push_back(shm->trace_ring(i));
  auto drain = [&] {
    report::TraceRecord r;
    for (auto& ring : rings)
      while (ring.try_pop(r)) {
        trace.records.push_back(r);
        if (tf) std::fputs(report::trace_line(r).c_str(), tf);
      }
  };

  std::string fatal;
  std::vector<std::size_t> reclaimed(cfg.cameras.size(), 0);
  auto reap = [&](bool stopping) {
    int st = 0;
    pid_t pid;
    while ((pid = ::waitpid(-1, &st, WNOHANG)) > 0) {
      for (auto& k : kids) {
        if (k.pid != pid) continue;
        k.pid = 0;
        k.status = st;
        if (k.block >= 0) shm->process(static_cast<std::size_t>(k.block)).pid.store(0, std::memory_order_relaxed);
        if (k.camera >= 0) {
          const auto n = pools[static_cast<std::size_t>(k.camera)]->reclaim_dead_readers();
          reclaimed[static_cast<std::size_t>(k.camera)] += n;
          if (n && !stopping)
            std::fprintf(stderr, "\nreflex-vision: reclaimed %zu frame attachment(s) of %s\n", n, k.role == "soft" ? k.arg.c_str() : k.role.c_str());
        }
        if (stopping) {
          k.exited = true;
          break;
        }
        const bool clean = WIFEXITED(st) && WEXITSTATUS(st) == 0;
        if (k.role == "capture" && clean) {
          k.exited = true;  // the source ended or the frame budget was reached
        } else if (k.restartable && k.restarts < cfg.policy.max_restarts) {
          std::fprintf(stderr, "\nreflex-vision: %s %s (%s); restarting\n", k.role.c_str(), k.arg.c_str(), describe_exit(st).c_str());
          k.restart_at = std::chrono::steady_clock::now() +
                         std::chrono::duration_cast<std::chrono::steady_clock::duration>(cfg.policy.restart_backoff);
        } else {
          k.exited = true;
          if (fatal.empty()) fatal = k.role + (k.arg.empty() ? "" : " " + k.arg) + " " + describe_exit(st);
        }
        break;
      }
    }
  };

  // Wait until every process is initialised, then release the cameras on a common start time.
  const auto t_ready = std::chrono::steady_clock::now();
  bool all_ready = false;
  while (!all_ready && !g_stop.load() && fatal.empty()) {
    all_ready = true;
    for (std::size_t i = 0; i < table.size(); ++i) all_ready &= shm->process(i).ready.load(std::memory_order_acquire) != 0;
    reap(false);
    if (std::chrono::steady_clock::now() - t_ready > std::chrono::seconds(30)) {
      fatal = "processes did not get ready within 30 s";
      break;
    }
    if (!all_ready) sig.wait_until(std::chrono::steady_clock::now() + std::chrono::milliseconds(5));
  }
  h.start_time = Clock::now() + std::chrono::milliseconds(50);
  h.go.store(1, std::memory_order_release);

  const auto t0 = std::chrono::steady_clock::now();
  auto last_status = t0, last_health = t0;
  std::chrono::steady_clock::time_point budget_done{};
  const bool tty = ::isatty(2);
  auto status = [&](bool final_line) {
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::string s;
    char buf[160];
    std::snprintf(buf, sizeof buf, "[%6.1fs]", t);
    s += buf;
    for (std::size_t c = 0; c < cfg.cameras.size(); ++c) {
      std::snprintf(buf, sizeof buf, " %s %llu fr", cfg.cameras[c].name.c_str(),
                    static_cast<unsigned long long>(shm->camera(c).frames.load()));
      s += buf;
    }
    s += " |";
    for (std::size_t i = 0; i < table.size(); ++i) {
      const auto& b = shm->process(i);
      const auto skipped = b.skipped_activations.load() + b.coalesced.load();
      std::snprintf(buf, sizeof buf, " %s %llu", table[i].name.c_str(), static_cast<unsigned long long>(b.activations.load()));
      s += buf;
      if (skipped) {
        std::snprintf(buf, sizeof buf, "/sk%llu", static_cast<unsigned long long>(skipped));
        s += buf;
      }
      if (b.skipped_frames.load()) {
        std::snprintf(buf, sizeof buf, "/fr%llu", static_cast<unsigned long long>(b.skipped_frames.load()));
        s += buf;
      }
      if (b.deadline_misses.load()) {
        std::snprintf(buf, sizeof buf, "/dm%llu", static_cast<unsigned long long>(b.deadline_misses.load()));
        s += buf;
      }
    }
    if (tty && !final_line) std::fprintf(stderr, "\r%s\033[K", s.c_str());
    else std::fprintf(stderr, "%s\n", s.c_str());
  };
  auto write_health = [&] {
    if (health_item < 0) return;
    ReflexVisionHealth vh{};
    vh.task_count = static_cast<std::uint32_t>(std::min<std::size_t>(table.size(), REFLEX_MAX_VISION_TASKS));
    for (std::uint32_t i = 0; i < vh.task_count; ++i) {
      const auto& b = shm->process(i);
      auto& t = vh.tasks[i];
      copy_name(t.name, table[i].name);
      t.activations = static_cast<std::uint32_t>(b.activations.load());
      t.overruns = static_cast<std::uint32_t>(b.skipped_activations.load() + b.coalesced.load() + b.watchdog.load());
      t.skipped_frames = static_cast<std::uint32_t>(b.skipped_frames.load());
      t.deadline_misses = static_cast<std::uint32_t>(b.deadline_misses.load());
      t.max_interval_us = static_cast<std::uint32_t>(b.max_interval_ns.load() / 1000);
      t.last_response_us = static_cast<std::uint32_t>(b.last_response_ns.load() / 1000);
      vh.frame_seq = std::max<std::uint64_t>(vh.frame_seq, b.last_frame.load());
    }
    // The cameras: state (a camera whose capture process is gone shows OFF), frames, losses.
    vh.camera_count = static_cast<std::uint32_t>(std::min<std::size_t>(cfg.cameras.size(), REFLEX_MAX_VISION_CAMERAS));
    for (std::uint32_t c = 0; c < vh.camera_count; ++c) {
      bool running = false;
      for (const auto& k : kids) running |= k.role == "capture" && k.camera == static_cast<int>(c) && k.pid != 0;
      fill_camera_health(shm->camera(c), cfg.cameras[c].name.c_str(), running, vh.cameras[c]);
    }
    (void)db->put(health_item, vh);
  };

  // What a control process would read: the RTDB's ball items, sampled every 500 ms (summary).
  nlohmann::json ball_samples = nlohmann::json::array();
  auto last_sample = t0;
  const int ball_ids[2] = {db->item_id("BALL_FR"), db->item_id("BALL_OM")};
  auto sample_balls = [&] {
    for (int k = 0; k < 2; ++k) {
      if (ball_ids[k] < 0) continue;
      auto b = db->get<ReflexBall>(db->self(), ball_ids[k]);
      if (!b) continue;
      ball_samples.push_back({{"item", k == 0 ? "BALL_FR" : "BALL_OM"}, {"found", b->value.found != 0},
                              {"frame_seq", b->value.frame_seq}, {"ground_x", b->value.ground_x},
                              {"ground_y", b->value.ground_y}, {"age_ms", to_ms(b->age)}});
    }
  };
  // Wake-ups: the 100 ms tick (collector, health, samples, status, frame budget), a child's
  // exit (SIGCHLD), a restart's back-off, the end of --duration, SIGINT/SIGTERM. Clock::resync()
  // about once a second.
  constexpr auto kTick = std::chrono::milliseconds(100);
  auto next_tick = t0 + kTick;
  auto last_resync = t0;
  std::uint64_t resyncs = 0;
  const auto t_end = o.duration > Duration::zero()
                         ? t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(o.duration)
                         : std::chrono::steady_clock::time_point::max();
  while (fatal.empty() && !g_stop.load()) {
    auto wake = std::min(next_tick, t_end);
    for (const auto& k : kids)
      if (k.pid == 0 && !k.exited && k.restart_at != std::chrono::steady_clock::time_point{}) wake = std::min(wake, k.restart_at);
    sig.wait_until(wake);
    reap(false);
    const auto now = std::chrono::steady_clock::now();
    if (now >= next_tick) {
      drain();
      next_tick += kTick;
      if (next_tick <= now) next_tick = now + kTick;  // a stall: no catch-up burst
    }
    for (auto& k : kids) {
      if (k.pid == 0 && !k.exited && k.restart_at != std::chrono::steady_clock::time_point{} && now >= k.restart_at) {
        k.restart_at = {};
        ++k.restarts;
        if (k.block >= 0) {
          auto& b = shm->process(static_cast<std::size_t>(k.block));
          b.ready.store(0, std::memory_order_relaxed);
          b.restarts.fetch_add(1, std::memory_order_relaxed);
        }
        k.pid = spawn(o, k, sig, assets.get());
        if (k.block >= 0) shm->process(static_cast<std::size_t>(k.block)).pid.store(k.pid, std::memory_order_relaxed);
      }
    }
    if (now - last_sample >= std::chrono::milliseconds(500)) {
      sample_balls();
      last_sample = now;
    }
    // Keep the shared TSC conversion steered onto CLOCK_MONOTONIC (non-RT, rate-limited by the
    // clock itself too): every process of the pipeline stamps with it.
    if (now - last_resync >= std::chrono::seconds(1)) {
      Clock::resync();
      ++resyncs;
      last_resync = now;
    }
    if (now - last_health >= kTick) {
      write_health();
      last_health = now;
    }
    if (o.status_line && now - last_status >= cfg.status_interval) {
      status(false);
      last_status = now;
    }
    if (now >= t_end) break;
    if (o.frame_budget) {
      bool done = true;
      for (std::size_t c = 0; c < cfg.cameras.size(); ++c) done &= shm->camera(c).finished.load() != 0;
      if (done && budget_done == std::chrono::steady_clock::time_point{}) budget_done = now;
      // Let the last frames be processed (the slowest process may still be busy).
      if (done && now - budget_done > std::chrono::milliseconds(1500)) break;
    }
  }

  // Stop: everyone finishes its current work; wake the waiters so they notice.
  h.stop.store(1, std::memory_order_release);
  for (std::size_t i = 0; i < table.size(); ++i) shm->process(i).wake.signal();
  for (auto& p : pools) p->frame_event().signal();
  const auto t_stop = std::chrono::steady_clock::now();
  for (;;) {
    reap(true);
    drain();
    bool alive = false;
    for (const auto& k : kids) alive |= k.pid != 0;
    if (!alive) break;
    if (std::chrono::steady_clock::now() - t_stop > std::chrono::seconds(3)) {
      for (auto& k : kids)
        if (k.pid) ::kill(k.pid, SIGKILL);
    } else if (std::chrono::steady_clock::now() - t_stop > std::chrono::milliseconds(1500)) {
      for (auto& k : kids)
        if (k.pid) ::kill(k.pid, SIGTERM);
    }
    sig.wait_until(std::chrono::steady_clock::now() + std::chrono::milliseconds(10));
  }
  drain();
  write_health();
  if (tf) std::fclose(tf);
  if (o.status_line) status(true);

  // Summary.
  nlohmann::json procs = nlohmann::json::array();
  for (std::size_t i = 0; i < table.size(); ++i) {
    const auto& b = shm->process(i);
    procs.push_back({{"name", table[i].name},
                     {"kind", table[i].kind == RuntimeKind::hard ? "hard" : table[i].kind == RuntimeKind::soft ? "soft" : "monolithic"},
                     {"priority", table[i].priority},
                     {"released", b.released.load()},
                     {"activations", b.activations.load()},
                     {"skipped_activations", b.skipped_activations.load()},
                     {"coalesced", b.coalesced.load()},
                     {"skipped_frames", b.skipped_frames.load()},
                     {"deadline_misses", b.deadline_misses.load()},
                     {"no_frame", b.no_frame.load()},
                     {"watchdog", b.watchdog.load()},
                     {"trace_dropped", b.trace_dropped.load()},
                     {"restarts", b.restarts.load()},
                     {"max_interval_ms", static_cast<double>(b.max_interval_ns.load()) / 1e6}});
  }
  nlohmann::json cams = nlohmann::json::array();
  for (std::size_t c = 0; c < cfg.cameras.size(); ++c) {
    const auto st = pools[c]->stats();
    std::size_t registered = st.readers.size(), attached = 0;
    for (const auto& r : st.readers) attached += r.attached_slot >= 0;
    cams.push_back({{"name", cfg.cameras[c].name},
                    {"frames", shm->camera(c).frames.load()},
                    {"source_errors", shm->camera(c).source_errors.load()},
                    {"acquire_failures", st.acquire_failures},
                    {"readers_registered_at_exit", registered},
                    {"readers_attached_at_exit", attached},
                    {"readers_reclaimed", reclaimed[c]},
                    {"dropped", shm->camera(c).dropped.load()},
                    {"lost", shm->camera(c).lost.load()}});
  }
  int restarts = 0;
  for (const auto& k : kids) restarts += k.restarts;
  // The RTDB's last ball sightings (what control code would read now).
  nlohmann::json balls = nlohmann::json::object();
  for (const char* item : {"BALL_FR", "BALL_OM"}) {
    const int id = db->item_id(item);
    if (id < 0) continue;
    auto b = db->get<ReflexBall>(db->self(), id);
    if (!b) {
      balls[item] = {{"error", rtdb::to_string(b.error())}};
      continue;
    }
    balls[item] = {{"found", b->value.found != 0}, {"frame_seq", b->value.frame_seq}, {"ground_x", b->value.ground_x},
                   {"ground_y", b->value.ground_y}, {"distance_m", b->value.distance_m},
                   {"age_ms", to_ms(b->age)}, {"version", b->version}};
  }
  out.summary = {{"architecture", to_string(cfg.architecture)},
                 {"instance", cfg.instance},
                 {"config", cfg.file},
                 {"duration_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()},
                 {"processes", procs},
                 {"cameras", cams},
                 {"restarts", restarts},
                 {"clock_resyncs", resyncs},
                 {"rtdb", {{"region", db->region_name()}, {"agent", cfg.agent}, {"agent_id", db->self()}}},
                 {"rtdb_ball", balls},
                 {"rtdb_ball_samples", ball_samples},
                 {"trace_records", trace.records.size()},
                 {"error", fatal}};
  if (o.print_table) {
    const auto rep = report::analyse(trace);
    std::printf("\n%s", report::format_table3(rep).c_str());
    std::printf("%-12s %8s %8s %8s %8s %8s\n", "Process", "released", "skipped", "coalesc", "no_frame", "restarts");
    for (std::size_t i = 0; i < table.size(); ++i) {
      const auto& b = shm->process(i);
      std::printf("%-12s %8llu %8llu %8llu %8llu %8u\n", table[i].name.c_str(),
                  static_cast<unsigned long long>(table[i].kind == RuntimeKind::soft ? b.released.load() : b.activations.load()),
                  static_cast<unsigned long long>(b.skipped_activations.load()),
                  static_cast<unsigned long long>(b.coalesced.load()), static_cast<unsigned long long>(b.no_frame.load()),
                  b.restarts.load());
    }
  }
  pools.clear();
  cleanup_shm();
  (void)shm::Region::unlink(names.exec);
  if (db_created) (void)rtdb::Rtdb::remove(db->region_name());
  if (!fatal.empty()) {
    std::fprintf(stderr, "reflex-vision: stopped: %s\n", fatal.c_str());
    out.exit_code = 1;
  }
  return out;
}

}  // namespace reflex::pipeline
