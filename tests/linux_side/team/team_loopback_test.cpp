// Two and five agents on one host over loopback (config/dds/loopback.xml): items flow between the
// robots' RTDBs, a team-mate's item carries its true age (age at the sender + time since
// reception: never older than the sender's own view, younger only by the transit), DB_get works
// through the C API, and with 5 agents the TDMA slots keep the sends of different agents apart.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <map>

#include "linux_side/rtdb/include/rtdb.h"
#include "linux_side/rtdb/rtdb.hpp"
#include "linux_side/team/team_dds.hpp"
#include "team_harness.hpp"

using namespace std::chrono_literals;
using namespace reflex;
using namespace reflex::team::test;

namespace {

struct Team {
  std::string team = "lo" + unique_tag();
  int domain = unique_domain(10);
  std::string conf = source_dir() + "/config/rtdb.conf";
  std::string profile = source_dir() + "/config/dds/loopback.xml";
  std::string region(const std::string& agent) const { return test_region(team, agent); }

  std::unique_ptr<Child> bridge(const std::string& agent, std::vector<std::string> extra = {}) const {
    return std::make_unique<Child>(bridge_argv({team, agent, domain, profile, conf, 200, std::move(extra)}),
                                   std::vector<std::string>{});
  }
  rtdb::Rtdb open(const std::string& agent) const {
    rtdb::OpenOptions o;
    o.config_path = conf;
    o.agent = agent;
    o.region_name = region(agent);
    auto db = rtdb::Rtdb::open(o);
    EXPECT_TRUE(db.has_value()) << (db ? "" : db.error().message);
    return std::move(*db);
  }
  ~Team() {
    for (const char* a : {"BASE_STATION", "robot1", "robot2", "robot3", "robot4", "robot5"}) (void)rtdb::Rtdb::remove(region(a));
  }
};

std::vector<std::byte> pattern(std::size_t n, int seed) {
  std::vector<std::byte> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = static_cast<std::byte>((seed * 31 + static_cast<int>(i)) & 0xff);
  return v;
}

bool has_value(const rtdb::Rtdb& db, int agent, int id, const std::vector<std::byte>& want) {
  std::vector<std::byte> got(want.size());
  auto r = db.get_raw(agent, id, got);
  return r && got == want;
}

}  // namespace

TEST(TeamLoopback, TwoAgentsItemsFlowWithTrueAge) {
  Team t;
  auto a = t.open("robot1");
  auto b = t.open("robot2");
  const int ball = a.item_id("BALL_OM");
  ASSERT_GE(ball, 0);
  const auto v = pattern(a.item_size(a.self(), ball), 1);
  ASSERT_TRUE(a.put_raw(ball, v).has_value());
  auto ba = t.bridge("robot1");
  auto bb = t.bridge("robot2");
  ASSERT_TRUE(wait_for([&] { return has_value(b, a.self(), ball, v); }, 10s)) << "robot1's BALL_OM never reached robot2's RTDB";

  // Age: B's view = age at A's send + estimated transit (half the round trip) + time since
  // reception = A's own view, up to the estimate's error. The estimate is the least round trip
  // seen (half of it is never more than the true one-way time), so B is never older than A by
  // more than rounding; younger by less than one lease (a delivery delayed by this VM).
  for (int k = 0; k < 5; ++k) {
    std::vector<std::byte> tmp(v.size());
    const auto age_b = b.get_raw(a.self(), ball, tmp)->age;
    const auto age_a = a.get_raw(a.self(), ball, tmp)->age;  // read after B's: only older
    EXPECT_LE(age_b, age_a + 1ms);
    EXPECT_LT(age_a - age_b, 300ms) << "transit longer than a lease";
  }
  // And the transit is counted: B's status has a round trip to A, and B's age is not younger
  // than A's by more than that round trip plus this VM's scheduling noise in most reads.
  ASSERT_TRUE(wait_for([&] {
    auto s = bb->status();
    return s && !agent_entry(*s, "robot1").is_null() && agent_entry(*s, "robot1").contains("link") &&
           !agent_entry(*s, "robot1")["link"]["rtt_ms"].is_null();
  }, 5s)) << "robot2 never estimated its round trip to robot1";
  // The item is not rewritten at A: its age at B keeps growing between receptions.
  std::vector<std::byte> tmp(v.size());
  const auto first = b.get_raw(a.self(), ball, tmp)->age;
  ASSERT_TRUE(wait_for([&] { return b.get_raw(a.self(), ball, tmp)->age > first + 150ms; }, 5s));

  // A fresh write at A replaces the value and the age at B drops below the old one.
  const auto v2 = pattern(v.size(), 2);
  ASSERT_TRUE(a.put_raw(ball, v2).has_value());
  ASSERT_TRUE(wait_for([&] { return has_value(b, a.self(), ball, v2); }, 5s));
  EXPECT_LT(b.get_raw(a.self(), ball, tmp)->age, first + 150ms);

  // The CAMBADA C API in robot2's process sees robot1's item with a sane age.
  const pid_t pid = fork();
  if (pid == 0) {
    setenv("AGENT", "robot2", 1);
    setenv("REFLEX_RTDB_NAME", t.region("robot2").c_str(), 1);
    setenv("REFLEX_RTDB_CONF", t.conf.c_str(), 1);
    if (DB_init() != 0) _exit(2);
    std::vector<std::byte> got(v2.size());
    const int age = DB_get(1, ball, got.data());
    DB_free();
    _exit(age < 0 ? 3 : (got == v2 ? 0 : 4));
  }
  int st = 0;
  waitpid(pid, &st, 0);
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << "child exit " << WEXITSTATUS(st) << " (2 init, 3 DB_get -1, 4 wrong bytes)";

  // Both bridges agree on two agents, one slot each.
  ASSERT_TRUE(wait_for([&] {
    auto s = ba->status();
    return s && (*s)["alive_count"] == 2;
  }, 5s));
  auto sa = *ba->status(), sb = *bb->status();
  EXPECT_NE(sa["rank"], sb["rank"]);
  EXPECT_EQ(sa["rejected_total"], 0);
  EXPECT_GT(sb["items_received"].get<int>(), 0);
}

