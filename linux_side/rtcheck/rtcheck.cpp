// The checks of reflex-rtcheck. Each one reads only files under Options::root and explains, in
// its fix, which knob to turn and why it matters to a 50 ms hard task on a robot.
#include "linux_side/rtcheck/rtcheck.hpp"


#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "linux_side/hw/gpio.hpp"
#include "linux_side/pipeline/config.hpp"

namespace reflex::rtcheck {
namespace fs = std::filesystem;
namespace {

bool read_text(const fs::path& p, std::string& out) {
  std::ifstream f(p);
  if (!f) return false;
  std::stringstream ss;
  ss << f.rdbuf();
  out = ss.str();
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  return true;
}

std::string read_or(const fs::path& p, const std::string& fallback = "") {
  std::string s;
  return read_text(p, s) ? s : fallback;
}

fs::path under(const fs::path& root, const std::string& abs) { return root / fs::path(abs).relative_path(); }

// "0-2,5" -> {0,1,2,5}; garbage is ignored (the kernel writes these files).
std::set<int> parse_cpu_list(const std::string& s) {
  std::set<int> cpus;
  std::stringstream ss(s);
  std::string part;
  while (std::getline(ss, part, ',')) {
    if (part.empty()) continue;
    try {
      const auto dash = part.find('-');
      const int a = std::stoi(part.substr(0, dash));
      const int b = dash == std::string::npos ? a : std::stoi(part.substr(dash + 1));
      for (int c = a; c <= b && c - a < 4096; ++c) cpus.insert(c);
    } catch (...) {
    }
  }
  return cpus;
}

std::string cpu_list(const std::set<int>& s) {
  std::string out;
  for (int c : s) out += (out.empty() ? "" : ",") + std::to_string(c);
  return out.empty() ? "none" : out;
}

std::vector<fs::path> cpu_dirs(const fs::path& root) {
  std::vector<fs::path> v;
  std::error_code ec;
  for (const auto& d : fs::directory_iterator(under(root, "/sys/devices/system/cpu"), ec)) {
    const auto n = d.path().filename().string();
    if (n.size() > 3 && n.rfind("cpu", 0) == 0 && std::all_of(n.begin() + 3, n.end(), ::isdigit)) v.push_back(d.path());
  }
  std::sort(v.begin(), v.end(), [](const fs::path& a, const fs::path& b) {
    return std::stoi(a.filename().string().substr(3)) < std::stoi(b.filename().string().substr(3));
  });
  return v;
}

// A line of /proc/self/limits: "Max locked memory   8388608   8388608   bytes".
bool limit(const fs::path& root, const std::string& name, std::string& soft) {
  std::ifstream f(under(root, "/proc/self/limits"));
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind(name, 0) != 0) continue;
    std::stringstream ss(line.substr(name.size()));
    ss >> soft;
    return true;
  }
  return false;
}

bool is_root_user(const fs::path& root) {
  std::ifstream f(under(root, "/proc/self/status"));
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("Uid:", 0) == 0) {
      std::stringstream ss(line.substr(4));
      int real = -1, eff = -1;
      ss >> real >> eff;
      return eff == 0;
    }
  return false;
}

Check preempt_rt(const fs::path& root) {
  Check c{"kernel.preempt_rt", Verdict::ok, "", ""};
  const auto rt = read_or(under(root, "/sys/kernel/realtime"));
  const auto version = read_or(under(root, "/proc/sys/kernel/version"));  // what `uname -v` prints
  const auto release = read_or(under(root, "/proc/sys/kernel/osrelease"));
  const std::string kernel = release + (version.empty() ? "" : " " + version);
  if (rt == "1" || version.find("PREEMPT_RT") != std::string::npos) {
    c.detail = "PREEMPT_RT kernel: " + kernel;
    return c;
  }
  const std::string fix =
      "install a PREEMPT_RT kernel (Debian: apt install linux-image-rt-amd64, or Linux >= 6.12 built with "
      "CONFIG_PREEMPT_RT=y) and reboot into it; without it, kernel sections can delay the hard tasks by milliseconds";
  if (version.find("PREEMPT_DYNAMIC") != std::string::npos || version.find("PREEMPT ") != std::string::npos ||
      (version.size() >= 7 && version.compare(version.size() - 7, 7, "PREEMPT") == 0)) {
    c.verdict = Verdict::warn;
    c.detail = "preemptible but not PREEMPT_RT: " + kernel;
    c.fix = fix + " (at least boot with preempt=full)";
  } else {
    c.verdict = Verdict::fail;
    c.detail = "not a preemptible kernel: " + (kernel.empty() ? std::string("unknown") : kernel);
    c.fix = fix;
  }
  return c;
}

