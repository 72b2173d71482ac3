// Plans as data: the PLAN.json writer and reader (docs/planner.md, "PLAN.json").
//
// The writer builds each value with nlohmann-json and lays the file out one action per line, so that the
// reader's messages (yaml-cpp: JSON is YAML, and yaml-cpp keeps line numbers) point at the action at fault.
#include "m2r/planner/plan.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "m2r/topology/errors.hpp"
#include "m2r/topology/input_file.hpp"
#include "m2r/topology/text.hpp"
#include "yaml_reader.hpp"  // topology/src: checked YAML access with file and line

namespace m2r::planner {

namespace {

using Json = nlohmann::ordered_json;

constexpr const char* kFormat = "m2r-plan";
constexpr int kVersion = 1;

Json poseRow(const Pose2& p) { return Json::array({p.x(), p.y(), p.z()}); }

Json poseRows(const std::vector<Pose2>& path) {
  Json rows = Json::array();
  for (const Pose2& p : path) rows.push_back(poseRow(p));
  return rows;
}

Json actionJson(const Action& a) {
  Json j;
  j["type"] = toString(a.type);
  switch (a.type) {
    case ActionType::Undock:
      j["active"] = a.active;
      break;
    case ActionType::Dock:
      j["active"] = a.active;
      j["passive"] = a.passive;
      j["face"] = a.face;
      j["orientation"] = a.orientation;
      j["approach"] = poseRows(a.approach);
      break;
    case ActionType::Drive:
      j["module"] = a.module;
      j["path"] = poseRows(a.drive_path);
      break;
    case ActionType::SetJoints: {
      j["assembly"] = a.assembly;
      Json rows = Json::array();
      for (const Eigen::VectorXd& q : a.joint_path) {
        Json row = Json::array();
        for (Eigen::Index i = 0; i < q.size(); ++i) row.push_back(q[i]);
        rows.push_back(row);
      }
      j["path"] = rows;
      break;
    }
  }
  j["t"] = a.t_start;
  j["duration"] = a.duration;
  if (a.type == ActionType::Drive || a.type == ActionType::SetJoints) j["planner"] = a.planner;
  return j;
}

// ---- Reading --------------------------------------------------------------------------------------------

// The plan reader is topology's checked YAML access (topology/src/yaml_reader.hpp: fail, checkKeys, require,
// toDouble, nonNegative, toInt), with what a plan needs beyond it: ranged and unsigned integers, booleans, free text
// and rows of numbers. Its own messages name a list's length ("a list of 3").
class Reader : public detail::YamlReader {
 public:
  using detail::YamlReader::YamlReader;

  static std::string describe(const YAML::Node& n) {
    if (n.IsSequence()) return "a list of " + std::to_string(n.size());
    return detail::YamlReader::describe(n);
  }

