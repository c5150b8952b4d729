// The one YAML reader (see yaml_reader.hpp).
#include "linux_side/config/yaml_reader.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

namespace reflex::config {

namespace {

std::string join(std::initializer_list<std::string_view> v) {
  std::string s;
  for (auto x : v) s += (s.empty() ? "" : ", ") + std::string(x);
  return s;
}

/// Walk the whole document once: duplicate keys in any map, and a bound on the nodes visited.
struct Checker {
  const std::string& file;
  std::size_t visited = 0;

  void walk(const YAML::Node& n, const std::string& key) {
    if (++visited > kMaxConfigNodes)
      throw ConfigError{Errc::parse, file + ": more than " + std::to_string(kMaxConfigNodes) +
                                         " values (aliases expanding without bound?)"};
    if (n.IsMap()) {
      std::map<std::string, int> seen;
      for (const auto& kv : n) {
        const std::string k = kv.first.IsScalar() ? kv.first.Scalar() : "?";
        const int line = kv.first.Mark().line + 1;
        const std::string path = key.empty() ? k : key + "." + k;
        if (auto [it, fresh] = seen.emplace(k, line); !fresh)
          throw ConfigError{Errc::parse, file + ":" + std::to_string(line) + ": " + path + ": duplicate key (first at line " +
                                             std::to_string(it->second) + ")"};
        walk(kv.second, path);
      }
    } else if (n.IsSequence()) {
      for (std::size_t i = 0; i < n.size(); ++i) walk(n[i], key + "[" + std::to_string(i) + "]");
    }
  }
};

}  // namespace

Node::Node(YAML::Node n, std::shared_ptr<const std::string> file, std::string key, YAML::Mark fallback)
    : node_(n), file_(std::move(file)), key_(std::move(key)), present_(n.IsDefined() && !n.IsNull()) {
  mark_ = present_ ? n.Mark() : fallback;
  if (!present_ && n.IsNull() && n.Mark().line >= 0) mark_ = n.Mark();  // `key:` with no value
}

Where Node::where() const { return Where{*file_, mark_.line >= 0 ? mark_.line + 1 : 0, mark_.column >= 0 ? mark_.column + 1 : 0}; }

void Node::fail(const std::string& what) const {
  throw ConfigError{Errc::invalid_argument, where().str() + ": " + (key_.empty() ? std::string("(top level)") : key_) + ": " + what};
}

Node Node::operator[](std::string_view k) const {
  const std::string path = key_.empty() ? std::string(k) : key_ + "." + std::string(k);
  if (!is_map()) return Node(YAML::Node(YAML::NodeType::Undefined), file_, path, mark_);
  for (const auto& kv : node_)
    if (kv.first.IsScalar() && kv.first.Scalar() == k) {
      Node c(kv.second, file_, path, kv.first.Mark());
      return c;
    }
  return Node(YAML::Node(YAML::NodeType::Undefined), file_, path, mark_);
}

Node Node::at(std::size_t i) const {
  const std::string path = key_ + "[" + std::to_string(i) + "]";
  if (!is_seq() || i >= node_.size()) return Node(YAML::Node(YAML::NodeType::Undefined), file_, path, mark_);
  return Node(node_[i], file_, path, mark_);
}

Node Node::need(std::string_view k) const {
  auto c = (*this)[k];
  if (!c) c.fail("missing");
  return c;
}

std::vector<std::pair<Node, Node>> Node::entries() const {
  std::vector<std::pair<Node, Node>> out;
  if (!is_map()) return out;
  for (const auto& kv : node_) {
    const std::string k = kv.first.IsScalar() ? kv.first.Scalar() : "?";
    const std::string path = key_.empty() ? k : key_ + "." + k;
    out.emplace_back(Node(kv.first, file_, path, mark_), Node(kv.second, file_, path, kv.first.Mark()));
  }
  return out;
}

std::vector<Node> Node::elements() const {
  std::vector<Node> out;
  for (std::size_t i = 0; i < size() && is_seq(); ++i) out.push_back(at(i));
  return out;
}

void Node::expect_map(const char* hint) const {
  if (!is_map()) fail(std::string("expected a mapping (") + hint + ")");
}

void Node::expect_seq(const char* hint) const {
  if (!is_seq()) fail(std::string("expected ") + hint);
}

void Node::allow_keys(std::initializer_list<std::string_view> allowed) const {
  for (const auto& [k, v] : entries()) {
    (void)v;
    const auto name = k.raw().IsScalar() ? k.raw().Scalar() : std::string("?");
    if (std::find(allowed.begin(), allowed.end(), name) == allowed.end())
      k.fail("unknown key (expected one of: " + join(allowed) + ")");
  }
}

template <class T>
T Node::scalar(const char* type) const {
  if (!present_) fail(std::string("missing (expected ") + type + ")");
  if (!node_.IsScalar()) fail(std::string("expected ") + type);
  try {
    return node_.as<T>();
  } catch (const YAML::Exception&) {
    fail("'" + node_.Scalar() + "' is not " + type);
  }
}

std::string Node::str() const { return scalar<std::string>("a string"); }
int Node::integer() const { return scalar<int>("an integer"); }
int Node::integer(int lo, int hi) const {
  const int v = integer();
  if (v < lo || v > hi) fail(std::to_string(v) + " is outside " + std::to_string(lo) + ".." + std::to_string(hi));
  return v;
}
double Node::number() const {
  const double v = scalar<double>("a number");
  if (!std::isfinite(v)) fail("must be a finite number");
  return v;
}
double Node::number(double lo, double hi) const {
  const double v = number();
  if (!(v >= lo && v <= hi)) {
    std::ostringstream o;
    o << v << " is outside " << lo << ".." << hi;
    fail(o.str());
  }
  return v;
}
bool Node::boolean() const { return scalar<bool>("true or false"); }
std::uint64_t Node::u64() const {
  if (is_scalar() && !node_.Scalar().empty() && node_.Scalar()[0] == '-') fail("must not be negative");
  return scalar<std::uint64_t>("a non-negative integer");
}
Duration Node::ms() const {
  const double v = number();
  if (v < 0 || v > 1e9) fail("must be a non-negative number of milliseconds (at most 1e9)");
  return Duration(static_cast<std::int64_t>(std::llround(v * 1e6)));
}
std::vector<int> Node::int_list() const {
  expect_seq("a list, e.g. [1]");
  std::vector<int> out;
  for (const auto& e : elements()) out.push_back(e.integer());
  return out;
}

Result<Document> Document::parse(const std::string& text, const std::string& file, std::size_t max_bytes) {
  if (text.size() > max_bytes)
    return reflex::fail(Errc::invalid_argument, file + ": " + std::to_string(text.size()) +
                                                    " bytes: a config file is at most " + std::to_string(max_bytes) + " bytes");
  Document d;
  d.file_ = std::make_shared<const std::string>(file);
  try {
    d.root_ = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    return reflex::fail(Errc::parse, file + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
                                         ": YAML syntax error: " + e.msg);
  } catch (const YAML::Exception& e) {
    return reflex::fail(Errc::parse, file + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  auto checked = guard(file, [&] { Checker{file}.walk(d.root_, ""); });
  if (!checked) return Unexpected<Error>{checked.error()};
  return d;
}

Result<Document> Document::load_file(const std::string& path, std::size_t max_bytes) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return Unexpected<Error>{errno_error(Errc::not_found, path + ": cannot open the config file")};
  if (!S_ISREG(st.st_mode)) return reflex::fail(Errc::invalid_argument, path + ": not a regular file");
  if (static_cast<std::uint64_t>(st.st_size) > max_bytes)
    return reflex::fail(Errc::invalid_argument, path + ": " + std::to_string(st.st_size) +
                                                    " bytes: a config file is at most " + std::to_string(max_bytes) + " bytes");
  std::ifstream in(path);
  if (!in) return Unexpected<Error>{errno_error(Errc::not_found, path + ": cannot open the config file")};
  std::stringstream ss;
  ss << in.rdbuf();
  return parse(ss.str(), path, max_bytes);
}

}  // namespace reflex::config
