// The multi-robot case: each agent in its own network namespace, linked by veth pairs to a
// Linux bridge in a hub namespace (all created and removed by this test; only these namespaces'
// private addresses are used), DDS over config/dds/team-wifi.xml on each namespace's eth0.
// Discovery across the links; kill one agent -> reported lost, slots re-computed, its items go
// stale; bring it back -> rejoins; a second team on the same links stays invisible.
// The impaired case: three namespaces whose only link is tap-relay (a user-space hub that delays
// every frame by 20 ms and drops 10 % of the UDP ones — netem in user space, this kernel has
// none): the TDMA offsets converge, the bursts never overlap, nobody is falsely reported lost,
// and ages count the transit.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "linux_side/rtdb/rtdb.hpp"
#include "team_harness.hpp"

using namespace std::chrono_literals;
using namespace reflex;
using namespace reflex::team::test;

namespace {

int sh(const std::string& cmd) {
  const int rc = std::system((cmd + " >/dev/null 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

class Netns {
 public:
  explicit Netns(const std::vector<std::string>& members) : tag_(std::to_string(getpid() % 100000)) {
    hub_ = "rfx" + tag_ + "hub";
    ok_ = sh("ip netns add " + hub_) == 0;
    if (!ok_) return;
    ok_ &= sh("ip -n " + hub_ + " link add br0 type bridge mcast_snooping 0") == 0;
    ok_ &= sh("ip -n " + hub_ + " link set br0 up") == 0;
    int i = 1;
    for (const auto& m : members) {
      const std::string ns = name(m), host = "rfx" + tag_ + "h" + std::to_string(i), peer = "rfx" + tag_ + "p" + std::to_string(i);
      ok_ &= sh("ip netns add " + ns) == 0;
      ok_ &= sh("ip link add " + host + " type veth peer name " + peer) == 0;
      ok_ &= sh("ip link set " + host + " netns " + hub_) == 0;
      ok_ &= sh("ip link set " + peer + " netns " + ns) == 0;
      ok_ &= sh("ip -n " + ns + " link set " + peer + " name eth0") == 0;
      ok_ &= sh("ip -n " + ns + " addr add 10.201.0." + std::to_string(i) + "/24 dev eth0") == 0;
      ok_ &= sh("ip -n " + ns + " link set lo up") == 0;
      ok_ &= sh("ip -n " + ns + " link set eth0 up") == 0;
      ok_ &= sh("ip -n " + ns + " route add 224.0.0.0/4 dev eth0") == 0;
      ok_ &= sh("ip -n " + hub_ + " link set " + host + " master br0") == 0;
      ok_ &= sh("ip -n " + hub_ + " link set " + host + " up") == 0;
      spaces_.push_back(ns);
      ++i;
    }
  }
  ~Netns() {
    for (const auto& ns : spaces_) sh("ip netns del " + ns);
    sh("ip netns del " + hub_);
  }
  bool ok() const { return ok_; }
  std::string name(const std::string& member) const { return "rfx" + tag_ + member; }

 private:
  std::string tag_, hub_;
  std::vector<std::string> spaces_;
  bool ok_ = false;
};

bool netns_permitted() {
  const std::string probe = "rfxprobe" + std::to_string(getpid());
  if (sh("ip netns add " + probe) != 0) return false;
  sh("ip netns del " + probe);
  return true;
}

}  // namespace

TEST(TeamNetns, DiscoveryLossRejoinAndTeamIsolationAcrossNamespaces) {
  if (!netns_permitted()) GTEST_SKIP() << "'ip netns add' is not permitted here (needs root / CAP_SYS_ADMIN); the loopback tests cover the rest";
  const std::vector<std::string> members = {"a1", "a2", "a3", "b4", "b5"};
  Netns net(members);
  ASSERT_TRUE(net.ok()) << "could not build the namespaces, veth pairs and bridge";
  const std::string team = "ns" + unique_tag(), other = team + "B";
  const int domain = unique_domain(90);
  const std::string conf = source_dir() + "/config/rtdb.conf", profile = source_dir() + "/config/dds/team-wifi.xml";
  auto region = [&](const std::string& t, const std::string& agent) { return test_region(t, agent); };
  auto start = [&](const std::string& ns, const std::string& t, const std::string& agent) {
    auto argv = bridge_argv({t, agent, domain, profile, conf, 100, {"--interface", "eth0"}});
    argv.insert(argv.begin(), {"ip", "netns", "exec", net.name(ns)});
    return std::make_unique<Child>(std::move(argv), std::vector<std::string>{});
  };
  struct Cleanup {
    std::vector<std::string> regions;
    ~Cleanup() {
      for (auto& r : regions) (void)rtdb::Rtdb::remove(r);
    }
  } cleanup{{region(team, "robot1"), region(team, "robot2"), region(team, "robot3"), region(other, "robot4"), region(other, "robot5")}};

  // robot2 has a ball to share before anything starts.
  rtdb::OpenOptions o;
  o.config_path = conf;
  o.agent = "robot2";
  o.region_name = region(team, "robot2");
  auto db2 = rtdb::Rtdb::open(o);
  ASSERT_TRUE(db2.has_value()) << db2.error().message;
  o.agent = "robot1";
  o.region_name = region(team, "robot1");
  auto db1 = rtdb::Rtdb::open(o);
  ASSERT_TRUE(db1.has_value());
  const int ball = db1->item_id("BALL_OM");
  const std::size_t n = db1->item_size(2, ball);
  const std::vector<std::uint8_t> v(n, 0x5a);
  ASSERT_TRUE(db2->put_raw(ball, v.data(), n).has_value());

  auto r1 = start("a1", team, "robot1");
  auto r2 = start("a2", team, "robot2");
  auto r3 = start("a3", team, "robot3");
  auto r4 = start("b4", other, "robot4");
  auto r5 = start("b5", other, "robot5");
  auto alive_count = [](const Child& c) {
    auto s = c.status();
    return s ? (*s)["alive_count"].get<int>() : 0;
  };
  ASSERT_TRUE(wait_for([&] { return alive_count(*r1) == 3 && alive_count(*r2) == 3 && alive_count(*r3) == 3; }, 15s))
      << "team A did not discover itself across the namespaces: " << (r1->status() ? r1->status()->dump() : "no status");
  ASSERT_TRUE(wait_for([&] { return alive_count(*r4) == 2 && alive_count(*r5) == 2; }, 15s)) << "team B did not form";
  std::vector<std::uint8_t> got(n);
  ASSERT_TRUE(wait_for([&] { return db1->get_raw(2, ball, got.data(), n) && got == v; }, 5s)) << "robot2's ball never reached robot1";
  // The other team, on the same links and domain, is invisible.
  for (int k = 0; k < 10; ++k) {
    auto s = *r1->status();
    ASSERT_EQ(s["alive_count"], 3);
    ASSERT_EQ(agent_entry(s, "robot4")["alive"], false);
    ASSERT_EQ(s["rejected_total"], 0);
    std::this_thread::sleep_for(50ms);  // sampling, not synchronising
  }
  const int recomputations = (*r1->status())["recomputations"];

  // Kill robot2: robot1 and robot3 report it lost and recompute their slots (3 -> 2 agents).
  const auto killed_at = std::chrono::steady_clock::now();
  r2->stop(SIGKILL);
  ASSERT_TRUE(wait_for([&] { return alive_count(*r1) == 2 && alive_count(*r3) == 2; }, 10s));
  const auto detect_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - killed_at).count();
  auto s1 = *r1->status();
  EXPECT_EQ(agent_entry(s1, "robot2")["alive"], false);
  EXPECT_GE(agent_entry(s1, "robot2")["losses"].get<int>(), 1);
  EXPECT_GT(s1["recomputations"].get<int>(), recomputations);
  EXPECT_NE(s1["rank"], (*r3->status())["rank"]);
  std::printf("robot2 killed: reported lost after %.0f ms (lease %.0f ms)\n", detect_ms, s1["lease_ms"].get<double>());
  // Its items go stale in robot1's RTDB: their age grows past the lease and keeps growing.
  ASSERT_TRUE(wait_for([&] {
    auto r = db1->get_raw(2, ball, got.data(), n);
    return r && r->age > std::chrono::milliseconds(static_cast<int>(s1["lease_ms"].get<double>()));
  }, 5s));

  // Bring it back (a new participant, same agent id): it rejoins, everybody back to 3 slots.
  r2 = start("a2", team, "robot2");
  ASSERT_TRUE(wait_for([&] { return alive_count(*r1) == 3 && alive_count(*r2) == 3 && alive_count(*r3) == 3; }, 15s))
      << "robot2 did not rejoin: " << (r1->status() ? r1->status()->dump() : "");
  s1 = *r1->status();
  EXPECT_GE(agent_entry(s1, "robot2")["joins"].get<int>(), 2);
  EXPECT_EQ(s1["rejected"]["duplicate_agent"], 0) << "the restarted robot2 must not be taken for an impostor";
  const std::vector<int> ranks = {(*r1->status())["rank"], (*r2->status())["rank"], (*r3->status())["rank"]};
  EXPECT_EQ(ranks, (std::vector<int>{0, 1, 2}));
  // Items flow from it again: a fresh write arrives, with an age below a lease (the old value
  // was re-published with its true, old age: the RTDB wrote it seconds ago).
  const std::vector<std::uint8_t> v2(n, 0xa5);
  ASSERT_TRUE(db2->put_raw(ball, v2.data(), n).has_value());
  ASSERT_TRUE(wait_for([&] {
    auto r = db1->get_raw(2, ball, got.data(), n);
    return r && got == v2 && r->age < 300ms;
  }, 5s));
}

namespace {
// The bursts each member sent, as tap-relay saw them, found by their beacon datagram (a Beacon is
// ~640 bytes on the wire; a burst's items travel batched in a datagram of their own): beacon
// datagrams of one source closer than 3 ms (one per peer) are one burst. Discovery (SPDP ~430
// bytes, multicast) and the items' datagrams are counted per burst but do not start one.
struct RelayLog {
  std::map<int, std::vector<double>> bursts_ms;  // source TAP -> burst start times
  std::map<int, double> datagrams_per_burst;
};
RelayLog read_relay_log(const std::string& path, double from_ms) {
  RelayLog r;
  std::ifstream in(path);
  std::string line;
  std::map<int, std::vector<double>> unicast;  // source -> every unicast datagram's time
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream f(line);
    long long t_ns;
    int src;
    std::string dst;
    unsigned port;
    std::size_t len;
    if (!(f >> t_ns >> src >> dst >> port >> len)) continue;
    const double t = static_cast<double>(t_ns) / 1e6;
    if (std::atoi(dst.c_str()) >= 224 || t < from_ms) continue;
    unicast[src].push_back(t);
    if (len >= 560 && len < 1000) {  // a beacon
      auto& b = r.bursts_ms[src];
      if (b.empty() || t - b.back() > 3.0) b.push_back(t);
    }
  }
  for (auto& [src, bursts] : r.bursts_ms) {
    std::uint64_t in_burst = 0;
    for (double t : unicast[src]) {
      const auto it = std::lower_bound(bursts.begin(), bursts.end(), t - 3.0);
      if (it != bursts.end() && *it - t <= 3.0) ++in_burst;
    }
    r.datagrams_per_burst[src] = static_cast<double>(in_burst) / static_cast<double>(bursts.size());
  }
  return r;
}
}  // namespace

TEST(TeamNetns, ImpairedLinkConvergesWithoutOverlapOrFalseLoss) {
  if (!netns_permitted()) GTEST_SKIP() << "'ip netns add' is not permitted here (needs root / CAP_SYS_ADMIN)";
  struct stat st{};
  if (stat("/dev/net/tun", &st) != 0) GTEST_SKIP() << "/dev/net/tun is missing: no TAP devices for the user-space relay";
  const std::string tag = std::to_string(getpid() % 100000);
  const std::vector<std::string> agents = {"robot1", "robot2", "robot3"};
  const double delay_ms = 20;  // and 10 % loss (the relay arguments below)
  const std::string log = "/tmp/rfx-relay-" + tag + ".log", ready = "/tmp/rfx-relay-" + tag + ".ready";
  std::remove(ready.c_str());
  std::vector<std::string> relay_argv = {bin_dir() + "/tap-relay", "--delay-ms", "20", "--loss", "0.1", "--seed", tag,
                                         "--log", log, "--ready", ready, "--duration-s", "110", "--rt-priority", "50"};
  std::vector<std::string> spaces, taps;
  for (std::size_t i = 0; i < agents.size(); ++i) {
    taps.push_back("rfx" + tag + "t" + std::to_string(i + 1));
    spaces.push_back("rfx" + tag + "i" + std::to_string(i + 1));
    relay_argv.insert(relay_argv.end(), {"--tap", taps.back()});
  }
  struct Cleanup {
    std::vector<std::string> spaces, regions;
    std::string log, ready;
    ~Cleanup() {
      for (auto& s : spaces) sh("ip netns del " + s);
      for (auto& r : regions) (void)rtdb::Rtdb::remove(r);
      if (!std::getenv("REFLEX_KEEP_RELAY_LOG")) std::remove(log.c_str());  // kept for a look when asked
      std::remove(ready.c_str());
    }
  } cleanup{spaces, {}, log, ready};
  Child relay(relay_argv, {});
  ASSERT_TRUE(wait_for([&] { struct stat s{}; return stat(ready.c_str(), &s) == 0; }, 5s)) << "tap-relay did not start";
  for (std::size_t i = 0; i < agents.size(); ++i) {
    const auto& ns = spaces[i];
    ASSERT_EQ(sh("ip netns add " + ns), 0);
    ASSERT_EQ(sh("ip link set " + taps[i] + " netns " + ns), 0) << "cannot move TAP " << taps[i];
    ASSERT_EQ(sh("ip -n " + ns + " link set " + taps[i] + " name eth0"), 0);
    ASSERT_EQ(sh("ip -n " + ns + " addr add 10.202.0." + std::to_string(i + 1) + "/24 dev eth0"), 0);
    ASSERT_EQ(sh("ip -n " + ns + " link set lo up"), 0);
    ASSERT_EQ(sh("ip -n " + ns + " link set eth0 up"), 0);
    ASSERT_EQ(sh("ip -n " + ns + " route add 224.0.0.0/4 dev eth0"), 0);
  }
  const std::string team = "imp" + tag;
  const int domain = unique_domain(130);
  const std::string conf = source_dir() + "/config/rtdb.conf", profile = source_dir() + "/config/dds/team-wifi.xml";
  std::vector<rtdb::Rtdb> dbs;
  for (const auto& a : agents) {
    cleanup.regions.push_back(test_region(team, a));
    rtdb::OpenOptions o;
    o.config_path = conf;
    o.agent = a;
    o.region_name = test_region(team, a);
    auto db = rtdb::Rtdb::open(o);
    ASSERT_TRUE(db.has_value()) << db.error().message;
    dbs.push_back(std::move(*db));
  }
  // Every robot has every shared item (a full burst: ~1.7 KB of items every other cycle).
  for (auto& db : dbs)
    for (const auto& it : db.items(db.self()))
      if (it.shared && it.name.rfind("WORLD_", 0) != 0) {
        const std::vector<std::byte> b(it.size, std::byte{0x11});
        ASSERT_TRUE(db.put_raw(it.id, b).has_value());
      }
  // robot2 shares a ball written once: its age grows at robot2 and, transit counted, at robot1.
  const int ball = dbs[0].item_id("BALL_OM");
  const std::size_t n = dbs[0].item_size(2, ball);
  const std::vector<std::uint8_t> v(n, 0x5a);
  ASSERT_TRUE(dbs[1].put_raw(ball, v.data(), n).has_value());
  std::vector<std::unique_ptr<Child>> bridges;
  // The bridges run SCHED_FIFO 20 (chrt) so that this shared VM's load — other builds push it far
  // past its 2 cores — does not stand in for the link's impairment: this test is about the link.
  // (On a robot the bridge runs above the normal load too; see the deployment notes.)
  const bool rt = sh("chrt -f 20 true") == 0;
  for (std::size_t i = 0; i < agents.size(); ++i) {
    auto argv = bridge_argv({team, agents[i], domain, profile, conf, 500, {"--interface", "eth0"}});
    if (rt) argv.insert(argv.begin(), {"chrt", "-f", "20"});
    argv.insert(argv.begin(), {"ip", "netns", "exec", spaces[i]});
    bridges.push_back(std::make_unique<Child>(std::move(argv), std::vector<std::string>{}));
  }
  auto all_three = [&] {
    for (auto& b : bridges) {
      auto s = b->status();
      if (!s || (*s)["alive_count"] != 3) return false;
    }
    return true;
  };
  ASSERT_TRUE(wait_for(all_three, 30s)) << "the team did not form over the relay: "
                                        << (bridges[0]->status() ? bridges[0]->status()->dump() : "no status");
  // Settle (joins, the first round trips), then measure for 20 s.
  std::this_thread::sleep_for(6s);  // settling time of the protocol under test, not synchronisation
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<nlohmann::json> first;
  for (auto& b : bridges) first.push_back(*b->status());
  // Ages at robot1 of robot2's ball against robot2's own, sampled over the window.
  std::vector<double> age_diff_ms;
  std::vector<std::uint8_t> got(n);
  while (std::chrono::steady_clock::now() - t0 < 20s) {
    const auto own1 = dbs[1].get_raw(2, ball, got.data(), n);
    const auto seen = dbs[0].get_raw(2, ball, got.data(), n);
    const auto own2 = dbs[1].get_raw(2, ball, got.data(), n);
    if (own1 && seen && own2) age_diff_ms.push_back(to_ms(seen->age - (own1->age + own2->age) / 2));
    std::this_thread::sleep_for(200ms);  // sampling interval
  }
  std::vector<nlohmann::json> last;
  for (auto& b : bridges) last.push_back(*b->status());
  const double slot_ms = last[0]["slot_ms"], cycle_ms = last[0]["cycle_ms"];
  for (auto& b : bridges) b->stop(SIGTERM);  // before the relay: its TAPs are their only link
  relay.stop(SIGTERM);

  // No false LOST: every member saw every other join once and never lose it.
  for (std::size_t i = 0; i < agents.size(); ++i)
    for (std::size_t j = 0; j < agents.size(); ++j) {
      if (i == j) continue;
      const auto e = agent_entry(last[i], agents[j]);
      EXPECT_EQ(e["losses"].get<int>(), 0) << agents[i] << " falsely lost " << agents[j];
      EXPECT_EQ(e["joins"].get<int>(), 1) << agents[i] << " saw " << agents[j] << " rejoin";
      // Round trip: at least the emulated 2 x 20 ms, and the estimate (least of 8) close to it.
      const double rtt = e["link"]["rtt_ms"].is_null() ? 0.0 : e["link"]["rtt_ms"].get<double>();
      EXPECT_GE(rtt, 2 * delay_ms * 0.95) << agents[i] << " -> " << agents[j];
      EXPECT_LT(rtt, 2 * delay_ms + slot_ms) << agents[i] << " -> " << agents[j];
      // Converged: over the window every team-mate's mean offset is near zero — within a quarter
      // slot (2.2 ms seen under stress-ng; a follower that kept delaying, as before, sat 25-42 ms
      // off against a 17 ms slot) — and its recent |offset|
      // (this VM's scheduling noise included: up to 7.7 ms with stress-ng on every CPU) inside
      // half the slot.
      const auto f = agent_entry(first[i], agents[j]);
      const double n0 = f["offset_ms"]["n"].get<double>(), n1 = e["offset_ms"]["n"].get<double>();
      const double mean = (e["offset_ms"]["mean"].get<double>() * n1 - f["offset_ms"]["mean"].get<double>() * n0) / std::max(1.0, n1 - n0);
      EXPECT_LT(std::abs(mean), slot_ms / 4) << agents[i] << " sees " << agents[j] << ": " << e.dump();
      EXPECT_LT(e["offset_ms"]["recent_abs"].get<double>(), slot_ms / 2) << agents[i] << " sees " << agents[j] << ": " << e.dump();
      std::printf("%s -> %s: rtt %.1f ms, loss %.1f %%, offset mean %.2f ms over the window, recent |%.2f| ms\n", agents[i].c_str(),
                  agents[j].c_str(), rtt, 100 * e["link"]["loss_recent"].get<double>(), mean, e["offset_ms"]["recent_abs"].get<double>());
    }
  // The team does not drift: what the followers corrected during the window is small against it.
  for (std::size_t i = 0; i < agents.size(); ++i) {
    const double drift = last[i]["adjust_net_ms"].get<double>() - first[i]["adjust_net_ms"].get<double>();
    std::printf("%s: rank %d, net correction over the 20 s window %.2f ms, own lateness mean %.2f ms\n", agents[i].c_str(),
                last[i]["rank"].get<int>(), drift, last[i]["own_late_ms"]["mean"].get<double>());
    EXPECT_LT(std::abs(drift), slot_ms) << agents[i] << " kept moving";
  }
  // Ages count the transit: robot1's view of robot2's ball matches robot2's own to within a
  // quarter of the one-way delay (it was 20.9 ms young before the transit was counted).
  ASSERT_GT(age_diff_ms.size(), 20u);
  std::sort(age_diff_ms.begin(), age_diff_ms.end());
  const double median = age_diff_ms[age_diff_ms.size() / 2];
  std::printf("age at robot1 - age at robot2 (median of %zu): %.2f ms (one-way delay %.0f ms)\n", age_diff_ms.size(), median, delay_ms);
  EXPECT_LT(std::abs(median), delay_ms / 4);
  // The relay's view: each member's bursts, one cycle apart (no stretched period), never on top
  // of another member's (no slot overlap), a few datagrams each.
  const auto rl = read_relay_log(log, 0);
  std::vector<std::pair<double, int>> all;
  for (const auto& [src, b] : rl.bursts_ms) {
    for (double t : b) all.emplace_back(t, src);
    const double per_peer = rl.datagrams_per_burst.at(src) / static_cast<double>(agents.size() - 1);
    std::printf("member %d: %zu bursts, %.2f datagrams per burst per peer\n", src, b.size(), per_peer);
    // Batched: the due items in one or two datagrams (1400-byte messages), then the beacon — not
    // one datagram per item (5-9 items are due per burst).
    EXPECT_LE(per_peer, 4.0) << "member " << src << ": the burst is not batched";
  }
  std::sort(all.begin(), all.end());
  ASSERT_FALSE(all.empty());
  const double window_start = all.back().first - 20000;  // the last 20 s the relay saw
  int pairs = 0, close = 0;
  std::map<int, int> in_window;
  for (std::size_t k = 0; k < all.size(); ++k) {
    if (all[k].first < window_start) continue;
    ++in_window[all[k].second];
    if (k == 0 || all[k - 1].first < window_start || all[k].second == all[k - 1].second) continue;
    ++pairs;
    if (all[k].first - all[k - 1].first < slot_ms / 2) ++close;
  }
  std::printf("bursts of different members closer than half a slot (%.1f ms): %d of %d\n", slot_ms / 2, close, pairs);
  EXPECT_GT(pairs, 500);
  // A member descheduled at its slot by this shared VM sends late; the protocol cannot prevent
  // that: 2.6 % idle, 5.9 % with stress-ng on every CPU. Unsynchronised members (the bug this
  // guards: offsets beyond a slot) land at random phases, ~40 % closer than half a slot; so the
  // bound sits between, at 15 %, where load alone does not reach it.
  EXPECT_LE(close * 100, pairs * 15) << "more than 15 % of consecutive bursts overlap";
  // The cycle: the median interval between a member's bursts in the window (its count drops by
  // 16 % when a stressed VM stalls, as the stretched-cycle bug's 25 % would: the median does not).
  for (const auto& [src, b] : rl.bursts_ms) {
    std::vector<double> iv;
    for (std::size_t k = 1; k < b.size(); ++k)
      if (b[k - 1] >= window_start) iv.push_back(b[k] - b[k - 1]);
    ASSERT_GT(iv.size(), 100u) << "member " << src;
    std::nth_element(iv.begin(), iv.begin() + static_cast<long>(iv.size() / 2), iv.end());
    const double typical = iv[iv.size() / 2];
    EXPECT_NEAR(typical, cycle_ms, 0.08 * cycle_ms) << "member " << src << ": the cycle stretched (it was 25 % longer)";
    EXPECT_GT(in_window[src], 20000 / cycle_ms * 0.5) << "member " << src << " stopped sending";
  }
}
