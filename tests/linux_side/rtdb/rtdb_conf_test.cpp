// rtdb.conf parser: a valid file with every construct, a catalogue of malformed files each with its
// precise file:line: message (names that cannot be macros, bytes that are not UTF-8), the generated
// rtdb_user.h and rtdb.ini in CAMBADA's formats, CAMBADA's own rtdb.ini read back, a catalogue of
// malformed tables (sizes out of range among them), and the datatype registry.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>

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
  EXPECT_EQ(cfg->items[2].period_ms, 1);          // not given: CAMBADA's default 1
  EXPECT_EQ(cfg->items[3].headerfile, "");         // not given: CAMBADA's default <datatype>.h
  EXPECT_EQ(cfg->items[3].effective_headerfile(), "ReflexVisionHealth.h");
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
        BadCase{"AGENTS = a b;\n", "bad.conf:1: expected ',' or ';' in AGENTS, got 'b'"},
        BadCase{"AGENTS = a,\n", "bad.conf:2: unexpected end of file in AGENTS (expected a name)"},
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
        BadCase{"AGENTS = a;\nITEM BALL { datatype = int = }\n", "bad.conf:2: expected ';' in ITEM BALL, got '='"},
        BadCase{"AGENTS = a;\nITEM 2BALL { datatype = int; }\n",
                "bad.conf:2: ITEM '2BALL' is not a C identifier (it becomes #define 2BALL in rtdb_user.h)"},
        BadCase{"AGENTS = a;\nITEM int { datatype = int; }\n",
                "bad.conf:2: ITEM 'int' is a C/C++ keyword or a name the RTDB headers define (it becomes #define int in "
                "rtdb_user.h)"},
        BadCase{"AGENTS = a;\nITEM N_AGENTS { datatype = int; }\n",
                "bad.conf:2: ITEM 'N_AGENTS' is a C/C++ keyword or a name the RTDB headers define (it becomes #define "
                "N_AGENTS in rtdb_user.h)"},
        BadCase{"AGENTS = BASE, robot-1;\n",
                "bad.conf:1: agent 'robot-1' is not a C identifier (it becomes #define robot-1 in rtdb_user.h)"},
        BadCase{"AGENTS = \"my robot\";\n",
                "bad.conf:1: agent 'my robot' is not a C identifier (it becomes #define my robot in rtdb_user.h)"},
        BadCase{"AGENTS = SELF;\n",
                "bad.conf:1: agent 'SELF' is a C/C++ keyword or a name the RTDB headers define (it becomes #define SELF "
                "in rtdb_user.h)"},
        BadCase{"AGENTS = a;\n# caf\xc3\xa9 is fine in a comment\nITEM \"B\xffLL\" { datatype = int; }\n",
                "bad.conf:3: not UTF-8 text (byte \\xff)"},
        BadCase{"AGENTS = a, BALL;\nITEM BALL { datatype = int; }\n",
                "bad.conf:2: ITEM BALL has the name of agent BALL (line 1): both become #define BALL"},
        BadCase{"AGENTS = a;\nITEM X { datatype = int; \x01 }\n", "bad.conf:2: invalid character '\\x01'"},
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

TEST(RtdbConf, HeaderfileDatatypesStayUnsizedUntilAProbeOrATable) {
  auto cfg = rtdb::parse_config(
      "AGENTS = a;\n\nITEM W { datatype = WorldState; headerfile = ws.h; }\nITEM U { datatype = Unused; }\n"
      "SCHEMA S { shared = W; }\nASSIGNMENT { schema = S; agents = a; }\n",
      "w.conf");
  ASSERT_TRUE(cfg) << cfg.error().message;
  EXPECT_TRUE(cfg->assigned(0));
  EXPECT_FALSE(cfg->assigned(1));
  EXPECT_EQ(cfg->items[0].size_from, rtdb::SizeFrom::none);
  auto r = rtdb::resolve_sizes(*cfg, rtdb::TypeRegistry::builtin());
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message.rfind("w.conf:3: ITEM W: the size of datatype 'WorldState' comes from its headerfile ws.h at "
                                    "build time; size it with `reflex-rtdb generate --probe",
                                    0),
            0u)
      << r.error().message;
  // An item nobody stores needs no size.
  rtdb::TypeRegistry reg = rtdb::TypeRegistry::builtin();
  reg.add("WorldState", 40);
  ASSERT_TRUE(rtdb::resolve_sizes(*cfg, reg));
  EXPECT_EQ(cfg->items[0].size, 40u);
  EXPECT_EQ(cfg->items[1].size_from, rtdb::SizeFrom::none);
}

TEST(RtdbConf, AgentWithoutAssignmentIsNamedAtItsLine) {
  EXPECT_EQ(parse_error("AGENTS = a,\n  b;\nSCHEMA S { }\nASSIGNMENT { schema = S; agents = a; }\n"),
            "bad.conf:2: agent b has no ASSIGNMENT (add it to the agents of one)");
}

