// The one YAML reader: positions and key paths in messages, unknown and duplicate keys, the size
// cap, alias bombs, typed accessors and their ranges.
#include "linux_side/config/yaml_reader.hpp"

#include <gtest/gtest.h>

#include <fstream>

using namespace reflex;
using namespace reflex::config;

namespace {

std::string error_of(const std::string& text, void (*read)(const Node&)) {
  auto doc = Document::parse(text, "t.yaml");
  if (!doc) return doc.error().message;
  auto r = guard(doc->file(), [&] { read(doc->root()); });
  return r ? std::string() : r.error().message;
}

}  // namespace

TEST(YamlReader, MessagesNameFileLineAndKeyPath) {
  const std::string text = "cameras:\n  front:\n    fps: fast\n";
  EXPECT_EQ(error_of(text, [](const Node& r) { (void)r["cameras"]["front"]["fps"].number(); }),
            "t.yaml:3: cameras.front.fps: 'fast' is not a number");
  EXPECT_EQ(error_of(text, [](const Node& r) { (void)r["cameras"]["front"].need("width"); }),
            "t.yaml:3: cameras.front.width: missing");
  EXPECT_EQ(error_of("a: [1, 2]\n", [](const Node& r) { (void)r["a"].at(1).integer(5, 9); }),
            "t.yaml:1: a[1]: 2 is outside 5..9");
}

TEST(YamlReader, UnknownKeysNameTheAllowedOnes) {
  EXPECT_EQ(error_of("x: 1\nfsp: 20\n", [](const Node& r) { r.allow_keys({"x", "fps"}); }),
            "t.yaml:2: fsp: unknown key (expected one of: x, fps)");
}

TEST(YamlReader, DuplicateKeysAreRefusedAnywhere) {
  auto d = Document::parse("a:\n  b: 1\n  c: 2\n  b: 3\n", "t.yaml");
  ASSERT_FALSE(d);
  EXPECT_EQ(d.error().message, "t.yaml:4: a.b: duplicate key (first at line 2)");
  d = Document::parse("list:\n  - {x: 1, x: 2}\n", "t.yaml");
  ASSERT_FALSE(d);
  EXPECT_NE(d.error().message.find("list[0].x: duplicate key"), std::string::npos) << d.error().message;
}

TEST(YamlReader, SyntaxErrorsHaveLineAndColumn) {
  auto d = Document::parse("a: [1, 2\nb: 3\n", "t.yaml");
  ASSERT_FALSE(d);
  EXPECT_EQ(d.error().code, Errc::parse);
  EXPECT_EQ(d.error().message.rfind("t.yaml:", 0), 0u);
  EXPECT_NE(d.error().message.find("YAML syntax error"), std::string::npos) << d.error().message;
}

TEST(YamlReader, SizeIsCappedBeforeParsing) {
  const std::string path = ::testing::TempDir() + "/big-" + std::to_string(::getpid()) + ".yaml";
  {
    std::ofstream f(path);
    const std::string line(1023, 'x');
    for (int i = 0; i < 1100; ++i) f << "# " << line << "\n";
  }
  auto d = Document::load_file(path);
  ASSERT_FALSE(d);
  EXPECT_NE(d.error().message.find("a config file is at most 1048576 bytes"), std::string::npos) << d.error().message;
  std::remove(path.c_str());
  auto missing = Document::load_file("/nonexistent/robot.yaml");
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, Errc::not_found);
  EXPECT_NE(missing.error().message.find("/nonexistent/robot.yaml: cannot open"), std::string::npos);
}

TEST(YamlReader, AliasBombIsRefused) {
  std::string t = "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int i = 1; i < 9; ++i)
    t += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [*a" + std::to_string(i - 1) + ", *a" +
         std::to_string(i - 1) + ", *a" + std::to_string(i - 1) + ", *a" + std::to_string(i - 1) + ", *a" +
         std::to_string(i - 1) + ", *a" + std::to_string(i - 1) + ", *a" + std::to_string(i - 1) + ", *a" +
         std::to_string(i - 1) + ", *a" + std::to_string(i - 1) + ", *a" + std::to_string(i - 1) + "]\n";
  auto d = Document::parse(t, "bomb.yaml");
  ASSERT_FALSE(d);
  EXPECT_NE(d.error().message.find("aliases expanding without bound"), std::string::npos) << d.error().message;
}

TEST(YamlReader, TypedAccessors) {
  auto d = Document::parse("n: -3\nd: 12.5\nb: yes\nl: [1, 2]\nc: skip\nz:\n", "t.yaml");
  ASSERT_TRUE(d) << d.error().message;
  const auto r = d->root();
  EXPECT_EQ(r["d"].ms(), std::chrono::microseconds(12500));
  EXPECT_TRUE(r["b"].boolean());
  EXPECT_EQ(r["l"].int_list(), (std::vector<int>{1, 2}));
  enum class P { skip, coalesce };
  EXPECT_EQ(r["c"].choice<P>({{"skip", P::skip}, {"coalesce", P::coalesce}}), P::skip);
  EXPECT_FALSE(r["z"]) << "a key without a value is absent";
  EXPECT_FALSE(r["nope"]);
  EXPECT_EQ(error_of("n: -3\n", [](const Node& n) { (void)n["n"].u64(); }), "t.yaml:1: n: must not be negative");
  EXPECT_EQ(error_of("n: -3\n", [](const Node& n) { (void)n["n"].ms(); }),
            "t.yaml:1: n: must be a non-negative number of milliseconds (at most 1e9)");
  EXPECT_EQ(error_of("c: both\n", [](const Node& n) { (void)n["c"].choice<int>({{"a", 1}, {"b", 2}}); }),
            "t.yaml:1: c: 'both' is not one of: a, b");
}
