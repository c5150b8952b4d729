// Rtdb C++ API: round trips, error cases, areas per agent, enumeration, write_remote / put_in age
// arithmetic on an injected clock, Whoami rules, refusal of regions of another layout version or
// config, a crashed run's region replaced by a clean one (one still in use kept, true ages), a
// damaged slot table refused, the config search order, and that put/get do not allocate.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "linux_side/rtdb/include/reflex_items.h"
#include "linux_side/rtdb/rtdb.hpp"
#include "shared/rtdb_layout.hpp"
#include "shared/shm_region.hpp"
#include "tests/support/alloc_counter.hpp"

namespace rtdb = reflex::rtdb;
using namespace std::chrono_literals;

REFLEX_TEST_COUNT_ALLOCATIONS();

namespace {

constexpr const char* kConf = R"(
AGENTS = BASE, r1, r2;
ITEM STATE { datatype = int32_t; period = 100; }
ITEM BALL { datatype = ReflexBall; headerfile = reflex_items.h; period = 50; }
ITEM LINES { datatype = ReflexFieldLines; period = 400; }
SCHEMA Base { shared = STATE; }
SCHEMA Player { shared = BALL; local = LINES; }
ASSIGNMENT { schema = Base; agents = BASE; }
ASSIGNMENT { schema = Player; agents = r1, r2; }
)";
constexpr int STATE = 0, BALL = 1, LINES = 2;
constexpr int BASE = 0, R1 = 1, R2 = 2;

std::atomic<std::int64_t> g_fake_ns{1'000'000'000};
reflex::TimePoint fake_now() noexcept { return reflex::TimePoint(reflex::Duration(g_fake_ns.load())); }

rtdb::Config config() {
  auto c = rtdb::parse_config(kConf, "test.conf");
  EXPECT_TRUE(c) << c.error().message;
  return std::move(*c);
}

class RtdbApi : public ::testing::Test {
 protected:
  void SetUp() override {
    name_ = "reflex.rtdb.test." + std::to_string(::getpid()) + "." +
            ::testing::UnitTest::GetInstance()->current_test_info()->name();
    (void)rtdb::Rtdb::remove(name_);
  }
  void TearDown() override { (void)rtdb::Rtdb::remove(name_); }
  rtdb::Rtdb open(const std::string& agent, rtdb::NowFn now = nullptr) {
    rtdb::OpenOptions o;
    o.agent = agent;
    o.region_name = name_;
    o.now = now;
    auto db = rtdb::Rtdb::open(config(), o);
    EXPECT_TRUE(db) << db.error().message;
    return std::move(*db);
  }
  std::string name_;
};

ReflexBall ball(std::uint64_t seq) {
  ReflexBall b{};
  b.frame_seq = seq;
  b.found = 1;
  b.camera = REFLEX_CAMERA_FRONT;
  b.image_x = 160.5f;
  b.distance_m = static_cast<float>(seq) * 0.5f;
  return b;
}

}  // namespace

TEST_F(RtdbApi, PutThenGetReturnsValueAgeAndVersion) {
  auto db = open("r1", &fake_now);
  EXPECT_TRUE(db.created());
  EXPECT_EQ(db.self(), R1);
  ASSERT_TRUE(db.put(BALL, ball(7)));
  g_fake_ns += 30'000'000;  // 30 ms later
  auto s = db.get<ReflexBall>(R1, BALL);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->value.frame_seq, 7u);
  EXPECT_EQ(s->value.distance_m, 3.5f);
  EXPECT_EQ(s->age, 30ms);
  EXPECT_EQ(s->version, 1u);
  ASSERT_TRUE(db.put(BALL, ball(8)));
  auto s2 = db.get<ReflexBall>(R1, BALL);
  ASSERT_TRUE(s2);
  EXPECT_EQ(s2->value.frame_seq, 8u);
  EXPECT_EQ(s2->age, 0ms);
  EXPECT_EQ(s2->version, 2u);
}