TEST(RtdbConf, CambadaGrammarOptionalSemicolons) {
  // AGENTS = «id» [, «id» , ...] [;]   — and the last value of a block may end at '}'.
  auto cfg = rtdb::parse_config("AGENTS = BASE_STATION, CAMBADA_1\nITEM X { datatype = int }\n;\n"
                                "SCHEMA S { shared = X; }\nASSIGNMENT { schema = S; agents = BASE_STATION, CAMBADA_1; }\n",
                                "c.conf");
  ASSERT_TRUE(cfg) << cfg.error().message;
  EXPECT_EQ(cfg->agents.size(), 2u);
  EXPECT_EQ(cfg->items[0].datatype, "int");
}

TEST(RtdbConf, UserHeaderIsWhatXrtdbWrites) {
  auto cfg = rtdb::parse_config(kValid, "valid.conf");
  ASSERT_TRUE(cfg);
  const std::string h = rtdb::generate_user_header(*cfg);
  for (const char* want : {"#ifndef _CAMBADA_RTDB_USER_\n#define _CAMBADA_RTDB_USER_\n", "/* agents section */\n\n#define BASE\t0\n",
                           "#define r1\t1\n#define r2\t2\n\n#define N_AGENTS\t3\n\n/* items section */\n\n#define BALL\t0\n",
                           "#define COUNT\t1\n", "#define HEALTH\t3\n\n#define N_ITEMS\t4\n\n#endif\n"})
    EXPECT_NE(h.find(want), std::string::npos) << want << "\n" << h;
  EXPECT_EQ(h.find("#include"), std::string::npos) << "xrtdb's header includes nothing";
  EXPECT_EQ(h.find("AGENT_"), std::string::npos);
}

TEST(RtdbConf, TableIsCambadasFormatAndRoundTrips) {
  auto cfg = rtdb::parse_config(kValid, "dir/valid.conf");
  ASSERT_TRUE(cfg);
  ASSERT_TRUE(rtdb::resolve_sizes(*cfg, rtdb::TypeRegistry::builtin()));
  auto t = rtdb::generate_table(*cfg, "rtdb.ini");
  ASSERT_TRUE(t) << t.error().message;
  const std::string ball = std::to_string(sizeof(ReflexBall));
  EXPECT_EQ(t->rfind("##\n## rtdb.ini IS AN AUTOGEN FILE, DO NOT EDIT. \n##\n", 0), 0u) << *t;
  EXPECT_NE(t->find("# 1    r1\n0    " + ball + std::string(8 - ball.size(), ' ') + " 50  s\n"), std::string::npos) << *t;
  EXPECT_NE(t->find("\n2    1        1   l\n"), std::string::npos) << *t;  // NOTE: char, default period 1
  EXPECT_NE(t->find("## item 1 COUNT unsigned int\n"), std::string::npos) << *t;
  std::istringstream lines(*t);
  for (std::string l; std::getline(lines, l);) EXPECT_LT(l.size(), 100u) << "CAMBADA's reader takes 100 characters: " << l;
  auto back = rtdb::parse_table(*t, "valid.ini");
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->format, rtdb::Config::Format::table);
  ASSERT_EQ(back->agents.size(), cfg->agents.size());
  ASSERT_EQ(back->items.size(), cfg->items.size());
  for (std::size_t i = 0; i < cfg->items.size(); ++i) {
    EXPECT_EQ(back->items[i].name, cfg->items[i].name);
    EXPECT_EQ(back->items[i].datatype, cfg->items[i].datatype);
    EXPECT_EQ(back->items[i].size, cfg->items[i].size);
    EXPECT_EQ(back->items[i].period_ms, cfg->items[i].period_ms);
  }
  for (std::size_t a = 0; a < cfg->agents.size(); ++a) {
    EXPECT_EQ(back->agents[a].name, cfg->agents[a].name);
    EXPECT_EQ(back->agents[a].shared, cfg->agents[a].shared);
    EXPECT_EQ(back->agents[a].local, cfg->agents[a].local);
  }
  // A table needs every size.
  auto unsized = rtdb::parse_config("AGENTS = a;\nITEM W { datatype = World; }\nSCHEMA S { local = W; }\n"
                                    "ASSIGNMENT { schema = S; agents = a; }\n", "u.conf");
  ASSERT_TRUE(unsized);
  auto no = rtdb::generate_table(*unsized);
  ASSERT_FALSE(no);
  EXPECT_NE(no.error().message.find("u.conf:2: ITEM W: size of 'World' unknown (give --probe to compile it against World.h)"),
            std::string::npos) << no.error().message;
}