  long long integer(const YAML::Node& n, const std::string& what, long long lo, long long hi) const {
    const long long v = toInt(n, what);
    if (v < lo || v > hi)
      fail(n, what + ": expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                  describe(n));
    return v;
  }

  std::uint64_t unsignedInteger(const YAML::Node& n, const std::string& what) const {
    if (!n.IsScalar()) fail(n, what + ": expected an integer >= 0, got " + describe(n));
    const std::string& s = n.Scalar();
    size_t used = 0;
    unsigned long long v = 0;
    try {
      if (!s.empty() && s[0] != '-' && s[0] != '+') v = std::stoull(s, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != s.size()) fail(n, what + ": expected an integer >= 0, got " + describe(n));
    return v;
  }

  bool boolean(const YAML::Node& n, const std::string& what) const {
    if (n.IsScalar() && n.Scalar() == "true") return true;
    if (n.IsScalar() && n.Scalar() == "false") return false;
    fail(n, what + ": expected true or false, got " + describe(n));
  }

  std::string text(const YAML::Node& n, const std::string& what) const {
    if (!n.IsScalar()) fail(n, what + ": expected a string, got " + describe(n));
    if (const auto why = nameProblem(n.Scalar()); why && !n.Scalar().empty())
      fail(n, what + ": expected printable UTF-8 text, got '" + messageValue(n.Scalar()) + "' (" + *why + ")");
    return n.Scalar();
  }

  /// A list of rows of `width` finite numbers (width < 0: any width, the same for every row).
  std::vector<Eigen::VectorXd> rows(const YAML::Node& n, const std::string& what, int width) const {
    if (!n.IsSequence()) fail(n, what + ": expected a list of rows, got " + describe(n));
    std::vector<Eigen::VectorXd> out;
    for (std::size_t i = 0; i < n.size(); ++i) {
      const YAML::Node row = n[i];
      const std::string w = what + "[" + std::to_string(i) + "]";
      if (!row.IsSequence()) fail(row, w + ": expected a list of numbers, got " + describe(row));
      if (width >= 0 && row.size() != static_cast<std::size_t>(width))
        fail(row, w + ": expected " + std::to_string(width) + " numbers, got " + describe(row));
      Eigen::VectorXd v(static_cast<Eigen::Index>(row.size()));
      for (std::size_t k = 0; k < row.size(); ++k)
        v[static_cast<Eigen::Index>(k)] = toDouble(row[k], w + "[" + std::to_string(k) + "]");
      out.push_back(v);
    }
    return out;
  }

  std::vector<Pose2> poses(const YAML::Node& n, const std::string& what) const {
    std::vector<Pose2> out;
    for (const Eigen::VectorXd& v : rows(n, what, 3)) out.push_back(Pose2(v[0], v[1], v[2]));
    return out;
  }

};

/// The text of a flow mapping that starts at `pos` ('{'), through its matching '}': JSON strings and YAML
/// quoted strings are skipped. npos when the text there is not a flow mapping.
std::size_t flowMappingEnd(const std::string& text, std::size_t pos) {
  if (pos >= text.size() || text[pos] != '{') return std::string::npos;
  int depth = 0;
  for (std::size_t i = pos; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '"') {
      for (++i; i < text.size() && text[i] != '"'; ++i)
        if (text[i] == '\\') ++i;
    } else if (c == '\'') {
      for (++i; i < text.size(); ++i) {
        if (text[i] == '\'' && i + 1 < text.size() && text[i + 1] == '\'') {
          ++i;
        } else if (text[i] == '\'') {
          break;
        }
      }
    } else if (c == '{' || c == '[') {
      ++depth;
    } else if (c == '}' || c == ']') {
      if (--depth == 0) return i + 1;
    }
  }
  return std::string::npos;
}

/// The embedded scene at `node` through the scene reader (parseScene), its messages naming the plan file
/// and the line in it: the scene's text keeps its place (padded with the lines and columns before it).
Scene embeddedScene(const Reader& r, const std::string& text, const YAML::Node& node, const std::string& what) {
  if (!node.IsMap()) r.fail(node, what + ": expected a scene (a mapping with the key 'assemblies'), got " + r.describe(node));
  const YAML::Mark mark = node.Mark();
  std::string scene_text;
  const std::size_t pos = mark.pos >= 0 ? static_cast<std::size_t>(mark.pos) : std::string::npos;
  const std::size_t end = flowMappingEnd(text, pos);
  if (end != std::string::npos) {
    scene_text = std::string(static_cast<std::size_t>(std::max(0, mark.line)), '\n') +
                 std::string(static_cast<std::size_t>(std::max(0, mark.column)), ' ') + text.substr(pos, end - pos);
  } else {
    // A plan written as block YAML: the scene is re-emitted, and a message names the scene's first line.
    YAML::Emitter out;
    out << node;
    try {
      return parseScene(out.c_str(), r.source());
    } catch (const InputError& e) {
      r.fail(node, what + ": " + e.what());
    }
  }
  return parseScene(scene_text, r.source());
}

void checkId(const Reader& r, const Scene& scene, const YAML::Node& n, const std::string& id, const std::string& what,
             const std::string& which) {
  if (scene.find(id).first < 0)
    r.fail(n, what + ": unknown module '" + messageValue(id) + "' (not in the " + which + " scene)");
}

Action parseAction(const Reader& r, const YAML::Node& n, const std::string& what, const Scene& start) {
  Action a;
  if (!n.IsMap()) r.fail(n, what + ": expected a mapping, got " + r.describe(n));
  const YAML::Node type = r.require(n, "type", what);
  const std::string t = r.text(type, what + ".type");
  auto id = [&](const std::string& key) {
    const YAML::Node v = r.require(n, key, what);
    const std::string s = r.text(v, what + "." + key);
    checkId(r, start, v, s, what + "." + key, "start");
    return s;
  };
  if (t == "undock") {
    a.type = ActionType::Undock;
    r.checkKeys(n, what, {"type", "active", "t", "duration"});
    a.active = id("active");
  } else if (t == "dock") {
    a.type = ActionType::Dock;
    r.checkKeys(n, what, {"type", "active", "passive", "face", "orientation", "approach", "t", "duration"});
    a.active = id("active");
    a.passive = id("passive");
    const YAML::Node face = r.require(n, "face", what);
    a.face = r.text(face, what + ".face");
    const int fi = start.spec ? start.spec->faceIndex(a.face) : -1;
    if (fi < 0 || start.spec->face(fi).role != FaceRole::Passive)
      r.fail(face, what + ".face: expected a passive face of the module type, got '" + messageValue(a.face) + "'");
    a.orientation = static_cast<int>(r.integer(r.require(n, "orientation", what), what + ".orientation", 0, 1000));
    const YAML::Node approach = r.require(n, "approach", what);
    a.approach = r.poses(approach, what + ".approach");
    if (!a.approach.empty() && a.approach.size() != 2)
      r.fail(approach, what + ".approach: expected 2 poses [x, y, yaw] (or none), got " + r.describe(approach));
  } else if (t == "drive") {
    a.type = ActionType::Drive;
    r.checkKeys(n, what, {"type", "module", "path", "t", "duration", "planner"});
    a.module = id("module");
    const YAML::Node path = r.require(n, "path", what);
    a.drive_path = r.poses(path, what + ".path");
    if (a.drive_path.empty()) r.fail(path, what + ".path: expected at least one pose [x, y, yaw], got none");
  } else if (t == "set_joints") {
    a.type = ActionType::SetJoints;
    r.checkKeys(n, what, {"type", "assembly", "path", "t", "duration", "planner"});
    const YAML::Node ids = r.require(n, "assembly", what);
    if (!ids.IsSequence() || ids.size() == 0)
      r.fail(ids, what + ".assembly: expected a list of module ids, got " + r.describe(ids));
    std::set<std::string> seen;
    for (std::size_t i = 0; i < ids.size(); ++i) {
      const std::string w = what + ".assembly[" + std::to_string(i) + "]";
      const std::string s = r.text(ids[i], w);
      checkId(r, start, ids[i], s, w, "start");
      if (!seen.insert(s).second) r.fail(ids[i], w + ": module '" + messageValue(s) + "' listed twice");
      a.assembly.push_back(s);
    }
    const YAML::Node path = r.require(n, "path", what);
    a.joint_path = r.rows(path, what + ".path", static_cast<int>(a.assembly.size()));
    if (a.joint_path.empty()) r.fail(path, what + ".path: expected at least one row of angles, got none");
  } else {
    r.fail(type, what + ".type: unknown action type '" + messageValue(t) +
                     "' (expected one of: undock, dock, drive, set_joints)");
  }
  a.t_start = r.nonNegative(r.require(n, "t", what), what + ".t");
  a.duration = r.nonNegative(r.require(n, "duration", what), what + ".duration");
  if (const YAML::Node p = n["planner"]; p.IsDefined()) a.planner = r.text(p, what + ".planner");
  return a;
}

}  // namespace

const char* toString(ActionType type) {
  switch (type) {
    case ActionType::SetJoints: return "set_joints";
    case ActionType::Undock: return "undock";
    case ActionType::Drive: return "drive";
    case ActionType::Dock: return "dock";
  }
  return "?";
}

double Plan::duration() const {
  double end = 0;
  for (const Action& a : actions) end = std::max(end, a.t_start + a.duration);
  return end;
}

std::string planToJson(const Plan& plan) {
  // One key per line, one action per line; the scenes in their own schema on one line each.
  Json mapping = Json::object();
  for (const auto& [from, to] : plan.mapping) mapping[from] = to;
  std::ostringstream os;
  os << "{\n";
  os << "\"format\": " << Json(kFormat).dump() << ",\n";
  os << "\"version\": " << kVersion << ",\n";
  os << "\"start\": " << sceneToJson(plan.start) << ",\n";
  os << "\"goal\": " << sceneToJson(plan.goal) << ",\n";
  os << "\"mapping\": " << mapping.dump() << ",\n";
  os << "\"actions\": [";
  for (std::size_t i = 0; i < plan.actions.size(); ++i)
    os << (i == 0 ? "\n" : ",\n") << actionJson(plan.actions[i]).dump();
  os << (plan.actions.empty() ? "],\n" : "\n],\n");
  os << "\"docks\": " << plan.docks << ",\n";
  os << "\"undocks\": " << plan.undocks << ",\n";
  os << "\"lower_bound\": " << plan.lower_bound << ",\n";
  os << "\"optimal\": " << (plan.optimal ? "true" : "false") << ",\n";
  os << "\"seed\": " << Json(plan.seed).dump() << ",\n";
  os << "\"planning_seconds\": " << Json(plan.planning_seconds).dump() << ",\n";
  os << "\"duration_s\": " << Json(plan.duration()).dump() << "\n";
  os << "}\n";
  return os.str();
}

Plan parsePlanJson(const std::string& text, const std::string& source) {
  const Reader r(source);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw InputError(source, e.mark.line + 1, "JSON syntax error: " + e.msg);
  }
  if (!root || root.IsNull()) throw InputError(source, 0, "the plan file is empty");
  if (!root.IsMap()) r.fail(root, "plan: expected a mapping at the top level, got " + r.describe(root));
  r.checkKeys(root, "plan",
              {"format", "version", "start", "goal", "mapping", "actions", "docks", "undocks", "lower_bound", "optimal",
               "seed", "planning_seconds", "duration_s"});
  const YAML::Node format = r.require(root, "format", "plan");
  if (!format.IsScalar() || format.Scalar() != kFormat)
    r.fail(format, "plan.format: expected '" + std::string(kFormat) + "', got " + r.describe(format));
  const YAML::Node version = r.require(root, "version", "plan");
  if (r.integer(version, "plan.version", 0, 1 << 30) != kVersion)
    r.fail(version, "plan.version: this m2r reads version " + std::to_string(kVersion) + ", got " + r.describe(version));

