// The multi-robot case: each agent in its own network namespace, linked by veth pairs to a
// Linux bridge in a hub namespace (all created and removed by this test; only these namespaces'
// private addresses are used), DDS over config/dds/team-wifi.xml on each namespace's eth0.
// Discovery across the links; kill one agent -> reported lost, slots re-computed, its items go
// stale; bring it back -> rejoins; a second team on the same links stays invisible.
#include <gtest/gtest.h>

#include <cstdlib>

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
