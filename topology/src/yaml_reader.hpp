#pragma once
// Checked access to YAML nodes: every failure becomes an InputError naming the file, the line and the
// offending value. Internal to the topology library.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "m2r/topology/errors.hpp"
#include "m2r/topology/se3.hpp"
#include "m2r/topology/text.hpp"

namespace m2r::detail {

class YamlReader {
 public:
  explicit YamlReader(std::string source) : source_(std::move(source)) {}

  const std::string& source() const { return source_; }

  /// Parses text; reports syntax errors and empty documents.
  YAML::Node parse(const std::string& text) const {
    YAML::Node root;
    try {
      root = YAML::Load(text);
    } catch (const YAML::ParserException& e) {
      throw InputError(source_, e.mark.line + 1, "YAML syntax error: " + e.msg);
    }
    if (!root || root.IsNull()) throw InputError(source_, 0, "the file is empty");
    if (!root.IsMap()) fail(root, "expected a mapping at the top level, got " + describe(root));
    return root;
  }

  [[noreturn]] void fail(const YAML::Node& n, const std::string& message) const {
    throw InputError(source_, lineOf(n), message);
  }

  static int lineOf(const YAML::Node& n) {
    if (!n.IsDefined()) return 0;
    return n.Mark().line >= 0 ? n.Mark().line + 1 : 0;
  }

  static std::string describe(const YAML::Node& n) {
    switch (n.Type()) {
      case YAML::NodeType::Null: return "nothing (null)";
      case YAML::NodeType::Scalar: return "'" + messageValue(n.Scalar()) + "'";
      case YAML::NodeType::Sequence: return "a list";
      case YAML::NodeType::Map: return "a mapping";
      default: return "nothing";
    }
  }

  /// Rejects keys other than `allowed` (a typo must not be silently ignored).
  void checkKeys(const YAML::Node& map, const std::string& what, const std::vector<std::string>& allowed) const {
    if (!map.IsMap()) fail(map, what + ": expected a mapping, got " + describe(map));
    std::set<std::string> seen;
    for (const auto& kv : map) {
      const std::string key = kv.first.Scalar();
      // yaml-cpp keeps both entries of a repeated key but map[key] sees only the first: refuse it.
      if (!seen.insert(key).second) fail(kv.first, what + ": duplicate key '" + messageValue(key) + "'");
      bool ok = false;
      for (const auto& a : allowed) ok = ok || a == key;
      if (!ok) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        fail(kv.first, what + ": unknown key '" + messageValue(key) + "' (expected one of: " + list + ")");
      }
    }
  }

  YAML::Node require(const YAML::Node& map, const std::string& key, const std::string& what) const {
    YAML::Node v = map[key];
    if (!v.IsDefined()) fail(map, what + ": missing key '" + key + "'");
    return v;
  }

  double toDouble(const YAML::Node& n, const std::string& what) const {
    if (!n.IsScalar()) fail(n, what + ": expected a number, got " + describe(n));
    const std::optional<double> v = parseNumber(n.Scalar());
    if (!v) fail(n, what + ": expected a finite number, got " + describe(n));
    return *v;
  }

  double positive(const YAML::Node& n, const std::string& what) const {
    const double v = toDouble(n, what);
    if (!(v > 0)) fail(n, what + ": expected a positive number, got " + describe(n));
    return v;
  }

  double nonNegative(const YAML::Node& n, const std::string& what) const {
    const double v = toDouble(n, what);
    if (v < 0) fail(n, what + ": expected a number >= 0, got " + describe(n));
    return v;
  }

  long toInt(const YAML::Node& n, const std::string& what) const {
    if (!n.IsScalar()) fail(n, what + ": expected an integer, got " + describe(n));
    const std::string& s = n.Scalar();
    size_t used = 0;
    long v = 0;
    try {
      v = std::stol(s, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != s.size()) fail(n, what + ": expected an integer, got " + describe(n));
    return v;
  }

  /// A name or id: non-empty, valid UTF-8, no control characters (m2r::nameProblem).
  std::string toString(const YAML::Node& n, const std::string& what) const {
    if (!n.IsScalar() || n.Scalar().empty()) fail(n, what + ": expected a name, got " + describe(n));
    if (const auto why = nameProblem(n.Scalar()))
      fail(n, what + ": expected a name of printable UTF-8 text, got '" + messageValue(n.Scalar()) + "' (" + *why + ")");
    return n.Scalar();
  }

  Eigen::Vector3d toVec3(const YAML::Node& n, const std::string& what) const {
    if (!n.IsSequence() || n.size() != 3)
      fail(n, what + ": expected a list of 3 numbers [x, y, z], got " + describe(n) +
                  (n.IsSequence() ? " of " + std::to_string(n.size()) : std::string()));
    return {toDouble(n[0], what + "[0]"), toDouble(n[1], what + "[1]"), toDouble(n[2], what + "[2]")};
  }

  Eigen::Vector3d toUnitVec3(const YAML::Node& n, const std::string& what) const {
    const Eigen::Vector3d v = toVec3(n, what);
    if (std::abs(v.norm() - 1.0) > 1e-9)
      fail(n, what + ": expected a unit vector, got one of length " + std::to_string(v.norm()));
    return v;
  }

 private:
  std::string source_;
};

}  // namespace m2r::detail
