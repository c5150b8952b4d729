// The supervisor's children (see children.hpp).
#include "linux_side/pipeline/children.hpp"

#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>

namespace reflex::pipeline {

const char* to_string(ChildRole r) noexcept {
  switch (r) {
    case ChildRole::capture: return "capture";
    case ChildRole::executive: return "executive";
    case ChildRole::soft: return "soft";
    case ChildRole::monolithic: return "monolithic";
    case ChildRole::display: return "display";
    case ChildRole::bridge: return "bridge";
  }
  return "?";
}

std::string describe_exit(int status) {
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return std::string("killed by signal ") + strsignal(WTERMSIG(status));
  return "stopped";
}

Children::Children(const RunOptions& o, PipelineShm& shm, std::vector<std::unique_ptr<FramePool>>& pools,
                   const VisionAssets* assets, const SignalWait& sig)
    : o_(o), shm_(shm), pools_(pools), assets_(assets), sig_(sig), reclaimed_(o.cfg.cameras.size(), 0) {}

void Children::plan(const std::vector<RuntimeProcess>& table) {
  const auto& cfg = o_.cfg;
  auto add = [&](ChildRole r, std::string arg, int block, int camera, bool restartable) {
    Child c;
    c.role = r;
    c.arg = std::move(arg);
    c.block = block;
    c.camera = camera;
    c.restartable = restartable;
    kids_.push_back(std::move(c));
  };
  if (cfg.architecture == Architecture::modular) {
    add(ChildRole::executive, "", -1, -1, false);
    for (std::size_t i = 0; i < table.size(); ++i)
      if (table[i].kind == RuntimeKind::soft)
        add(ChildRole::soft, table[i].name, static_cast<int>(i), table[i].camera, cfg.policy.restart_soft);
  } else {
    for (std::size_t i = 0; i < table.size(); ++i)
      add(ChildRole::monolithic, cfg.cameras[static_cast<std::size_t>(table[i].camera)].name, static_cast<int>(i),
          table[i].camera, false);
  }
  if (o_.display || cfg.display.enabled)
    add(ChildRole::display, cfg.display.camera, -1, cfg.camera_index(cfg.display.camera), true);
  if (cfg.team.enabled) add(ChildRole::bridge, "", -1, -1, true);
  for (std::size_t c = 0; c < cfg.cameras.size(); ++c) add(ChildRole::capture, cfg.cameras[c].name, -1, static_cast<int>(c), false);
}

/// The team bridge is its own program (Cyclone DDS allocates and runs its own threads: it never
/// shares a process with RT code): exec'd from the directory reflex-vision runs from.
pid_t Children::spawn_bridge() const {
  const auto& cfg = o_.cfg;
  const auto& t = cfg.team;
  const auto slash = o_.self_exe.rfind('/');
  const std::string exe = (slash == std::string::npos ? std::string(".") : o_.self_exe.substr(0, slash)) + "/reflex-bridge";
  std::vector<std::string> args{exe, "--agent", cfg.agent, "--team", t.name, "--quiet"};
  if (t.domain >= 0) args.insert(args.end(), {"--domain", std::to_string(t.domain)});
  if (t.period_ms > 0) args.insert(args.end(), {"--period-ms", std::to_string(t.period_ms)});
  if (t.lease_ms > 0) args.insert(args.end(), {"--lease-ms", std::to_string(t.lease_ms)});
  if (t.lease_periods > 0) args.insert(args.end(), {"--lease-periods", std::to_string(t.lease_periods)});
  if (t.max_clock_skew_ms > 0) args.insert(args.end(), {"--max-clock-skew-ms", std::to_string(t.max_clock_skew_ms)});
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
    sig_.restore_in_child();
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    // reflex-vision's stdout is its summary (--json: one JSON document); the bridge's own final
    // table goes with the other children's messages, to stderr.
    ::dup2(STDERR_FILENO, STDOUT_FILENO);
    ::execv(argv[0], argv.data());
    std::fprintf(stderr, "reflex-vision: exec %s: %s\n", argv[0], std::strerror(errno));
    ::_exit(127);
  }
  return pid;
}

pid_t Children::spawn(const Child& c) const {
  if (c.role == ChildRole::bridge) return spawn_bridge();
  std::fflush(nullptr);  // nothing buffered is written twice
  const pid_t pid = ::fork();
  if (pid == 0) {
    sig_.restore_in_child();
    child_signals();
    const std::string comm = "rv-" + (c.arg.empty() ? std::string(to_string(c.role)) : c.arg);
    ::prctl(PR_SET_NAME, comm.c_str());
    const bool cam_arg = c.role == ChildRole::capture || c.role == ChildRole::monolithic || c.role == ChildRole::display;
    RoleArgs ra{o_.cfg, cam_arg ? c.arg : "", c.role == ChildRole::soft ? c.arg : "",
                c.role == ChildRole::capture ? o_.record_dir : "", assets_};
    const int rc = o_.run_role(to_string(c.role), ra);
    std::fflush(nullptr);
    ::_exit(rc);
  }
  return pid;
}

void Children::spawn_all() {
  for (std::size_t i = 0; i < kids_.size(); ++i) {
    auto& k = kids_[i];
    k.pid = spawn(k);
    if (k.block >= 0) shm_.process(static_cast<std::size_t>(k.block)).pid.store(k.pid, std::memory_order_relaxed);
    if (i < kMaxChildren) shm_.header().children[i].store(k.pid, std::memory_order_relaxed);
  }
}

