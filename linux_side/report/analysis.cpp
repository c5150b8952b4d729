// Trace analysis, tables, Perfetto export and histogram plots (see analysis.hpp).
#include "linux_side/report/analysis.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sys/wait.h>

#include "shared/stats.hpp"

namespace reflex::report {

namespace {

Summary summarise(const OnlineStats& s) {
  Summary o;
  o.n = s.count();
  o.max_ms = s.max_ns() / 1e6;
  o.min_ms = s.min_ns() / 1e6;
  o.mean_ms = s.mean_ns() / 1e6;
  o.sd_ms = s.stddev_ns() / 1e6;
  return o;
}

nlohmann::json summary_json(const Summary& s) {
  return {{"n", s.n}, {"max_ms", s.max_ms}, {"min_ms", s.min_ms}, {"mean_ms", s.mean_ms}, {"sd_ms", s.sd_ms}};
}

std::string line(const char* fmt, auto... args) {
  char buf[256];
  std::snprintf(buf, sizeof buf, fmt, args...);
  return buf;
}

}  // namespace

const ProcessReport* Report::find(const std::string& name) const noexcept {
  for (const auto& p : processes)
    if (p.name == name) return &p;
  return nullptr;
}

Report analyse(const Trace& t) {
  Report rep;
  rep.architecture = t.architecture;
  rep.note = t.note;
  std::vector<std::vector<const ActivationRecord*>> per(t.processes.size());
  TimePoint first = TimePoint::max(), last = TimePoint::min();
  for (const auto& r : t.records) {
    if (r.process >= per.size()) continue;
    per[r.process].push_back(&r);
    first = std::min(first, r.start);
    last = std::max(last, r.end);
  }
  rep.span_s = t.records.empty() ? 0.0 : std::chrono::duration<double>(last - first).count();
  for (std::size_t i = 0; i < t.processes.size(); ++i) {
    const auto& tp = t.processes[i];
    auto& recs = per[i];
    std::sort(recs.begin(), recs.end(), [](const auto* a, const auto* b) { return a->start < b->start; });
    ProcessReport p;
    p.name = tp.name;
    p.camera = static_cast<std::size_t>(tp.camera) < t.cameras.size() ? t.cameras[static_cast<std::size_t>(tp.camera)].name : "?";
    p.priority = tp.priority;
    p.hard = tp.hard;
    p.period_ms = to_ms(tp.period);
    p.activations = recs.size();
    OnlineStats resp, exec, lat, ival, cap;
    for (std::size_t k = 0; k < recs.size(); ++k) {
      const auto& r = *recs[k];
      const auto response = r.end - r.release;
      resp.add(response);
      exec.add(r.end - r.start);
      lat.add(r.start - r.release);
      if (r.frame_capture != TimePoint{}) cap.add(r.start - r.frame_capture);
      p.responses_ms.push_back(to_ms(response));
      if (k > 0) {
        const auto d = r.start - recs[k - 1]->start;
        ival.add(d);
        p.intervals_ms.push_back(to_ms(d));
      }
      p.skipped_frames += r.frames_skipped;
      p.skipped_activations += r.skipped_activations;
      // The record's own deadline where it has one (version-2 traces), else the implicit one.
      if (r.deadline != TimePoint{} ? (r.flags & kActDeadlineMiss) != 0 : response > tp.period) ++p.deadline_misses;
      p.found += r.payload.found != 0;
    }
    p.response = summarise(resp);
    p.execution = summarise(exec);
    p.latency = summarise(lat);
    p.from_capture = summarise(cap);
    p.interval = summarise(ival);
    rep.processes.push_back(std::move(p));
  }
  std::stable_sort(rep.processes.begin(), rep.processes.end(), [](const auto& a, const auto& b) {
    if (a.priority != b.priority) return a.priority > b.priority;
    return a.name < b.name;
  });
  return rep;
}

std::string format_table1(const Report& r) {
  std::string o = "Table 1 — response time (end - release), " + r.architecture + " architecture\n";
  o += line("%-12s %6s %10s %10s %12s %10s %10s\n", "Process", "n", "Max (ms)", "Min (ms)", "Average (ms)",
            "Std (ms)", "Exec avg");
  for (const auto& p : r.processes)
    o += line("%-12s %6llu %10.1f %10.1f %12.1f %10.1f %10.2f\n", p.name.c_str(),
              static_cast<unsigned long long>(p.activations), p.response.max_ms, p.response.min_ms,
              p.response.mean_ms, p.response.sd_ms, p.execution.mean_ms);
  return o;
}

std::string format_table3(const Report& r) {
  std::string o = "Table 3 — inter-activation intervals, " + r.architecture + " architecture";
  o += line(" (%.1f s)\n", r.span_s);
  o += line("%-12s %4s %5s %6s %10s %10s %10s %10s %8s %8s %8s\n", "Process", "prio", "class", "acts", "Max (ms)",
            "Min (ms)", "Mean (ms)", "Std (ms)", "skip.fr", "skip.act", "misses");
  for (const auto& p : r.processes)
    o += line("%-12s %4d %5s %6llu %10.1f %10.1f %10.1f %10.1f %8llu %8llu %8llu\n", p.name.c_str(), p.priority,
              p.hard ? "hard" : "soft", static_cast<unsigned long long>(p.activations), p.interval.max_ms,
              p.interval.min_ms, p.interval.mean_ms, p.interval.sd_ms,
              static_cast<unsigned long long>(p.skipped_frames), static_cast<unsigned long long>(p.skipped_activations),
              static_cast<unsigned long long>(p.deadline_misses));
  return o;
}

nlohmann::json to_json(const Report& r) {
  nlohmann::json procs = nlohmann::json::array();
  for (const auto& p : r.processes) {
    procs.push_back({{"name", p.name},
                     {"camera", p.camera},
                     {"priority", p.priority},
                     {"class", p.hard ? "hard" : "soft"},
                     {"period_ms", p.period_ms},
                     {"activations", p.activations},
                     {"response", summary_json(p.response)},
                     {"execution", summary_json(p.execution)},
                     {"latency", summary_json(p.latency)},
                     {"from_capture", summary_json(p.from_capture)},
                     {"interval", summary_json(p.interval)},
                     {"skipped_frames", p.skipped_frames},
                     {"skipped_activations", p.skipped_activations},
                     {"deadline_misses", p.deadline_misses},
                     {"found", p.found}});
  }
  return {{"architecture", r.architecture}, {"note", r.note}, {"span_s", r.span_s}, {"processes", procs}};
}

nlohmann::json perfetto_json(const Trace& t) {
  nlohmann::json ev = nlohmann::json::array();
  const int pid = t.architecture == "monolithic" ? 2 : 1;
  ev.push_back({{"ph", "M"}, {"name", "process_name"}, {"pid", pid}, {"args", {{"name", "reflex " + t.architecture}}}});
  for (std::size_t i = 0; i < t.processes.size(); ++i) {
    const auto& p = t.processes[i];
    ev.push_back({{"ph", "M"}, {"name", "thread_name"}, {"pid", pid}, {"tid", i + 1},
                  {"args", {{"name", p.name + " (prio " + std::to_string(p.priority) + ")"}}}});
    ev.push_back({{"ph", "M"}, {"name", "thread_sort_index"}, {"pid", pid}, {"tid", i + 1},
                  {"args", {{"sort_index", 100 - p.priority}}}});
  }
  TimePoint t0 = TimePoint::max();
  for (const auto& r : t.records) t0 = std::min(t0, r.release);
  const auto us = [&](TimePoint x) { return std::chrono::duration<double, std::micro>(x - t0).count(); };
  for (const auto& r : t.records) {
    if (r.process >= t.processes.size()) continue;
    const auto tid = static_cast<int>(r.process) + 1;
    ev.push_back({{"ph", "X"}, {"name", t.processes[r.process].name}, {"pid", pid}, {"tid", tid},
                  {"ts", us(r.start)}, {"dur", std::chrono::duration<double, std::micro>(r.end - r.start).count()},
                  {"args", {{"frame", r.frame_seq},
                            {"release_to_start_us", std::chrono::duration<double, std::micro>(r.start - r.release).count()},
                            {"frames_skipped", r.frames_skipped},
                            {"skipped_activations", r.skipped_activations},
                            {"pixels", r.payload.pixels},
                            {"found", r.payload.found != 0},
                            {"frame_capture_to_release_us", r.frame_capture == TimePoint{} ? 0.0 : std::chrono::duration<double, std::micro>(r.release - r.frame_capture).count()},
                            {"flags", r.flags}}}});
    ev.push_back({{"ph", "i"}, {"s", "t"}, {"name", "release"}, {"pid", pid}, {"tid", tid}, {"ts", us(r.release)}});
  }
  return {{"traceEvents", ev}, {"displayTimeUnit", "ms"}};
}

namespace {

// Plotting runs Debian's python3 with matplotlib (the python3 first on PATH may lack it). The
// script is embedded so that the tool works from any build or install directory.
constexpr const char* kPlotScript = R"PY(
import json, sys, math
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
d = json.load(open(sys.argv[1]))
out = sys.argv[2]
procs = [p for p in d["processes"] if p["intervals"]]
def hist(ax, p):
    xs = p["intervals"]
    hi = max(xs) if xs else 1.0
    width = 1.0 if hi <= 200 else (5.0 if hi <= 1000 else 10.0)
    bins = [i * width for i in range(int(hi / width) + 2)]
    ax.hist(xs, bins=bins, color="#3b6ea5", edgecolor="#1d3c5e", linewidth=0.3)
    ax.set_title("%s (%s, prio %d): sd %.1f ms" % (p["name"], d["architecture"], p["priority"], p["sd"]), fontsize=9)
    ax.set_xlabel("inter-activation interval (ms)", fontsize=8)
    ax.set_ylabel("activations", fontsize=8)
    ax.axvline(p["period"], color="#c0392b", linestyle="--", linewidth=0.8)
    ax.tick_params(labelsize=7)
files = []
for p in procs:
    fig, ax = plt.subplots(figsize=(5, 3.2))
    hist(ax, p)
    fig.tight_layout()
    f = "%s%s-intervals.png" % (out, p["name"])
    fig.savefig(f, dpi=110)
    plt.close(fig)
    files.append(f)
if procs:
    cols = 2
    rows = int(math.ceil(len(procs) / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(10, 2.8 * rows), squeeze=False)
    for i, p in enumerate(procs):
        hist(axes[i // cols][i % cols], p)
    for j in range(len(procs), rows * cols):
        axes[j // cols][j % cols].axis("off")
    fig.tight_layout()
    f = "%sintervals.png" % out
    fig.savefig(f, dpi=100)
    plt.close(fig)
    files.append(f)
print("\n".join(files))
)PY";

}  // namespace

Result<std::vector<std::string>> run_plot_script(const char* script_text, const nlohmann::json& data_json, const std::string& dir,
                                                 const std::string& prefix) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return fail(Errc::io, dir + ": cannot create the plot directory: " + ec.message());
  const auto base = (std::filesystem::path(dir) / prefix).string();
  const auto data = base + "plot-data.json";
  const auto script = base + "plot.py";
  std::ofstream(data) << data_json.dump();
  std::ofstream(script) << script_text;
  const char* py = "/usr/bin/python3";
  if (!std::filesystem::exists(py))
    return fail(Errc::not_found, "/usr/bin/python3 not found: install python3-matplotlib (config/debian-packages.txt)");
  const std::string cmd = std::string(py) + " '" + script + "' '" + data + "' '" + base + "' 2>&1";
  std::FILE* pipe = ::popen(cmd.c_str(), "r");
  if (!pipe) return Unexpected<Error>{errno_error(Errc::io, "popen " + std::string(py))};
  std::string out;
  char buf[512];
  while (std::fgets(buf, sizeof buf, pipe)) out += buf;
  const int st = ::pclose(pipe);
  std::filesystem::remove(data, ec);
  std::filesystem::remove(script, ec);
  if (st != 0)
    return fail(Errc::io, "plotting with /usr/bin/python3 failed (is python3-matplotlib installed?): " + out);
  std::vector<std::string> files;
  std::size_t pos = 0;
  while (pos < out.size()) {
    const auto nl = out.find('\n', pos);
    auto l = out.substr(pos, nl == std::string::npos ? std::string::npos : nl - pos);
    if (!l.empty() && std::filesystem::exists(l)) files.push_back(l);  // anything else is the script's chatter
    if (nl == std::string::npos) break;
    pos = nl + 1;
  }
  return files;
}

Result<std::vector<std::string>> plot_intervals(const Report& r, const std::string& dir, const std::string& prefix) {
  nlohmann::json d;
  d["architecture"] = r.architecture;
  d["processes"] = nlohmann::json::array();
  for (const auto& p : r.processes)
    d["processes"].push_back({{"name", p.name}, {"priority", p.priority}, {"period", p.period_ms},
                              {"sd", p.interval.sd_ms}, {"intervals", p.intervals_ms}});
  return run_plot_script(kPlotScript, d, dir, prefix);
}

Comparison compare(const Report& mono, const Report& mod) {
  Comparison c;
  for (const auto& p : mono.processes) {
    c.mono_interval_sd_ms = std::max(c.mono_interval_sd_ms, p.interval.sd_ms);
    c.mono_skipped_frames += p.skipped_frames;
  }
  std::map<int, double, std::greater<>> level_sd;  // soft priority level -> worst stddev
  for (const auto& p : mod.processes) {
    if (p.hard) {
      c.hard_interval_sd_ms = std::max(c.hard_interval_sd_ms, p.interval.sd_ms);
      c.hard_skipped_frames += p.skipped_frames;
      c.hard_deadline_misses += p.deadline_misses;
    } else {
      auto& v = level_sd[p.priority];
      v = std::max(v, p.interval.sd_ms);
    }
  }
  c.jitter_ratio = c.hard_interval_sd_ms > 0 ? c.mono_interval_sd_ms / c.hard_interval_sd_ms : 0;
  c.soft_jitter_ordered_by_priority = true;
  double prev = -1;
  int prev_prio = 0;
  for (const auto& [prio, sd] : level_sd) {
    if (prev >= 0 && sd < prev) {
      c.soft_jitter_ordered_by_priority = false;
      c.order_violations.push_back(line("priority %d sd %.1f ms < priority %d sd %.1f ms", prio, sd, prev_prio, prev));
    }
    prev = sd;
    prev_prio = prio;
  }
  return c;
}

std::string format_comparison(const Comparison& c) {
  std::string o = "Monolithic vs modular\n";
  o += line("  worst inter-activation stddev, monolithic processes: %8.2f ms\n", c.mono_interval_sd_ms);
  o += line("  worst inter-activation stddev, modular hard tasks:   %8.2f ms\n", c.hard_interval_sd_ms);
  o += line("  jitter ratio monolithic / modular hard:              %8.1f x  (expected >= 10)\n", c.jitter_ratio);
  o += line("  skipped frames: monolithic %llu, modular hard tasks %llu (expected 0)\n",
            static_cast<unsigned long long>(c.mono_skipped_frames), static_cast<unsigned long long>(c.hard_skipped_frames));
  o += line("  hard deadline misses: %llu\n", static_cast<unsigned long long>(c.hard_deadline_misses));
  o += std::string("  soft jitter ordered by priority: ") + (c.soft_jitter_ordered_by_priority ? "yes" : "no") + "\n";
  for (const auto& v : c.order_violations) o += "    " + v + "\n";
  return o;
}

nlohmann::json to_json(const Comparison& c) {
  return {{"mono_interval_sd_ms", c.mono_interval_sd_ms},
          {"hard_interval_sd_ms", c.hard_interval_sd_ms},
          {"jitter_ratio", c.jitter_ratio},
          {"mono_skipped_frames", c.mono_skipped_frames},
          {"hard_skipped_frames", c.hard_skipped_frames},
          {"hard_deadline_misses", c.hard_deadline_misses},
          {"soft_jitter_ordered_by_priority", c.soft_jitter_ordered_by_priority},
          {"order_violations", c.order_violations}};
}

}  // namespace reflex::report