  Plan plan;
  plan.start = embeddedScene(r, text, r.require(root, "start", "plan"), "plan.start");
  plan.goal = embeddedScene(r, text, r.require(root, "goal", "plan"), "plan.goal");

  const YAML::Node mapping = r.require(root, "mapping", "plan");
  if (!mapping.IsMap()) r.fail(mapping, "plan.mapping: expected a mapping {start id: goal id}, got " + r.describe(mapping));
  std::set<std::string> targets;
  for (const auto& kv : mapping) {
    const std::string from = r.text(kv.first, "plan.mapping key");
    const std::string to = r.text(kv.second, "plan.mapping." + from);
    checkId(r, plan.start, kv.first, from, "plan.mapping", "start");
    checkId(r, plan.goal, kv.second, to, "plan.mapping." + from, "goal");
    if (!plan.mapping.emplace(from, to).second) r.fail(kv.first, "plan.mapping: module '" + messageValue(from) + "' mapped twice");
    if (!targets.insert(to).second)
      r.fail(kv.second, "plan.mapping." + from + ": goal module '" + messageValue(to) + "' is the image of two modules");
  }
  for (const PlacedAssembly& pa : plan.start.assemblies)
    for (const std::string& id : pa.assembly.ids)
      if (!plan.mapping.count(id)) r.fail(mapping, "plan.mapping: start module '" + messageValue(id) + "' has no goal module");
  if (plan.start.moduleCount() != plan.goal.moduleCount())
    r.fail(mapping, "plan: the start has " + std::to_string(plan.start.moduleCount()) + " modules, the goal " +
                        std::to_string(plan.goal.moduleCount()));