void Children::exited(Child& k, int st, bool stopping) {
  k.pid = 0;
  k.status = st;
  if (k.block >= 0) shm_.process(static_cast<std::size_t>(k.block)).pid.store(0, std::memory_order_relaxed);
  if (k.camera >= 0) {
    const auto n = pools_[static_cast<std::size_t>(k.camera)]->reclaim_dead_readers();
    reclaimed_[static_cast<std::size_t>(k.camera)] += n;
    if (n && !stopping) std::fprintf(stderr, "\nreflex-vision: reclaimed %zu frame attachment(s) of %s\n", n, k.label().c_str());
  }
  if (stopping) {
    k.exited = true;
    return;
  }
  const bool clean = WIFEXITED(st) && WEXITSTATUS(st) == 0;
  if (k.role == ChildRole::capture && clean) {
    k.exited = true;  // the source ended or the frame budget was reached
    return;
  }
  if (!k.restartable) {
    k.exited = true;
    if (fatal_.empty()) fatal_ = k.label() + " " + describe_exit(st);
    return;
  }
  // A rate, not a lifetime count: crashes within the window.
  const auto now = std::chrono::steady_clock::now();
  const auto window = std::chrono::duration_cast<std::chrono::steady_clock::duration>(o_.cfg.policy.restart_window);
  k.crashes.push_back(now);
  while (!k.crashes.empty() && now - k.crashes.front() > window) k.crashes.pop_front();
  if (static_cast<int>(k.crashes.size()) > o_.cfg.policy.max_restarts) {
    k.exited = true;
    k.given_up = true;
    std::fprintf(stderr, "\nreflex-vision: %s %s: %zu crashes within %.0f s (policy.max_restarts %d): giving up on it, the "
                 "rest runs on\n", k.label().c_str(), describe_exit(st).c_str(), k.crashes.size(),
                 to_ms(o_.cfg.policy.restart_window) / 1000, o_.cfg.policy.max_restarts);
    return;
  }
  std::fprintf(stderr, "\nreflex-vision: %s %s; restarting\n", k.label().c_str(), describe_exit(st).c_str());
  k.restart_at = now + std::chrono::duration_cast<std::chrono::steady_clock::duration>(o_.cfg.policy.restart_backoff);
}

void Children::reap(bool stopping) {
  int st = 0;
  pid_t pid;
  while ((pid = ::waitpid(-1, &st, WNOHANG)) > 0)
    for (auto& k : kids_)
      if (k.pid == pid) {
        exited(k, st, stopping);
        break;
      }
}

void Children::restart_due(SteadyTime now) {
  for (auto& k : kids_) {
    if (k.pid != 0 || k.exited || k.restart_at == SteadyTime{} || now < k.restart_at) continue;
    k.restart_at = {};
    ++k.restarts;
    if (k.block >= 0) {
      auto& b = shm_.process(static_cast<std::size_t>(k.block));
      b.ready.store(0, std::memory_order_relaxed);
      b.restarts.fetch_add(1, std::memory_order_relaxed);
    }
    k.pid = spawn(k);
    if (k.block >= 0) shm_.process(static_cast<std::size_t>(k.block)).pid.store(k.pid, std::memory_order_relaxed);
    const auto slot = static_cast<std::size_t>(&k - kids_.data());
    if (slot < kMaxChildren) shm_.header().children[slot].store(k.pid, std::memory_order_relaxed);
  }
}

SteadyTime Children::next_restart() const {
  auto t = SteadyTime::max();
  for (const auto& k : kids_)
    if (k.pid == 0 && !k.exited && k.restart_at != SteadyTime{}) t = std::min(t, k.restart_at);
  return t;
}

bool Children::any_alive() const {
  for (const auto& k : kids_)
    if (k.pid != 0) return true;
  return false;
}

void Children::signal_all(int sig) const {
  for (const auto& k : kids_)
    if (k.pid) ::kill(k.pid, sig);
}

bool Children::capture_running(int camera) const {
  for (const auto& k : kids_)
    if (k.role == ChildRole::capture && k.camera == camera && k.pid != 0) return true;
  return false;
}

const Child* Children::process_child(int block) const {
  for (const auto& k : kids_)
    if (k.block == block) return &k;
  return nullptr;
}

namespace {

/// The command name of a live process ("" if it is gone).
std::string comm_of(pid_t pid) {
  std::FILE* f = std::fopen(("/proc/" + std::to_string(pid) + "/comm").c_str(), "r");
  if (!f) return "";
  char buf[64] = {};
  const bool ok = std::fgets(buf, sizeof buf, f) != nullptr;
  std::fclose(f);
  std::string s = ok ? buf : "";
  if (!s.empty() && s.back() == '\n') s.pop_back();
  return s;
}

}  // namespace

std::size_t kill_orphans(const std::string& name) {
  const auto info = shm::Region::inspect(name);
  if (!info.exists || !info.stale || info.payload_size < sizeof(PipelineHeader)) return 0;
  auto r = shm::Region::open(name, kPipelineKind, kPipelineLayoutVersion, info.payload_size);
  if (!r) return 0;
  const auto& h = *static_cast<const PipelineHeader*>(r->payload());
  std::size_t killed = 0;
  for (const auto& slot : h.children) {
    const pid_t pid = slot.load(std::memory_order_relaxed);
    if (pid <= 1 || pid == ::getpid()) continue;
    const auto comm = comm_of(pid);
    if (comm.rfind("rv-", 0) != 0 && comm != "reflex-bridge") continue;  // gone, or another program by now
    if (::kill(pid, SIGKILL) == 0) {
      std::fprintf(stderr, "reflex-vision: killed pid %d (%s), left running by the dead supervisor of %s\n", pid, comm.c_str(),
                   name.c_str());
      ++killed;
    }
  }
  return killed;
}

int Children::restarts() const {
  int n = 0;
  for (const auto& k : kids_) n += k.restarts;
  return n;
}

}  // namespace reflex::pipeline