Check isolation(const fs::path& root, const Needs& n, std::set<int>& isolated) {
  Check c{"cpu.isolated", Verdict::ok, "", ""};
  isolated = parse_cpu_list(read_or(under(root, "/sys/devices/system/cpu/isolated")));
  const auto cmdline = read_or(under(root, "/proc/cmdline"));
  const std::set<int> want(n.rt_cpus.begin(), n.rt_cpus.end());
  if (isolated.empty()) {
    c.verdict = Verdict::warn;
    c.detail = "no isolated CPUs (the RT executive shares every CPU with the rest of the system)";
    c.fix = "boot with isolcpus=N nohz_full=N rcu_nocbs=N irqaffinity=<the others> for one RT CPU N (e.g. the last "
            "core) and set policy.rt_cpus: [N] in the robot config";
    return c;
  }
  c.detail = "isolated: " + cpu_list(isolated);
  if (cmdline.find("nohz_full=") == std::string::npos) c.detail += " (no nohz_full: the tick still interrupts them)";
  if (want.empty()) {
    c.verdict = Verdict::warn;
    c.fix = "set policy.rt_cpus to the isolated CPU(s) (" + cpu_list(isolated) + ") so the RT executive runs there";
    return c;
  }
  std::set<int> outside;
  for (int cpu : want)
    if (!isolated.count(cpu)) outside.insert(cpu);
  if (!outside.empty()) {
    c.verdict = Verdict::fail;
    c.detail += "; policy.rt_cpus " + cpu_list(want) + " includes non-isolated " + cpu_list(outside);
    c.fix = "set policy.rt_cpus to isolated CPUs only (" + cpu_list(isolated) + "), or add them to isolcpus=";
  } else {
    c.detail += "; policy.rt_cpus " + cpu_list(want) + " inside";
  }
  return c;
}

Check irq_affinity(const fs::path& root, const std::set<int>& isolated) {
  Check c{"irq.affinity", Verdict::ok, "", ""};
  if (isolated.empty()) {
    c.verdict = Verdict::warn;
    c.detail = "no isolated CPU: device interrupts may run on the CPU of the hard tasks";
    c.fix = "isolate a CPU first (cpu.isolated), then keep IRQs off it with irqaffinity= or irqbalance --banned-cpus";
    return c;
  }
  std::vector<std::string> hit;
  int total = 0;
  std::error_code ec;
  for (const auto& d : fs::directory_iterator(under(root, "/proc/irq"), ec)) {
    if (!d.is_directory()) continue;
    const auto list = read_or(d.path() / "smp_affinity_list");
    if (list.empty()) continue;
    ++total;
    const auto cpus = parse_cpu_list(list);
    bool on_isolated = false;
    for (int cpu : cpus) on_isolated |= isolated.count(cpu) > 0;
    // An IRQ allowed everywhere is routed by the kernel to housekeeping CPUs when isolated with
    // managed_irq; flag only those that the isolated CPUs alone could take, or the explicit ones.
    if (on_isolated && cpus.size() <= isolated.size()) hit.push_back(d.path().filename().string());
  }
  const auto dflt = parse_cpu_list(read_or(under(root, "/proc/irq/default_smp_affinity_list"), ""));
  bool default_hits = false;
  for (int cpu : dflt) default_hits |= isolated.count(cpu) > 0;
  if (hit.empty() && !default_hits) {
    c.detail = std::to_string(total) + " IRQs, none bound to isolated CPUs " + cpu_list(isolated);
    return c;
  }
  c.verdict = Verdict::warn;
  std::string names;
  for (std::size_t i = 0; i < hit.size() && i < 8; ++i) names += (i ? "," : "") + hit[i];
  c.detail = std::to_string(hit.size()) + " of " + std::to_string(total) + " IRQs on isolated CPUs" +
             (names.empty() ? "" : " (" + names + (hit.size() > 8 ? ",..." : "") + ")") +
             (default_hits ? "; default affinity includes them" : "");
  c.fix = "boot with irqaffinity=<housekeeping CPUs>, or write those CPUs to /proc/irq/*/smp_affinity_list "
          "(keep the camera's USB controller IRQ off the RT CPU too)";
  return c;
}