TEST_F(RtdbApi, ErrorsAreSmallEnums) {
  auto db = open("r1");
  auto none = db.get<ReflexBall>(R1, BALL);
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error(), rtdb::DbError::no_data);
  EXPECT_EQ(db.get<ReflexBall>(7, BALL).error(), rtdb::DbError::unknown_agent);
  EXPECT_EQ(db.get<ReflexBall>(-1, BALL).error(), rtdb::DbError::unknown_agent);
  EXPECT_EQ(db.get<ReflexBall>(R1, 99).error(), rtdb::DbError::unknown_item);
  EXPECT_EQ(db.get<std::int32_t>(R1, BALL).error(), rtdb::DbError::size_mismatch);
  EXPECT_EQ(db.put(BALL, std::int32_t{1}).error(), rtdb::DbError::size_mismatch);
  // Items that are not ours: the base station's STATE is not in r1's own area.
  EXPECT_EQ(db.put(STATE, std::int32_t{1}).error(), rtdb::DbError::unknown_item);
  // A team-mate's local items are not stored here at all.
  EXPECT_EQ(db.get<ReflexFieldLines>(R2, LINES).error(), rtdb::DbError::unknown_item);
  EXPECT_EQ(db.item_size(R2, LINES), 0u);
  EXPECT_EQ(db.item_size(R1, LINES), sizeof(ReflexFieldLines));
  EXPECT_STREQ(rtdb::to_string(rtdb::DbError::no_data), "no data yet");
}

TEST_F(RtdbApi, EnumerationListsAreasWithSharedAndLocalFlags) {
  auto db = open("r2");
  auto agents = db.agents();
  ASSERT_EQ(agents.size(), 3u);
  EXPECT_EQ(agents[2].name, "r2");
  EXPECT_TRUE(agents[2].self);
  EXPECT_FALSE(agents[1].self);
  auto own = db.items(R2);
  ASSERT_EQ(own.size(), 2u);
  EXPECT_EQ(own[0].name, "BALL");
  EXPECT_TRUE(own[0].shared);
  EXPECT_EQ(own[0].period_ms, 50);
  EXPECT_EQ(own[0].size, sizeof(ReflexBall));
  EXPECT_EQ(own[1].name, "LINES");
  EXPECT_FALSE(own[1].shared);
  auto mate = db.items(R1);
  ASSERT_EQ(mate.size(), 1u);  // only shared items of team-mates
  EXPECT_EQ(mate[0].id, BALL);
  auto base = db.items(BASE);
  ASSERT_EQ(base.size(), 1u);
  EXPECT_EQ(base[0].name, "STATE");
  EXPECT_EQ(db.item_id("LINES"), LINES);
  EXPECT_EQ(db.item_id("NOPE"), -1);
  EXPECT_EQ(db.agent_id("BASE"), BASE);
}

TEST_F(RtdbApi, WriteRemoteAgeIsAgeAtSenderPlusTimeSinceReception) {
  auto db = open("r1", &fake_now);
  const auto mate = ball(42);
  ASSERT_TRUE(db.write_remote(R2, BALL, &mate, sizeof mate, 12ms));
  auto a0 = db.get<ReflexBall>(R2, BALL);
  ASSERT_TRUE(a0);
  EXPECT_EQ(a0->value.frame_seq, 42u);
  EXPECT_EQ(a0->age, 12ms);  // at reception
  g_fake_ns += 25'000'000;
  auto a1 = db.get<ReflexBall>(R2, BALL);
  ASSERT_TRUE(a1);
  EXPECT_EQ(a1->age, 12ms + 25ms);  // sum, no clock sync needed
  // A fresher sample with a larger sender age replaces it; ages order by true sample time.
  ASSERT_TRUE(db.write_remote(R2, BALL, &mate, sizeof mate, 5ms));
  auto a2 = db.get<ReflexBall>(R2, BALL);
  ASSERT_TRUE(a2);
  EXPECT_EQ(a2->age, 5ms);
  EXPECT_LT(a2->age, a1->age);
  EXPECT_EQ(a2->version, 2u);
  const std::int32_t st = 3;
  ASSERT_TRUE(db.write_remote(BASE, STATE, &st, sizeof st, 0ms));
  EXPECT_EQ(db.get<std::int32_t>(BASE, STATE)->value, 3);
  // Refusals: own area, local items of team-mates, bad sizes, unknown agents.
  EXPECT_EQ(db.write_remote(R1, BALL, &mate, sizeof mate, 0ms).error(), rtdb::DbError::own_agent);
  ReflexFieldLines fl{};
  EXPECT_EQ(db.write_remote(R2, LINES, &fl, sizeof fl, 0ms).error(), rtdb::DbError::unknown_item);
  EXPECT_EQ(db.write_remote(R2, BALL, &st, sizeof st, 0ms).error(), rtdb::DbError::size_mismatch);
  EXPECT_EQ(db.write_remote(9, BALL, &mate, sizeof mate, 0ms).error(), rtdb::DbError::unknown_agent);
}

