// rtdb.conf parser: a valid file with every construct, a catalogue of malformed files each with its
// precise file:line: message, the generated header and table, and the datatype registry.
#include <gtest/gtest.h>

#include <string>

#include "linux_side/rtdb/include/reflex_items.h"
#include "linux_side/rtdb/rtdb_conf.hpp"
#include "linux_side/rtdb/type_registry.hpp"

namespace rtdb = reflex::rtdb;

namespace {

constexpr const char* kValid = R"(# all sections, comments everywhere
AGENTS = BASE, r1, r2;   # three agents

ITEM BALL { datatype = ReflexBall; headerfile = reflex_items.h; period = 50; }
ITEM COUNT {
  datatype = unsigned   int;   # two words
  period = 100;
}
ITEM NOTE { datatype = char; headerfile = "my header.h"; }
ITEM HEALTH { period = 100; datatype = ReflexVisionHealth; }

SCHEMA Base { shared = COUNT; }
SCHEMA Player {
  shared = BALL, HEALTH;
  local = NOTE, COUNT;
}
SCHEMA Unused { }
ASSIGNMENT { schema = Base; agents = BASE; }
ASSIGNMENT { agents = r1, r2; schema = Player; }
)";

std::string parse_error(const std::string& text) {
  auto r = rtdb::parse_config(text, "bad.conf");
  if (r) return "(parsed)";
  EXPECT_EQ(r.error().code, reflex::Errc::parse);
  return r.error().message;
}

}  // namespace

TEST(RtdbConf, ValidFileWithAllSections) {
  auto cfg = rtdb::parse_config(kValid, "valid.conf");
  ASSERT_TRUE(cfg) << cfg.error().message;
  ASSERT_EQ(cfg->agents.size(), 3u);
  EXPECT_EQ(cfg->agents[0].name, "BASE");
  EXPECT_EQ(cfg->agents[2].name, "r2");
  ASSERT_EQ(cfg->items.size(), 4u);
  EXPECT_EQ(cfg->items[0].name, "BALL");          // ids are declaration order
  EXPECT_EQ(cfg->items[0].datatype, "ReflexBall");
  EXPECT_EQ(cfg->items[0].headerfile, "reflex_items.h");
  EXPECT_EQ(cfg->items[0].period_ms, 50);
  EXPECT_EQ(cfg->items[0].line, 4);
  EXPECT_EQ(cfg->items[1].datatype, "unsigned int");
  EXPECT_EQ(cfg->items[2].headerfile, "my header.h");
  EXPECT_EQ(cfg->items[2].period_ms, 0);          // not given
  EXPECT_EQ(cfg->items[3].period_ms, 100);        // keys in any order
  ASSERT_EQ(cfg->schemas.size(), 3u);
  EXPECT_EQ(cfg->agents[0].shared, std::vector<int>({1}));
  EXPECT_TRUE(cfg->agents[0].local.empty());
  EXPECT_EQ(cfg->agents[1].shared, std::vector<int>({0, 3}));
  EXPECT_EQ(cfg->agents[1].local, std::vector<int>({2, 1}));
  EXPECT_EQ(cfg->agents[2].schema, 1);
  EXPECT_EQ(cfg->item_index("HEALTH"), 3);
  EXPECT_EQ(cfg->agent_index("r1"), 1);
  EXPECT_EQ(cfg->agent_index("nobody"), -1);

  ASSERT_TRUE(rtdb::resolve_sizes(*cfg, rtdb::TypeRegistry::builtin()));
  EXPECT_EQ(cfg->items[0].size, sizeof(ReflexBall));
  EXPECT_EQ(cfg->items[1].size, sizeof(unsigned int));
  EXPECT_EQ(cfg->items[2].size, 1u);
  EXPECT_EQ(cfg->items[3].size, sizeof(ReflexVisionHealth));
}

