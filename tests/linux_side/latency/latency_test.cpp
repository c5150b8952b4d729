// reflex-latency: cyclictest-compatible option parsing, byte-exact summary/histogram format, one
// parser for both tools' output (real /usr/bin/cyclictest run briefly here), and the JSON file.
#include <gtest/gtest.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>

#include "linux_side/latency/cyclictest_format.hpp"
#include "linux_side/latency/options.hpp"
#include "rtai_lxrt.h"

using namespace reflex;
using namespace reflex::latency;

namespace {

std::string run_cmd(const std::string& cmd, int* rc = nullptr) {
  std::string out;
  FILE* p = popen((cmd + " 2>/dev/null").c_str(), "r");
  if (!p) return out;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int st = pclose(p);
  if (rc) *rc = st;
  return out;
}

bool have_cyclictest() { return access("/usr/bin/cyclictest", X_OK) == 0; }

Result<Options> parse(std::vector<std::string> a) {
  a.insert(a.begin(), "reflex-latency");
  return parse_options(a);
}

}  // namespace

TEST(LatencyOptions, CyclictestCommonSet) {
  auto o = parse({"-p80", "-i", "500", "-l100", "-t2", "-a1", "-m", "-h", "50", "-q", "--json=x.json", "-D", "2m"});
  ASSERT_TRUE(o) << o.error().message;
  EXPECT_EQ(o->priority, 80);
  EXPECT_EQ(o->interval_us, 500);
  EXPECT_EQ(o->loops, 100u);
  EXPECT_EQ(o->threads, 2);
  EXPECT_TRUE(o->affinity);
  EXPECT_EQ(o->cpus, std::vector<int>{1});
  EXPECT_TRUE(o->mlockall);
  EXPECT_EQ(o->histogram_us, 50);
  EXPECT_TRUE(o->quiet);
  EXPECT_EQ(o->json_file, "x.json");
  EXPECT_EQ(o->duration, std::chrono::minutes(2));
  EXPECT_EQ(o->distance_us, 500);
}

TEST(LatencyOptions, OptionalArgumentsAndLongForms) {
  const int ncpu = static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN));
  auto o = parse({"-t", "-a", "--priority=70", "--interval=2000", "--loops=5", "--histogram=20", "--duration=10"});
  ASSERT_TRUE(o) << o.error().message;
  EXPECT_EQ(o->threads, ncpu);         // -t alone: one per CPU
  EXPECT_TRUE(o->affinity);
  EXPECT_TRUE(o->cpus.empty());        // -a alone: thread N on CPU N
  EXPECT_EQ(o->priority, 70);
  EXPECT_EQ(o->duration, std::chrono::seconds(10));
  auto s = parse({"-S", "-p", "90"});
  ASSERT_TRUE(s);
  EXPECT_EQ(s->threads, ncpu);
  EXPECT_TRUE(s->affinity);
  auto t = parse({"-t", "3", "-a", "0"});
  ASSERT_TRUE(t);
  EXPECT_EQ(t->threads, 3);
  EXPECT_EQ(t->cpus, std::vector<int>{0});
  auto l = parse({"--load", "--plot", "p.png", "--strict"});
  ASSERT_TRUE(l) << l.error().message;
  EXPECT_EQ(l->load, "cpu,vm");
  EXPECT_EQ(l->plot_file, "p.png");
  EXPECT_TRUE(l->strict);
  auto api = parse({"--api=rtai"});
  ASSERT_TRUE(api);
  EXPECT_EQ(api->api, "rtai");
  EXPECT_EQ(parse({})->api, "core");
  EXPECT_FALSE(parse({"--api=posix"}));
  EXPECT_EQ(*parse_cpuset("3-5,0"), (std::vector<int>{3, 4, 5, 0}));
  EXPECT_EQ(*parse_duration("1h"), std::chrono::hours(1));
  EXPECT_EQ(*parse_duration("2d"), std::chrono::hours(48));
}

TEST(LatencyOptions, ErrorsNameTheProblem) {
  auto a = parse({"-p", "120"});
  ASSERT_FALSE(a);
  auto b = parse({"-D", "5x"});
  ASSERT_FALSE(b);
  EXPECT_NE(b.error().message.find("unknown suffix"), std::string::npos) << b.error().message;
  auto c = parse({"-N"});
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().message.find("not supported"), std::string::npos) << c.error().message;
  auto d = parse({"--load=disk"});
  ASSERT_FALSE(d);
  auto e = parse({"-a", "99"});
  ASSERT_FALSE(e);
  EXPECT_NE(e.error().message.find("does not exist"), std::string::npos);
  auto h = parse({"--help"});
  ASSERT_FALSE(h);
  EXPECT_EQ(h.error().code, Errc::ok);
}