TEST_F(RtdbApi, SecondOpenSharesTheRegion) {
  auto a = open("r1", &fake_now);
  auto b = open("r1", &fake_now);
  EXPECT_TRUE(a.created());
  EXPECT_FALSE(b.created());
  ASSERT_TRUE(a.put(BALL, ball(5)));
  auto s = b.get<ReflexBall>(R1, BALL);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->value.frame_seq, 5u);
}

TEST_F(RtdbApi, RefusesRegionOfAnotherLayoutVersion) {
  namespace L = reflex::rtdb_layout;
  auto other = reflex::shm::Region::create(name_, L::kKind, L::kLayoutVersion + 7, 4096);
  ASSERT_TRUE(other) << other.error().message;
  rtdb::OpenOptions o;
  o.agent = "r1";
  o.region_name = name_;
  auto db = rtdb::Rtdb::open(config(), o);
  ASSERT_FALSE(db);
  EXPECT_EQ(db.error().code, reflex::Errc::version_mismatch);
  const std::string& m = db.error().message;
  EXPECT_NE(m.find("layout version " + std::to_string(L::kLayoutVersion + 7)), std::string::npos) << m;
  EXPECT_NE(m.find("expects version " + std::to_string(L::kLayoutVersion)), std::string::npos) << m;
}

TEST_F(RtdbApi, RefusesRegionBuiltFromAnotherConfig) {
  auto a = open("r1");
  // Same sizes, different period: same byte count, different item table.
  std::string other = kConf;
  other.replace(other.find("period = 50"), 11, "period = 60");
  auto cfg = rtdb::parse_config(other, "other.conf");
  ASSERT_TRUE(cfg);
  rtdb::OpenOptions o;
  o.agent = "r1";
  o.region_name = name_;
  auto db = rtdb::Rtdb::open(std::move(*cfg), o);
  ASSERT_FALSE(db);
  EXPECT_EQ(db.error().code, reflex::Errc::version_mismatch);
  EXPECT_NE(db.error().message.find("different item table than other.conf"), std::string::npos) << db.error().message;
  // And a different agent may not open r1's region.
  o.agent = "r2";
  auto wrong = rtdb::Rtdb::open(config(), o);
  ASSERT_FALSE(wrong);
  EXPECT_NE(wrong.error().message.find("belongs to agent 1, this process is agent 2"), std::string::npos)
      << wrong.error().message;
}

TEST_F(RtdbApi, RegionWhoseCreatorDiedBeforeInitialisingIsReclaimed) {
  namespace L = reflex::rtdb_layout;
  std::uint64_t payload = 0;
  {
    auto probe = open("r1");  // learn the payload size of this config
    payload = reflex::shm::Region::inspect(name_).payload_size;
  }
  ASSERT_TRUE(rtdb::Rtdb::remove(name_));
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {  // creates the region, then dies before the RTDB tables are written
    auto r = reflex::shm::Region::create(name_, L::kKind, L::kLayoutVersion, static_cast<std::size_t>(payload));
    ::_exit(r ? 0 : 1);
  }
  int st = 0;
  ASSERT_EQ(::waitpid(child, &st, 0), child);
  ASSERT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0);
  ASSERT_TRUE(reflex::shm::Region::inspect(name_).stale);
  auto db = open("r1");
  EXPECT_TRUE(db.created());
  ASSERT_TRUE(db.put(BALL, ball(3)));
  EXPECT_EQ(db.get<ReflexBall>(R1, BALL)->value.frame_seq, 3u);
}

TEST_F(RtdbApi, OpenWithoutCreateFailsWhenMissing) {
  rtdb::OpenOptions o;
  o.agent = "r1";
  o.region_name = name_;
  o.create = false;
  auto db = rtdb::Rtdb::open(config(), o);
  ASSERT_FALSE(db);
  EXPECT_EQ(db.error().code, reflex::Errc::not_found);
}