Check throttling(const fs::path& root) {
  Check c{"sched.rt_throttling", Verdict::ok, "", ""};
  const auto runtime = read_or(under(root, "/proc/sys/kernel/sched_rt_runtime_us"));
  const auto period = read_or(under(root, "/proc/sys/kernel/sched_rt_period_us"), "1000000");
  if (runtime.empty()) {
    c.verdict = Verdict::warn;
    c.detail = "sched_rt_runtime_us unreadable";
    c.fix = "check /proc/sys/kernel/sched_rt_runtime_us";
    return c;
  }
  if (runtime == "-1") {
    c.detail = "off (sched_rt_runtime_us = -1)";
    return c;
  }
  c.verdict = Verdict::warn;
  c.detail = "RT tasks limited to " + runtime + " us per " + period + " us";
  c.fix = "on the robot, with the RT CPU isolated: sysctl -w kernel.sched_rt_runtime_us=-1 (persist in "
          "/etc/sysctl.d/); otherwise a busy RT CPU is paused for the rest of each period";
  return c;
}

Check governor(const fs::path& root) {
  Check c{"cpu.governor", Verdict::ok, "", ""};
  std::map<std::string, std::vector<std::string>> by;
  for (const auto& d : cpu_dirs(root)) {
    std::string g;
    if (read_text(d / "cpufreq" / "scaling_governor", g)) by[g].push_back(d.filename().string());
  }
  if (by.empty()) {
    c.detail = "no cpufreq (fixed frequency, or a VM)";
    return c;
  }
  std::string desc;
  for (const auto& [g, cpus] : by) desc += (desc.empty() ? "" : ", ") + g + " on " + std::to_string(cpus.size()) + " CPU(s)";
  c.detail = desc;
  if (by.size() == 1 && by.count("performance")) return c;
  c.verdict = Verdict::warn;
  c.fix = "cpupower frequency-set -g performance (or the kernel's cpufreq.default_governor=performance): "
          "frequency changes add latency and make run times vary";
  return c;
}

Check idle_states(const fs::path& root) {
  Check c{"cpu.idle_states", Verdict::ok, "", ""};
  const auto driver = read_or(under(root, "/sys/devices/system/cpu/cpuidle/current_driver"));
  int deep = 0;
  std::uint64_t worst_us = 0;
  std::string worst_name;
  for (const auto& d : cpu_dirs(root)) {
    std::error_code ec;
    for (const auto& s : fs::directory_iterator(d / "cpuidle", ec)) {
      if (s.path().filename().string().rfind("state", 0) != 0) continue;
      if (read_or(s.path() / "disable", "0") == "1") continue;
      std::uint64_t lat = 0;
      try {
        lat = std::stoull(read_or(s.path() / "latency", "0"));
      } catch (...) {
      }
      if (lat > 10) {
        ++deep;
        if (lat > worst_us) {
          worst_us = lat;
          worst_name = read_or(s.path() / "name", s.path().filename().string());
        }
      }
    }
  }
  if (deep == 0) {
    c.detail = driver.empty() ? "no cpuidle states exposed" : "driver " + driver + ", no deep states enabled";
    return c;
  }
  c.verdict = Verdict::warn;
  c.detail = std::to_string(deep) + " deep idle state(s) enabled (worst " + worst_name + ": " + std::to_string(worst_us) +
             " us exit latency)";
  c.fix = "reflex-vision holds /dev/cpu_dma_latency at 0 while it runs; for a fixed setup boot with "
          "processor.max_cstate=1 intel_idle.max_cstate=0 (or disable states via /sys/.../cpuidle/stateN/disable)";
  return c;
}

Check dma_latency(const fs::path& root) {
  Check c{"dev.cpu_dma_latency", Verdict::ok, "", ""};
  const auto p = under(root, "/dev/cpu_dma_latency");
  std::error_code ec;
  if (!fs::exists(p, ec)) {
    c.verdict = Verdict::warn;
    c.detail = p.string() + " missing";
    c.fix = "a kernel with PM QoS (CONFIG_PM) provides it; without it deep idle states cannot be held off at run time";
    return c;
  }
  c.detail = "present (reflex-vision writes 0 to it and keeps it open: no deep C-states while running)";
  return c;
}

