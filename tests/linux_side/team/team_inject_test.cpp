// Bad and foreign samples injected by a test publisher into a running bridge: each kind is
// refused under its own reason, counted in the bridge's status and in its beacon (what
// reflex-monitor shows), and never written into the RTDB. A second team on the same domain and
// links is invisible (partition per team).
#include <gtest/gtest.h>

#include <cstring>

#include "linux_side/rtdb/rtdb.hpp"
#include "linux_side/team/team_dds.hpp"
#include "team_harness.hpp"

using namespace std::chrono_literals;
using namespace reflex;
using namespace reflex::team::test;

namespace {
struct Rig {
  std::string team = "inj" + unique_tag();
  int domain = unique_domain(50);
  std::string conf = source_dir() + "/config/rtdb.conf";
  std::string profile = source_dir() + "/config/dds/loopback.xml";
  std::string region(const std::string& t, const std::string& agent) const { return test_region(t, agent); }
  std::unique_ptr<Child> bridge(const std::string& t, const std::string& agent) const {
    return std::make_unique<Child>(bridge_argv({t, agent, domain, profile, conf, 100, {}}), std::vector<std::string>{});
  }
  team::TeamConfig cfg(const std::string& agent) const {
    team::TeamConfig c;
    c.agent = agent;
    c.team = team;
    c.domain = domain;
    c.profile = profile;
    return c;
  }
  ~Rig() {
    for (const char* a : {"robot1", "robot2"}) {
      (void)rtdb::Rtdb::remove(region(team, a));
      (void)rtdb::Rtdb::remove(region(team + "B", a));
    }
  }
};

struct Times {
  std::uint32_t age_ms = 0;
  std::uint16_t age_us_rem = 0;
  dds_duration_t clock_offset = 0;  // added to the DDS source timestamp (dds_write_ts)
};

void write_item(dds_entity_t w, const std::string& team, int agent, int item, const std::vector<std::uint8_t>& bytes, Times t = {}) {
  reflex_team_RtdbItem s;
  std::memset(&s, 0, sizeof s);
  s.agent = static_cast<std::uint8_t>(agent);
  s.item = static_cast<std::uint16_t>(item);
  s.age_ms = t.age_ms;
  s.age_us_rem = t.age_us_rem;
  std::snprintf(s.team, sizeof s.team, "%s", team.c_str());
  s.payload._buffer = const_cast<std::uint8_t*>(bytes.data());
  s.payload._length = s.payload._maximum = static_cast<std::uint32_t>(bytes.size());
  ASSERT_EQ(dds_write_ts(w, &s, dds_time() + t.clock_offset), DDS_RETCODE_OK);
}

std::uint64_t rejected(const Child& b, const char* reason) {
  auto s = b.status();
  return s ? (*s)["rejected"][reason].get<std::uint64_t>() : 0;
}
}  // namespace

TEST(TeamInject, BadAndForeignSamplesAreRefusedCountedAndNeverWritten) {
  Rig st;
  rtdb::OpenOptions o;
  o.config_path = st.conf;
  o.agent = "robot1";
  o.region_name = st.region(st.team, "robot1");
  auto db = rtdb::Rtdb::open(o);
  ASSERT_TRUE(db.has_value()) << db.error().message;
  const int ball = db->item_id("BALL_OM"), goal = db->item_id("GOAL_BLUE");
  const std::size_t n = db->item_size(db->self(), ball);
  const std::vector<std::uint8_t> own(n, 0x11), good(n, 0x22), dup(n, 0x33), foreign(n, 0x44), small(n - 1, 0x55);
  ASSERT_TRUE(db->put_raw(ball, own.data(), n).has_value());
  auto bridge = st.bridge(st.team, "robot1");

  auto inj1 = team::TeamDds::create(st.cfg("injector1"));
  auto inj2 = team::TeamDds::create(st.cfg("injector2"));
  ASSERT_TRUE(inj1.has_value() && inj2.has_value());
  const dds_entity_t w1 = (*inj1)->item_writer(), w2 = (*inj2)->item_writer();
  ASSERT_TRUE(wait_for([&] {
    dds_publication_matched_status_t m1{}, m2{};
    dds_get_publication_matched_status(w1, &m1);
    dds_get_publication_matched_status(w2, &m2);
    return m1.current_count >= 1 && m2.current_count >= 1;
  }, 10s)) << "injectors never matched the bridge";

  // injector1 claims robot2's id first (whoever sends first owns it).
  std::vector<std::uint8_t> got(n);
  ASSERT_TRUE(wait_for([&] {
    write_item(w1, st.team, 2, ball, good);
    return db->get_raw(2, ball, got.data(), n) && got == good;
  }, 10s));
  // Best-effort, keep-last 1: repeat each kind until the bridge has counted it (with a deadline).
  const char* reasons[] = {"unknown_agent", "unknown_item", "not_shared", "wrong_size", "foreign_team", "own_agent", "duplicate_agent"};
  ASSERT_TRUE(wait_for([&] {
    write_item(w1, st.team, 2, ball, good);           // valid: injector1 now owns robot2's id
    write_item(w1, st.team, 9, ball, good);           // no agent 9 in rtdb.conf
    write_item(w1, st.team, 2, 99, good);             // no item 99
    write_item(w1, st.team, 2, goal, good);           // GOAL_BLUE is local to robots
    write_item(w1, st.team, 2, ball, small);          // one byte short
    write_item(w1, "other" + st.team, 2, ball, foreign);  // another team's data in our partition
    write_item(w1, st.team, 1, ball, foreign);        // claims to be robot1, the bridge itself
    write_item(w2, st.team, 2, ball, dup);            // a second participant claiming robot2
    for (const char* r : reasons)
      if (rejected(*bridge, r) == 0) return false;
    return true;
  }, 10s)) << (bridge->status() ? bridge->status()->dump() : "no status");

  // The last sample written was the duplicate (0x33), and every refused one differs from 0x22:
  // robot2's item in robot1's RTDB is the good one; robot1's own item is untouched.
  ASSERT_TRUE(wait_for([&] { return db->get_raw(2, ball, got.data(), n) && got == good; }, 2s));
  write_item(w2, st.team, 2, ball, dup);
  write_item(w1, "other" + st.team, 2, ball, foreign);
  ASSERT_TRUE(wait_for([&] { return rejected(*bridge, "foreign_team") >= 2; }, 5s));
  ASSERT_TRUE(db->get_raw(2, ball, got.data(), n).has_value());
  EXPECT_EQ(got, good);
  ASSERT_TRUE(db->get_raw(1, ball, got.data(), n).has_value());
  EXPECT_EQ(got, own);

  // The counts reach the team in robot1's beacon: reflex-monitor --once --json shows them.
  Child mon({bin_dir() + "/reflex-monitor", "--team", st.team, "--domain", std::to_string(st.domain), "--profile", st.profile,
             "--rtdb-conf", st.conf, "--once", "--json", "--wait-ms", "1500"},
            {});
  ASSERT_TRUE(wait_for([&] { return mon.status().has_value(); }, 10s));
  const auto snap = *mon.status();
  const auto r1 = agent_entry(snap, "robot1");
  ASSERT_TRUE(r1.is_object()) << snap.dump();
  EXPECT_TRUE(r1["alive"].get<bool>());
  for (const char* r : reasons) EXPECT_GE(r1["rejected"][r].get<std::uint64_t>(), 1u) << r;
}