TEST(RtdbWhoami, FromEnvironmentByNameOrNumber) {
  const auto cfg = config();
  ::setenv("AGENT", "r2", 1);
  EXPECT_EQ(*rtdb::Rtdb::resolve_agent(cfg), 2);
  ::setenv("AGENT", "1", 1);
  EXPECT_EQ(*rtdb::Rtdb::resolve_agent(cfg), 1);
  ::setenv("AGENT", "robot9", 1);
  auto bad = rtdb::Rtdb::resolve_agent(cfg);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().message, "AGENT=robot9 is not an agent of test.conf (agents: 0=BASE, 1=r1, 2=r2)");
  ::setenv("AGENT", "3", 1);
  EXPECT_FALSE(rtdb::Rtdb::resolve_agent(cfg));
  // An explicit agent wins over the environment.
  EXPECT_EQ(*rtdb::Rtdb::resolve_agent(cfg, "BASE"), 0);
  ::unsetenv("AGENT");
  auto none = rtdb::Rtdb::resolve_agent(cfg);  // this host is not called BASE, r1 or r2
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("set AGENT=<name or number>"), std::string::npos);
  auto one = rtdb::parse_config("AGENTS = solo;\nSCHEMA S { }\nASSIGNMENT { schema = S; agents = solo; }\n", "one.conf");
  ASSERT_TRUE(one);
  EXPECT_EQ(*rtdb::Rtdb::resolve_agent(*one), 0);  // the only agent
}

TEST_F(RtdbApi, PutAndGetDoNotAllocate) {
  auto db = open("r1");
  ReflexFieldLines lines{};
  lines.count = 3;
  const auto mate = ball(1);
  ASSERT_TRUE(db.put(LINES, lines));  // warm up
  const auto before = reflex::test::allocations();
  for (int i = 0; i < 1000; ++i) {
    lines.frame_seq = static_cast<std::uint64_t>(i);
    auto p = db.put(LINES, lines);
    auto g = db.get<ReflexFieldLines>(R1, LINES);
    auto r = db.write_remote(R2, BALL, &mate, sizeof mate, 1ms);
    auto m = db.get<ReflexBall>(R2, BALL);
    auto e = db.get<ReflexBall>(R1, 99);  // the error path too
    ASSERT_TRUE(p && g && r && m && !e);
    ASSERT_EQ(g->value.frame_seq, static_cast<std::uint64_t>(i));
  }
  EXPECT_EQ(reflex::test::allocations(), before);
}

namespace {

// Runs `body` in a child process that then dies without closing anything (as a crash does).
template <class F>
pid_t crash_after(F body) {
  const pid_t child = ::fork();
  if (child == 0) {
    body();
    ::_exit(0);
  }
  int st = 0;
  ::waitpid(child, &st, 0);
  return child;
}

}  // namespace

TEST_F(RtdbApi, ARegionLeftByACrashedRunIsReplacedByACleanOne) {
  const pid_t crashed = crash_after([&] {
    rtdb::OpenOptions o;
    o.agent = "r1";
    o.region_name = name_;
    auto db = rtdb::Rtdb::open(config(), o);
    if (db) (void)db->put(BALL, ball(11));
  });
  auto u = rtdb::Rtdb::usage(name_);
  ASSERT_TRUE(u.exists);
  EXPECT_TRUE(u.stale()) << "creator gone, nobody holds it";
  auto db = open("r1");
  EXPECT_TRUE(db.created());
  EXPECT_TRUE(db.reclaimed_stale());
  EXPECT_EQ(db.reclaimed_from_pid(), crashed);
  EXPECT_EQ(db.get<ReflexBall>(R1, BALL).error(), rtdb::DbError::no_data) << "an old value read as current";
}

TEST_F(RtdbApi, ARegionStillInUseKeepsItsValuesWithTheirTrueAges) {
  int ready[2], go[2];
  ASSERT_EQ(::pipe(ready), 0);
  ASSERT_EQ(::pipe(go), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {  // the creator: writes, then dies while the parent still holds the region
    rtdb::OpenOptions o;
    o.agent = "r1";
    o.region_name = name_;
    auto db = rtdb::Rtdb::open(config(), o);
    char c = db && db->put(BALL, ball(12)) ? 'y' : 'n';
    (void)!::write(ready[1], &c, 1);
    (void)!::read(go[0], &c, 1);
    ::_exit(0);
  }
  char c = 0;
  ASSERT_EQ(::read(ready[0], &c, 1), 1);
  ASSERT_EQ(c, 'y');
  auto holder = open("r1");  // attached while the creator lives
  EXPECT_FALSE(holder.created());
  (void)!::write(go[1], &c, 1);
  int st = 0;
  ASSERT_EQ(::waitpid(child, &st, 0), child);
  std::this_thread::sleep_for(20ms);
  EXPECT_FALSE(rtdb::Rtdb::usage(name_).creator_alive);
  EXPECT_TRUE(rtdb::Rtdb::usage(name_).in_use);
  auto again = open("r1");  // creator gone, but in use: not a crashed run's leftover
  EXPECT_FALSE(again.created());
  EXPECT_FALSE(again.reclaimed_stale());
  auto s = again.get<ReflexBall>(R1, BALL);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->value.frame_seq, 12u);
  EXPECT_GE(s->age, 20ms);  // its true age, not "just written"
  for (int fd : {ready[0], ready[1], go[0], go[1]}) ::close(fd);
}

