// The executive: periodic release counts on the exact grid, event release with a watchdog (no event
// -> a watchdog activation counted as a miss), trace order, stats read from another process
// (reflex-exec-stats --json), modules loaded by name (unknown -> clear error), priority order of two
// tasks released together, and the unprivileged child (strict fails, lax runs best-effort).
#include <gtest/gtest.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <atomic>
#include <cstdio>
#include <thread>

#include "rt/executive/executive.hpp"
#include "rt/executive/stats_reader.hpp"
#include "tests/rt/sched/drop_privileges.hpp"

using namespace reflex;
using namespace reflex::exec;
using namespace std::chrono_literals;

namespace {

void noop_body(TaskContext& ctx, const Activation& a) { ctx.record->frame_seq = a.event_seq * 1000 + a.index; }
int counting_init(TaskContext& ctx) {
  ctx.state = ctx.scratch.data();
  return ctx.scratch.size() >= 8 ? 0 : 22;
}
void counting_body(TaskContext& ctx, const Activation&) {
  auto* n = static_cast<std::uint64_t*>(ctx.state);
  ctx.record->frame_seq = ++*n;
}
std::atomic<int> g_cleanups{0};
void counting_cleanup(TaskContext&) { ++g_cleanups; }

}  // namespace

REFLEX_RT_MODULE(test_noop, nullptr, nullptr, noop_body);
REFLEX_RT_MODULE(test_counting, counting_init, counting_cleanup, counting_body);

namespace {

std::string unique_name(const char* what) { return std::string("reflex.test.exec.") + what + "." + std::to_string(getpid()); }

ExecutiveConfig base_config(const char* what) {
  ExecutiveConfig c;
  c.shm_name = unique_name(what);
  c.lock_memory = false;       // keep tests light; the hygiene tests cover mlockall
  c.hold_dma_latency = false;
  c.trace_capacity = 1024;
  return c;
}

TaskConfig periodic(const std::string& name, const std::string& module, Duration period, int prio) {
  TaskConfig t;
  t.name = name;
  t.module = module;
  t.period = period;
  t.priority = prio;
  return t;
}

// Wait (polling, with a generous bound) until task i has at least n activations.
bool wait_activations(Executive& ex, std::size_t i, std::uint64_t n, std::chrono::seconds limit = 20s) {
  const auto t0 = std::chrono::steady_clock::now();
  while (ex.stats(i).activations < n) {
    if (std::chrono::steady_clock::now() - t0 > limit) return false;
    std::this_thread::sleep_for(1ms);
  }
  return true;
}

std::vector<ActivationRecord> drain(Executive& ex, std::size_t i) {
  std::vector<ActivationRecord> v;
  ActivationRecord r;
  while (ex.try_pop_trace(i, r)) v.push_back(r);
  return v;
}

}  // namespace

TEST(Executive, PeriodicReleasesFollowTheGridAndAreAllTraced) {
  auto cfg = base_config("periodic");
  cfg.tasks.push_back(periodic("counter", "test_counting", 2ms, 40));
  cfg.tasks[0].scratch_bytes = 64;
  cfg.tasks[0].offset = 1ms;
  const int cleanups0 = g_cleanups.load();
  {
    auto ex = Executive::create(cfg);
    ASSERT_TRUE(ex) << ex.error().message;
    ASSERT_TRUE((*ex)->start());
    ASSERT_TRUE(wait_activations(**ex, 0, 150));
    (*ex)->stop();
    const auto st = (*ex)->stats(0);
    const auto tr = drain(**ex, 0);
    EXPECT_EQ(st.activations, tr.size() + st.trace_dropped);
    EXPECT_EQ(st.trace_dropped, 0u);
    ASSERT_GE(tr.size(), 150u);
    for (std::size_t k = 0; k < tr.size(); ++k) {
      EXPECT_EQ(tr[k].index, k);
      EXPECT_EQ(tr[k].frame_seq, k + 1);  // the body's preallocated counter
      // catch_up: release k is exactly origin + offset + k * period, however late the wake-up was
      EXPECT_EQ(tr[k].release, (*ex)->origin() + 1ms + static_cast<std::int64_t>(k) * 2ms) << k;
      EXPECT_LE(tr[k].release, tr[k].start);
      EXPECT_LE(tr[k].start, tr[k].end);
      if (k) {
        EXPECT_LT(tr[k - 1].start, tr[k].start);
      }
    }
    EXPECT_EQ(st.response.count(), st.activations);
    EXPECT_EQ(st.interval.count(), st.activations - 1);
  }
  EXPECT_EQ(g_cleanups.load(), cleanups0 + 1);  // cleanup ran once, at destruction
}

