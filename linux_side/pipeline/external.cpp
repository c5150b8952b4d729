// The host of an external process (process table `tracker: external`): a CAMBADA PMAN program
// reflex did not write, in the table under its PMAN name (this row's name). The host starts it
// (`program:`, with AGENT set to this robot's RTDB agent number, as CAMBADA's programs expect) or
// waits for it to attach by itself; each release of its camera's dispatcher becomes the program's
// PMAN activation (SIGCONT), its PMAN_epilogue completes the release, and both go into the process's
// activation log — so a team can move one tracker at a time onto reflex.
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

#include "linux_side/pipeline/role.hpp"
#include "linux_side/pman/host.hpp"
#include "rt/dispatch/dispatcher.hpp"

extern char** environ;

namespace reflex::pipeline {

namespace {

// Start the program; -1 (with a message) if it cannot be.
pid_t start_program(const ProcessConfig& pc, int agent) {
  std::vector<std::string> env_s;
  for (char** e = environ; *e; ++e)
    if (std::string(*e).rfind("AGENT=", 0) != 0) env_s.emplace_back(*e);
  env_s.push_back("AGENT=" + std::to_string(agent));
  std::vector<char*> env, argv;
  for (auto& e : env_s) env.push_back(e.data());
  env.push_back(nullptr);
  std::vector<std::string> args = pc.program;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  if (const int rc = ::posix_spawnp(&pid, argv[0], nullptr, nullptr, argv.data(), env.data()); rc != 0) {
    std::fprintf(stderr, "%s: cannot start %s: %s\n", pc.name.c_str(), argv[0], std::strerror(rc));
    return -1;
  }
  return pid;
}

struct ExternalHost {
  RoleContext& ctx;
  const ProcessConfig& pc;
  pman::HostTable& table;
  int entry;
  dispatch::DispatchInbox inbox;
  ActivationLog log;
  bool notify;  // it has successors: wake the dispatcher when done
  std::uint64_t index = 0;

  // One release: activate the program, wait for its epilogue (or the stop).
  void activate(const Release& rel, std::uint32_t folded) {
    ActivationRecord r;
    r.release = rel.at;
    r.deadline = rel.deadline != TimePoint{} ? rel.deadline : rel.at + pc.period;
    r.index = index++;
    r.kind = static_cast<std::uint8_t>(ActivationKind::dispatched);
    r.skipped_activations = rel.skipped_before + folded;
    if (folded) r.flags |= kActCoalesced;
    if (rel.skipped_before) r.flags |= kActOverrun;
    if (rel.flags & kReleaseHeld) r.flags |= kActHeld;
    if (rel.flags & kReleaseTimingChanged) r.flags |= kActTimingChanged;
    const auto seen = table.epilogues(entry);
    r.start = Clock::now();
    if (!table.release(entry)) {
      r.flags |= kActNoProcess;
    } else {
      while (!ctx.stopping() && table.attached(entry) != 0 &&
             !table.wait_epilogue(entry, seen, Clock::now() + std::chrono::milliseconds(200))) {
      }
    }
    r.end = Clock::now();
    inbox.done(rel.seq);
    if (notify && ctx.has_pool()) ctx.pool().frame_event().signal();
    log.record(r);
  }
};

}  // namespace

int run_external(const RoleArgs& a, std::size_t bi, const ProcessConfig& pc, bool notify) {
  const auto& cfg = a.cfg;
  auto ctx = RoleContext::open(a, a.process, RoleNeeds{notify ? cfg.camera_index(pc.camera) : -1, false, true, false});
  if (!ctx) return role_failed(a.process, ctx.error());
  auto& c = **ctx;
  auto table = pman::HostTable::attach(static_cast<key_t>(cfg.pman.key));
  if (!table) return role_failed(a.process, table.error());
  const int entry = table->index_of(pc.name);
  if (entry < 0) return role_failed(a.process, Error{Errc::not_found, "not in the PMAN table " + table->name()});
  pid_t child = -1;
  if (!pc.program.empty() && (child = start_program(pc, c.db().self())) < 0) return 1;
  auto& b = c.shm().process(bi);
  ExternalHost h{c, pc, *table, entry, dispatch::DispatchInbox(b.dispatch, c.shm().release_ring(bi)), c.shm().take_over_log(bi), notify};
  h.index = h.log.own_stats().activations;
  h.inbox.reset();
  b.ready.store(1, std::memory_order_release);
  while (!c.stopping()) {
    const auto seen = h.inbox.wake().value();
    Release rel;
    std::uint32_t folded = 0;
    if (!h.inbox.take_newest(rel, folded)) {
      (void)h.inbox.wake().wait(seen, Clock::now() + std::chrono::milliseconds(200));
      if (c.stopping()) break;
      if (child > 0 && ::waitpid(child, nullptr, WNOHANG) == child) {
        std::fprintf(stderr, "%s: %s exited\n", pc.name.c_str(), pc.program.front().c_str());
        return 1;  // restarted by the supervisor like any soft process
      }
      continue;
    }
    h.activate(rel, folded);
  }
  if (child > 0) {  // as PMAN_close(PMAN_CLFREE) does to registered processes
    ::kill(child, SIGINT);
    for (int i = 0; i < 100 && ::waitpid(child, nullptr, WNOHANG) == 0; ++i) ::usleep(10000);
    if (::waitpid(child, nullptr, WNOHANG) == 0) {
      ::kill(child, SIGKILL);
      ::waitpid(child, nullptr, 0);
    }
  }
  return 0;
}

}  // namespace reflex::pipeline
