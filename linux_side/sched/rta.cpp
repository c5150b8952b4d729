// Fixed-priority response-time analysis with offsets, and the schedule simulation (see rta.hpp).
#include "linux_side/sched/rta.hpp"

#include <algorithm>
#include <cstdio>
#include <map>
#include <numeric>
#include <tuple>

namespace reflex::sched {

namespace {

using Ns = std::int64_t;

constexpr std::size_t kMaxJobs = 20000;          // jobs of one unrolled transaction; beyond: no offset bound
constexpr Ns kMaxSpan = 3600LL * 1000000000LL;  // an hour: a longer hyperperiod gets no offset bound

Ns ceil_div(Ns a, Ns b) { return a <= 0 ? 0 : (a + b - 1) / b; }
Ns mod(Ns a, Ns b) { return ((a % b) + b) % b; }

bool higher(std::size_t j, std::size_t i, const std::vector<TaskModel>& all) {
  return j != i && all[j].cpu == all[i].cpu && all[j].priority >= all[i].priority;
}

/// Where a response came from: the window and what each task put into it.
struct Bound {
  Ns response = -1;             // -1: diverged
  std::vector<Ns> per_task;     // interference per input task in the worst window
};

/// The bound without offsets (every task released together, jitter delaying the analysed one).
Bound classic(std::size_t i, const std::vector<TaskModel>& all, Ns limit) {
  const auto& t = all[i];
  auto hp_demand = [&](Ns w, std::vector<Ns>* per) {
    Ns sum = 0;
    for (std::size_t j = 0; j < all.size(); ++j) {
      if (!higher(j, i, all)) continue;
      const Ns c = ceil_div(w + all[j].jitter.count(), all[j].period.count()) * all[j].wcet.count();
      sum += c;
      if (per) (*per)[j] += c;
    }
    return sum;
  };
  Bound b;
  b.per_task.assign(all.size(), 0);
  Ns w = t.blocking.count() + t.wcet.count();
  for (int iter = 0; iter < 100000 && w <= limit; ++iter) {
    const Ns next = t.blocking.count() + t.wcet.count() + hp_demand(w, nullptr);
    if (next == w) {
      hp_demand(w, &b.per_task);
      b.response = w + t.jitter.count();
      return b;
    }
    w = next;
  }
  hp_demand(std::min(w, limit), &b.per_task);
  return b;
}

/// A transaction's (or part of one's) jobs over its hyperperiod: phase in [0, period).
struct Job {
  Ns phase = 0, cost = 0;
  std::size_t task = 0;
};
struct Unrolled {
  Ns period = 1;
  std::vector<Job> jobs;
  bool ok = true;
};

Unrolled unroll(const std::vector<TaskModel>& all, const std::vector<std::size_t>& members) {
  Unrolled u;
  for (auto m : members) {
    u.period = std::lcm(u.period, all[m].period.count());
    if (u.period > kMaxSpan) return {1, {}, false};
  }
  for (auto m : members) {
    const Ns period = all[m].period.count();
    const auto n = static_cast<std::size_t>(u.period / period);
    if (u.jobs.size() + n > kMaxJobs) return {1, {}, false};
    for (std::size_t k = 0; k < n; ++k)
      u.jobs.push_back({mod(all[m].offset.count() + static_cast<Ns>(k) * period, u.period), all[m].wcet.count(), m});
  }
  return u;
}

/// Work of `u` released in [0, len) when time 0 is its phase `c`.
Ns demand(const Unrolled& u, Ns c, Ns len, std::vector<Ns>* per) {
  Ns sum = 0;
  for (const auto& j : u.jobs) {
    const Ns w = ceil_div(len - mod(j.phase - c, u.period), u.period) * j.cost;
    sum += w;
    if (per) (*per)[j.task] += w;
  }
  return sum;
}

/// The most work of `u` in any window of length `len` starting at one of its releases.
Ns max_demand(const Unrolled& u, Ns len, std::vector<Ns>* per) {
  Ns best = 0, best_c = 0;
  for (const auto& j : u.jobs) {
    const Ns d = demand(u, j.phase, len, nullptr);
    if (d > best) best = d, best_c = j.phase;
  }
  if (per) demand(u, best_c, len, per);
  return best;
}

/// What interferes with task i under the offset bound.
struct OffsetModel {
  Unrolled own;                  // i's own transaction: its higher-priority tasks...
  std::vector<Ns> mine;          // ...and i's release phases in own.period
  std::vector<Unrolled> others;  // the other transactions' higher-priority tasks
  std::vector<std::size_t> loose;  // jittered or phase-less higher-priority tasks
  bool ok = true;
};

OffsetModel offset_model(std::size_t i, const std::vector<TaskModel>& all) {
  OffsetModel m;
  std::map<int, std::vector<std::size_t>> groups;
  std::vector<std::size_t> own{i};
  for (std::size_t j = 0; j < all.size(); ++j) {
    if (!higher(j, i, all)) continue;
    if (all[j].transaction < 0 || all[j].jitter > Duration::zero()) m.loose.push_back(j);
    else if (all[j].transaction == all[i].transaction) own.push_back(j);
    else groups[all[j].transaction].push_back(j);
  }
  auto u = unroll(all, own);
  m.ok = u.ok;
  for (const auto& j : u.jobs) {
    if (j.task == i) m.mine.push_back(j.phase);
    else m.own.jobs.push_back(j);
  }
  m.own.period = u.period;
  for (const auto& [id, members] : groups) {
    m.others.push_back(unroll(all, members));
    if (!m.others.back().ok) m.ok = false;
  }
  return m;
}

/// Higher-priority work in a window of `len` from candidate phase `c` of i's own transaction.
Ns hp_work(const OffsetModel& m, const std::vector<TaskModel>& all, Ns c, Ns len, std::vector<Ns>* per) {
  Ns sum = demand(m.own, c, len, per);
  for (const auto& u : m.others) sum += max_demand(u, len, per);
  for (auto j : m.loose) {
    const Ns w = ceil_div(len + all[j].jitter.count(), all[j].period.count()) * all[j].wcet.count();
    sum += w;
    if (per) (*per)[j] += w;
  }
  return sum;
}

/// Least fixed point of len = f(len) from `start`, or -1 past `limit`.
template <class F>
Ns fixed_point(Ns start, Ns limit, F f) {
  Ns len = start;
  for (int iter = 0; iter < 100000 && len <= limit; ++iter) {
    const Ns next = f(len);
    if (next <= len) return len;
    len = next;
  }
  return -1;
}

/// The bound with offsets: every candidate start of the busy period in i's own transaction, every
/// job of i in that busy period.
Bound with_offsets(std::size_t i, const std::vector<TaskModel>& all, Ns limit) {
  const auto& t = all[i];
  Bound b;
  const auto m = offset_model(i, all);
  if (!m.ok) return b;
  const Ns period = m.own.period, cost = t.wcet.count(), block = t.blocking.count();
  std::vector<Ns> cands = m.mine;
  for (const auto& j : m.own.jobs) cands.push_back(j.phase);
  std::sort(cands.begin(), cands.end());
  cands.erase(std::unique(cands.begin(), cands.end()), cands.end());
  Ns worst = 0, worst_c = 0, worst_len = 0;
  for (Ns c : cands) {
    // releases of i in [0, len) / in [0, a] when time 0 is phase c
    auto mine_before = [&](Ns len) {
      Ns n = 0;
      for (Ns p : m.mine) n += ceil_div(len - mod(p - c, period), period);
      return n;
    };
    const Ns busy = fixed_point(1, limit, [&](Ns len) { return block + hp_work(m, all, c, len, nullptr) + cost * mine_before(len); });
    if (busy < 0) return b;
    for (Ns p : m.mine) {
      for (Ns a = mod(p - c, period); a < busy; a += period) {
        const Ns upto = mine_before(a + 1);
        const Ns done = fixed_point(a + cost, limit, [&](Ns len) { return block + hp_work(m, all, c, len, nullptr) + cost * upto; });
        if (done < 0) return b;
        if (done - a > worst) worst = done - a, worst_c = c, worst_len = done;
      }
    }
  }
  b.per_task.assign(all.size(), 0);
  hp_work(m, all, worst_c, worst_len, &b.per_task);
  b.response = worst;
  return b;
}

TaskResult response_of(std::size_t i, const std::vector<TaskModel>& all) {
  const auto& t = all[i];
  TaskResult r;
  r.name = t.name;
  r.cpu = t.cpu;
  r.deadline = t.deadline > Duration::zero() ? t.deadline : t.period;
  const Ns limit = std::max<Ns>(r.deadline.count(), t.period.count()) * 1000;  // far past any deadline: diverged
  Bound b = classic(i, all, limit);
  // Higher-priority and own work beyond the CPU: the backlog grows without end, job after job.
  double load = static_cast<double>(t.wcet.count()) / static_cast<double>(t.period.count());
  for (std::size_t j = 0; j < all.size(); ++j)
    if (higher(j, i, all)) load += static_cast<double>(all[j].wcet.count()) / static_cast<double>(all[j].period.count());
  if (load > 1.0) b.response = -1;
  r.without_offsets = b.response < 0 ? Duration::max() : Duration(b.response);
  if (load <= 1.0 && t.transaction >= 0 && t.jitter == Duration::zero()) {
    Bound o = with_offsets(i, all, limit);
    if (o.response >= 0 && (b.response < 0 || o.response < b.response)) {
      b = std::move(o);
      r.offsets_used = true;
    }
  }
  r.response = b.response < 0 ? Duration::max() : Duration(b.response);
  r.meets = r.response <= r.deadline;
  Ns best = 0;
  for (std::size_t j = 0; j < all.size(); ++j) {
    if (j == i || b.per_task[j] <= best) continue;
    best = b.per_task[j];
    r.worst_interferer = all[j].name;
    r.interference = Duration(best);
  }
  return r;
}

}  // namespace

bool Analysis::schedulable() const noexcept {
  return std::all_of(tasks.begin(), tasks.end(), [](const TaskResult& t) { return t.meets; });
}

Analysis analyse(const std::vector<TaskModel>& in) {
  std::vector<TaskModel> tasks;
  for (const auto& t : in)
    if (t.period > Duration::zero() && t.wcet > Duration::zero()) tasks.push_back(t);
  Analysis a;
  std::map<int, double> load;
  for (const auto& t : tasks) load[t.cpu] += static_cast<double>(t.wcet.count()) / static_cast<double>(t.period.count());
  for (const auto& [cpu, u] : load) a.cpus.push_back({cpu, u});
  for (std::size_t i = 0; i < tasks.size(); ++i)
    if (tasks[i].analysed) a.tasks.push_back(response_of(i, tasks));
  return a;
}

std::string describe(const Analysis& a) {
  std::string out;
  char buf[200];
  for (const auto& t : a.tasks) {
    const bool inf = t.response == Duration::max();
    std::snprintf(buf, sizeof buf, "  %-10s CPU %d: worst-case response %s ms, deadline %.1f ms: %s", t.name.c_str(), t.cpu,
                  inf ? "unbounded" : std::to_string(to_ms(t.response)).substr(0, 6).c_str(), to_ms(t.deadline),
                  t.meets ? "meets it" : "MISSES it");
    out += buf;
    if (!t.worst_interferer.empty()) {
      std::snprintf(buf, sizeof buf, " (most interference: %s, %.1f ms)", t.worst_interferer.c_str(), to_ms(t.interference));
      out += buf;
    }
    out += "\n";
  }
  for (const auto& c : a.cpus) {
    std::snprintf(buf, sizeof buf, "  CPU %d: utilisation %.0f %%\n", c.cpu, c.utilisation * 100);
    out += buf;
  }
  return out;
}

Duration hyperperiod(const std::vector<TaskModel>& tasks) {
  Ns h = 1;
  for (const auto& t : tasks) {
    if (t.period <= Duration::zero()) continue;
    h = std::lcm(h, t.period.count());
    if (h > kMaxSpan) return Duration::max();
  }
  return Duration(h);
}

namespace {

struct SimJob {
  Ns release = 0, left = 0;
  std::size_t task = 0;
};

/// One CPU's schedule: `jobs` sorted by release.
void simulate_cpu(const std::vector<TaskModel>& tasks, std::vector<SimJob> jobs, int cpu, Ns horizon, Schedule& s) {
  std::vector<SimJob> ready;
  std::size_t next = 0;
  Ns now = 0;
  auto before = [&](const SimJob& x, const SimJob& y) {  // x runs before y
    if (tasks[x.task].priority != tasks[y.task].priority) return tasks[x.task].priority > tasks[y.task].priority;
    return std::tie(x.release, x.task) < std::tie(y.release, y.task);
  };
  while (now < horizon) {
    while (next < jobs.size() && jobs[next].release <= now) ready.push_back(jobs[next++]);
    if (ready.empty()) {
      if (next == jobs.size()) break;
      now = jobs[next].release;
      continue;
    }
    auto run = std::min_element(ready.begin(), ready.end(), before);
    const Ns until = std::min({now + run->left, next < jobs.size() ? jobs[next].release : horizon, horizon});
    auto& segs = s.segments;
    if (!segs.empty() && segs.back().cpu == cpu && segs.back().task == run->task && segs.back().end == Duration(now))
      segs.back().end = Duration(until);
    else
      segs.push_back({run->task, cpu, Duration(now), Duration(until)});
    run->left -= until - now;
    now = until;
    if (run->left == 0) {
      auto& w = s.worst_response[run->task];
      w = std::max(w, Duration(now - run->release));
      ready.erase(run);
    }
  }
  for (const auto& j : ready) s.worst_response[j.task] = std::max(s.worst_response[j.task], Duration(horizon - j.release));
}

}  // namespace

Schedule simulate(const std::vector<TaskModel>& tasks, Duration horizon) {
  Schedule s;
  s.worst_response.assign(tasks.size(), Duration::zero());
  std::map<int, std::vector<SimJob>> per_cpu;
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    const auto& t = tasks[i];
    if (t.period <= Duration::zero() || t.wcet <= Duration::zero()) continue;
    for (Ns r = t.offset.count(); r < horizon.count(); r += t.period.count()) per_cpu[t.cpu].push_back({r, t.wcet.count(), i});
  }
  for (auto& [cpu, jobs] : per_cpu) {
    std::stable_sort(jobs.begin(), jobs.end(), [](const SimJob& a, const SimJob& b) { return a.release < b.release; });
    simulate_cpu(tasks, std::move(jobs), cpu, horizon.count(), s);
  }
  return s;
}

}  // namespace reflex::sched