TEST(LatencyFormat, SummaryLineIsByteExact) {
  ThreadSummary t{0, 11261, 80, 1000, 500, 23, 33, 35, 75};
  // A line printed by /usr/bin/cyclictest 2.40 on this machine.
  EXPECT_EQ(format_summary_line(t), "T: 0 (11261) P:80 I:1000 C:    500 Min:     23 Act:   33 Avg:   35 Max:      75");
  ThreadSummary u{12, 7, 5, 250, 12345678, 1, 2, 3, 123456789};
  EXPECT_EQ(format_summary_line(u), "T:12 (    7) P: 5 I:250 C:12345678 Min:      1 Act:    2 Avg:    3 Max:123456789");
}

TEST(LatencyFormat, HistogramBlockIsByteExactAndRoundTrips) {
  HistogramDump h;
  h.buckets = 3;
  h.counts = {{0, 5, 1}, {2, 0, 0}};
  h.total = {6, 2};
  h.min_us = {1, 0};
  h.avg_us = {1, 0};
  h.max_us = {7, 9};
  h.overflows = {1, 3};
  h.overflow_cycles = {{4}, {0, 1, 2}};
  h.overflow_others = {0, 1};
  const std::string want =
      "# Histogram\n000000 000000\t000002\n000001 000005\t000000\n000002 000001\t000000\n"
      "# Total: 000000006 000000002\n# Min Latencies: 00001 00000\n# Avg Latencies: 00001 00000\n"
      "# Max Latencies: 00007 00009\n# Histogram Overflows: 00001 00003\n# Histogram Overflow at cycle number:\n"
      "# Thread 0: 00004\n# Thread 1: 00000 00001 00002 # 00001 others\n\n";
  EXPECT_EQ(format_histogram(h), want);
  auto p = parse_cyclictest_output("# /dev/cpu_dma_latency set to 0us\n" + want);
  ASSERT_TRUE(p) << p.error().message;
  EXPECT_TRUE(p->dma_latency_line);
  ASSERT_TRUE(p->histogram);
  EXPECT_EQ(p->histogram->counts, h.counts);
  EXPECT_EQ(p->histogram->overflow_cycles, h.overflow_cycles);
  EXPECT_EQ(p->histogram->overflow_others, h.overflow_others);
  EXPECT_EQ(p->histogram->max_us, h.max_us);
  EXPECT_EQ(percentile_us(h.counts[0], h.overflows[0], 0.5), 1);
  EXPECT_EQ(percentile_us(h.counts[0], h.overflows[0], 0.99), -1);  // in the overflow
}

TEST(LatencyFormat, ParserReadsTheLiveDisplay) {
  const std::string live =
      "# /dev/cpu_dma_latency set to 0us\n\033[3Apolicy: fifo: loadavg: 1.04 0.37 0.18 1/132 11267\n\n"
      "T: 0 (11267) P:80 I:1000 C:    100 Min:     27 Act:   33 Avg:   36 Max:      56\n"
      "\033[3Apolicy: fifo: loadavg: 1.04 0.37 0.18 1/132 11267\n\n"
      "T: 0 (11267) P:80 I:1000 C:    300 Min:     27 Act:   33 Avg:   36 Max:      56\n";
  auto p = parse_cyclictest_output(live);
  ASSERT_TRUE(p) << p.error().message;
  ASSERT_EQ(p->threads.size(), 1u);
  EXPECT_EQ(p->threads[0].cycles, 300u);  // the last line of each thread counts
  EXPECT_FALSE(parse_cyclictest_output("T: 0 (1) P:80 I:x\n"));
}

// The same parser on real cyclictest and on reflex-latency, same arguments.
class BothTools : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!have_cyclictest()) GTEST_SKIP() << "/usr/bin/cyclictest not installed (apt-get install rt-tests)";
  }
  static CyclictestOutput run_parsed(const std::string& bin, const std::string& args) {
    int rc = -1;
    const std::string out = run_cmd(bin + " " + args, &rc);
    EXPECT_EQ(rc, 0) << bin << " " << args << "\n" << out;
    auto p = parse_cyclictest_output(out);
    EXPECT_TRUE(p) << (p ? "" : p.error().message) << "\n" << out;
    return p ? *p : CyclictestOutput{};
  }
};

TEST_F(BothTools, HistogramOutputHasTheSameShape) {
  const std::string args = "-l 200 -i 1000 -q -h 100";
  for (const std::string& bin : {std::string("/usr/bin/cyclictest"), std::string(REFLEX_LATENCY_BIN)}) {
    SCOPED_TRACE(bin);
    const auto p = run_parsed(bin, args);
    ASSERT_TRUE(p.histogram);
    const auto& h = *p.histogram;
    EXPECT_EQ(h.buckets, 100u);
    ASSERT_EQ(h.threads(), 1u);
    EXPECT_EQ(h.total[0] + h.overflows[0], 200u);  // every loop is in a bucket or an overflow
    std::uint64_t sum = 0;
    for (auto c : h.counts[0]) sum += c;
    EXPECT_EQ(sum, h.total[0]);
    EXPECT_LE(h.min_us[0], h.avg_us[0]);
    EXPECT_LE(h.avg_us[0], h.max_us[0]);
    EXPECT_LE(h.overflow_cycles[0].size(), 100u);
    EXPECT_EQ(h.overflow_cycles[0].size() + h.overflow_others[0], h.overflows[0]);
    EXPECT_TRUE(p.threads.empty());  // -q -h: no summary lines, as cyclictest
  }
}