TEST_F(RtdbApi, ADamagedSlotTableIsRefusedNotUsed) {
  namespace L = reflex::rtdb_layout;
  auto a = open("r1");
  {  // scribble over the region's slot table as a stray write would
    auto raw = reflex::shm::Region::open(name_, L::kKind, L::kLayoutVersion, reflex::shm::Region::inspect(name_).payload_size);
    ASSERT_TRUE(raw) << raw.error().message;
    auto* h = static_cast<L::DbHeader*>(raw->payload());
    auto* slots = reinterpret_cast<L::SlotRecord*>(static_cast<std::byte*>(raw->payload()) + h->slots_offset);
    slots[1].agent = 123456;
    slots[1].cell_offset = ~0ull;
    for (auto& row : h->index)
      for (auto& v : row) v = 0x7fffffff;  // never read at all
  }
  rtdb::OpenOptions o;
  o.agent = "r1";
  o.region_name = name_;
  auto b = rtdb::Rtdb::open(config(), o);
  ASSERT_FALSE(b);
  EXPECT_EQ(b.error().code, reflex::Errc::stale);
  EXPECT_NE(b.error().message.find("is damaged: slot 1 says agent 123456"), std::string::npos) << b.error().message;
  EXPECT_NE(b.error().message.find("reflex-rtdb clean"), std::string::npos) << b.error().message;
}

TEST_F(RtdbApi, PutInWritesAnyStoredItemWithAnAge) {
  auto db = open("r1", &fake_now);
  const auto b = ball(21);
  ASSERT_TRUE(db.put_in(R1, BALL, &b, sizeof b, 30ms));  // own, aged
  EXPECT_EQ(db.get<ReflexBall>(R1, BALL)->age, 30ms);
  ReflexFieldLines fl{};
  ASSERT_TRUE(db.put_in(R1, LINES, &fl, sizeof fl, 0ms));  // own local
  ASSERT_TRUE(db.put_in(R2, BALL, &b, sizeof b, 5ms));     // a team-mate's shared
  EXPECT_EQ(db.put_in(R2, LINES, &fl, sizeof fl, 0ms).error(), rtdb::DbError::unknown_item);
  EXPECT_EQ(db.put_in(7, BALL, &b, sizeof b, 0ms).error(), rtdb::DbError::unknown_agent);
}

TEST(RtdbConfigSearch, NamedFilesThenCambadasLayoutThenTheInstalledOne) {
  namespace fs = std::filesystem;
  const auto dir = fs::temp_directory_path() / ("reflex-rtdb-search-" + std::to_string(::getpid()));
  fs::create_directories(dir / "bin");
  fs::create_directories(dir / "config");
  const auto cwd = fs::current_path();
  ::unsetenv("REFLEX_RTDB_CONF");
  fs::current_path(dir / "bin");
  auto none = rtdb::default_config_path();
  // Not found here (unless this build's sysconfdir has one): the error names what was tried.
  if (!none) {
    EXPECT_NE(none.error().message.find("../config/rtdb.ini"), std::string::npos) << none.error().message;
    EXPECT_EQ(none.error().message.find(REFLEX_SOURCE_DIR "/config"), std::string::npos) << "never the source tree";
  }
  std::ofstream(dir / "config/rtdb.ini") << "# 0 solo\n0 4 1 s\n";
  auto cambada = rtdb::default_config_path();  // CAMBADA's CONFIG_FILE, from the working directory
  ASSERT_TRUE(cambada) << cambada.error().message;
  EXPECT_EQ(*cambada, "../config/rtdb.ini");
  ::setenv("REFLEX_RTDB_CONF", (dir / "config/other.conf").c_str(), 1);
  auto env = rtdb::default_config_path();  // named but missing: an error, not a fallback
  ASSERT_FALSE(env);
  EXPECT_NE(env.error().message.find("other.conf: no such file"), std::string::npos) << env.error().message;
  auto expl = rtdb::default_config_path((dir / "config/rtdb.ini").string());  // the call wins over the environment
  ASSERT_TRUE(expl) << expl.error().message;
  ::unsetenv("REFLEX_RTDB_CONF");
  fs::current_path(cwd);
  fs::remove_all(dir);
}
