// Schedulability of a process table from a trace (see schedulability.hpp).
#include "linux_side/report/schedulability.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "linux_side/report/analysis.hpp"
#include "linux_side/sched/config_model.hpp"

namespace reflex::report {

using pipeline::RobotConfig;

namespace {

double ms(Duration d) { return to_ms(d); }
double ms(TimePoint a, TimePoint b) { return to_ms(b - a); }

ExecDistribution distribution(std::vector<double> xs) {
  ExecDistribution d;
  d.n = xs.size();
  if (xs.empty()) return d;
  std::sort(xs.begin(), xs.end());
  auto rank = [&](double q) {
    const auto i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(xs.size())));
    return xs[std::min(xs.size() - 1, i == 0 ? 0 : i - 1)];
  };
  d.p50_ms = rank(0.5);
  d.p99_ms = rank(0.99);
  d.p999_ms = rank(0.999);
  d.max_ms = xs.back();
  return d;
}

/// Execution and response times per trace process, by name.
struct Measured {
  std::vector<double> exec, response;
  double latency_max = 0;  // start - release
};
std::map<std::string, Measured> measure(const Trace& t) {
  std::map<std::string, Measured> m;
  for (const auto& r : t.records) {
    if (r.process >= t.processes.size() || r.end < r.start) continue;
    auto& x = m[t.processes[r.process].name];
    x.exec.push_back(ms(r.start, r.end));
    if (r.release != TimePoint{} && r.end >= r.release) x.response.push_back(ms(r.release, r.end));
    if (r.release != TimePoint{} && r.start >= r.release) x.latency_max = std::max(x.latency_max, ms(r.release, r.start));
  }
  return m;
}

void apply_analysis(const sched::Analysis& a, const sched::ConfigModel& model, Schedulability& s) {
  for (const auto& r : a.tasks) {
    auto it = std::find_if(s.processes.begin(), s.processes.end(), [&](const auto& p) { return p.name == r.name; });
    if (it == s.processes.end()) continue;
    it->cpu = r.cpu;
    it->bound_ms = r.response == Duration::max() ? -1 : ms(r.response);
    it->bound_without_offsets_ms = r.without_offsets == Duration::max() ? -1 : ms(r.without_offsets);
    it->deadline_ms = ms(r.deadline);
    it->meets = r.meets;
    it->worst_interferer = r.worst_interferer;
    it->interference_ms = ms(r.interference);
    for (double x : it->responses_ms) it->measured_over_bound += it->bound_ms < 0 || x > it->bound_ms;
  }
  s.cpus = a.cpus;
  s.schedulable = a.schedulable() && !a.tasks.empty();
  s.models = model.tasks;
  s.notes.insert(s.notes.end(), model.notes.begin(), model.notes.end());
}

/// The platform's wake-up latency per CPU (see sched::Costs): for the tasks at fixed priorities
/// the largest start - release of the hard tasks there (they run above everything modelled but
/// the capture); for soft processes at SCHED_OTHER (whose wake-up the kernel's fair scheduler
/// decides) the largest start - release of any of them there.
void add_latency(const RobotConfig& cfg, const std::map<std::string, Measured>& measured, sched::Costs& costs, Schedulability& s,
                 long online) {
  const auto m = sched::config_model(cfg, costs, false, online);
  std::map<int, double> hard, soft;
  for (std::size_t k = 0; k < m.tasks.size(); ++k) {
    auto it = measured.find(m.tasks[k].name);
    if (m.process[k] < 0 || it == measured.end()) continue;
    const bool is_hard = cfg.processes[static_cast<std::size_t>(m.process[k])].klass == pipeline::TaskClass::hard;
    auto& w = is_hard ? hard[m.tasks[k].cpu] : soft[m.tasks[k].cpu];
    w = std::max(w, it->second.latency_max);
  }
  auto ns = [](double v) { return Duration(static_cast<std::int64_t>(v * 1e6 + 0.5)); };
  char buf[200];
  for (const auto& [cpu, l] : hard) {
    costs.latency[cpu] = ns(l);
    s.latency_ms.push_back({cpu, l});
    std::snprintf(buf, sizeof buf, "CPU %d: platform latency %.3f ms (the hard tasks' worst start - release), analysed as blocking", cpu, l);
    s.notes.push_back(buf);
  }
  if (cfg.policy.soft_scheduling != pipeline::SoftScheduling::normal) return;
  for (const auto& [cpu, l] : soft) {
    costs.soft_latency[cpu] = ns(l);
    std::snprintf(buf, sizeof buf, "CPU %d: SCHED_OTHER wake-up latency %.3f ms (the soft processes' worst start - release), "
                  "analysed as blocking of the soft processes", cpu, l);
    s.notes.push_back(buf);
  }
}

}  // namespace