TEST(Executive, EventReleaseAndWatchdog) {
  LocalEvent frames;
  auto cfg = base_config("event");
  TaskConfig t;
  t.name = "avoid";
  t.module = "test_noop";
  t.release = ReleaseKind::event;
  t.event = "front";
  t.watchdog = 40ms;
  t.priority = 40;
  cfg.tasks.push_back(t);
  auto ex = Executive::create(cfg, {{"front", &frames}});
  ASSERT_TRUE(ex) << ex.error().message;
  ASSERT_TRUE((*ex)->start());
  // Five frames, each waited for (the watchdog may also fire in between on a stalled VM).
  for (int i = 0; i < 5; ++i) {
    const auto before = (*ex)->stats(0).activations;
    frames.signal();
    ASSERT_TRUE(wait_activations(**ex, 0, before + 1));
  }
  // Then no frame: the watchdog must release the task, twice at least.
  const auto w0 = (*ex)->stats(0).watchdog;
  const auto t0 = std::chrono::steady_clock::now();
  while ((*ex)->stats(0).watchdog < w0 + 2 && std::chrono::steady_clock::now() - t0 < 20s) std::this_thread::sleep_for(1ms);
  (*ex)->stop();
  const auto st = (*ex)->stats(0);
  const auto tr = drain(**ex, 0);
  ASSERT_EQ(tr.size(), st.activations);
  std::uint64_t events = 0, watchdogs = 0, expect_seq = 1;
  for (const auto& r : tr) {
    if (r.kind == static_cast<std::uint8_t>(ActivationKind::event)) {
      EXPECT_EQ(r.event_seq, expect_seq++);  // every frame seen, in order
      EXPECT_EQ(r.frame_seq, r.event_seq * 1000 + r.index);
      ++events;
    } else {
      EXPECT_EQ(r.kind, static_cast<std::uint8_t>(ActivationKind::watchdog));
      EXPECT_TRUE(r.flags & kActWatchdog);
      ++watchdogs;
    }
  }
  EXPECT_EQ(events, 5u);
  EXPECT_EQ(watchdogs, st.watchdog);
  EXPECT_GE(st.watchdog, w0 + 2);
  // A watchdog release is counted as such, not as a deadline miss: the task ran on time, its
  // event did not come (the host decides what that means: the camera task calls it a lost frame).
}

TEST(Executive, StatsAreReadableFromAnotherProcess) {
  auto cfg = base_config("xproc");
  cfg.tasks.push_back(periodic("alpha", "test_noop", 2ms, 40));
  cfg.tasks.push_back(periodic("beta", "test_noop", 4ms, 39));
  auto ex = Executive::create(cfg);
  ASSERT_TRUE(ex) << ex.error().message;
  ASSERT_TRUE((*ex)->start());
  ASSERT_TRUE(wait_activations(**ex, 1, 20));
  const std::string cmd = std::string(REFLEX_EXEC_STATS_BIN) + " --json --name " + cfg.shm_name;
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  ASSERT_EQ(pclose(p), 0) << out;
  const auto after = (*ex)->stats(0).activations;
  (*ex)->stop();
  const auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j["pid"].get<int>(), getpid());
  EXPECT_TRUE(j["running"].get<bool>());
  ASSERT_EQ(j["tasks"].size(), 2u);
  EXPECT_EQ(j["tasks"][0]["name"], "alpha");
  EXPECT_EQ(j["tasks"][1]["name"], "beta");
  EXPECT_EQ(j["tasks"][1]["priority"], 39);
  const auto seen = j["tasks"][0]["activations"].get<std::uint64_t>();
  EXPECT_GE(seen, 20u);
  EXPECT_LE(seen, after);
  EXPECT_EQ(j["tasks"][0]["response"]["count"].get<std::uint64_t>(), seen);  // a consistent snapshot
}

TEST(Executive, ModulesAreLoadedByNameFromTheConfig) {
  const std::string good = R"(
executive:
  shm_name: reflex.test.exec.cfg
  tasks:
    - {name: a, module: test_noop, period_ms: 5, priority: 30}
    - {name: b, module: test_counting, period_ms: 10, priority: 31, scratch_bytes: 8, overrun: skip, params: {k: v}}
)";
  auto c = parse_config(good, "exec.yaml");
  ASSERT_TRUE(c) << c.error().message;
  ASSERT_EQ(c->tasks.size(), 2u);
  EXPECT_EQ(c->tasks[1].module, "test_counting");
  EXPECT_EQ(c->tasks[1].period, 10ms);
  EXPECT_EQ(c->tasks[1].overrun, rt::OverrunPolicy::skip);
  EXPECT_EQ(c->tasks[1].params.at("k"), "v");

  const std::string bad = R"(