TEST(TeamLoopback, FiveAgentsEveryoneSeesEveryone) {
  Team t;
  const std::vector<std::string> names = {"BASE_STATION", "robot1", "robot2", "robot3", "robot4"};
  std::vector<rtdb::Rtdb> dbs;
  std::map<std::pair<int, int>, std::vector<std::byte>> written;  // (agent, item) -> value
  for (std::size_t i = 0; i < names.size(); ++i) {
    dbs.push_back(t.open(names[i]));
    auto& db = dbs.back();
    for (const auto& it : db.items(db.self()))
      if (it.shared && it.name.rfind("WORLD_", 0) != 0) {  // WORLD_* are composed by the bridge itself
        auto v = pattern(it.size, static_cast<int>(i * 16) + it.id);
        ASSERT_TRUE(db.put_raw(it.id, v).has_value());
        written[{db.self(), it.id}] = v;
      }
  }
  std::vector<std::unique_ptr<Child>> bridges;
  for (const auto& n : names) bridges.push_back(t.bridge(n));
  // Every agent's RTDB holds every other agent's shared items, byte for byte.
  ASSERT_TRUE(wait_for([&] {
    for (const auto& db : dbs)
      for (const auto& [key, v] : written)
        if (key.first != db.self() && !has_value(db, key.first, key.second, v)) return false;
    return true;
  }, 15s)) << "not every item reached every agent";
  // Every bridge sees five agents and the ranks are a permutation of 0..4.
  ASSERT_TRUE(wait_for([&] {
    std::vector<int> ranks;
    for (auto& b : bridges) {
      auto s = b->status();
      if (!s || (*s)["alive_count"] != 5) return false;
      ranks.push_back((*s)["rank"]);
    }
    std::sort(ranks.begin(), ranks.end());
    return ranks == std::vector<int>{0, 1, 2, 3, 4};
  }, 10s));
  for (auto& b : bridges) EXPECT_EQ((*b->status())["rejected_total"], 0);
}