TEST(RtdbConf, TheRobotsConfigIsValid) {
  auto cfg = rtdb::load_config(REFLEX_SOURCE_DIR "/config/rtdb.conf", rtdb::TypeRegistry::builtin());
  ASSERT_TRUE(cfg) << cfg.error().message;
  EXPECT_EQ(cfg->agents.size(), 6u);
  EXPECT_EQ(cfg->agent_index("BASE_STATION"), 0);
  EXPECT_EQ(cfg->agent_index("robot5"), 5);
  for (const char* it : {"BALL_FR", "BALL_OM", "OBSTACLES_FR", "OBSTACLES_OM", "VISION_HEALTH"}) {
    const int id = cfg->item_index(it);
    ASSERT_GE(id, 0) << it;
    const auto& sh = cfg->agents[1].shared;
    EXPECT_NE(std::find(sh.begin(), sh.end(), id), sh.end()) << it << " is shared by the robots";
  }
}

struct BadCase {
  const char* text;
  const char* message;
};

class RtdbConfMalformed : public ::testing::TestWithParam<BadCase> {};

TEST_P(RtdbConfMalformed, PreciseMessage) { EXPECT_EQ(parse_error(GetParam().text), GetParam().message); }

INSTANTIATE_TEST_SUITE_P(
    Catalogue, RtdbConfMalformed,
    ::testing::Values(
        BadCase{"AGENTS = a, b\n", "bad.conf:2: unexpected end of file in AGENTS (missing ';')"},
        BadCase{"AGENTS a;\n", "bad.conf:1: expected '=' after AGENTS, got 'a'"},
        BadCase{"AGENTS = a;\n\nITEMS X { datatype = int; }\n",
                "bad.conf:3: unexpected 'ITEMS' (expected AGENTS, ITEM, SCHEMA or ASSIGNMENT)"},
        BadCase{"AGENTS = a;\nITEM BALL {\n  datatype = int;\n  colour = red;\n}\n",
                "bad.conf:4: ITEM BALL: unknown key 'colour' (expected datatype, headerfile or period)"},
        BadCase{"AGENTS = a;\nITEM BALL { period = 50; }\n", "bad.conf:2: ITEM BALL: missing datatype"},
        BadCase{"AGENTS = a;\nITEM BALL { datatype = int; period = fast; }\n",
                "bad.conf:2: ITEM BALL: period = 'fast' is not a positive integer (milliseconds)"},
        BadCase{"AGENTS = a;\nITEM BALL { datatype = int; period = 0; }\n",
                "bad.conf:2: ITEM BALL: period = '0' is not a positive integer (milliseconds)"},
        BadCase{"AGENTS = a;\nITEM BALL { datatype = int; }\n# again\nITEM BALL { datatype = float; }\n",
                "bad.conf:4: duplicate ITEM BALL (first declared at line 2)"},
        BadCase{"AGENTS = a;\nITEM BALL { datatype = int; datatype = float; }\n",
                "bad.conf:2: ITEM BALL: datatype given twice"},
        BadCase{"AGENTS = a;\nITEM BALL { datatype = int;\n", "bad.conf:3: unexpected end of file in ITEM BALL (missing '}')"},
        BadCase{"AGENTS = a;\nITEM BALL { datatype = int }\n", "bad.conf:2: expected ';' in ITEM BALL, got '}'"},
        BadCase{"AGENTS = a;\nITEM 2BALL { datatype = int; }\n",
                "bad.conf:2: ITEM '2BALL' is not a C identifier (it becomes #define 2BALL)"},
        BadCase{"AGENTS = a;\nITEM BALL { datatype = int; }\nSCHEMA S { shared = BAL; }\n",
                "bad.conf:3: SCHEMA S: unknown item 'BAL'"},
        BadCase{"AGENTS = a;\nITEM BALL { datatype = int; }\nSCHEMA S {\n shared = BALL;\n local = BALL;\n}\n",
                "bad.conf:5: SCHEMA S: item BALL is both shared and local"},
        BadCase{"AGENTS = a;\nITEM BALL { datatype = int; }\nSCHEMA S { local = BALL, BALL; }\n",
                "bad.conf:3: SCHEMA S: item BALL listed twice in local"},
        BadCase{"AGENTS = a;\nSCHEMA S { owned = X; }\n", "bad.conf:2: SCHEMA S: unknown key 'owned' (expected shared or local)"},
        BadCase{"AGENTS = a;\nSCHEMA S { }\nSCHEMA S { }\n", "bad.conf:3: duplicate SCHEMA S (first declared at line 2)"},
        BadCase{"AGENTS = a;\nSCHEMA S { }\nASSIGNMENT { schema = T; agents = a; }\n",
                "bad.conf:3: ASSIGNMENT: unknown schema 'T'"},
        BadCase{"AGENTS = a;\nSCHEMA S { }\nASSIGNMENT { schema = S;\n agents = a, robot9; }\n",
                "bad.conf:4: ASSIGNMENT: unknown agent 'robot9' (not in AGENTS)"},
        BadCase{"AGENTS = a, b;\nSCHEMA S { }\nASSIGNMENT { schema = S; agents = a; }\n",
                "bad.conf:1: agent b has no ASSIGNMENT (add it to the agents of one)"},
        BadCase{"AGENTS = a;\nSCHEMA S { }\nSCHEMA T { }\nASSIGNMENT { schema = S; agents = a; }\n"
                "ASSIGNMENT { schema = T; agents = a; }\n",
                "bad.conf:5: agent a is assigned twice (schema S at line 4, then T)"},
        BadCase{"AGENTS = a;\nSCHEMA S { }\nASSIGNMENT { agents = a; }\n", "bad.conf:3: ASSIGNMENT: missing schema"},
        BadCase{"AGENTS = a;\nASSIGNMENT { schema = S; agents = a; owner = me; }\n",
                "bad.conf:2: ASSIGNMENT: unknown key 'owner' (expected schema or agents)"},
        BadCase{"AGENTS = a, a;\n", "bad.conf:1: agent 'a' listed twice in AGENTS"},
        BadCase{"AGENTS = a;\nAGENTS = b;\n", "bad.conf:2: AGENTS declared twice (first at line 1)"},
        BadCase{"# nothing but a comment\nITEM X { datatype = int; }\n",
                "bad.conf:3: no AGENTS declaration (AGENTS = A, B, ...;)"},
        BadCase{"AGENTS = a;\nITEM X { datatype = int; @ }\n", "bad.conf:2: invalid character '@'"},
        BadCase{"AGENTS = a;\nITEM X { headerfile = \"x.h; }\n", "bad.conf:2: unterminated string starting with '\"x.h; }'"},
        BadCase{"AGENTS = a;\nITEM { datatype = int; }\n", "bad.conf:2: expected an item name after ITEM, got '{'"}));

