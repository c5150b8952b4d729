// reflex-latency option parsing with CLI11. cyclictest's getopt has optional arguments (-t [N],
// -a [CPUSET]) and uses -h for the histogram; both are normalised before CLI11 sees them.
#include "linux_side/latency/options.hpp"

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cctype>

namespace reflex::latency {

Result<std::vector<int>> parse_cpuset(const std::string& s) {
  std::vector<int> out;
  std::size_t i = 0;
  auto num = [&](int& v) {
    if (i >= s.size() || !std::isdigit(static_cast<unsigned char>(s[i]))) return false;
    v = 0;
    while (i < s.size() && std::isdigit(static_cast<unsigned char>(s[i]))) v = v * 10 + (s[i++] - '0');
    return true;
  };
  while (i < s.size()) {
    int a = 0, b = 0;
    if (!num(a)) return fail(Errc::invalid_argument, "CPU set \"" + s + "\": expected e.g. 1 or 0,2-3");
    b = a;
    if (i < s.size() && s[i] == '-') {
      ++i;
      if (!num(b) || b < a) return fail(Errc::invalid_argument, "CPU set \"" + s + "\": bad range");
    }
    for (int c = a; c <= b; ++c) out.push_back(c);
    if (i < s.size()) {
      if (s[i] != ',') return fail(Errc::invalid_argument, "CPU set \"" + s + "\": expected ',' at position " + std::to_string(i));
      ++i;
    }
  }
  if (out.empty()) return fail(Errc::invalid_argument, "CPU set is empty");
  return out;
}

Result<std::chrono::seconds> parse_duration(const std::string& s) {
  if (s.empty()) return fail(Errc::invalid_argument, "-D: empty duration");
  std::size_t pos = 0;
  long v = 0;
  try {
    v = std::stol(s, &pos);
  } catch (...) {
    return fail(Errc::invalid_argument, "-D " + s + ": expected a number with an optional s, m, h or d suffix");
  }
  if (v < 0) return fail(Errc::invalid_argument, "-D " + s + ": must be >= 0");
  const std::string suf = s.substr(pos);
  long mult = 1;
  if (suf.empty() || suf == "s") mult = 1;
  else if (suf == "m") mult = 60;
  else if (suf == "h") mult = 3600;
  else if (suf == "d") mult = 86400;
  else return fail(Errc::invalid_argument, "-D " + s + ": unknown suffix \"" + suf + "\" (use s, m, h or d)");
  return std::chrono::seconds(v * mult);
}

namespace {
bool looks_numeric(const std::string& s) {
  return !s.empty() && std::isdigit(static_cast<unsigned char>(s[0]));
}
}  // namespace

namespace {

// cyclictest's optional-argument options (-t [N], -a [CPUSET], -S, --load) as --name=value forms.
std::vector<std::string> normalise(const std::vector<std::string>& args_in) {
  std::vector<std::string> args;
  for (std::size_t i = 1; i < args_in.size(); ++i) {
    const std::string& a = args_in[i];
    const bool next_num = i + 1 < args_in.size() && looks_numeric(args_in[i + 1]);
    if (a == "-t" || a == "--threads") {
      args.push_back("--threads=" + (next_num ? args_in[++i] : std::string("-1")));
    } else if (a.rfind("-t", 0) == 0 && a.size() > 2 && a[1] != '-') {
      args.push_back("--threads=" + a.substr(2));
    } else if (a == "-a" || a == "--affinity") {
      args.push_back("--affinity=" + (next_num ? args_in[++i] : std::string("each")));
    } else if (a.rfind("-a", 0) == 0 && a.size() > 2 && a[1] != '-') {
      args.push_back("--affinity=" + a.substr(2));
    } else if (a == "--load") {
      args.push_back("--load=cpu,vm");
    } else if (a == "-S" || a == "--smp") {
      args.push_back("--threads=-1");
      args.push_back("--affinity=each");
    } else {
      args.push_back(a);
    }
  }
  return args;
}

// The values that need more than CLI11's checks: duration, thread count, CPU sets, load kinds.
Result<void> finish_options(Options& o, int threads, const std::string& duration, const std::string& affinity,
                            const std::string& load_cpus) {
  if (!duration.empty()) {
    auto d = parse_duration(duration);
    if (!d) return Unexpected<Error>{d.error()};
    o.duration = *d;
  }
  const long ncpu = sysconf(_SC_NPROCESSORS_ONLN);
  o.threads = threads < 0 ? static_cast<int>(ncpu) : threads;
  if (o.threads < 1) return fail(Errc::invalid_argument, "-t " + std::to_string(threads) + ": need at least one thread");
  if (!affinity.empty()) {
    o.affinity = true;
    if (affinity != "each") {
      auto c = parse_cpuset(affinity);
      if (!c) return Unexpected<Error>{Error{c.error().code, "-a: " + c.error().message}};
      o.cpus = *c;
    }
  }
  if (!load_cpus.empty()) {
    auto c = parse_cpuset(load_cpus);
    if (!c) return Unexpected<Error>{Error{c.error().code, "--load-cpus: " + c.error().message}};
    o.load_cpus = *c;
  }
  if (!o.load.empty() && o.load != "cpu" && o.load != "vm" && o.load != "cpu,vm" && o.load != "vm,cpu")
    return fail(Errc::invalid_argument, "--load=" + o.load + ": expected cpu, vm or cpu,vm");
  for (int c : o.cpus)
    if (c >= ncpu) return fail(Errc::invalid_argument, "-a: CPU " + std::to_string(c) + " does not exist (" + std::to_string(ncpu) + " online)");
  return {};
}

}  // namespace

Result<Options> parse_options(const std::vector<std::string>& args_in) {
  Options o;
  for (std::size_t i = 0; i < args_in.size(); ++i) o.cmdline += (i ? " " : "") + args_in[i];
  const std::vector<std::string> args = normalise(args_in);
  CLI::App app{"reflex-latency: cyclictest-compatible wake-up latency harness on reflex's RT layer"};
  app.set_help_flag("--help", "print this help");
  int threads = 1;
  std::string affinity, duration;
  app.add_option("-p,--priority", o.priority, "SCHED_FIFO priority of the measuring threads (0: SCHED_OTHER)")
      ->check(CLI::Range(0, 99));
  app.add_option("-i,--interval", o.interval_us, "base interval in us (default 1000)")->check(CLI::PositiveNumber);
  app.add_option("-d,--distance", o.distance_us, "distance of thread intervals in us (default 500)")->check(CLI::NonNegativeNumber);
  app.add_option("-l,--loops", o.loops, "number of loops per thread (0: endless)");
  app.add_option("-D,--duration", duration, "run length: N, Ns, Nm, Nh or Nd");
  app.add_option("--threads", threads, "-t [N]: N threads; -t alone: one per CPU");
  app.add_option("--affinity", affinity, "-a [CPUSET]: pin threads round-robin to CPUSET; -a alone: thread N on CPU N");
  app.add_flag("-m,--mlockall", o.mlockall, "lock current and future memory");
  app.add_option("-h,--histogram", o.histogram_us, "dump a latency histogram of N us to stdout after the run")
      ->check(CLI::Range(0, 1000000));
  app.add_flag("-q,--quiet", o.quiet, "print a summary only on exit");
  app.add_option("--json", o.json_file, "write the results to FILE as JSON (cyclictest's keys plus \"reflex\")");
  app.add_flag("--strict", o.strict, "fail instead of running best-effort without SCHED_FIFO/mlockall/cpu_dma_latency");
  app.add_option("--load", o.load, "run a stressor while measuring: cpu, vm or cpu,vm (--load alone: cpu,vm)");
  std::string load_cpus;
  app.add_option("--load-cpus", load_cpus, "CPUSET for the stressor (default: the CPUs not measured)");
  app.add_option("--load-tool", o.load_tool, "auto (stress-ng if installed), stress-ng or builtin")
      ->check(CLI::IsMember({"auto", "stress-ng", "builtin"}));
  app.add_option("--api", o.api, "core: rt::PeriodicTimer (measures the layer overhead); rtai: rt_task_make_periodic/rt_task_wait_period")
      ->check(CLI::IsMember({"core", "rtai"}));
  app.add_option("--plot", o.plot_file, "write an OSADL-style latency plot (PNG, log counts) to FILE");
  try {
    // CLI11's vector overload takes the arguments in reverse order.
    std::vector<std::string> rev(args.rbegin(), args.rend());
    app.parse(rev);
  } catch (const CLI::CallForHelp&) {
    return fail(Errc::ok, app.help());
  } catch (const CLI::ParseError& e) {
    std::string what = e.what();
    for (const auto& a : args)
      for (const char* unsupported : {"-N", "-r", "-s", "-x", "-A", "-b", "-c", "-F", "-H", "-M", "-o", "-R", "-u", "-v", "-w", "-W", "-Y"})
        if (a == unsupported)
          what = std::string("option ") + unsupported + " of cyclictest is not supported by reflex-latency (supported: -p -i -d -l -D -t -a -m -h -q -S --json)";
    return fail(Errc::invalid_argument, what);
  }
  if (auto r = finish_options(o, threads, duration, affinity, load_cpus); !r) return Unexpected<Error>{r.error()};
  return o;
}

Result<Options> parse_options(int argc, const char* const* argv) {
  std::vector<std::string> v(argv, argv + argc);
  return parse_options(v);
}

}  // namespace reflex::latency