RobotConfig config_from_trace(const Trace& t) {
  RobotConfig cfg;
  cfg.file = "(the trace's process table)";
  for (const auto& c : t.cameras) {
    pipeline::CameraConfig cc;
    cc.name = c.name;
    cc.fps = c.period > Duration::zero() ? 1e9 / static_cast<double>(c.period.count()) : 0;
    cfg.cameras.push_back(cc);
  }
  for (const auto& p : t.processes) {
    pipeline::ProcessConfig pc;
    pc.name = p.name;
    pc.camera = p.camera >= 0 && static_cast<std::size_t>(p.camera) < t.cameras.size() ? t.cameras[static_cast<std::size_t>(p.camera)].name : "";
    pc.tracker = p.tracker;
    pc.period = p.period;
    pc.offset = p.offset;
    pc.priority = p.priority;
    pc.klass = p.hard ? pipeline::TaskClass::hard : pipeline::TaskClass::soft;
    cfg.processes.push_back(pc);
  }
  return cfg;
}

Schedulability schedulability(const Trace& t, const RobotConfig& cfg, double margin, long online, bool latency) {
  Schedulability s;
  s.margin = margin;
  s.online_cpus = online;
  s.config = cfg.file;
  const auto measured = measure(t);
  sched::Costs costs;
  for (const auto& p : cfg.processes) {
    ProcessSchedulability ps;
    ps.name = p.name;
    ps.priority = p.priority;
    ps.hard = p.klass == pipeline::TaskClass::hard;
    ps.period_ms = ms(p.period);
    ps.deadline_ms = ps.period_ms;
    Duration cost{};
    if (auto it = measured.find(p.name); it != measured.end() && !it->second.exec.empty()) {
      ps.execution = distribution(it->second.exec);
      ps.responses_ms = it->second.response;
      ps.measured_max_ms = ps.responses_ms.empty() ? 0 : *std::max_element(ps.responses_ms.begin(), ps.responses_ms.end());
      ps.wcet_ms = ps.execution.max_ms * margin;
      cost = Duration(static_cast<std::int64_t>(ps.wcet_ms * 1e6 + 0.5));
    } else if (p.wcet > Duration::zero()) {
      ps.wcet_ms = ms(p.wcet);
      ps.declared = true;
      cost = p.wcet;
      s.notes.push_back(p.name + ": not in the trace, its declared wcet_ms analysed");
    } else {
      s.notes.push_back(p.name + ": not in the trace and no wcet_ms: not modelled");
    }
    costs.process.push_back(cost);
    s.processes.push_back(std::move(ps));
  }
  for (const auto& c : cfg.cameras) costs.capture.push_back(c.capture_wcet);
  if (latency) add_latency(cfg, measured, costs, s, online);
  const auto model = sched::config_model(cfg, costs, false, online);
  s.costs = costs;
  apply_analysis(sched::analyse(model.tasks), model, s);
  return s;
}

namespace {

std::string fmt_ms(double v, int width) {
  char buf[32];
  if (v < 0) std::snprintf(buf, sizeof buf, "%*s", width, "unbounded");
  else std::snprintf(buf, sizeof buf, "%*.3f", width, v);
  return buf;
}

/// `text` as lines of at most 78 columns, the first after `lead`, the rest indented.
std::string wrap(const std::string& lead, const std::string& text) {
  std::string out = lead;
  std::size_t col = lead.size();
  std::size_t pos = 0;
  while (pos < text.size()) {
    auto sp = text.find(' ', pos);
    const auto word = text.substr(pos, sp == std::string::npos ? std::string::npos : sp - pos);
    if (col + word.size() + 1 > 78 && col > lead.size()) {
      out += "\n" + std::string(lead.size(), ' ');
      col = lead.size();
    } else if (col > lead.size()) {
      out += " ";
      ++col;
    }
    out += word;
    col += word.size();
    if (sp == std::string::npos) break;
    pos = sp + 1;
  }
  return out + "\n";
}

std::string execution_table(const Schedulability& s) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "Execution times (end - start, ms); WCET estimate = max x %.2f\n", s.margin);
  std::string out = buf;
  out += "process         n      p50      p99    p99.9      max     WCET\n";
  for (const auto& p : s.processes) {
    if (p.execution.n == 0) {
      std::snprintf(buf, sizeof buf, "%-10.10s %6s %8s %8s %8s %8s %8s\n", p.name.c_str(), "0", "-", "-", "-", "-",
                    p.declared ? fmt_ms(p.wcet_ms, 8).c_str() : "-");
    } else {
      std::snprintf(buf, sizeof buf, "%-10.10s %6llu %8.3f %8.3f %8.3f %8.3f %8.3f\n", p.name.c_str(),
                    static_cast<unsigned long long>(p.execution.n), p.execution.p50_ms, p.execution.p99_ms, p.execution.p999_ms,
                    p.execution.max_ms, p.wcet_ms);
    }
    out += buf;
  }
  return out;
}