TEST(RtdbConf, UnknownDatatypeNamesLineAndType) {
  auto cfg = rtdb::parse_config(
      "AGENTS = a;\n\nITEM W { datatype = WorldState; headerfile = ws.h; }\nSCHEMA S { }\n"
      "ASSIGNMENT { schema = S; agents = a; }\n",
      "w.conf");
  ASSERT_TRUE(cfg) << cfg.error().message;
  auto r = rtdb::resolve_sizes(*cfg, rtdb::TypeRegistry::builtin());
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message.rfind("w.conf:3: ITEM W: unknown datatype 'WorldState'", 0), 0u) << r.error().message;
}

TEST(RtdbConf, AgentWithoutAssignmentIsNamedAtItsLine) {
  EXPECT_EQ(parse_error("AGENTS = a,\n  b;\nSCHEMA S { }\nASSIGNMENT { schema = S; agents = a; }\n"),
            "bad.conf:2: agent b has no ASSIGNMENT (add it to the agents of one)");
}

TEST(RtdbConf, GeneratedHeaderDefinesIdsInDeclarationOrder) {
  auto cfg = rtdb::parse_config(kValid, "valid.conf");
  ASSERT_TRUE(cfg);
  const std::string h = rtdb::generate_header(*cfg);
  EXPECT_NE(h.find("#define BALL 0\n"), std::string::npos) << h;
  EXPECT_NE(h.find("#define COUNT 1\n"), std::string::npos);
  EXPECT_NE(h.find("#define HEALTH 3\n"), std::string::npos);
  EXPECT_NE(h.find("#define N_ITEMS 4\n"), std::string::npos);
  EXPECT_NE(h.find("#define AGENT_r2 2\n"), std::string::npos);
  EXPECT_NE(h.find("#include \"reflex_items.h\"\n"), std::string::npos);
  EXPECT_NE(h.find("#include \"my header.h\"\n"), std::string::npos);
}

