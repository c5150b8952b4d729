// reflex-latency outputs (see report.hpp).
#include "linux_side/latency/report.hpp"

#include <sys/utsname.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>

namespace reflex::latency {

std::string format_final(const Options& o, const RunResult& r) {
  std::string out;
  if (o.histogram_us > 0) return format_histogram(r.histogram());
  for (const auto& t : r.threads) out += format_summary_line(t.summary) + "\n";
  return out;
}

std::string format_extras(const Options& o, const RunResult& r, const std::string& load_desc) {
  std::string out;
  char buf[512];
  for (const auto& t : r.threads) {
    std::snprintf(buf, sizeof buf,
                  "# reflex T:%2d P50:%6ld P99:%6ld P99.9:%6ld Max:%6ld Overruns:%6llu Overhead(ns) avg:%6.0f p99:%6.0f max:%6.0f%s\n",
                  t.summary.index, t.p50_us(), t.p99_us(), t.p999_us(), t.summary.max_us,
                  static_cast<unsigned long long>(t.overruns), t.overhead.mean_ns(), t.overhead_p99_ns(),
                  t.overhead.max_ns(), t.best_effort ? " BEST-EFFORT" : "");
    out += buf;
  }
  if (!load_desc.empty()) out += "# reflex load: " + load_desc + "\n";
  out += r.rt.to_text("# ");
  (void)o;
  return out;
}

nlohmann::ordered_json to_json(const Options& o, const RunResult& r, const std::string& load_desc, int return_code) {
  nlohmann::ordered_json j;  // cyclictest's key order
  j["file_version"] = 1;
  j["cmdline:"] = o.cmdline;           // sic: cyclictest 2.4 writes these two keys with a colon
  j["rt_test_version:"] = "reflex-latency 0.1 (cyclictest 2.40 format)";
  j["start_time"] = r.start_time;
  j["end_time"] = r.end_time;
  j["return_code"] = return_code;
  utsname u{};
  ::uname(&u);
  j["sysinfo"] = {{"sysname", u.sysname}, {"nodename", u.nodename}, {"release", u.release},
                  {"version", u.version}, {"machine", u.machine},
                  {"realtime", std::string(u.version).find("PREEMPT_RT") != std::string::npos ? 1 : 0}};
  j["num_threads"] = r.threads.size();
  j["resolution_in_ns"] = 0;
  nlohmann::ordered_json th = nlohmann::ordered_json::object();
  for (const auto& t : r.threads) {
    nlohmann::ordered_json x;
    if (o.histogram_us > 0) {
      nlohmann::ordered_json h = nlohmann::ordered_json::object();
      for (int b = 0; b < o.histogram_us && static_cast<std::size_t>(b) < t.fine.size(); ++b)
        if (t.fine[static_cast<std::size_t>(b)]) h[std::to_string(b)] = t.fine[static_cast<std::size_t>(b)];
      x["histogram"] = h;
    }
    x["cycles"] = t.summary.cycles;
    x["min"] = t.summary.min_us;
    x["max"] = t.summary.max_us;
    x["avg"] = static_cast<double>(static_cast<long long>(t.avg_exact_us * 100.0 + 0.5)) / 100.0;
    x["cpu"] = t.cpu < 0 ? 0 : t.cpu;
    x["node"] = 0;
    x["reflex"] = {{"tid", t.summary.tid},
                   {"priority", t.summary.priority},
                   {"interval_us", t.summary.interval_us},
                   {"p50_us", t.p50_us()},
                   {"p99_us", t.p99_us()},
                   {"p999_us", t.p999_us()},
                   {"overruns", t.overruns},
                   {"histogram_overflows", t.overflow_count},
                   {"overhead_ns", {{"mean", t.overhead.mean_ns()}, {"p99", t.overhead_p99_ns()}, {"max", t.overhead.max_ns()}}},
                   {"best_effort", t.best_effort}};
    th[std::to_string(t.summary.index)] = x;
  }
  j["thread"] = th;
  j["reflex"] = {{"best_effort", r.best_effort}, {"rt", nlohmann::ordered_json::parse(r.rt.to_json().dump())}, {"load", load_desc},
                 {"latency_definition", "task body start - release (CLOCK_MONOTONIC), truncated to us as cyclictest"},
                 {"overhead_definition", "task body start - return from clock_nanosleep"}};
  return j;
}

namespace {
// Plot script: reads the JSON written above from argv[1], writes argv[2]. Kept here (not a file
// beside the binary) so the tool works wherever it is installed.
constexpr const char* kPlotScript = R"PY(
import json, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
d = json.load(open(sys.argv[1]))
fig, ax = plt.subplots(figsize=(10, 5.5))
top = 0
for k, t in sorted(d["thread"].items(), key=lambda kv: int(kv[0])):
    h = {int(b): c for b, c in t["fine"].items()}
    if not h:
        continue
    xs = list(range(0, max(h) + 2))
    ys = [h.get(x, 0) for x in xs]
    top = max(top, max(xs))
    ax.step(xs, [y if y > 0 else 0.8 for y in ys], where="post", linewidth=1,
            label="T:%s P:%s I:%sus max %sus" % (k, t["priority"], t["interval_us"], t["max"]))
ax.set_yscale("log")
ax.set_ylim(bottom=0.8)
ax.set_xlim(0, max(top, 10))
ax.set_xlabel("Latency (us)")
ax.set_ylabel("Number of latency samples (log)")
ax.set_title(d["title"], fontsize=10)
ax.grid(True, which="both", alpha=0.3)
ax.legend(fontsize=8)
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=110)
)PY";
}  // namespace