TEST(TeamInject, ImplausibleTimesAreRefusedCountedAndNeverWritten) {
  Rig st;
  rtdb::OpenOptions o;
  o.config_path = st.conf;
  o.agent = "robot1";
  o.region_name = st.region(st.team, "robot1");
  auto db = rtdb::Rtdb::open(o);
  ASSERT_TRUE(db.has_value()) << db.error().message;
  const int ball = db->item_id("BALL_OM");
  const std::size_t n = db->item_size(db->self(), ball);
  const std::vector<std::uint8_t> good(n, 0x22), future(n, 0x61), ancient(n, 0x62), remainder(n, 0x63);
  auto bridge = st.bridge(st.team, "robot1");
  auto inj = team::TeamDds::create(st.cfg("injector"));
  ASSERT_TRUE(inj.has_value());
  const dds_entity_t w = (*inj)->item_writer();
  std::vector<std::uint8_t> got(n);
  ASSERT_TRUE(wait_for([&] {
    write_item(w, st.team, 2, ball, good, {5, 0, 0});
    return db->get_raw(2, ball, got.data(), n) && got == good;
  }, 10s)) << "the valid sample never arrived";
  // Each implausible kind, repeated (best effort) until the bridge names it as the last refusal.
  struct Case {
    const std::vector<std::uint8_t>* bytes;
    Times t;
    const char* says;
  };
  const Case cases[] = {{&future, {5, 0, DDS_SECS(3600)}, "source timestamp"},   // an hour ahead of our clock
                        {&ancient, {0xFFFFFFFFu, 0, 0}, "age 4294967295 ms"},    // DB_get would say 2147483647
                        {&remainder, {5, 1500, 0}, "remainder 1500"}};          // was clamped to 999
  std::uint64_t malformed = 0;
  for (const auto& k : cases) {
    ASSERT_TRUE(wait_for([&] {
      write_item(w, st.team, 2, ball, *k.bytes, k.t);
      auto s = bridge->status();
      return s && (*s)["rejected"]["malformed"].get<std::uint64_t>() > malformed &&
             (*s)["last_reject"].get<std::string>().find(k.says) != std::string::npos;
    }, 10s)) << k.says << ": " << (bridge->status() ? bridge->status()->dump() : "no status");
    malformed = (*bridge->status())["rejected"]["malformed"];
  }
  EXPECT_GE(malformed, 3u);
  // Nothing implausible reached the RTDB: the value is the good one, with a sane age.
  auto r = db->get_raw(2, ball, got.data(), n);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(got, good);
  EXPECT_LT(r->age, 60s);
}

TEST(TeamInject, ASecondTeamOnTheSameDomainIsInvisible) {
  Rig st;
  const std::string other = st.team + "B";
  auto a1 = st.bridge(st.team, "robot1");
  auto b2 = st.bridge(other, "robot2");
  auto b1 = st.bridge(other, "robot1");  // the other team has a robot1 too
  // Team B finds its own two members...
  ASSERT_TRUE(wait_for([&] {
    auto s = b2->status();
    return s && (*s)["alive_count"] == 2;
  }, 10s));
  // ... while team A's robot1, on the same domain and loopback, stays alone for several leases.
  const auto until = std::chrono::steady_clock::now() + 1s;
  while (std::chrono::steady_clock::now() < until) {
    auto s = a1->status();
    if (s) {
      ASSERT_EQ((*s)["alive_count"], 1) << s->dump();
      ASSERT_EQ((*s)["rejected_total"], 0) << "team B's data must not even arrive";
    }
    std::this_thread::sleep_for(50ms);  // sampling the status, not synchronising
  }
  auto s = a1->status();
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(agent_entry(*s, "robot2")["alive"], false);
}