TEST(RtdbConf, TableRoundTrip) {
  auto cfg = rtdb::parse_config(kValid, "valid.conf");
  ASSERT_TRUE(cfg);
  ASSERT_TRUE(rtdb::resolve_sizes(*cfg, rtdb::TypeRegistry::builtin()));
  const std::string t = rtdb::generate_table(*cfg);
  EXPECT_NE(t.find("[r1]\n0 " + std::to_string(sizeof(ReflexBall)) + " 50 s  # BALL ReflexBall\n"), std::string::npos) << t;
  EXPECT_NE(t.find("2 1 0 l  # NOTE char\n"), std::string::npos) << t;
  auto back = rtdb::parse_table(t, "valid.ini");
  ASSERT_TRUE(back) << back.error().message;
  ASSERT_EQ(back->agents.size(), cfg->agents.size());
  ASSERT_EQ(back->items.size(), cfg->items.size());
  for (std::size_t i = 0; i < cfg->items.size(); ++i) {
    EXPECT_EQ(back->items[i].name, cfg->items[i].name);
    EXPECT_EQ(back->items[i].size, cfg->items[i].size);
    EXPECT_EQ(back->items[i].period_ms, cfg->items[i].period_ms);
  }
  for (std::size_t a = 0; a < cfg->agents.size(); ++a) {
    EXPECT_EQ(back->agents[a].name, cfg->agents[a].name);
    EXPECT_EQ(back->agents[a].shared, cfg->agents[a].shared);
    EXPECT_EQ(back->agents[a].local, cfg->agents[a].local);
  }
}

TEST(RtdbConf, MalformedTableLinesAreNamed) {
  auto r = rtdb::parse_table("[a]\n0 4 100 s\n1 four 100 l\n", "t.ini");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message, "t.ini:3: expected 'id size period s|l', got '1 four 100 l'");
  auto r2 = rtdb::parse_table("0 4 100 s\n", "t.ini");
  ASSERT_FALSE(r2);
  EXPECT_EQ(r2.error().message, "t.ini:1: item line before the first [agent]");
  auto r3 = rtdb::parse_table("[a]\n0 4 100 x\n", "t.ini");
  ASSERT_FALSE(r3);
  EXPECT_EQ(r3.error().message, "t.ini:2: expected 'id size period s|l', got '0 4 100 x'");
}

TEST(RtdbRegistry, ScalarsAndReflexItems) {
  const auto& reg = rtdb::TypeRegistry::builtin();
  EXPECT_EQ(reg.size_of("double"), sizeof(double));
  EXPECT_EQ(reg.size_of("unsigned  long"), sizeof(unsigned long));
  EXPECT_EQ(reg.size_of("uint16_t"), 2u);
  EXPECT_EQ(reg.size_of("ReflexObstacles"), sizeof(ReflexObstacles));
  EXPECT_EQ(reg.size_of("ReflexFieldLines"), sizeof(ReflexFieldLines));
  EXPECT_FALSE(reg.size_of("WorldState"));
  rtdb::TypeRegistry mine = reg;
  mine.add("WorldState", 320);
  EXPECT_EQ(mine.size_of("WorldState"), 320u);
}