std::string analysis_table(const Schedulability& s) {
  char buf[200];
  std::string out = "Response-time analysis (fixed priorities; offsets within a camera; ms)\n";
  out += "process   cpu prio   D ms     bound  no-offs  measured verdict interferer\n";
  for (const auto& p : s.processes) {
    if (p.cpu < 0) {
      std::snprintf(buf, sizeof buf, "%-10.10s  - %4d %6.1f %9s %8s %9.3f %-7s\n", p.name.c_str(), p.priority, p.deadline_ms, "-", "-",
                    p.measured_max_ms, "-");
    } else {
      std::snprintf(buf, sizeof buf, "%-10.10s%3d %4d %6.1f %s %s %9.3f %-7s %.14s\n", p.name.c_str(), p.cpu, p.priority, p.deadline_ms,
                    fmt_ms(p.bound_ms, 9).c_str(), fmt_ms(p.bound_without_offsets_ms, 8).c_str(), p.measured_max_ms,
                    p.meets ? "meets" : "MISSES", p.worst_interferer.c_str());
    }
    out += buf;
  }
  return out;
}

}  // namespace

std::string format_schedulability(const Schedulability& s) {
  std::string out = execution_table(s) + "\n" + analysis_table(s) + "\n";
  char buf[160];
  for (const auto& c : s.cpus) {
    std::snprintf(buf, sizeof buf, "CPU %d: utilisation %.1f %%\n", c.cpu, c.utilisation * 100);
    out += buf;
  }
  std::string over, missing;
  for (const auto& p : s.processes) {
    if (p.cpu >= 0 && p.measured_over_bound) over += (over.empty() ? "" : ", ") + p.name + " " + std::to_string(p.measured_over_bound);
    if (p.cpu >= 0 && !p.meets) missing += (missing.empty() ? "" : ", ") + p.name;
  }
  if (!over.empty()) out += wrap("measured above the bound (activations): ", over);
  out += s.schedulable ? "verdict: SCHEDULABLE - every modelled process meets its deadline\n"
                       : wrap("verdict: NOT SCHEDULABLE - ", missing.empty() ? "nothing was modelled"
                                                                            : missing + " miss (worst interferers above)");
  for (const auto& n : s.notes) out += wrap("note: ", n);
  return out;
}

nlohmann::json to_json(const Schedulability& s) {
  nlohmann::json lat = nlohmann::json::array();
  for (const auto& [cpu, l] : s.latency_ms) lat.push_back({{"cpu", cpu}, {"latency_ms", l}});
  nlohmann::json j{{"margin", s.margin}, {"platform_latency", lat}, {"online_cpus", s.online_cpus}, {"config", s.config}, {"schedulable", s.schedulable},
                   {"notes", s.notes}, {"processes", nlohmann::json::array()}, {"cpus", nlohmann::json::array()}};
  for (const auto& p : s.processes) {
    const auto& e = p.execution;
    j["processes"].push_back({{"name", p.name}, {"cpu", p.cpu}, {"modelled", p.cpu >= 0}, {"priority", p.priority}, {"hard", p.hard},
                              {"period_ms", p.period_ms}, {"deadline_ms", p.deadline_ms},
                              {"execution", {{"n", e.n}, {"p50_ms", e.p50_ms}, {"p99_ms", e.p99_ms}, {"p999_ms", e.p999_ms}, {"max_ms", e.max_ms}}},
                              {"wcet_ms", p.wcet_ms}, {"wcet_declared", p.declared},
                              {"bound_ms", p.bound_ms < 0 ? nlohmann::json(nullptr) : nlohmann::json(p.bound_ms)},
                              {"bound_without_offsets_ms", p.bound_without_offsets_ms < 0 ? nlohmann::json(nullptr) : nlohmann::json(p.bound_without_offsets_ms)},
                              {"measured_max_ms", p.measured_max_ms}, {"measured_over_bound", p.measured_over_bound},
                              {"meets", p.meets}, {"worst_interferer", p.worst_interferer}, {"interference_ms", p.interference_ms}});
  }
  for (const auto& c : s.cpus) j["cpus"].push_back({{"cpu", c.cpu}, {"utilisation", c.utilisation}});
  return j;
}