Check memlock(const fs::path& root, bool as_root) {
  Check c{"limits.memlock", Verdict::ok, "", ""};
  std::string soft;
  if (!limit(root, "Max locked memory", soft)) {
    c.verdict = Verdict::warn;
    c.detail = "/proc/self/limits unreadable";
    c.fix = "check ulimit -l";
    return c;
  }
  c.detail = "soft limit " + soft + (soft == "unlimited" ? "" : " bytes");
  if (soft == "unlimited") return c;
  c.verdict = as_root ? Verdict::warn : Verdict::fail;
  c.detail += as_root ? " (root: CAP_IPC_LOCK lets mlockall pass anyway)" : " (mlockall of the frame pools will fail)";
  c.fix = "the reflex-vision unit sets LimitMEMLOCK=infinity; for a shell: ulimit -l unlimited, or memlock "
          "unlimited in /etc/security/limits.d/reflex.conf";
  return c;
}

Check rtprio(const fs::path& root, bool as_root, int need) {
  Check c{"limits.rtprio", Verdict::ok, "", ""};
  std::string soft;
  if (!limit(root, "Max realtime priority", soft)) {
    c.verdict = Verdict::warn;
    c.detail = "/proc/self/limits unreadable";
    c.fix = "check ulimit -r";
    return c;
  }
  int v = 0;
  try {
    v = soft == "unlimited" ? 99 : std::stoi(soft);
  } catch (...) {
  }
  c.detail = "soft limit " + soft + ", config needs " + std::to_string(need);
  if (v >= need) return c;
  c.verdict = as_root ? Verdict::warn : Verdict::fail;
  c.detail += as_root ? " (root: CAP_SYS_NICE lets SCHED_FIFO pass anyway)" : " (SCHED_FIFO will be refused)";
  c.fix = "the reflex-vision unit sets LimitRTPRIO=" + std::to_string(std::max(need, 50)) +
          "; for a shell: ulimit -r " + std::to_string(need) + ", or rtprio in /etc/security/limits.d/reflex.conf";
  return c;
}

Check tsc(const fs::path& root) {
  Check c{"clock.tsc", Verdict::ok, "", ""};
  std::ifstream f(under(root, "/proc/cpuinfo"));
  std::string line, flags;
  while (std::getline(f, line))
    if (line.rfind("flags", 0) == 0) {
      flags = " " + line.substr(line.find(':') + 1) + " ";
      break;
    }
  const bool constant = flags.find(" constant_tsc ") != std::string::npos;
  const bool nonstop = flags.find(" nonstop_tsc ") != std::string::npos;
  if (constant && nonstop) {
    c.detail = "invariant TSC (constant_tsc nonstop_tsc): reflex stamps with the TSC";
    const auto avail = " " + read_or(under(root, "/sys/devices/system/clocksource/clocksource0/available_clocksource")) + " ";
    const auto cmdline = read_or(under(root, "/proc/cmdline"));
    if (avail.find(" tsc ") == std::string::npos) {
      c.verdict = Verdict::warn;
      c.detail += ", but the kernel does not offer tsc as a clocksource" +
                  std::string(cmdline.find("tsc=unstable") != std::string::npos ? " (tsc=unstable on the command line)" : "");
      c.fix = "the kernel distrusts this TSC (VM or failed sync checks: dmesg | grep -i tsc); reflex's TSC stamps may "
              "drift from CLOCK_MONOTONIC — run with REFLEX_CLOCK=monotonic here, or fix the TSC on the robot";
    }
    return c;
  }
  c.verdict = Verdict::warn;
  c.detail = flags.empty() ? "no cpu flags found" : std::string("TSC not invariant (") + (constant ? "" : "no constant_tsc ") +
                                                         (nonstop ? "" : "no nonstop_tsc") + ")";
  c.fix = "reflex falls back to CLOCK_MONOTONIC stamps (slower to read, still correct); prefer a CPU with an "
          "invariant TSC on the robot";
  return c;
}

Check clocksource(const fs::path& root) {
  Check c{"clock.source", Verdict::ok, "", ""};
  const auto base = under(root, "/sys/devices/system/clocksource/clocksource0");
  const auto cur = read_or(base / "current_clocksource");
  const auto avail = read_or(base / "available_clocksource");
  c.detail = (cur.empty() ? std::string("unknown") : cur) + (avail.empty() ? "" : " (available: " + avail + ")");
  if (cur == "tsc") return c;
  c.verdict = Verdict::warn;
  if (cur == "kvm-clock" || cur == "hyperv_clocksource_tsc_page" || cur == "xen")
    c.fix = "a virtual machine's clock: fine for development, on the robot expect tsc (timing numbers from a VM "
            "are not the robot's)";
  else
    c.fix = "the kernel distrusts the TSC (dmesg | grep -i tsc): " + cur +
            " costs microseconds per clock read; fix the BIOS (C-states, spread spectrum) or boot with tsc=reliable if "
            "the TSC is known good";
  return c;
}

