#include "m2r/planner/scene.hpp"

#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "assembly_node.hpp"  // topology/src: the assembly schema from a parsed node
#include "m2r/planner/builtin_spec.hpp"
#include "m2r/planner/world_collision.hpp"
#include "m2r/planner/world_state.hpp"
#include "m2r/topology/floor_contact.hpp"
#include "m2r/topology/forward_kinematics.hpp"
#include "m2r/topology/input_file.hpp"
#include "m2r/topology/kinematic_tree.hpp"
#include "m2r/topology/text.hpp"
#include "yaml_reader.hpp"  // topology/src: checked YAML access with file and line

namespace m2r::planner {

int Scene::moduleCount() const {
  int n = 0;
  for (const PlacedAssembly& pa : assemblies) n += pa.assembly.size();
  return n;
}

std::pair<int, int> Scene::find(const std::string& id) const {
  for (size_t k = 0; k < assemblies.size(); ++k) {
    const int i = assemblies[k].assembly.indexOf(id);
    if (i >= 0) return {static_cast<int>(k), i};
  }
  return {-1, -1};
}

namespace {

using detail::YamlReader;

[[noreturn]] void fail(const Scene& s, int line, const std::string& message) {
  throw InputError(s.source, line, message);
}

std::string assemblyLabel(const Scene& s, size_t k) {
  return "assemblies[" + std::to_string(k) + "] ('" + messageValue(s.assemblies[k].assembly.name) + "')";
}

std::string lineNote(int line) { return line > 0 ? " (line " + std::to_string(line) + ")" : std::string(); }

// Puts one assembly at its scene pose and rests it on the floor: T_world_base = Trans(x, y, z_rest) *
// Rz(yaw) * R_file with the joints at alpha. The assembly is validated (finalizeAssembly) at Trans(x, y, 0)
// first, so that one built in code gets its derived fields before its kinematic tree is built.
void restPlaced(PlacedAssembly& pa) {
  if (!pa.R_file) pa.R_file = pa.assembly.T_world_base.linear();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(pa.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * *pa.R_file;
  T.translation() = Eigen::Vector3d(pa.x, pa.y, 0.0);
  pa.assembly.T_world_base = T;
  finalizeAssembly(pa.assembly);
  const KinematicTree tree = buildKinematicTree(pa.assembly);
  KinematicsData data(tree);
  pa.assembly.T_world_base = restOnFloor(tree, data, pa.alpha).T_world_base;
}

std::string rangeText(double half_x, double half_y) {
  return "[" + formatNumber(-half_x) + ", " + formatNumber(half_x) + "] x [" + formatNumber(-half_y) + ", " +
         formatNumber(half_y) + "] m";
}

void checkObstacles(const Scene& s) {
  std::map<std::string, int> names;
  const double hx = 0.5 * s.floor.size_x, hy = 0.5 * s.floor.size_y;
  for (size_t k = 0; k < s.obstacles.size(); ++k) {
    const Obstacle& o = s.obstacles[k];
    const std::string label = "obstacles[" + std::to_string(k) + "] ('" + messageValue(o.name) + "')";
    if (o.name.empty()) fail(s, o.line, "obstacles[" + std::to_string(k) + "]: the obstacle has no name");
    if (const auto [it, inserted] = names.emplace(o.name, o.line); !inserted)
      fail(s, o.line, label + ": the name is also used by another obstacle" + lineNote(it->second));
    if (!o.center.allFinite() || !std::isfinite(o.yaw))
      fail(s, o.line, label + ": center and yaw must be finite numbers");
    if (!(o.size.allFinite() && (o.size.array() > 0).all()))
      fail(s, o.line, label + ": size: expected three positive edge lengths, got [" + formatNumber(o.size.x()) + ", " +
                          formatNumber(o.size.y()) + ", " + formatNumber(o.size.z()) + "]");
    const Eigen::Matrix2d R = Eigen::Rotation2Dd(o.yaw).toRotationMatrix();
    for (int c = 0; c < 4; ++c) {
      const Eigen::Vector2d corner =
          o.center.head<2>() + R * Eigen::Vector2d((c & 1 ? 0.5 : -0.5) * o.size.x(), (c & 2 ? 0.5 : -0.5) * o.size.y());
      if (std::abs(corner.x()) > hx + 1e-9 || std::abs(corner.y()) > hy + 1e-9)
        fail(s, o.line, label + ": the corner (" + formatNumber(corner.x(), 4) + ", " + formatNumber(corner.y(), 4) +
                            ") m is outside the floor " + rangeText(hx, hy));
    }
  }
}

// Nothing of any assembly outside the floor, no two assemblies intersecting, none intersecting an obstacle or
// itself (at its joint angles), with the boxes shrunk by the collision margin as in topology/collision.hpp.
void checkCollisions(const Scene& s) {
  const WorldState world = worldFromScene(s);
  std::vector<size_t> assembly_of;
  for (size_t k = 0; k < s.assemblies.size(); ++k) assembly_of.insert(assembly_of.end(), s.assemblies[k].assembly.size(), k);
  WorldCollisionChecker checker(*s.spec, s.floor, s.obstacles);
  const WorldCollisionResult r = checker.check(world);
  if (!r.collision) return;
  const size_t k = assembly_of[static_cast<size_t>(r.module)];
  const PlacedAssembly& pa = s.assemblies[k];
  switch (r.contact) {
    case WorldContact::OutsideFloor:
      fail(s, pa.line, assemblyLabel(s, k) + " at x " + formatNumber(pa.x) + ", y " + formatNumber(pa.y) +
                           " is (partly) outside the floor " +
                           rangeText(0.5 * s.floor.size_x, 0.5 * s.floor.size_y) + ": " + r.what);
    case WorldContact::BelowFloor:
      fail(s, pa.line, assemblyLabel(s, k) + " reaches below the floor: " + r.what);
    case WorldContact::Obstacle: {
      const Obstacle& o = s.obstacles[static_cast<size_t>(r.other)];
      fail(s, pa.line, assemblyLabel(s, k) + " intersects obstacle '" + messageValue(o.name) + "'" + lineNote(o.line) +
                           ": " + r.what);
    }
    case WorldContact::Modules: {
      const size_t j = assembly_of[static_cast<size_t>(r.other)];
      if (j == k)
        fail(s, pa.line, assemblyLabel(s, k) + " collides with itself at its joint angles: " + r.what);
      // Blame the later entry: the earlier one was placed first.
      const size_t later = std::max(j, k), earlier = std::min(j, k);
      fail(s, s.assemblies[later].line, assemblyLabel(s, later) + " intersects " + assemblyLabel(s, earlier) +
                                            lineNote(s.assemblies[earlier].line) + ": " + r.what);
    }
    case WorldContact::None: break;
  }
}

}  // namespace

void finalizeScene(Scene& s) {
  if (!s.spec) s.spec = !s.assemblies.empty() && s.assemblies[0].assembly.spec ? s.assemblies[0].assembly.spec : builtinSpecPtr();
  const ModuleSpec& spec = *s.spec;
  if (!(std::isfinite(s.floor.size_x) && s.floor.size_x > 0 && std::isfinite(s.floor.size_y) && s.floor.size_y > 0))
    fail(s, 0, "floor.size: expected two positive numbers, got [" + formatNumber(s.floor.size_x) + ", " +
                   formatNumber(s.floor.size_y) + "]");
  checkObstacles(s);
  if (s.assemblies.empty()) fail(s, 0, "assemblies: the scene has no assemblies");

  std::map<std::string, size_t> seen;  // id -> assembly
  for (size_t k = 0; k < s.assemblies.size(); ++k) {
    PlacedAssembly& pa = s.assemblies[k];
    Assembly& a = pa.assembly;
    if (!a.spec) a.spec = s.spec;
    if (a.spec != s.spec) {
      if (!sameModuleFile(*a.spec, spec))
        fail(s, pa.line, assemblyLabel(s, k) + ": module type '" + messageValue(a.spec->name) + "' from '" +
                             messageValue(a.spec->source) + "', but the scene's modules are '" +
                             messageValue(spec.name) + "' from '" + messageValue(spec.source) +
                             "' (a scene has one module type)");
      a.spec = s.spec;
    }
    if (a.support == AssemblySupport::Base)
      fail(s, pa.line, assemblyLabel(s, k) + ": support: base (held by its base module) is not allowed in a scene; "
                                            "every assembly of a scene rests on the floor");
    for (const std::string& id : a.ids) {
      const auto [it, inserted] = seen.emplace(id, k);
      if (!inserted)
        fail(s, pa.line, "module id '" + messageValue(id) + "' of " + assemblyLabel(s, k) + " is also in " +
                             assemblyLabel(s, it->second) + lineNote(s.assemblies[it->second].line) +
                             "; module ids must be unique across the scene");
    }
    if (!(std::isfinite(pa.x) && std::isfinite(pa.y) && std::isfinite(pa.yaw)))
      fail(s, pa.line, assemblyLabel(s, k) + ": pose: expected finite numbers, got x " + formatNumber(pa.x) + ", y " +
                           formatNumber(pa.y) + ", yaw " + formatNumber(pa.yaw));
    if (std::hypot(pa.x, pa.y) > kMaxBaseDistance)
      fail(s, pa.line, assemblyLabel(s, k) + ": pose: the base is beyond " + formatNumber(kMaxBaseDistance, 0) +
                           " m from the origin");
    if (pa.alpha.size() == 0) pa.alpha = Eigen::VectorXd::Zero(a.size());
    if (pa.alpha.size() != a.size())
      fail(s, pa.line, assemblyLabel(s, k) + ": joints: expected " + std::to_string(a.size()) +
                           " angles (one per module), got " + std::to_string(pa.alpha.size()));
    for (int i = 0; i < a.size(); ++i) {
      const double q = pa.alpha[i];
      if (!(std::isfinite(q) && q >= spec.joint.lower && q <= spec.joint.upper))
        fail(s, pa.line, assemblyLabel(s, k) + ": joints: " + formatNumber(q) + " rad for module '" +
                             messageValue(a.ids[i]) + "' is outside the joint limits [" +
                             formatNumber(spec.joint.lower, 4) + ", " + formatNumber(spec.joint.upper, 4) + "] rad");
    }
    if (!(pa.R_file ? pa.R_file->allFinite() : a.T_world_base.linear().allFinite()))
      fail(s, pa.line, assemblyLabel(s, k) + ": base_pose: the attitude is not finite");
    restPlaced(pa);
    if (!a.isTree()) {
      // A loop's joints are coupled: only angles that keep every closing dock docked are states of it (the
      // 1e-6 tolerance of m2r check's loop test, apps/m2r/floor_cli.cpp).
      const KinematicTree tree = buildKinematicTree(a);
      KinematicsData data(tree);
      forwardKinematics(tree, data, pa.alpha);
      const auto errors = loopClosureErrors(tree, data);
      for (size_t l = 0; l < errors.size(); ++l)
        if (!(errors[l].first <= 1e-6 && errors[l].second <= 1e-6))
          fail(s, pa.line, assemblyLabel(s, k) + ": joints: the loop closed by docking " +
                               a.describe(a.connections[tree.loops[l].connection]) + " opens by " +
                               formatNumber(errors[l].first * 1e3, 3) + " mm at these joint angles");
    }
  }
  checkCollisions(s);
}

// ---------------------------------------------------------------------------------------------- reading

namespace {

std::shared_ptr<const ModuleSpec> readModule(const YamlReader& r, const YAML::Node& root,
                                             const SceneLoadOptions& options) {
  if (!root["module"].IsDefined()) return options.default_spec ? options.default_spec : builtinSpecPtr();
  std::filesystem::path p = r.toString(root["module"], "module");
  if (p.is_relative()) p = std::filesystem::path(r.source()).parent_path() / p;
  try {
    return std::make_shared<const ModuleSpec>(loadModuleSpec(p.string()));
  } catch (const InputError& e) {
    r.fail(root["module"], std::string("module: ") + e.what());
  }
}

Obstacle readObstacle(const YamlReader& r, const YAML::Node& n, size_t k) {
  const std::string what = "obstacles[" + std::to_string(k) + "]";
  r.checkKeys(n, what, {"name", "center", "size", "yaw"});
  Obstacle o;
  o.line = YamlReader::lineOf(n);
  o.name = n["name"].IsDefined() ? r.toString(n["name"], what + ".name") : "obstacle" + std::to_string(k + 1);
  o.center = r.toVec3(r.require(n, "center", what), what + ".center");
  const YAML::Node size = r.require(n, "size", what);
  o.size = r.toVec3(size, what + ".size");
  for (int i = 0; i < 3; ++i)
    if (!(o.size[i] > 0))
      r.fail(size, what + ".size: expected three positive edge lengths, got [" + formatNumber(o.size.x()) + ", " +
                       formatNumber(o.size.y()) + ", " + formatNumber(o.size.z()) + "]");
  if (n["yaw"].IsDefined()) o.yaw = r.toDouble(n["yaw"], what + ".yaw");
  return o;
}

void readJoints(const YamlReader& r, const YAML::Node& n, const std::string& what, const ModuleSpec& spec,
                PlacedAssembly& pa) {
  const Assembly& a = pa.assembly;
  pa.alpha = Eigen::VectorXd::Zero(a.size());
  auto angle = [&](const YAML::Node& v, const std::string& label) {
    const double q = r.toDouble(v, label);
    if (q < spec.joint.lower || q > spec.joint.upper)
      r.fail(v, label + ": " + formatNumber(q) + " rad is outside the joint limits [" +
                    formatNumber(spec.joint.lower, 4) + ", " + formatNumber(spec.joint.upper, 4) + "] rad");
    return q;
  };
  if (n.IsNull()) return;
  if (n.IsSequence()) {
    if (n.size() != static_cast<size_t>(a.size()))
      r.fail(n, what + ": expected " + std::to_string(a.size()) + " angles (one per module, in the assembly's order), got " +
                    std::to_string(n.size()));
    for (size_t i = 0; i < n.size(); ++i)
      pa.alpha[static_cast<Eigen::Index>(i)] = angle(n[i], what + "[" + std::to_string(i) + "] ('" + messageValue(a.ids[i]) + "')");
    return;
  }
  if (n.IsMap()) {
    std::map<std::string, int> given;
    for (const auto& kv : n) {
      const std::string id = r.toString(kv.first, what + " key");
      const int i = a.indexOf(id);
      if (i < 0)
        r.fail(kv.first, what + ": unknown module id '" + messageValue(id) + "' (not in assembly '" +
                             messageValue(a.name) + "')");
      if (!given.emplace(id, i).second) r.fail(kv.first, what + ": module id '" + messageValue(id) + "' given twice");
      pa.alpha[i] = angle(kv.second, what + "." + messageValue(id));
    }
    return;
  }
  r.fail(n, what + ": expected a list of angles (rad, assembly order) or a mapping {module id: angle}, got " +
                YamlReader::describe(n));
}

PlacedAssembly readPlaced(const YamlReader& r, const YAML::Node& n, size_t k, const std::shared_ptr<const ModuleSpec>& spec) {
  const std::string what = "assemblies[" + std::to_string(k) + "]";
  r.checkKeys(n, what, {"file", "assembly", "pose", "joints"});
  PlacedAssembly pa;
  pa.line = YamlReader::lineOf(n);
  const bool has_file = n["file"].IsDefined(), has_inline = n["assembly"].IsDefined();
  if (has_file == has_inline)
    r.fail(n, what + ": expected exactly one of 'file' (an assembly file) or 'assembly' (an inline assembly), got " +
                  (has_file ? "both" : "neither"));
  AssemblyLoadOptions aopt;
  aopt.default_spec = spec;
  if (has_file) {
    std::filesystem::path p = r.toString(n["file"], what + ".file");
    if (p.is_relative()) p = std::filesystem::path(r.source()).parent_path() / p;
    try {
      pa.assembly = loadAssembly(p.string(), aopt);
    } catch (const InputError& e) {
      r.fail(n["file"], what + ".file: " + e.what());
    }
  } else {
    const YAML::Node body = n["assembly"];
    std::string name = "assembly" + std::to_string(k + 1);
    // yaml-cpp throws on the type of a missing key's node: test IsDefined() first.
    if (body.IsMap() && body["modules"].IsDefined() && body["modules"].IsSequence() && body["modules"].size() > 0 &&
        body["modules"][0].IsScalar() && !nameProblem(body["modules"][0].Scalar()))
      name = body["modules"][0].Scalar();
    try {
      pa.assembly = detail::parseAssemblyNode(r, body, name, aopt);
    } catch (const InputError& e) {
      if (e.line() > 0) throw;
      // Whole-assembly problems (disconnected, ...) have no line of their own: the entry's.
      const std::string prefix = r.source() + ": ";
      std::string message = e.what();
      if (message.rfind(prefix, 0) == 0) message = message.substr(prefix.size());
      r.fail(body, what + ".assembly: " + message);
    }
  }
  if (n["pose"].IsDefined()) {
    const YAML::Node pose = n["pose"];
    r.checkKeys(pose, what + ".pose", {"x", "y", "yaw"});
    if (pose["x"].IsDefined()) pa.x = r.toDouble(pose["x"], what + ".pose.x");
    if (pose["y"].IsDefined()) pa.y = r.toDouble(pose["y"], what + ".pose.y");
    if (pose["yaw"].IsDefined()) pa.yaw = r.toDouble(pose["yaw"], what + ".pose.yaw");
  }
  if (n["joints"].IsDefined()) {
    readJoints(r, n["joints"], what + ".joints", *pa.assembly.spec, pa);
  } else {
    pa.alpha = Eigen::VectorXd::Zero(pa.assembly.size());
  }
  return pa;
}

}  // namespace

Scene parseScene(const std::string& text, const std::string& source, const SceneLoadOptions& options) {
  const YamlReader r(source);
  const YAML::Node root = r.parse(text);
  std::vector<std::string> keys = {"name", "module", "floor", "obstacles", "assemblies"};
  keys.insert(keys.end(), options.extra_keys.begin(), options.extra_keys.end());
  r.checkKeys(root, "scene", keys);
  Scene s;
  s.source = source;
  if (root["name"].IsDefined()) {
    s.name = r.toString(root["name"], "name");
  } else {
    const std::string stem = std::filesystem::path(source).stem().string();
    s.name = stem.empty() ? "scene" : nameProblem(stem) ? printable(stem) : stem;
  }
  s.spec = readModule(r, root, options);

  if (root["floor"].IsDefined()) {
    const YAML::Node floor = root["floor"];
    r.checkKeys(floor, "floor", {"size"});
    if (floor["size"].IsDefined()) {
      const YAML::Node size = floor["size"];
      if (!size.IsSequence() || size.size() != 2)
        r.fail(size, "floor.size: expected a list of 2 numbers [size_x, size_y] (m), got " + YamlReader::describe(size));
      s.floor.size_x = r.positive(size[0], "floor.size[0]");
      s.floor.size_y = r.positive(size[1], "floor.size[1]");
    }
  }

  if (root["obstacles"].IsDefined() && !root["obstacles"].IsNull()) {
    const YAML::Node obs = root["obstacles"];
    if (!obs.IsSequence()) r.fail(obs, "obstacles: expected a list, got " + YamlReader::describe(obs));
    for (size_t k = 0; k < obs.size(); ++k) s.obstacles.push_back(readObstacle(r, obs[k], k));
  }

  const YAML::Node list = r.require(root, "assemblies", "scene");
  if (!list.IsSequence() || list.size() == 0)
    r.fail(list, "assemblies: expected a non-empty list of assemblies, got " +
                     (list.IsSequence() ? std::string("an empty list") : YamlReader::describe(list)));
  if (list.size() > static_cast<size_t>(kMaxAssemblyModules))
    r.fail(list, "assemblies: " + std::to_string(list.size()) + " entries, more than the limit of " +
                     std::to_string(kMaxAssemblyModules) + " modules");
  for (size_t k = 0; k < list.size(); ++k) s.assemblies.push_back(readPlaced(r, list[k], k, s.spec));
  finalizeScene(s);
  return s;
}

Scene loadScene(const std::string& path, const SceneLoadOptions& options) {
  return parseScene(readInputFile(path, "scene file", kMaxYamlFileBytes), path, options);
}

bool isSceneText(const std::string& text) {
  // Without the word (or an escape that could spell it) there is no such key: skip parsing a large assembly
  // file twice (m2r validate reads it once more as an assembly).
  if (text.find("assemblies") == std::string::npos && text.find('\\') == std::string::npos) return false;
  try {
    const YAML::Node root = YAML::Load(text);
    return root.IsMap() && root["assemblies"].IsDefined();
  } catch (const YAML::Exception&) {
    return false;
  }
}

Scene loadSceneOrAssembly(const std::string& path, const SceneLoadOptions& options) {
  const std::string text = readInputFile(path, "scene or assembly file", kMaxYamlFileBytes);
  if (isSceneText(text)) return parseScene(text, path, options);
  AssemblyLoadOptions aopt;
  aopt.default_spec = options.default_spec;
  Scene s;
  s.source = path;
  PlacedAssembly pa;
  pa.assembly = parseAssembly(text, path, aopt);
  if (pa.assembly.support == AssemblySupport::Base)
    throw InputError(path, 0, "support: base (held by its base module) cannot be a start or a goal: the planner's "
                              "assemblies rest on the floor");
  s.name = pa.assembly.name;
  s.spec = pa.assembly.spec;
  s.assemblies.push_back(std::move(pa));
  finalizeScene(s);
  return s;
}

// ---------------------------------------------------------------------------------------------- writing

namespace {

// The assembly as its file would read inside the scene: base_pose holds R_file only (the scene's pose
// places it).
Assembly asWritten(const PlacedAssembly& pa) {
  Assembly a = pa.assembly;
  a.T_world_base = Eigen::Isometry3d::Identity();
  a.T_world_base.linear() = pa.R_file ? *pa.R_file : pa.assembly.T_world_base.linear();
  return a;
}

std::string moduleReference(const Scene& s) {
  if (!s.spec || s.spec.get() == &defaultModuleSpec() || s.spec->source == defaultModuleSpec().source) return "";
  std::error_code ec;
  const auto p = std::filesystem::absolute(s.spec->source, ec);
  return ec ? s.spec->source : p.string();
}

}  // namespace

std::string sceneToYaml(const Scene& s) {
  YAML::Emitter out;
  auto num = [&out](double v) { out << formatNumber(v + 0.0); };
  out << YAML::BeginMap;
  if (!s.name.empty()) out << YAML::Key << "name" << YAML::Value << s.name;
  if (const std::string m = moduleReference(s); !m.empty()) out << YAML::Key << "module" << YAML::Value << m;
  out << YAML::Key << "floor" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "size" << YAML::Value
      << YAML::Flow << YAML::BeginSeq;
  num(s.floor.size_x);
  num(s.floor.size_y);
  out << YAML::EndSeq << YAML::EndMap;
  if (!s.obstacles.empty()) {
    out << YAML::Key << "obstacles" << YAML::Value << YAML::BeginSeq;
    for (const Obstacle& o : s.obstacles) {
      out << YAML::Flow << YAML::BeginMap << YAML::Key << "name" << YAML::Value << o.name;
      for (const auto& [key, v] : {std::pair{"center", o.center}, std::pair{"size", o.size}}) {
        out << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq;
        for (int i = 0; i < 3; ++i) num(v[i]);
        out << YAML::EndSeq;
      }
      out << YAML::Key << "yaw" << YAML::Value;
      num(o.yaw);
      out << YAML::EndMap;
    }
    out << YAML::EndSeq;
  }
  out << YAML::Key << "assemblies" << YAML::Value << YAML::BeginSeq;
  for (const PlacedAssembly& pa : s.assemblies) {
    out << YAML::BeginMap;
    out << YAML::Key << "assembly" << YAML::Value << YAML::Load(assemblyToYaml(asWritten(pa)));
    out << YAML::Key << "pose" << YAML::Value << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "x" << YAML::Value;
    num(pa.x);
    out << YAML::Key << "y" << YAML::Value;
    num(pa.y);
    out << YAML::Key << "yaw" << YAML::Value;
    num(pa.yaw);
    out << YAML::EndMap;
    out << YAML::Key << "joints" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (int i = 0; i < pa.alpha.size(); ++i) num(pa.alpha[i]);
    out << YAML::EndSeq << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

std::string sceneToJson(const Scene& s) {
  nlohmann::ordered_json j;
  if (!s.name.empty()) j["name"] = s.name;
  if (const std::string m = moduleReference(s); !m.empty()) j["module"] = m;
  j["floor"] = {{"size", {s.floor.size_x, s.floor.size_y}}};
  if (!s.obstacles.empty()) {
    j["obstacles"] = nlohmann::ordered_json::array();
    for (const Obstacle& o : s.obstacles)
      j["obstacles"].push_back({{"name", o.name},
                                {"center", {o.center.x(), o.center.y(), o.center.z()}},
                                {"size", {o.size.x(), o.size.y(), o.size.z()}},
                                {"yaw", o.yaw}});
  }
  j["assemblies"] = nlohmann::ordered_json::array();
  for (const PlacedAssembly& pa : s.assemblies) {
    nlohmann::ordered_json e;
    e["assembly"] = nlohmann::ordered_json::parse(assemblyToJson(asWritten(pa)));
    e["pose"] = {{"x", pa.x}, {"y", pa.y}, {"yaw", pa.yaw}};
    e["joints"] = std::vector<double>(pa.alpha.data(), pa.alpha.data() + pa.alpha.size());
    j["assemblies"].push_back(e);
  }
  return j.dump();
}

}  // namespace m2r::planner
