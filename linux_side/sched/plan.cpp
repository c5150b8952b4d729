// Offset (and priority) planning for a robot config (see plan.hpp).
#include "linux_side/sched/plan.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <tuple>

#include "rt/dispatch/release_rule.hpp"

namespace reflex::sched {

using pipeline::RobotConfig;
using pipeline::TaskClass;

namespace {

/// Whole frames of its camera in `d` for process `p`.
std::int64_t frames(const RobotConfig& cfg, const pipeline::ProcessConfig& p, Duration d) {
  const auto* cam = cfg.camera(p.camera);
  if (!cam || cam->period() <= Duration::zero()) return 0;
  return std::llround(static_cast<double>(d.count()) / static_cast<double>(cam->period().count()));
}

/// The most cost released at one frame of one camera, over the cameras' hyperperiods (in frames).
double peak_load_ms(const RobotConfig& cfg, const Costs& costs) {
  double peak = 0;
  for (const auto& cam : cfg.cameras) {
    std::int64_t span = 1;
    for (const auto& p : cfg.processes)
      if (p.camera == cam.name) span = std::lcm(span, std::max<std::int64_t>(1, frames(cfg, p, p.period)));
    for (std::int64_t k = 0; k < std::min<std::int64_t>(span, 100000); ++k) {
      double sum = 0;
      for (std::size_t i = 0; i < cfg.processes.size() && i < costs.process.size(); ++i) {
        const auto& p = cfg.processes[i];
        if (p.camera != cam.name) continue;
        const auto per = static_cast<std::uint64_t>(std::max<std::int64_t>(1, frames(cfg, p, p.period)));
        const auto off = static_cast<std::uint64_t>(frames(cfg, p, p.offset));
        if (dispatch::is_released(static_cast<std::uint64_t>(k) + per * (off / per + 1), per, off)) sum += to_ms(costs.process[i]);
      }
      peak = std::max(peak, sum);
    }
  }
  return peak;
}

PlanScore score(const RobotConfig& cfg, const Costs& costs, long online, Analysis* out) {
  const auto a = analyse(config_model(cfg, costs, false, online).tasks);
  PlanScore s;
  for (const auto& t : a.tasks) {
    s.misses += !t.meets;
    const bool inf = t.response == Duration::max();
    s.worst_ratio = std::max(s.worst_ratio, inf ? std::numeric_limits<double>::infinity() : to_ms(t.response) / to_ms(t.deadline));
    s.sum_ms += inf ? 1e12 : to_ms(t.response);
  }
  s.peak_load_ms = peak_load_ms(cfg, costs);
  if (out) *out = a;
  return s;
}

bool better(const PlanScore& a, const PlanScore& b, Objective o) {
  if (o == Objective::load)
    return std::tie(a.peak_load_ms, a.misses, a.worst_ratio, a.sum_ms) < std::tie(b.peak_load_ms, b.misses, b.worst_ratio, b.sum_ms);
  return std::tie(a.misses, a.worst_ratio, a.sum_ms) < std::tie(b.misses, b.worst_ratio, b.sum_ms);
}

/// Each process's candidate offsets: whole frames below its period (hard tasks keep theirs).
std::vector<std::vector<Duration>> choices(const RobotConfig& cfg) {
  std::vector<std::vector<Duration>> out;
  for (const auto& p : cfg.processes) {
    const auto* cam = cfg.camera(p.camera);
    const auto n = frames(cfg, p, p.period);
    if (p.klass == TaskClass::hard || !cam || n <= 1) {
      out.push_back({p.offset});
      continue;
    }
    std::vector<Duration> c;
    for (std::int64_t k = 0; k < n; ++k) c.push_back(Duration(static_cast<std::int64_t>(std::llround(static_cast<double>(k) * 1e9 / cam->fps))));
    out.push_back(c);
  }
  return out;
}

void search_exhaustive(RobotConfig& best, PlanScore& best_score, const std::vector<std::vector<Duration>>& ch, const Costs& costs,
                       long online, Objective o, Plan& plan) {
  std::vector<std::size_t> idx(ch.size(), 0);
  RobotConfig cfg = best;
  while (true) {
    for (std::size_t i = 0; i < ch.size(); ++i) cfg.processes[i].offset = ch[i][idx[i]];
    const auto s = score(cfg, costs, online, nullptr);
    ++plan.evaluated;
    if (better(s, best_score, o)) best_score = s, best = cfg;
    std::size_t i = 0;
    while (i < ch.size() && ++idx[i] == ch[i].size()) idx[i++] = 0;
    if (i == ch.size()) return;
  }
}

void search_greedy(RobotConfig& best, PlanScore& best_score, const std::vector<std::vector<Duration>>& ch, const Costs& costs,
                   long online, Objective o, Plan& plan) {
  std::vector<std::size_t> order(ch.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return best.processes[a].priority > best.processes[b].priority; });
  for (int pass = 0; pass < 10; ++pass) {
    bool changed = false;
    for (auto i : order) {
      RobotConfig cfg = best;
      for (const auto& off : ch[i]) {
        cfg.processes[i].offset = off;
        const auto s = score(cfg, costs, online, nullptr);
        ++plan.evaluated;
        if (better(s, best_score, o)) best_score = s, best = cfg, changed = true;
      }
    }
    if (!changed) return;
  }
}

}  // namespace