TEST_F(BothTools, SummaryLinesHaveTheSameFields) {
  const std::string args = "-l 150 -i 1000 -q -t 2";
  for (const std::string& bin : {std::string("/usr/bin/cyclictest"), std::string(REFLEX_LATENCY_BIN)}) {
    SCOPED_TRACE(bin);
    const auto p = run_parsed(bin, args);
    ASSERT_EQ(p.threads.size(), 2u);
    EXPECT_EQ(p.threads[0].interval_us, 1000);
    EXPECT_EQ(p.threads[1].interval_us, 1500);  // -d default 500, as cyclictest
    // -l counts for the first thread to finish; it ends the run for all (cyclictest's rule)
    // (cyclictest 2.40 may print one less for the thread that finished: its last update races the print)
    EXPECT_GE(p.threads[0].cycles, 149u);
    EXPECT_LE(p.threads[0].cycles, 150u);
    EXPECT_GT(p.threads[1].cycles, 0u);
    EXPECT_LT(p.threads[1].cycles, 150u);
    for (const auto& t : p.threads) {
      EXPECT_EQ(t.priority, 0);                 // no -p: SCHED_OTHER
      EXPECT_GT(t.tid, 0);
      EXPECT_LE(t.min_us, t.avg_us);
      EXPECT_LE(t.avg_us, t.max_us);
    }
  }
}

TEST(LatencyJson, CyclictestKeysPlusReflex) {
  const std::string file = "/tmp/reflex-latency-test-" + std::to_string(getpid()) + ".json";
  int rc = -1;
  run_cmd(std::string(REFLEX_LATENCY_BIN) + " -l 50 -i 500 -q -h 20 -t 2 --json=" + file, &rc);
  ASSERT_EQ(rc, 0);
  std::ifstream f(file);
  const auto j = nlohmann::json::parse(f);
  std::remove(file.c_str());
  for (const char* k : {"file_version", "cmdline:", "rt_test_version:", "start_time", "end_time", "return_code", "sysinfo",
                        "num_threads", "resolution_in_ns", "thread"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["num_threads"], 2);
  for (const char* t : {"0", "1"}) {
    const auto& th = j["thread"][t];
    for (const char* k : {"histogram", "cycles", "min", "max", "avg", "cpu", "node"}) EXPECT_TRUE(th.contains(k)) << t << "." << k;
    if (std::string(t) == "0") {
      EXPECT_EQ(th["cycles"], 50);  // thread 0 runs -l loops, then all stop
    }
    std::uint64_t in_hist = 0;
    for (auto& [b, c] : th["histogram"].items()) {
      EXPECT_LT(std::stoi(b), 20);
      in_hist += c.get<std::uint64_t>();
    }
    EXPECT_EQ(in_hist + th["reflex"]["histogram_overflows"].get<std::uint64_t>(), th["cycles"].get<std::uint64_t>());
    const auto& r = th["reflex"];
    EXPECT_LE(r["p50_us"].get<long>(), r["p99_us"].get<long>());
    EXPECT_LE(r["p99_us"].get<long>(), r["p999_us"].get<long>());
    EXPECT_LE(r["p999_us"].get<long>(), th["max"].get<long>());
    EXPECT_GE(r["overhead_ns"]["mean"].get<double>(), 0.0);
    EXPECT_TRUE(r.contains("overruns"));
  }
  EXPECT_TRUE(j["reflex"].contains("best_effort"));
  EXPECT_TRUE(j["reflex"]["rt"].contains("cpu_dma_latency_held"));
}

// The RTAI registry of its own (REFLEX_RTAI_NAMESPACE, inherited by reflex-latency): the default
// one is shared by every RTAI program on the machine and may hold another reflex version's layout,
// which reflex-latency rightly refuses (exit 1) — that, not the measurement, failed this test.
TEST(LatencyRtaiApi, MeasuresThroughRtTaskWaitPeriod) {
  const std::string ns = "reflex-rtai-latency-test-" + std::to_string(getpid());
  ASSERT_EQ(::setenv("REFLEX_RTAI_NAMESPACE", ns.c_str(), 1), 0);
  int rc = -1;
  const std::string out = run_cmd(std::string(REFLEX_LATENCY_BIN) + " --api=rtai -l 60 -i 1000 -q -t 2", &rc);
  EXPECT_STREQ(reflex_rtai_namespace(), ns.c_str());
  reflex_rtai_unlink();
  ASSERT_EQ(rc, 0) << out;
  auto p = parse_cyclictest_output(out);
  ASSERT_TRUE(p) << p.error().message;
  ASSERT_EQ(p->threads.size(), 2u);
  EXPECT_EQ(p->threads[0].cycles, 60u);
  EXPECT_EQ(p->threads[1].interval_us, 1500);
  EXPECT_LE(p->threads[0].min_us, p->threads[0].max_us);
  EXPECT_GE(p->threads[0].min_us, 0);
}
