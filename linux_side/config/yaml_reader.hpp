// The one YAML reader of reflex: every config file (robot.yaml and its overlays, gpio.yaml,
// colours.yaml, sim.yaml, the executive's config) is read through it. It caps the file size,
// rejects duplicate keys anywhere in the document, and hands out Nodes that know their file,
// line, column and dotted key path, so every error reads `file:line: key.path: what to fix`.
// yaml-cpp does the parsing; this layer only adds what yaml-cpp leaves to each caller.
// [non-rt] throughout: configs are read before anything real-time starts.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "shared/clock.hpp"
#include "shared/error.hpp"

namespace reflex::config {

/// A config file is at most this big (a robot's configs are a few KiB; a bigger file is a
/// mistake — a recording or a log given as --config — and parsing it would take seconds).
inline constexpr std::size_t kMaxConfigBytes = 1u << 20;
/// Nodes visited when checking a document (aliases can make a small file a huge tree).
inline constexpr std::size_t kMaxConfigNodes = 200'000;

/// Where a value is: "config/robot.yaml:14" (line 0: the file itself, e.g. a default value).
struct Where {
  std::string file;
  int line = 0;    // 1-based
  int column = 0;  // 1-based; 0 = unknown
  std::string str() const { return line > 0 ? file + ":" + std::to_string(line) : file; }
};

/// Thrown by Node's accessors inside a load; `guard()` turns it into an Error at the boundary.
struct ConfigError {
  Errc code = Errc::invalid_argument;
  std::string message;
};

/// One value of a document, with its file, position and key path (e.g. "cameras.front.fps").
/// A Node for a key that is absent is falsy and remembers its parent's position, so
/// `need("x")` can say where "x" is missing.
class Node {
 public:
  Node() = default;
  Node(YAML::Node n, std::shared_ptr<const std::string> file, std::string key, YAML::Mark fallback = {});

  explicit operator bool() const noexcept { return present_; }
  bool is_map() const { return present_ && node_.IsMap(); }
  bool is_seq() const { return present_ && node_.IsSequence(); }
  bool is_scalar() const { return present_ && node_.IsScalar(); }
  std::size_t size() const { return present_ ? node_.size() : 0; }
  const std::string& key() const noexcept { return key_; }
  const std::string& file() const noexcept { return *file_; }
  Where where() const;
  const YAML::Node& raw() const noexcept { return node_; }

  /// Child of a map by key (absent: a falsy Node); element of a sequence.
  Node operator[](std::string_view k) const;
  Node at(std::size_t i) const;
  /// A child that must be present.
  Node need(std::string_view k) const;
  /// The same value under another key path for messages (e.g. "processes.Ball_Fr" once the
  /// entry's name is known instead of "processes[3]"); its children inherit it.
  Node named(std::string key) const {
    Node c = *this;
    c.key_ = std::move(key);
    return c;
  }
  /// Key/value pairs of a map in file order (the key's own Node is `.first`'s position).
  std::vector<std::pair<Node, Node>> entries() const;
  std::vector<Node> elements() const;

  /// Throw "file:line: key: what".
  [[noreturn]] void fail(const std::string& what) const;
  void expect_map(const char* hint = "key: value lines") const;
  void expect_seq(const char* hint = "a list") const;
  /// Unknown keys are errors naming the ones allowed.
  void allow_keys(std::initializer_list<std::string_view> allowed) const;

  std::string str() const;
  int integer() const;
  int integer(int lo, int hi) const;
  double number() const;
  double number(double lo, double hi) const;
  bool boolean() const;
  std::uint64_t u64() const;
  /// A non-negative number of milliseconds as a Duration.
  Duration ms() const;
  std::vector<int> int_list() const;
  template <class E>
  E choice(std::initializer_list<std::pair<const char*, E>> opts) const {
    const auto s = str();
    std::string list;
    for (const auto& [name, v] : opts) {
      if (s == name) return v;
      list += std::string(list.empty() ? "" : ", ") + name;
    }
    fail("'" + s + "' is not one of: " + list);
  }

 private:
  template <class T>
  T scalar(const char* type) const;
  YAML::Node node_;
  std::shared_ptr<const std::string> file_ = std::make_shared<const std::string>("<config>");
  std::string key_;
  YAML::Mark mark_;
  bool present_ = false;
};

/// A parsed config file.
class Document {
 public:
  /// Read `path` (at most max_bytes) and parse it. Errors: the file is missing or unreadable,
  /// too big, a YAML syntax error (file:line:column), a duplicate key (both lines), too many nodes.
  static Result<Document> load_file(const std::string& path, std::size_t max_bytes = kMaxConfigBytes);
  /// Parse `text`; `file` names it in messages.
  static Result<Document> parse(const std::string& text, const std::string& file,
                                std::size_t max_bytes = kMaxConfigBytes);
  Node root() const { return Node(root_, file_, ""); }
  const std::string& file() const noexcept { return *file_; }

 private:
  YAML::Node root_;
  std::shared_ptr<const std::string> file_;
};

/// Run a reading function at the boundary: ConfigError and yaml-cpp exceptions become an Error
/// (`file` names the file for the latter).
template <class F>
Result<void> guard(const std::string& file, F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return reflex::fail(e.code, e.message);
  } catch (const YAML::Exception& e) {
    return reflex::fail(Errc::parse, file + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  return {};
}

}  // namespace reflex::config