void deadline_monotonic(RobotConfig& cfg) {
  std::vector<std::size_t> soft;
  std::vector<int> prios;
  for (std::size_t i = 0; i < cfg.processes.size(); ++i)
    if (cfg.processes[i].klass == TaskClass::soft) soft.push_back(i), prios.push_back(cfg.processes[i].priority);
  std::sort(prios.begin(), prios.end(), std::greater<>());
  const auto& ps = cfg.processes;
  std::stable_sort(soft.begin(), soft.end(), [&](std::size_t a, std::size_t b) { return ps[a].priority > ps[b].priority; });
  std::stable_sort(soft.begin(), soft.end(), [&](std::size_t a, std::size_t b) { return ps[a].period < ps[b].period; });
  for (std::size_t k = 0; k < soft.size(); ++k) cfg.processes[soft[k]].priority = prios[k];
}

Plan plan(const RobotConfig& cfg, const Costs& costs, long online, Objective objective, bool dm) {
  Plan p;
  p.before = cfg;
  p.before_score = score(cfg, costs, online, &p.before_analysis);
  RobotConfig best = cfg;
  if (dm) deadline_monotonic(best);
  PlanScore best_score = score(best, costs, online, nullptr);
  const auto ch = choices(best);
  double combos = 1;
  for (const auto& c : ch) combos *= static_cast<double>(c.size());
  p.exhaustive = combos <= static_cast<double>(kExhaustive);
  if (p.exhaustive) search_exhaustive(best, best_score, ch, costs, online, objective, p);
  else search_greedy(best, best_score, ch, costs, online, objective, p);
  p.after = best;
  p.after_score = score(best, costs, online, &p.after_analysis);
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s search: %.0f offset tables possible, %zu analysed", p.exhaustive ? "exhaustive" : "greedy", combos,
                p.evaluated);
  p.notes.push_back(buf);
  return p;
}

namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string list(const std::vector<std::string>& xs) {
  std::string out = "[";
  for (std::size_t i = 0; i < xs.size(); ++i) out += (i ? ", " : "") + quoted(xs[i]);
  return out + "]";
}

}  // namespace

std::string overlay_yaml(const RobotConfig& cfg, const std::string& base_path) {
  std::string out = "# Planned by reflex-plan: the process table of " + base_path + " with chosen offsets.\nbase: " + quoted(base_path) +
                    "\nprocesses:\n";
  for (const auto& p : cfg.processes) {
    out += "  - {name: " + quoted(p.name) + ", camera: " + quoted(p.camera) + ", tracker: " + quoted(p.tracker) +
           ", period_ms: " + num(to_ms(p.period)) + ", priority: " + std::to_string(p.priority) + ", offset_ms: " + num(to_ms(p.offset)) +
           ", class: " + pipeline::to_string(p.klass);
    if (p.wcet > Duration::zero()) out += ", wcet_ms: " + num(to_ms(p.wcet));
    if (p.cost_scale != 1.0) out += ", cost_scale: " + num(p.cost_scale);
    if (p.extra_work > Duration::zero()) out += ", extra_work_ms: " + num(to_ms(p.extra_work));
    if (!p.after.empty()) out += ", after: " + list(p.after);
    if (!p.program.empty()) out += ", program: " + list(p.program);
    out += "}\n";
  }
  return out;
}

std::string describe(const Plan& p) {
  std::string out = "process   prio     offset ms            bound ms       D ms  after\n";
  char buf[200];
  auto bound = [](const Analysis& a, const std::string& name) {
    for (const auto& t : a.tasks)
      if (t.name == name) {
        if (t.response == Duration::max()) return std::string("unbounded");
        char b[32];
        std::snprintf(b, sizeof b, "%.3f", to_ms(t.response));
        return std::string(b);
      }
    return std::string("-");
  };
  auto meets = [](const Analysis& a, const std::string& name) {
    for (const auto& t : a.tasks)
      if (t.name == name) return t.meets ? "meets" : "MISSES";
    return "-";
  };
  for (std::size_t i = 0; i < p.after.processes.size(); ++i) {
    const auto& b = p.before.processes[i];
    const auto& a = p.after.processes[i];
    std::snprintf(buf, sizeof buf, "%-10.10s%2d->%-3d %6s->%-6s %9s->%-9s %6.1f  %s\n", a.name.c_str(), b.priority, a.priority,
                  num(to_ms(b.offset)).c_str(), num(to_ms(a.offset)).c_str(), bound(p.before_analysis, a.name).c_str(),
                  bound(p.after_analysis, a.name).c_str(), to_ms(a.period), meets(p.after_analysis, a.name));
    out += buf;
  }
  std::snprintf(buf, sizeof buf, "worst response/deadline %.3f -> %.3f, misses %d -> %d\npeak load per frame %.2f -> %.2f ms\n",
                p.before_score.worst_ratio, p.after_score.worst_ratio, p.before_score.misses, p.after_score.misses,
                p.before_score.peak_load_ms, p.after_score.peak_load_ms);
  out += buf;
  for (const auto& n : p.notes) out += n + "\n";
  return out;
}

}  // namespace reflex::sched
