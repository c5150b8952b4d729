// TeamConfig: precedence (command line > environment > robot config > defaults), errors that name
// file:line: key, and the profile's ${VAR} expansion.
#include "linux_side/team/team_config.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

using namespace std::chrono_literals;
using namespace reflex::team;

namespace {
// A robot config is a whole robot config: these overlay the shipped one.
const std::string kBase = "base: " REFLEX_SOURCE_DIR "/config/robot.yaml\n";
std::string write_file(const std::string& name, const std::string& text) {
  const std::string p = testing::TempDir() + name;
  std::ofstream(p) << text;
  return p;
}
void clear_env() {
  for (const char* v : {"AGENT", "REFLEX_TEAM", "REFLEX_DDS_DOMAIN", "REFLEX_DDS_PROFILE", "REFLEX_DDS_INTERFACE",
                        "REFLEX_TEAM_PERIOD_MS", "REFLEX_TEAM_LEASE_MS", "REFLEX_ROBOT_CONFIG"})
    unsetenv(v);
}
struct CleanEnv {
  CleanEnv() { clear_env(); }
  ~CleanEnv() { clear_env(); }
};
}  // namespace

TEST(TeamConfig, RobotConfigThenEnvironmentThenCommandLine) {
  CleanEnv env;
  const auto robot = write_file("robot_team.yaml", "agent: robot3\nteam:\n  name: blue\n  domain: 7\n  interface: wlan1\n  period_ms: 50\n  lease_ms: 200\n" + kBase);
  TeamOverrides o;
  o.robot_config = robot;
  o.profile = "x.xml";
  auto c = resolve_team_config(o);
  ASSERT_TRUE(c.has_value()) << c.error().message;
  EXPECT_EQ(c->agent, "robot3");
  EXPECT_EQ(c->team, "blue");
  EXPECT_EQ(c->domain, 7);
  EXPECT_EQ(c->interface, "wlan1");
  EXPECT_EQ(c->period, 50ms);
  EXPECT_EQ(c->lease, 200ms);
  EXPECT_EQ(c->partition(), "reflex.team.blue");
  setenv("REFLEX_TEAM", "red", 1);
  setenv("REFLEX_DDS_DOMAIN", "9", 1);
  c = resolve_team_config(o);
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->team, "red");
  EXPECT_EQ(c->domain, 9);
  o.team = "green";
  o.domain = 3;
  c = resolve_team_config(o);
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->team, "green");
  EXPECT_EQ(c->domain, 3);
}

TEST(TeamConfig, ErrorsNameWhatToFix) {
  CleanEnv env;
  TeamOverrides o;
  o.profile = "x.xml";
  o.robot_config = write_file("robot_bad.yaml", "agent: robot1\nteam:\n  name: blue\n  colour: red\n" + kBase);
  auto c = resolve_team_config(o);
  ASSERT_FALSE(c.has_value());
  EXPECT_NE(c.error().message.find("robot_bad.yaml:4: team.colour: unknown key"), std::string::npos) << c.error().message;
  o.robot_config.clear();
  setenv("REFLEX_DDS_DOMAIN", "x7", 1);
  c = resolve_team_config(o);
  ASSERT_FALSE(c.has_value());
  EXPECT_NE(c.error().message.find("REFLEX_DDS_DOMAIN: 'x7' is not an integer"), std::string::npos) << c.error().message;
  unsetenv("REFLEX_DDS_DOMAIN");
  o.period_ms = 100;
  o.lease_ms = 50;
  c = resolve_team_config(o);
  ASSERT_FALSE(c.has_value());
  EXPECT_NE(c.error().message.find("lease"), std::string::npos);
}

TEST(TeamConfig, ProfileExpandsVariables) {
  CleanEnv env;
  TeamConfig c;
  c.profile = write_file("p.xml", "<a>${REFLEX_DDS_INTERFACE:-wlan0}</a><b>${REFLEX_TEST_X:-d}</b>");
  auto x = load_profile(c);
  ASSERT_TRUE(x.has_value());
  EXPECT_EQ(*x, "<a>wlan0</a><b>d</b>");
  c.interface = "eth0";
  setenv("REFLEX_TEST_X", "y", 1);
  x = load_profile(c);
  ASSERT_TRUE(x.has_value());
  EXPECT_EQ(*x, "<a>eth0</a><b>y</b>");
  c.profile = write_file("q.xml", "<a>${REFLEX_NOT_SET_ANYWHERE}</a>");
  x = load_profile(c);
  ASSERT_FALSE(x.has_value());
  EXPECT_NE(x.error().message.find("${REFLEX_NOT_SET_ANYWHERE} is not set"), std::string::npos);
  unsetenv("REFLEX_TEST_X");
}

TEST(TeamConfig, ShippedProfilesAreFound) {
  for (const char* p : {"loopback.xml", "team-wifi.xml"}) {
    auto path = default_profile_path(p);
    ASSERT_TRUE(path.has_value()) << path.error().message;
    TeamConfig c;
    c.profile = *path;
    auto x = load_profile(c);
    ASSERT_TRUE(x.has_value()) << x.error().message;
    EXPECT_EQ(x->find("${"), std::string::npos);
  }
}
