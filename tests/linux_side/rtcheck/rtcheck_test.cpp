// reflex-rtcheck on crafted /proc and /sys trees (a robot ready for RT, and one with every
// problem), on this machine (verdicts must match what uname and /sys say), and as a tool
// (table, --json, exit code = worst verdict).
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "linux_side/rtcheck/rtcheck.hpp"

using namespace reflex::rtcheck;
namespace fs = std::filesystem;

namespace {

struct Tree {
  fs::path root;
  Tree() {
    root = fs::temp_directory_path() / ("reflex-rtcheck-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    fs::remove_all(root);
    fs::create_directories(root);
  }
  ~Tree() { fs::remove_all(root); }
  void put(const std::string& rel, const std::string& text) {
    const auto p = root / fs::path(rel).relative_path();
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text << "\n";
  }
  void chardev(const std::string& rel) {
    const auto p = root / fs::path(rel).relative_path();
    fs::create_directories(p.parent_path());
    ASSERT_EQ(::mknod(p.c_str(), S_IFCHR | 0600, makedev(1, 3)), 0) << p;  // needs root (tests run as root here)
  }
  static inline int counter = 0;
};

const char* kLimitsGood =
    "Limit                     Soft Limit           Hard Limit           Units     \n"
    "Max locked memory         unlimited            unlimited            bytes     \n"
    "Max realtime priority     95                   95                   \n";

void robot_ready(Tree& t) {
  t.put("/sys/kernel/realtime", "1");
  t.put("/proc/sys/kernel/version", "#1 SMP PREEMPT_RT Debian 6.1.0-rt");
  t.put("/proc/sys/kernel/osrelease", "6.1.0-18-rt-amd64");
  t.put("/proc/cmdline", "BOOT_IMAGE=/vmlinuz isolcpus=3 nohz_full=3 rcu_nocbs=3 irqaffinity=0-2");
  t.put("/sys/devices/system/cpu/isolated", "3");
  t.put("/proc/irq/default_smp_affinity_list", "0-2");
  for (int irq : {1, 8, 16}) t.put("/proc/irq/" + std::to_string(irq) + "/smp_affinity_list", "0-2");
  t.put("/proc/sys/kernel/sched_rt_runtime_us", "-1");
  t.put("/proc/sys/kernel/sched_rt_period_us", "1000000");
  for (int cpu = 0; cpu < 4; ++cpu) {
    const auto d = "/sys/devices/system/cpu/cpu" + std::to_string(cpu);
    t.put(d + "/cpufreq/scaling_governor", "performance");
    t.put(d + "/cpuidle/state0/name", "POLL");
    t.put(d + "/cpuidle/state0/latency", "0");
    t.put(d + "/cpuidle/state0/disable", "0");
    t.put(d + "/cpuidle/state1/name", "C6");
    t.put(d + "/cpuidle/state1/latency", "170");
    t.put(d + "/cpuidle/state1/disable", "1");
  }
  t.put("/sys/devices/system/cpu/cpuidle/current_driver", "intel_idle");
  t.put("/dev/cpu_dma_latency", "");
  t.put("/proc/self/limits", kLimitsGood);
  t.put("/proc/self/status", "Name:\treflex\nUid:\t1000\t1000\t1000\t1000\n");
  t.put("/proc/cpuinfo", "processor\t: 0\nflags\t\t: fpu tsc constant_tsc nonstop_tsc rdtscp\n");
  t.put("/sys/devices/system/clocksource/clocksource0/current_clocksource", "tsc");
  t.put("/sys/devices/system/clocksource/clocksource0/available_clocksource", "tsc hpet acpi_pm");
  t.put("/proc/swaps", "Filename\t\t\t\tType\t\tSize\t\tUsed\t\tPriority");
}

Needs robot_needs() {
  Needs n;
  n.rt_cpus = {3};
  n.max_priority = 45;
  n.cameras = {{"front", "v4l2", "/dev/v4l/by-id/usb-cam-front-video-index0"}, {"omni", "v4l2", "/dev/video2"}};
  n.gpio_chips = {"gpiochip0"};
  n.config_file = "robot.yaml";
  n.gpio_file = "gpio.yaml";
  return n;
}

std::map<std::string, Check> by_item(const std::vector<Check>& v) {
  std::map<std::string, Check> m;
  for (const auto& c : v) m[c.item] = c;
  return m;
}

}  // namespace

TEST(RtCheck, ARobotReadyForRtIsAllOk) {
  if (::geteuid() != 0) GTEST_SKIP() << "mknod of the crafted camera/GPIO device nodes needs root";
  Tree t;
  robot_ready(t);
  t.chardev("/dev/v4l/by-id/usb-cam-front-video-index0");
  t.chardev("/dev/video2");
  t.chardev("/dev/gpiochip0");
  const auto checks = run_checks({t.root, robot_needs()});
  for (const auto& c : checks) EXPECT_EQ(c.verdict, Verdict::ok) << c.item << ": " << c.detail << " / " << c.fix;
  EXPECT_EQ(worst(checks), Verdict::ok);
  EXPECT_NE(format_table(checks).find("ready for the hard tasks"), std::string::npos);
}

TEST(RtCheck, EveryProblemIsFoundWithItsFix) {
  Tree t;
  robot_ready(t);
  t.put("/sys/kernel/realtime", "0");
  t.put("/proc/sys/kernel/version", "#1 SMP Debian 6.1.76-1");  // not preemptible at all
  t.put("/sys/devices/system/cpu/isolated", "2");               // rt_cpus 3 is not isolated
  t.put("/proc/irq/16/smp_affinity_list", "2");                 // an IRQ pinned to the isolated CPU
  t.put("/proc/sys/kernel/sched_rt_runtime_us", "950000");
  t.put("/sys/devices/system/cpu/cpu1/cpufreq/scaling_governor", "powersave");
  t.put("/sys/devices/system/cpu/cpu2/cpuidle/state1/disable", "0");  // C6 enabled
  fs::remove(t.root / "dev/cpu_dma_latency");
  t.put("/proc/self/limits",
        "Max locked memory         65536                65536                bytes\n"
        "Max realtime priority     0                    0\n");
  t.put("/proc/cpuinfo", "flags\t\t: fpu tsc\n");
  t.put("/sys/devices/system/clocksource/clocksource0/current_clocksource", "hpet");
  t.put("/proc/swaps", "Filename\tType\tSize\tUsed\tPriority\n/dev/sda3                               partition\t999420\t0\t-2");
  const auto m = by_item(run_checks({t.root, robot_needs()}));
  auto expect = [&](const std::string& item, Verdict v, const std::string& in_detail, const std::string& in_fix) {
    ASSERT_TRUE(m.count(item)) << item;
    const auto& c = m.at(item);
    EXPECT_EQ(c.verdict, v) << item << ": " << c.detail;
    EXPECT_NE(c.detail.find(in_detail), std::string::npos) << item << ": " << c.detail;
    EXPECT_NE(c.fix.find(in_fix), std::string::npos) << item << ": " << c.fix;
  };
  expect("kernel.preempt_rt", Verdict::fail, "not a preemptible kernel", "linux-image-rt-amd64");
  expect("cpu.isolated", Verdict::fail, "includes non-isolated 3", "isolated CPUs only (2)");
  expect("irq.affinity", Verdict::warn, "1 of 3 IRQs on isolated CPUs (16)", "irqaffinity=");
  expect("sched.rt_throttling", Verdict::warn, "950000 us per 1000000 us", "sched_rt_runtime_us=-1");
  expect("cpu.governor", Verdict::warn, "powersave on 1 CPU(s)", "performance");
  expect("cpu.idle_states", Verdict::warn, "C6: 170 us", "cpu_dma_latency");
  expect("dev.cpu_dma_latency", Verdict::warn, "missing", "PM QoS");
  expect("limits.memlock", Verdict::fail, "65536", "LimitMEMLOCK=infinity");
  expect("limits.rtprio", Verdict::fail, "soft limit 0, config needs 45", "LimitRTPRIO=");
  expect("clock.tsc", Verdict::warn, "no constant_tsc", "CLOCK_MONOTONIC");
  expect("clock.source", Verdict::warn, "hpet", "tsc=reliable");
  expect("mem.swap", Verdict::warn, "/dev/sda3", "swapoff");
  expect("camera.front", Verdict::fail, "missing", "by-id");
  expect("camera.omni", Verdict::fail, "/dev/video2 missing", "cameras.omni.path");
  expect("gpio.gpiochip0", Verdict::fail, "not found", "gpiodetect");
}

TEST(RtCheck, RootBypassesLimitsWithAWarningAndLabelsFindGpioChips) {
  Tree t;
  robot_ready(t);
  t.put("/proc/self/status", "Uid:\t0\t0\t0\t0\n");
  t.put("/proc/self/limits", "Max locked memory         65536   65536   bytes\nMax realtime priority     0   0\n");
  t.put("/sys/class/gpio/gpiochip512/label", "robot-io");
  auto n = robot_needs();
  n.cameras.clear();
  n.gpio_chips = {"robot-io"};
  const auto m = by_item(run_checks({t.root, n}));
  EXPECT_EQ(m.at("limits.memlock").verdict, Verdict::warn);
  EXPECT_NE(m.at("limits.memlock").detail.find("CAP_IPC_LOCK"), std::string::npos);
  EXPECT_EQ(m.at("limits.rtprio").verdict, Verdict::warn);
  EXPECT_EQ(m.at("gpio.robot-io").verdict, Verdict::ok);
}

TEST(RtCheck, PreemptDynamicIsAWarningNotOk) {
  Tree t;
  robot_ready(t);
  fs::remove(t.root / "sys/kernel/realtime");
  t.put("/proc/sys/kernel/version", "#1 SMP PREEMPT_DYNAMIC Debian 6.1.76-1");
  const auto m = by_item(run_checks({t.root, robot_needs()}));
  EXPECT_EQ(m.at("kernel.preempt_rt").verdict, Verdict::warn);
  EXPECT_NE(m.at("kernel.preempt_rt").fix.find("preempt=full"), std::string::npos);
}

// On this machine: each verdict must agree with what the kernel itself says.
TEST(RtCheck, VerdictsOnThisMachineMatchTheMachine) {
  Options opt;
  opt.root = "/";
  const auto m = by_item(run_checks(opt));
  utsname u{};
  ASSERT_EQ(::uname(&u), 0);
  std::string rt;
  std::ifstream("/sys/kernel/realtime") >> rt;
  const bool is_rt = rt == "1" || std::string(u.version).find("PREEMPT_RT") != std::string::npos;
  EXPECT_EQ(m.at("kernel.preempt_rt").verdict == Verdict::ok, is_rt) << m.at("kernel.preempt_rt").detail;
  EXPECT_NE(m.at("kernel.preempt_rt").detail.find(u.release), std::string::npos);

  std::string cs;
  std::ifstream("/sys/devices/system/clocksource/clocksource0/current_clocksource") >> cs;
  EXPECT_EQ(m.at("clock.source").verdict == Verdict::ok, cs == "tsc") << cs;
  EXPECT_EQ(m.at("clock.source").detail.rfind(cs, 0), 0u);

  std::string isolated;
  std::getline(std::ifstream("/sys/devices/system/cpu/isolated"), isolated);
  EXPECT_EQ(m.at("cpu.isolated").verdict == Verdict::warn, isolated.empty() || opt.needs.rt_cpus.empty());

  std::string runtime;
  std::ifstream("/proc/sys/kernel/sched_rt_runtime_us") >> runtime;
  EXPECT_EQ(m.at("sched.rt_throttling").verdict == Verdict::ok, runtime == "-1");

  std::ifstream swaps("/proc/swaps");
  std::string line;
  int areas = -1;
  while (std::getline(swaps, line)) ++areas;
  EXPECT_EQ(m.at("mem.swap").verdict == Verdict::ok, areas == 0);

  EXPECT_EQ(m.at("dev.cpu_dma_latency").verdict == Verdict::ok, fs::exists("/dev/cpu_dma_latency"));
}

TEST(RtCheckTool, TableJsonAndExitCode) {
  Tree t;
  robot_ready(t);
  t.put("/proc/sys/kernel/sched_rt_runtime_us", "950000");  // one warning
  t.put("/robot.yaml",
        "base: " REFLEX_SOURCE_DIR "/config/robot.yaml\npolicy:\n  rt_cpus: [3]\n");
  const std::string bin = REFLEX_RTCHECK_BIN;
  const std::string args = " --root " + t.root.string() + " --config " + (t.root / "robot.yaml").string();
  auto run = [](const std::string& cmd, std::string& out) {
    FILE* p = ::popen(cmd.c_str(), "r");
    char buf[4096];
    out.clear();
    while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
    const int st = ::pclose(p);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  };
  std::string out;
  EXPECT_EQ(run(bin + args, out), 1) << out;
  EXPECT_NE(out.find("sched.rt_throttling"), std::string::npos);
  EXPECT_NE(out.find("fix: "), std::string::npos);
  EXPECT_EQ(run(bin + args + " --json", out), 1);
  const auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j["worst"], "warn");
  EXPECT_EQ(j["exit_code"], 1);
  int warns = 0;
  for (const auto& c : j["checks"]) warns += c["verdict"] == "warn";
  EXPECT_EQ(warns, 1) << out;
  EXPECT_EQ(run(bin + " --config /nonexistent/robot.yaml", out), 3);
  // The same tree with the warning fixed: exit 0.
  t.put("/proc/sys/kernel/sched_rt_runtime_us", "-1");
  EXPECT_EQ(run(bin + args, out), 0) << out;
}