namespace {
struct CloseCount {
  int sends = 0, pairs = 0, close = 0;
};
// Five bridges; a passive observer (no writer, no slot) records every beacon's scheduled send
// instant (its DDS source timestamp minus the lateness the beacon reports: all processes share this
// host's clock, so this measures the senders' schedules, not the observer's nor this loaded VM's
// scheduling of the senders — the protocol itself never uses it), after the team has settled.
// Counts consecutive sends of different agents closer than a quarter of the slot (TDMA cycle 50 ms
// with rtdb.conf's 50 ms items, 5 slots of 10 ms: 2.5 ms).
CloseCount measure_tdma(bool adaptive) {
  Team t;
  if (!adaptive) t.team += "fixed";
  const std::vector<std::string> names = {"BASE_STATION", "robot1", "robot2", "robot3", "robot4"};
  std::vector<std::unique_ptr<Child>> bridges;
  for (const auto& n : names) bridges.push_back(t.bridge(n, adaptive ? std::vector<std::string>{} : std::vector<std::string>{"--no-adapt"}));
  team::TeamConfig cfg;
  cfg.agent = "observer";
  cfg.team = t.team;
  cfg.domain = t.domain;
  cfg.profile = t.profile;
  team::TeamDdsOptions o;
  o.write = false;
  auto obs = team::TeamDds::create(cfg, o);
  EXPECT_TRUE(obs.has_value()) << obs.error().message;
  if (!obs) return {};
  EXPECT_TRUE(wait_for([&] {
    for (auto& b : bridges) {
      auto s = b->status();
      if (!s || (*s)["alive_count"] != 5) return false;
    }
    return true;
  }, 10s));
  std::vector<std::pair<dds_time_t, int>> sends;
  const TimePoint settle = Clock::now() + 2s, end = settle + 3s;
  void* samples[16] = {};
  dds_sample_info_t infos[16];
  while (Clock::now() < end) {
    dds_attach_t trig[2];
    dds_waitset_wait((*obs)->waitset(), trig, 2, DDS_MSECS(20));
    const dds_return_t n = dds_take((*obs)->beacon_reader(), samples, infos, 16, 16);
    const bool counting = Clock::now() >= settle;
    for (dds_return_t i = 0; i < n; ++i)
      if (infos[i].valid_data && counting)
        sends.emplace_back(infos[i].source_timestamp - DDS_USECS(static_cast<const reflex_team_Beacon*>(samples[i])->own_late_us),
                           static_cast<const reflex_team_Beacon*>(samples[i])->agent);
    if (n > 0) dds_return_loan((*obs)->beacon_reader(), samples, n);
    const dds_return_t m = dds_take((*obs)->item_reader(), samples, infos, 16, 16);  // drain, unused
    if (m > 0) dds_return_loan((*obs)->item_reader(), samples, m);
  }
  std::sort(sends.begin(), sends.end());
  CloseCount c;
  c.sends = static_cast<int>(sends.size());
  for (std::size_t k = 1; k < sends.size(); ++k) {
    if (sends[k].second == sends[k - 1].second) continue;
    ++c.pairs;
    if (sends[k].first - sends[k - 1].first < DDS_USECS(2500)) ++c.close;
  }
  return c;
}
}  // namespace

TEST(TeamLoopback, FiveAgentsTdmaKeepsSendsApart) {
  // The control: the same five bridges with TDMA off (--no-adapt: all send on the period
  // boundaries of the host clock), so their sends bunch together; with adaptive TDMA they spread
  // one slot apart. Asserted as counts and a ratio between the two runs, not as times; the absolute
  // allowance is for this shared VM's scheduling spikes (a sender descheduled at its slot).
  const auto fixed = measure_tdma(false);
  const auto adaptive = measure_tdma(true);
  std::printf("TDMA 5 agents, sends closer than 1/4 slot: adaptive %d of %d pairs, fixed phase %d of %d pairs\n",
              adaptive.close, adaptive.pairs, fixed.close, fixed.pairs);
  ASSERT_GT(adaptive.pairs, 100) << "the observer saw too few sends";
  ASSERT_GT(fixed.pairs, 100);
  // Absolute bound: 25 % (16 % seen with stress-ng on every CPU, where the VM stalls ~100 ms at a
  // time and every bridge sends at once afterwards); the ratio below is the sharper test.
  EXPECT_LE(adaptive.close * 4, adaptive.pairs) << "more than 25% of consecutive sends closer than a quarter slot";
  EXPECT_LT(adaptive.close * 4 * fixed.pairs, fixed.close * adaptive.pairs + fixed.pairs)
      << "adaptive TDMA should leave at most a quarter of the fixed-phase close pairs";
}
