// Fixed-priority response-time analysis (see rta.hpp).
#include "linux_side/sched/rta.hpp"

#include <algorithm>
#include <cstdio>
#include <map>

namespace reflex::sched {

namespace {

using Ns = std::int64_t;

Ns ceil_div(Ns a, Ns b) { return (a + b - 1) / b; }

bool higher(const TaskModel& j, const TaskModel& i) { return &j != &i && j.cpu == i.cpu && j.priority >= i.priority; }

/// w = B + C + sum ceil((w + J_j) / T_j) C_j, iterated to its fixed point (or past the limit).
TaskResult response_of(const TaskModel& t, const std::vector<TaskModel>& all) {
  TaskResult r;
  r.name = t.name;
  r.cpu = t.cpu;
  r.deadline = t.deadline > Duration::zero() ? t.deadline : t.period;
  const Ns limit = std::max<Ns>(r.deadline.count(), t.period.count()) * 1000;  // far past any deadline: diverged
  Ns w = t.blocking.count() + t.wcet.count();
  for (int iter = 0; iter < 100000; ++iter) {
    Ns next = t.blocking.count() + t.wcet.count();
    for (const auto& j : all)
      if (higher(j, t) && j.period > Duration::zero()) next += ceil_div(w + j.jitter.count(), j.period.count()) * j.wcet.count();
    if (next == w || next > limit) {
      w = next;
      break;
    }
    w = next;
  }
  if (w > limit) {
    r.response = Duration::max();
  } else {
    r.response = Duration(w + t.jitter.count());
  }
  r.meets = r.response <= r.deadline;
  Ns best = 0;
  const Ns window = std::min<Ns>(w, limit);
  for (const auto& j : all) {
    if (!higher(j, t) || j.period <= Duration::zero()) continue;
    const Ns c = ceil_div(window + j.jitter.count(), j.period.count()) * j.wcet.count();
    if (c > best) {
      best = c;
      r.worst_interferer = j.name;
      r.interference = Duration(c);
    }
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
  for (const auto& t : tasks)
    if (t.analysed) a.tasks.push_back(response_of(t, tasks));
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

}  // namespace reflex::sched