Check swap(const fs::path& root) {
  Check c{"mem.swap", Verdict::ok, "", ""};
  std::ifstream f(under(root, "/proc/swaps"));
  std::string line;
  int n = 0;
  std::getline(f, line);  // header
  std::string names;
  while (std::getline(f, line)) {
    if (line.empty()) continue;
    ++n;
    names += (names.empty() ? "" : ", ") + line.substr(0, line.find_first_of(" \t"));
  }
  if (n == 0) {
    c.detail = "no swap";
    return c;
  }
  c.verdict = Verdict::warn;
  c.detail = std::to_string(n) + " swap area(s): " + names + " (swappiness " +
             read_or(under(root, "/proc/sys/vm/swappiness"), "?") + ")";
  c.fix = "swapoff -a and remove it from /etc/fstab: reflex locks its memory, but the bridge, the trackers and sshd "
          "stall when paged out";
  return c;
}

void cameras(const fs::path& root, const Needs& n, std::vector<Check>& out) {
  if (n.config_file.empty()) {
    out.push_back({"config.cameras", Verdict::warn, "no robot config found (config/robot.yaml or --config)",
                   "run from the checkout or pass --config /etc/reflex/robot.yaml to check the configured cameras"});
    return;
  }
  for (const auto& cam : n.cameras) {
    Check c{"camera." + cam.name, Verdict::ok, "", ""};
    if (cam.source != "v4l2") {
      c.detail = "source " + cam.source + (cam.path.empty() ? "" : " (" + cam.path + ")") + ": no device needed";
      out.push_back(c);
      continue;
    }
    const auto p = under(root, cam.path);
    std::error_code ec;
    const auto st = fs::status(p, ec);
    if (!fs::exists(st)) {
      c.verdict = Verdict::fail;
      c.detail = cam.path + " missing";
      c.fix = "plug the camera in and check `v4l2-ctl --list-devices`; use its /dev/v4l/by-id/ path in " + n.config_file +
              " (cameras." + cam.name + ".path)";
    } else if (!fs::is_character_file(st)) {
      c.verdict = Verdict::fail;
      c.detail = cam.path + " is not a device node";
      c.fix = "cameras." + cam.name + ".path in " + n.config_file + " must name a /dev/video* node or its by-id link";
    } else {
      c.detail = cam.path + " present";
    }
    out.push_back(c);
  }
}

bool gpio_chip_present(const fs::path& root, const std::string& spec) {
  std::error_code ec;
  if (!spec.empty() && spec[0] == '/') return fs::exists(under(root, spec), ec);
  if (std::all_of(spec.begin(), spec.end(), ::isdigit) && !spec.empty())
    return fs::exists(under(root, "/dev/gpiochip" + spec), ec);
  if (fs::exists(under(root, "/dev/" + spec), ec)) return true;
  // By label: /sys/bus/gpio/devices/gpiochipN/ has no label, the gpio class directory does.
  for (const auto& d : fs::directory_iterator(under(root, "/sys/class/gpio"), ec))
    if (read_or(d.path() / "label") == spec) return true;
  for (const auto& d : fs::directory_iterator(under(root, "/sys/bus/gpio/devices"), ec))
    if (read_or(d.path() / "label") == spec) return true;
  return false;
}

void gpio(const fs::path& root, const Needs& n, std::vector<Check>& out) {
  if (n.gpio_chips.empty()) {
    out.push_back({"gpio", Verdict::ok, n.gpio_file.empty() ? "no gpio config: no lines used" : "no lines configured in " + n.gpio_file, ""});
    return;
  }
  for (const auto& chip : n.gpio_chips) {
    Check c{"gpio." + chip, Verdict::ok, "", ""};
    if (gpio_chip_present(root, chip)) {
      c.detail = "chip '" + chip + "' present";
    } else {
      c.verdict = Verdict::fail;
      c.detail = "chip '" + chip + "' not found (by path, name, number or label)";
      c.fix = "list the chips with `gpiodetect` and fix the chip in " + n.gpio_file + " (or load the GPIO driver)";
    }
    out.push_back(c);
  }
}

}  // namespace

const char* to_string(Verdict v) noexcept {
  switch (v) {
    case Verdict::ok: return "OK";
    case Verdict::warn: return "warn";
    case Verdict::fail: return "FAIL";
  }
  return "?";
}