// The shape of CAMBADA's own config/rtdb.ini (as its xrtdb writes it: tabs or spaces, no names).
constexpr const char* kCambadaIni = "##\n## rtdb.ini IS AN AUTOGEN FILE, DO NOT EDIT. \n##\n\n\n"
                                    "# 0    BASE_STATION\n2    260      1   s\n5    88       1   s\n20   60004    1   l\n\n"
                                    "# 1    CAMBADA_1\n0    408      1   s\n1    2        1   s\n2    260      1   l\n"
                                    "8\t3\t1\tl\n\n"
                                    "# 2    CAMBADA_2\n0    408      1   s\n1    2        1   s\n2    260      1   l\n\n";

TEST(RtdbConf, ReadsCambadasOwnTable) {
  auto t = rtdb::parse_table(kCambadaIni, "../config/rtdb.ini");
  ASSERT_TRUE(t) << t.error().message;
  ASSERT_EQ(t->agents.size(), 3u);
  EXPECT_EQ(t->agents[1].name, "CAMBADA_1");
  EXPECT_EQ(t->agents[0].shared, std::vector<int>({2, 5}));
  EXPECT_EQ(t->agents[0].local, std::vector<int>({20}));
  EXPECT_EQ(t->agents[1].local, std::vector<int>({2, 8}));
  ASSERT_EQ(t->items.size(), 21u);
  EXPECT_EQ(t->items[20].size, 60004u);
  EXPECT_EQ(t->items[0].size, 408u);
  EXPECT_EQ(t->items[8].name, "ITEM_8");  // CAMBADA's tables carry no names
  EXPECT_EQ(t->items[3].size_from, rtdb::SizeFrom::none);  // an id no agent stores
  // read_config recognises it by its content, whatever the file is called.
  const auto path = std::string("/tmp/reflex-rtdb-conf-test-") + std::to_string(::getpid()) + ".table";
  std::ofstream(path) << kCambadaIni;
  auto byname = rtdb::read_config(path);
  std::remove(path.c_str());
  ASSERT_TRUE(byname) << byname.error().message;
  EXPECT_EQ(byname->format, rtdb::Config::Format::table);
}

class RtdbTableMalformed : public ::testing::TestWithParam<BadCase> {};

TEST_P(RtdbTableMalformed, PreciseMessage) {
  auto r = rtdb::parse_table(GetParam().text, "t.ini");
  ASSERT_FALSE(r) << GetParam().text;
  EXPECT_EQ(r.error().code, reflex::Errc::parse);
  EXPECT_EQ(r.error().message, GetParam().message);
}

INSTANTIATE_TEST_SUITE_P(
    Catalogue, RtdbTableMalformed,
    ::testing::Values(
        BadCase{"# 0 a\n0 4 100 s\n1 four 100 l\n", "t.ini:3: expected size (a number), got 'four'"},
        BadCase{"0 4 100 s\n", "t.ini:1: item line before the first agent block ('# 0 NAME')"},
        BadCase{"# 0 a\n0 4 100 x\n", "t.ini:2: expected 'id size period s|l', got '0 4 100 x'"},
        BadCase{"# 0 a\n0 4 100 s junk\n", "t.ini:2: expected 'id size period s|l', got '0 4 100 s junk'"},
        BadCase{"# 0 a\n0 4294967296 1 s\n",
                "t.ini:2: item 0: size 4294967296 is more than the 16777216 bytes an item may have in this build"},
        BadCase{"# 0 a\n0 99999999999999999999999 1 s\n",
                "t.ini:2: size 99999999999999999999999 is out of range (1..18446744073709551615)"},
        BadCase{"# 0 a\n0 0 1 s\n", "t.ini:2: size 0 is out of range (1..18446744073709551615)"},
        BadCase{"# 0 a\n0 -4 1 s\n", "t.ini:2: expected size (a number), got '-4'"},
        BadCase{"# 0 a\n100 4 1 s\n", "t.ini:2: item id 100 is out of range (0..99)"},
        BadCase{"# 0 a\n0 4 3000000000 s\n", "t.ini:2: period 3000000000 is out of range (0..2147483647)"},
        BadCase{"# 1 a\n", "t.ini:1: agent block 1 out of order (expected 0): agent numbers are the order of the blocks"},
        BadCase{"# 0 robot-1\n", "t.ini:1: agent name 'robot-1' is not a C identifier"},
        BadCase{"# 0 a\n# 1 a\n", "t.ini:2: agent a listed twice"},
        BadCase{"# 0 a\n0 4 1 s\n0 4 1 l\n", "t.ini:3: item 0 listed twice for agent a"},
        BadCase{"# 0 a\n0 4 1 s\n# 1 b\n0 8 1 s\n", "t.ini:4: item 0 has size 8 period 1 here but size 4 period 1 at line 2"},
        BadCase{"## item 0 int\n# 0 a\n", "t.ini:1: item name 'int' is a C/C++ keyword or a name the RTDB headers define"},
        BadCase{"# 0 a\n0 4 1 s \xfe\n", "t.ini:2: not UTF-8 text (byte \\xfe)"},
        BadCase{"## nothing\n", "t.ini:2: no agent blocks ('# 0 NAME' followed by 'id size period s|l' lines)"}));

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