Result<void> write_plot(const Options& o, const RunResult& r, const std::string& png, const std::string& load_desc) {
  nlohmann::json d;
  utsname u{};
  ::uname(&u);
  d["title"] = std::string("reflex-latency on ") + u.nodename + " " + u.release + " — -p" + std::to_string(o.priority) +
               " -i" + std::to_string(o.interval_us) + (load_desc.empty() ? ", idle" : ", load: " + load_desc) +
               (r.best_effort ? " [BEST-EFFORT]" : "");
  for (const auto& t : r.threads) {
    nlohmann::json f = nlohmann::json::object();
    for (std::size_t b = 0; b < t.fine.size(); ++b)
      if (t.fine[b]) f[std::to_string(b)] = t.fine[b];
    d["thread"][std::to_string(t.summary.index)] = {
        {"fine", f}, {"priority", t.summary.priority}, {"interval_us", t.summary.interval_us}, {"max", t.summary.max_us}};
  }
  char jpath[] = "/tmp/reflex-latency-plot-XXXXXX";
  const int jfd = ::mkstemp(jpath);
  char spath[] = "/tmp/reflex-latency-plot-py-XXXXXX";
  const int sfd = ::mkstemp(spath);
  if (jfd < 0 || sfd < 0) return Unexpected<Error>{errno_error(Errc::io, "mkstemp (plot data)")};
  const std::string js = d.dump();
  const std::string py = kPlotScript;
  const bool ok = ::write(jfd, js.data(), js.size()) == static_cast<ssize_t>(js.size()) &&
                  ::write(sfd, py.data(), py.size()) == static_cast<ssize_t>(py.size());
  ::close(jfd);
  ::close(sfd);
  int rc = -1;
  if (ok) {
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::execl("/usr/bin/python3", "python3", spath, jpath, png.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    int st = 0;
    if (pid > 0 && ::waitpid(pid, &st, 0) == pid && WIFEXITED(st)) rc = WEXITSTATUS(st);
  }
  ::unlink(jpath);
  ::unlink(spath);
  if (rc != 0)
    return fail(Errc::io, "--plot " + png + ": /usr/bin/python3 with matplotlib failed (exit " + std::to_string(rc) +
                              "; apt-get install python3-matplotlib)");
  return {};
}

}  // namespace reflex::latency
