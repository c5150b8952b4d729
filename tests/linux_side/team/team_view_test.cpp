// TeamView fed offline (as a replay feeds it): UPDATES and RATE count new values, not re-sends; a
// lost agent holds no slot; the lateness shown is the mean of what the agent reported; the
// terminal table fits 80 columns (wider with --wide); items decode into the world state.
#include "linux_side/team/team_view.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <sstream>

#include "linux_side/rtdb/rtdb_conf.hpp"
#include "linux_side/team/rtdb_store.hpp"

using namespace std::chrono_literals;
using namespace reflex;
using namespace reflex::team;

namespace {

// Characters a terminal shows: ANSI colour sequences (ESC [ digits ; ... m) take no column.
std::size_t visible_width(const std::string& l) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < l.size(); ++i) {
    if (l[i] == '\x1b' && i + 1 < l.size() && l[i + 1] == '[') {
      i += 2;
      while (i < l.size() && l[i] != 'm') ++i;
      continue;
    }
    ++n;
  }
  return n;
}
TimePoint at(Duration d) { return TimePoint(d); }

struct Feed {
  std::unique_ptr<TeamView> view;
  TeamSchema schema;
  int ball = -1;
  explicit Feed(const rtdb::Config& rc) {
    TeamConfig cfg;
    cfg.team = "blue";
    schema = schema_from_config(rc, "blue");
    view = TeamView::create_offline(cfg, schema);
    ball = rc.item_index("BALL_OM");
  }
  void beacon(int agent, std::uint32_t burst, TimePoint rx, std::int32_t late_us, int rank, int n) {
    reflex_team_Beacon b;
    std::memset(&b, 0, sizeof b);
    b.agent = static_cast<std::uint8_t>(agent);
    std::snprintf(b.team, sizeof b.team, "blue");
    std::snprintf(b.agent_name, sizeof b.agent_name, "%s", schema.agents[static_cast<std::size_t>(agent)].name.c_str());
    b.burst = burst;
    b.rank = static_cast<std::uint16_t>(rank);
    b.alive_count = static_cast<std::uint16_t>(n);
    b.cycle_us = 50000;
    b.lease_us = 300000;
    b.own_late_us = late_us;
    view->set_now(rx);
    view->ingest_beacon(b, rx, 0ms);
  }
  void item(int agent, std::uint64_t version, std::uint32_t age_ms, TimePoint rx) {
    std::vector<std::uint8_t> payload(sizeof(ReflexBall), 0);
    reflex_team_RtdbItem s;
    std::memset(&s, 0, sizeof s);
    s.agent = static_cast<std::uint8_t>(agent);
    s.item = static_cast<std::uint16_t>(ball);
    std::snprintf(s.team, sizeof s.team, "blue");
    s.age_ms = age_ms;
    s.version = version;
    s.payload._buffer = payload.data();
    s.payload._length = s.payload._maximum = static_cast<std::uint32_t>(payload.size());
    view->set_now(rx);
    view->ingest_item(s, rx, 0ms);
  }
};

nlohmann::json item_json(const nlohmann::json& snap, const char* agent, const char* item) {
  for (const auto& a : snap["agents"])
    if (a["name"] == agent)
      for (const auto& i : a["items"])
        if (i["name"] == item) return i;
  return nullptr;
}
nlohmann::json agent_json(const nlohmann::json& snap, const char* agent) {
  for (const auto& a : snap["agents"])
    if (a["name"] == agent) return a;
  return nullptr;
}
}  // namespace

TEST(TeamView, NewValuesNotResendsLostHoldsNoSlotLatenessIsTheMeanAndItFits80Columns) {
  auto rc = rtdb::load_config(REFLEX_SOURCE_DIR "/config/rtdb.conf", rtdb::TypeRegistry::builtin());
  ASSERT_TRUE(rc) << rc.error().message;
  Feed f(*rc);
  // robot1 and robot2 send every 50 ms; robot1's BALL_OM gets a new value every 100 ms (every
  // other burst re-sends the same version, 50 ms older).
  for (int k = 0; k < 40; ++k) {
    const TimePoint t = at(1s + 50ms * k);
    f.item(1, 1 + k / 2, (k % 2) * 50 + 2, t);
    f.beacon(1, static_cast<std::uint32_t>(k), t + 100us, k % 2 ? 1000 : 3000, 0, 2);
    f.beacon(2, static_cast<std::uint32_t>(k), t + 25ms, 500, 1, 2);
  }
  auto snap = f.view->snapshot();
  const auto ball = item_json(snap, "robot1", "BALL_OM");
  EXPECT_EQ(ball["updates"], 20);
  EXPECT_EQ(ball["resends"], 20);
  EXPECT_EQ(ball["receptions"], 40);
  EXPECT_NEAR(ball["rate_hz"].get<double>(), 10.0, 0.5) << "a new value every 100 ms";
  const auto r1 = agent_json(snap, "robot1");
  EXPECT_NEAR(r1["own_late_ms"]["mean"].get<double>(), 2.0, 0.01) << "the mean of 1 and 3 ms, not the last";
  EXPECT_EQ(r1["rank"], 0);
  // The table fits 80 columns, colours or not; --wide may use more.
  for (bool color : {false, true}) {
    std::istringstream lines(f.view->render({color, false}));
    for (std::string l; std::getline(lines, l);) EXPECT_LE(visible_width(l), 80u) << l;
  }
  std::istringstream wide(f.view->render({false, true}));
  std::size_t longest = 0;
  for (std::string l; std::getline(wide, l);) longest = std::max(longest, l.size());
  EXPECT_GT(longest, 80u);
  // robot2 falls silent: after its lease it is lost and holds no slot any more.
  f.view->set_now(at(1s + 50ms * 40 + 400ms));
  f.view->tick();
  snap = f.view->snapshot();
  const auto r2 = agent_json(snap, "robot2");
  EXPECT_FALSE(r2["alive"].get<bool>());
  EXPECT_EQ(r2["rank"], -1);
  EXPECT_TRUE(r2["slot_ms"].is_null());
  EXPECT_FALSE(r2.contains("phase_ms"));
  std::istringstream lines(f.view->render({false, false}));
  bool found = false;
  for (std::string l; std::getline(lines, l);)
    if (l.rfind("robot2       LOST   -", 0) == 0) found = true;
  EXPECT_TRUE(found) << f.view->render({false, false});
}