namespace {

constexpr const char* kSchedPlot = R"PY(
import json, sys, math
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
d = json.load(open(sys.argv[1]))
out = sys.argv[2]
procs = [p for p in d["processes"] if p["responses"]]
cpus = sorted(set(s["cpu"] for s in d["segments"]))
names = sorted(set(s["task"] for s in d["segments"]))
colours = plt.get_cmap("tab20")
colour = {n: colours(i % 20) for i, n in enumerate(names)}
cols = 2
rows = int(math.ceil(len(procs) / cols))
fig = plt.figure(figsize=(11, 1.2 + 0.5 * max(1, len(cpus)) + 2.6 * rows))
gs = fig.add_gridspec(rows + 1, cols, height_ratios=[0.4 + 0.35 * max(1, len(cpus))] + [1.0] * rows)
ax = fig.add_subplot(gs[0, :])
for s in d["segments"]:
    ax.broken_barh([(s["start"], s["end"] - s["start"])], (cpus.index(s["cpu"]) - 0.4, 0.8), color=colour[s["task"]])
ax.set_yticks(range(len(cpus)))
ax.set_yticklabels(["CPU %d" % c for c in cpus], fontsize=8)
ax.set_xlim(0, d["horizon"])
ax.set_xlabel("ms (simulated worst-case costs, cameras in phase)", fontsize=8)
ax.set_title("one hyperperiod (%.0f ms): who runs when" % d["horizon"], fontsize=9)
ax.legend(handles=[matplotlib.patches.Patch(color=colour[n], label=n) for n in names], fontsize=6, ncol=min(6, len(names)),
          loc="upper right", bbox_to_anchor=(1.0, -0.35))
for i, p in enumerate(procs):
    a = fig.add_subplot(gs[1 + i // cols, i % cols])
    hi = max(max(p["responses"]), p["bound"] or 0) * 1.25
    a.hist(p["responses"], bins=[hi * i / 60 for i in range(61)], color="#3b6ea5", edgecolor="#1d3c5e", linewidth=0.3)
    if p["bound"] is not None:
        a.axvline(p["bound"], color="#c0392b", linestyle="-", linewidth=1.0, label="predicted bound %.2f ms" % p["bound"])
    else:
        a.text(0.98, 0.9, "bound: unbounded", transform=a.transAxes, ha="right", fontsize=7, color="#c0392b")
    if p["deadline"] <= hi:
        a.axvline(p["deadline"], color="#555555", linestyle="--", linewidth=0.8, label="deadline %.0f ms" % p["deadline"])
    a.set_xlim(0, hi)
    a.set_title("%s: measured max %.2f ms, deadline %.0f ms" % (p["name"], max(p["responses"]), p["deadline"]), fontsize=9)
    a.set_xlabel("response time (ms)", fontsize=8)
    if a.get_legend_handles_labels()[0]:
        a.legend(fontsize=6)
    a.tick_params(labelsize=7)
fig.tight_layout()
f = "%sschedulability.png" % out
fig.savefig(f, dpi=100)
print(f)
)PY";

constexpr Duration kMaxTimeline = std::chrono::seconds(2);

}  // namespace

Result<std::vector<std::string>> plot_schedulability(const Schedulability& s, const std::string& dir) {
  auto horizon = sched::hyperperiod(s.models);
  if (horizon > kMaxTimeline) horizon = kMaxTimeline;
  const auto sim = sched::simulate(s.models, horizon);
  nlohmann::json d{{"horizon", ms(horizon)}, {"segments", nlohmann::json::array()}, {"processes", nlohmann::json::array()}};
  for (const auto& g : sim.segments)
    d["segments"].push_back({{"cpu", g.cpu}, {"task", s.models[g.task].name}, {"start", ms(g.start)}, {"end", ms(g.end)}});
  for (const auto& p : s.processes)
    d["processes"].push_back({{"name", p.name}, {"responses", p.responses_ms}, {"deadline", p.deadline_ms},
                              {"bound", p.bound_ms < 0 ? nlohmann::json(nullptr) : nlohmann::json(p.bound_ms)}});
  return run_plot_script(kSchedPlot, d, dir, "");
}

}  // namespace reflex::report