executive:
  tasks:
    - {name: a, module: test_noop, period_ms: 5, priority: 30}
    - name: b
      module: no_such_module
      period_ms: 10
)";
  auto e = parse_config(bad, "exec.yaml");
  ASSERT_FALSE(e);
  EXPECT_NE(e.error().message.find("exec.yaml:6: executive.tasks[1].module: \"no_such_module\" is not a registered module"),
            std::string::npos)
      << e.error().message;
  EXPECT_NE(e.error().message.find("test_noop"), std::string::npos) << "lists the registered modules";

  auto cfg = base_config("unknown");
  cfg.tasks.push_back(periodic("x", "nope", 5ms, 30));
  auto ex = Executive::create(cfg);
  ASSERT_FALSE(ex);
  EXPECT_EQ(ex.error().code, Errc::not_found);
  EXPECT_NE(ex.error().message.find("\"nope\" is not a registered module"), std::string::npos) << ex.error().message;

  auto bad_prio = parse_config("executive:\n  tasks:\n    - {name: a, module: test_noop, period_ms: 5, priority: 120}\n", "p.yaml");
  ASSERT_FALSE(bad_prio);
  EXPECT_NE(bad_prio.error().message.find("p.yaml:3: executive.tasks[0].priority: 120 is outside 1..99"), std::string::npos)
      << bad_prio.error().message;
}

TEST(Executive, TwoTasksReleasedTogetherRunHighestPriorityFirst) {
  auto cfg = base_config("prio");
  // Same period, same offset, same CPU: every release wakes both at the same instant.
  cfg.tasks.push_back(periodic("low", "test_noop", 3ms, 30));
  cfg.tasks.push_back(periodic("high", "test_noop", 3ms, 60));
  auto ex = Executive::create(cfg);
  ASSERT_TRUE(ex) << ex.error().message;
  ASSERT_TRUE((*ex)->start());
  if ((*ex)->best_effort()) {
    (*ex)->stop();
    GTEST_SKIP() << "no SCHED_FIFO here: priority order is not defined";
  }
  ASSERT_TRUE(wait_activations(**ex, 0, 60));
  (*ex)->stop();
  const auto low = drain(**ex, 0), high = drain(**ex, 1);
  const std::size_t n = std::min(low.size(), high.size());
  ASSERT_GE(n, 60u);
  // Expected sequence per release: high.start, high.end, low.start, low.end.
  for (std::size_t k = 0; k < n; ++k) {
    ASSERT_EQ(low[k].release, high[k].release);
    std::vector<std::pair<TimePoint, std::string>> seq{
        {low[k].start, "low.start"}, {low[k].end, "low.end"}, {high[k].start, "high.start"}, {high[k].end, "high.end"}};
    std::stable_sort(seq.begin(), seq.end(), [](auto& a, auto& b) { return a.first < b.first; });
    std::string got;
    for (auto& s : seq) got += s.second + " ";
    EXPECT_EQ(got, "high.start high.end low.start low.end ") << "release " << k;
  }
}

TEST(Executive, UnprivilegedStrictFailsAndLaxRunsBestEffort) {
  const std::string name = unique_name("unpriv");
  const auto r = rt_testing::run_unprivileged([&] {
    std::string out;
    for (bool strict : {true, false}) {
      ExecutiveConfig cfg;
      cfg.shm_name = name;
      cfg.strict = strict;
      cfg.lock_memory = false;
      cfg.hold_dma_latency = false;
      cfg.tasks.push_back(periodic("t", "test_noop", 2ms, 45));
      auto ex = Executive::create(cfg);
      if (!ex) { out += "create-error " + ex.error().message + "\n"; continue; }
      auto s = (*ex)->start();
      if (!s) { out += std::string(strict ? "strict" : "lax") + ":start-error " + s.error().message + "\n"; continue; }
      const auto t0 = std::chrono::steady_clock::now();
      while ((*ex)->stats(0).activations < 10 && std::chrono::steady_clock::now() - t0 < 20s) std::this_thread::sleep_for(1ms);
      (*ex)->stop();
      out += std::string(strict ? "strict" : "lax") + ":ran best_effort=" + ((*ex)->best_effort() ? "1" : "0") +
             " activations>=10=" + ((*ex)->stats(0).activations >= 10 ? "1" : "0") + "\n";
    }
    return out;
  });
  ASSERT_EQ(r.exit_code, 0);
  EXPECT_NE(r.output.find("strict:start-error task t: sched_setscheduler(SCHED_FIFO, 45)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("CAP_SYS_NICE"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("lax:ran best_effort=1 activations>=10=1"), std::string::npos) << r.output;
}