namespace {

std::vector<std::string> chips_of(const hw::GpioConfig& g) {
  std::set<std::string> chips;
  if (g.obstacle_alarm) chips.insert(g.obstacle_alarm->line.chip);
  for (const auto& [t, l] : g.activity) chips.insert(l.chip);
  for (const auto& [cam, t] : g.frame_trigger) chips.insert(t.line.chip);
  return {chips.begin(), chips.end()};
}

}  // namespace

Result<Needs> load_needs(const std::string& robot_yaml, const std::string& gpio_yaml) {
  Needs n;
  if (!robot_yaml.empty()) {
    // The robot's config through the pipeline's own reader: rtcheck checks what reflex-vision runs.
    auto cfg = pipeline::load_config(robot_yaml);
    if (!cfg) return Unexpected<Error>{cfg.error()};
    n.config_file = robot_yaml;
    for (const auto& c : cfg->cameras)
      n.cameras.push_back(Needs::Camera{c.name, pipeline::to_string(c.source), c.source_path});
    n.rt_cpus = cfg->policy.rt_cpus;
    n.max_priority = 0;
    for (const auto& p : cfg->processes) n.max_priority = std::max(n.max_priority, p.priority);
    if (!cfg->gpio.empty() && gpio_yaml.empty()) {
      n.gpio_file = robot_yaml;
      n.gpio_chips = chips_of(cfg->gpio);
    }
  }
  if (!gpio_yaml.empty()) {
    auto g = hw::load_gpio_config(gpio_yaml);
    if (!g) return Unexpected<Error>{g.error()};
    n.gpio_file = gpio_yaml;
    n.gpio_chips = chips_of(*g);
  }
  return n;
}

std::vector<Check> run_checks(const Options& opt) {
  const auto& root = opt.root;
  const bool as_root = is_root_user(root);
  std::vector<Check> out;
  std::set<int> isolated;
  out.push_back(preempt_rt(root));
  out.push_back(isolation(root, opt.needs, isolated));
  out.push_back(irq_affinity(root, isolated));
  out.push_back(throttling(root));
  out.push_back(governor(root));
  out.push_back(idle_states(root));
  out.push_back(dma_latency(root));
  out.push_back(memlock(root, as_root));
  out.push_back(rtprio(root, as_root, opt.needs.max_priority));
  out.push_back(tsc(root));
  out.push_back(clocksource(root));
  out.push_back(swap(root));
  cameras(root, opt.needs, out);
  gpio(root, opt.needs, out);
  return out;
}

Verdict worst(const std::vector<Check>& checks) noexcept {
  Verdict w = Verdict::ok;
  for (const auto& c : checks) w = std::max(w, c.verdict);
  return w;
}

std::string format_table(const std::vector<Check>& checks) {
  std::size_t wi = 4;
  for (const auto& c : checks) wi = std::max(wi, c.item.size());
  std::string out;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%-*s  %-4s  ", static_cast<int>(wi), "item", "");
  out += buf + std::string("what was found\n");
  for (const auto& c : checks) {
    std::snprintf(buf, sizeof buf, "%-*s  %-4s  ", static_cast<int>(wi), c.item.c_str(), to_string(c.verdict));
    out += buf + c.detail + "\n";
    if (!c.fix.empty()) out += std::string(wi + 8, ' ') + "fix: " + c.fix + "\n";
  }
  int counts[3] = {0, 0, 0};
  for (const auto& c : checks) ++counts[static_cast<int>(c.verdict)];
  out += "\n" + std::to_string(counts[0]) + " OK, " + std::to_string(counts[1]) + " warn, " + std::to_string(counts[2]) +
         " FAIL — " +
         (worst(checks) == Verdict::ok     ? "ready for the hard tasks"
          : worst(checks) == Verdict::warn ? "runs, but latency is not what a robot needs until the warnings are fixed"
                                           : "not ready: fix the FAIL items") +
         "\n";
  return out;
}

std::string format_json(const std::vector<Check>& checks, const Options& opt) {
  nlohmann::json j;
  j["root"] = opt.root.string();
  j["config"] = opt.needs.config_file;
  j["worst"] = to_string(worst(checks));
  j["exit_code"] = static_cast<int>(worst(checks));
  auto& arr = j["checks"] = nlohmann::json::array();
  for (const auto& c : checks) {
    std::string v = to_string(c.verdict);
    std::transform(v.begin(), v.end(), v.begin(), ::tolower);
    arr.push_back({{"item", c.item}, {"verdict", v}, {"detail", c.detail}, {"fix", c.fix}});
  }
  return j.dump(2) + "\n";
}

}  // namespace reflex::rtcheck