  const YAML::Node actions = r.require(root, "actions", "plan");
  if (!actions.IsSequence()) r.fail(actions, "plan.actions: expected a list, got " + r.describe(actions));
  double previous = 0;
  for (std::size_t i = 0; i < actions.size(); ++i) {
    const std::string what = "plan.actions[" + std::to_string(i) + "]";
    Action a = parseAction(r, actions[i], what, plan.start);
    if (a.t_start < previous)
      r.fail(actions[i]["t"], what + ".t: times must not decrease, got " + formatNumber(a.t_start) + " s after " +
                                  formatNumber(previous) + " s");
    if (!std::isfinite(a.t_start + a.duration))
      r.fail(actions[i]["duration"], what + ": t + duration is not a finite time, got " + formatNumber(a.t_start) + " s + " +
                                         formatNumber(a.duration) + " s");
    previous = a.t_start;
    plan.actions.push_back(std::move(a));
  }

  auto count = [&](const char* key, int& out) {
    if (const YAML::Node v = root[key]; v.IsDefined())
      out = static_cast<int>(r.integer(v, std::string("plan.") + key, 0, std::numeric_limits<int>::max()));
  };
  count("docks", plan.docks);
  count("undocks", plan.undocks);
  count("lower_bound", plan.lower_bound);
  if (const YAML::Node v = root["optimal"]; v.IsDefined()) plan.optimal = r.boolean(v, "plan.optimal");
  if (const YAML::Node v = root["seed"]; v.IsDefined()) plan.seed = r.unsignedInteger(v, "plan.seed");
  if (const YAML::Node v = root["planning_seconds"]; v.IsDefined())
    plan.planning_seconds = r.nonNegative(v, "plan.planning_seconds");
  if (const YAML::Node v = root["duration_s"]; v.IsDefined()) r.nonNegative(v, "plan.duration_s");
  return plan;
}

Plan loadPlan(const std::string& path) { return parsePlanJson(readInputFile(path, "plan file", kMaxYamlFileBytes), path); }

}  // namespace m2r::planner
