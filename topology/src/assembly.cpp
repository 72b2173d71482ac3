#include "m2r/topology/assembly.hpp"

#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/connected_components.hpp>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <yaml-cpp/yaml.h>

#include "dock_traversal.hpp"
#include "m2r/topology/docking.hpp"
#include "m2r/topology/input_file.hpp"
#include "m2r/topology/text.hpp"
#include "assembly_node.hpp"
#include "yaml_reader.hpp"

namespace m2r {

int Assembly::indexOf(const std::string& id) const {
  for (size_t i = 0; i < ids.size(); ++i)
    if (ids[i] == id) return static_cast<int>(i);
  return -1;
}

std::string Assembly::describe(const Connection& c) const {
  return spec->face(spec->activeFace()).name + " of " + ids.at(static_cast<size_t>(c.active)) + " onto " +
         spec->face(c.face).name + " of " + ids.at(static_cast<size_t>(c.passive)) +
         " (orientation " + std::to_string(c.orientation) + ")";
}

namespace {

using ModuleGraph = boost::adjacency_list<boost::vecS, boost::vecS, boost::undirectedS, boost::no_property,
                                          boost::property<boost::edge_index_t, int>>;

std::string vecToString(const Eigen::Vector3d& v) {
  std::ostringstream os;
  os.precision(6);
  os << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]";
  return os.str();
}

[[noreturn]] void failAt(const Assembly& a, int line, const std::string& message) {
  throw InputError(a.source, line, message);
}

// Docks must be legal one by one: known face, passive role, allowed orientation, no face used twice.
void checkConnections(const Assembly& a) {
  const ModuleSpec& spec = *a.spec;
  std::vector<int> active_used(a.ids.size(), -1);
  std::map<std::pair<int, int>, int> passive_used;
  for (size_t k = 0; k < a.connections.size(); ++k) {
    const Connection& c = a.connections[k];
    const int n = a.size();
    if (c.active < 0 || c.active >= n || c.passive < 0 || c.passive >= n)
      failAt(a, c.line, "connection " + std::to_string(k) + ": module index out of range");
    if (c.active == c.passive)
      failAt(a, c.line, "module '" + a.ids[c.active] + "' is docked to itself");
    if (c.face < 0 || c.face >= static_cast<int>(spec.faces.size()) || spec.face(c.face).role != FaceRole::Passive)
      failAt(a, c.line, "connection " + std::to_string(k) + ": face index " + std::to_string(c.face) +
                            " is not a passive face");
    const auto& allowed = spec.face(c.face).orientations;
    if (std::find(allowed.begin(), allowed.end(), c.orientation) == allowed.end()) {
      std::string list;
      for (int o : allowed) list += (list.empty() ? "" : ", ") + std::to_string(o);
      failAt(a, c.line, "orientation " + std::to_string(c.orientation) + " is not allowed on face " +
                            spec.face(c.face).name + " (expected one of " + list + ")");
    }
    if (active_used[c.active] >= 0)
      failAt(a, c.line, "the active face " + spec.face(spec.activeFace()).name + " of '" + a.ids[c.active] +
                            "' is used twice (first on line " +
                            std::to_string(a.connections[active_used[c.active]].line) + ")");
    active_used[c.active] = static_cast<int>(k);
    const auto key = std::make_pair(c.passive, c.face);
    if (auto it = passive_used.find(key); it != passive_used.end())
      failAt(a, c.line, "face " + spec.face(c.face).name + " of '" + a.ids[c.passive] +
                            "' is used twice (first on line " + std::to_string(a.connections[it->second].line) +
                            ")");
    passive_used[key] = static_cast<int>(k);
  }
}

void checkConnected(const Assembly& a) {
  ModuleGraph g(a.ids.size());
  for (size_t k = 0; k < a.connections.size(); ++k)
    boost::add_edge(a.connections[k].active, a.connections[k].passive, static_cast<int>(k), g);
  std::vector<int> component(a.ids.size());
  const int count = boost::connected_components(g, component.data());
  if (count <= 1) return;
  std::string cut;
  int shown = 0;
  for (size_t i = 0; i < a.ids.size(); ++i)
    if (component[i] != component[a.base]) {
      if (shown++ < 8) cut += (cut.empty() ? "" : ", ") + a.ids[i];
    }
  if (shown > 8) cut += ", ...";
  throw InputError(a.source, 0,
                   "the assembly is disconnected: " + std::to_string(count) + " separate parts; not connected to '" +
                       a.ids[a.base] + "': " + cut);
}

// Depth-first traversal from the base (neighbours in file order): places every module at alpha = 0,
// classifies docks into the spanning tree and loop closures, and checks that each loop closes.
void placeModules(Assembly& a) {
  a.T_base_module0.assign(a.ids.size(), Eigen::Isometry3d::Identity());
  a.tree_connections.clear();
  a.loop_connections.clear();
  detail::traverseDocks(a, a.base, [&a](int m, int k, int other, bool discovers) {
    const Connection& c = a.connections[static_cast<size_t>(k)];
    const Eigen::Isometry3d T_ap = T_active_passive(*a.spec, c.face, c.orientation);
    const Eigen::Isometry3d T_base_other =
        c.active == m ? a.T_base_module0[m] * T_ap : a.T_base_module0[m] * T_ap.inverse();
    if (discovers) {
      a.T_base_module0[other] = T_base_other;
      a.tree_connections.push_back(k);
      return;
    }
    const Eigen::Isometry3d& T_have = a.T_base_module0[other];
    const double dp = (T_have.translation() - T_base_other.translation()).norm();
    const double dR = (T_have.linear() - T_base_other.linear()).norm();
    if (dp > 1e-9 * a.spec->edge || dR > 1e-9) {
      failAt(a, c.line,
             "the loop closed by docking " + a.describe(c) + " does not meet: the dock would put '" + a.ids[other] +
                 "' at " + vecToString(T_base_other.translation()) + " but the rest of the assembly puts it at " +
                 vecToString(T_have.translation()) + (dp <= 1e-9 * a.spec->edge ? " with a different orientation" : ""));
    }
    a.loop_connections.push_back(k);
  });
}

void checkLattice(Assembly& a) {
  const double l = a.spec->edge;
  a.cells.resize(a.ids.size());
  std::map<std::tuple<int, int, int>, int> occupied;
  // Modules in the order the traversal placed them (the base, then one per tree dock), so that a clash
  // is reported at the dock that moved the second module into the cell.
  std::vector<std::pair<int, int>> order{{a.base, 0}};  // (module, line of the dock that placed it)
  std::vector<bool> placed(a.ids.size(), false);
  placed[a.base] = true;
  for (int k : a.tree_connections) {
    const Connection& c = a.connections[k];
    const int m = placed[c.active] ? c.passive : c.active;
    placed[m] = true;
    order.emplace_back(m, c.line);
  }
  for (const auto& [i, line] : order) {
    const Eigen::Vector3d p = a.T_base_module0[i].translation() / l;
    const Eigen::Vector3i cell(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y())),
                               static_cast<int>(std::lround(p.z())));
    a.cells[i] = cell;
    const auto key = std::make_tuple(cell.x(), cell.y(), cell.z());
    if (auto it = occupied.find(key); it != occupied.end()) {
      failAt(a, line, "modules '" + a.ids[it->second] + "' and '" + a.ids[i] + "' occupy the same lattice cell " +
                          vecToString(cell.cast<double>()) + " (in units of the edge l, base frame)");
    }
    occupied[key] = i;
  }
}

}  // namespace

const char* toString(AssemblySupport support) { return support == AssemblySupport::Base ? "base" : "floor"; }

void finalizeAssembly(Assembly& a) {
  if (!a.spec) throw InputError(a.source, 0, "the assembly has no module type");
  if (a.ids.empty()) throw InputError(a.source, 0, "the assembly has no modules");
  if (a.base < 0 || a.base >= a.size()) throw InputError(a.source, 0, "the base module index is out of range");
  if (a.size() > kMaxAssemblyModules)
    throw InputError(a.source, 0, "the assembly has " + std::to_string(a.size()) + " modules, more than the limit of " +
                                      std::to_string(kMaxAssemblyModules));
  if (!a.T_world_base.matrix().allFinite() || a.T_world_base.translation().norm() > kMaxBaseDistance)
    throw InputError(a.source, 0, "base_pose.xyz: the base is " + formatNumber(a.T_world_base.translation().norm()) +
                                      " m from the world origin, beyond the limit of " + formatNumber(kMaxBaseDistance, 0) +
                                      " m (double precision cannot hold the geometry further out)");
  checkConnections(a);
  checkConnected(a);
  placeModules(a);
  checkLattice(a);
}

Assembly parseAssembly(const std::string& text, const std::string& source, const AssemblyLoadOptions& options) {
  const detail::YamlReader r(source);
  const YAML::Node root = r.parse(text);
  // A file name may hold any bytes, a name must be text (nameProblem): show what is not as \xNN.
  const std::string stem = std::filesystem::path(source).stem().string();
  std::string name = nameProblem(stem) ? printable(stem) : stem;
  if (name.empty()) name = "assembly";
  return detail::parseAssemblyNode(r, root, name, options);
}

Assembly detail::parseAssemblyNode(const YamlReader& r, const YAML::Node& root, const std::string& default_name,
                                   const AssemblyLoadOptions& options) {
  const std::string& source = r.source();
  r.checkKeys(root, "assembly", {"name", "modules", "base", "base_pose", "support", "connections", "module"});
  Assembly a;
  a.source = source;
  a.name = root["name"].IsDefined() ? r.toString(root["name"], "name") : default_name;

  if (root["module"].IsDefined()) {
    std::filesystem::path p = r.toString(root["module"], "module");
    if (p.is_relative()) p = std::filesystem::path(source).parent_path() / p;
    a.spec = std::make_shared<const ModuleSpec>(loadModuleSpec(p.string()));
  } else if (options.default_spec) {
    a.spec = options.default_spec;
  } else {
    a.spec = std::shared_ptr<const ModuleSpec>(&defaultModuleSpec(), [](const ModuleSpec*) {});
  }
  const ModuleSpec& spec = *a.spec;

  const YAML::Node modules = r.require(root, "modules", "assembly");
  if (!modules.IsSequence() || modules.size() == 0)
    r.fail(modules, "modules: expected a non-empty list of module ids, got " + detail::YamlReader::describe(modules));
  if (modules.size() > static_cast<size_t>(kMaxAssemblyModules))
    r.fail(modules, "modules: " + std::to_string(modules.size()) + " modules, more than the limit of " +
                        std::to_string(kMaxAssemblyModules) + " (docs/assembly-format.md, \"Limits\")");
  std::map<std::string, int> index;  // id -> module, so that a large file loads in O(n log n)
  for (size_t i = 0; i < modules.size(); ++i) {
    const std::string id = r.toString(modules[i], "modules[" + std::to_string(i) + "]");
    if (!index.emplace(id, static_cast<int>(i)).second) r.fail(modules[i], "modules: duplicate module id '" + id + "'");
    a.ids.push_back(id);
  }

  auto moduleRef = [&](const YAML::Node& n, const std::string& what) {
    const std::string id = r.toString(n, what);
    const auto it = index.find(id);
    if (it == index.end()) r.fail(n, what + ": unknown module id '" + messageValue(id) + "' (not in modules)");
    return it->second;
  };

  a.base = root["base"].IsDefined() ? moduleRef(root["base"], "base") : 0;

  if (root["base_pose"].IsDefined()) {
    const YAML::Node bp = root["base_pose"];
    r.checkKeys(bp, "base_pose", {"xyz", "rpy"});
    const Eigen::Vector3d xyz =
        bp["xyz"].IsDefined() ? r.toVec3(bp["xyz"], "base_pose.xyz") : Eigen::Vector3d(0, 0, spec.edge / 2);
    if (!(xyz.norm() <= kMaxBaseDistance))
      r.fail(bp["xyz"], "base_pose.xyz: [" + formatNumber(xyz.x()) + ", " + formatNumber(xyz.y()) + ", " +
                            formatNumber(xyz.z()) + "] is " + formatNumber(xyz.norm()) +
                            " m from the world origin, beyond the limit of " + formatNumber(kMaxBaseDistance, 0) +
                            " m (double precision cannot hold the module geometry further out)");
    const Eigen::Vector3d rpy = bp["rpy"].IsDefined() ? r.toVec3(bp["rpy"], "base_pose.rpy") : Eigen::Vector3d::Zero();
    a.T_world_base = poseFromXyzRpy(xyz, rpy);
  } else {
    a.T_world_base = poseFromXyzRpy(Eigen::Vector3d(0, 0, spec.edge / 2), Eigen::Vector3d::Zero());
  }

  if (root["support"].IsDefined()) {
    const std::string support = r.toString(root["support"], "support");
    if (support == "floor") {
      a.support = AssemblySupport::Floor;
    } else if (support == "base") {
      a.support = AssemblySupport::Base;
    } else {
      r.fail(root["support"], "support: unknown value '" + messageValue(support) +
                                  "' (expected floor: resting on the floor, or base: the base module fixed to the world)");
    }
  }

  if (root["connections"].IsDefined() && !root["connections"].IsNull()) {
    const YAML::Node conns = root["connections"];
    if (!conns.IsSequence())
      r.fail(conns, "connections: expected a list, got " + detail::YamlReader::describe(conns));
    for (size_t k = 0; k < conns.size(); ++k) {
      const YAML::Node c = conns[k];
      const std::string what = "connections[" + std::to_string(k) + "]";
      r.checkKeys(c, what, {"active", "passive", "face", "orientation"});
      Connection con;
      con.line = detail::YamlReader::lineOf(c);
      con.active = moduleRef(r.require(c, "active", what), what + ".active");
      con.passive = moduleRef(r.require(c, "passive", what), what + ".passive");
      const YAML::Node face = r.require(c, "face", what);
      const std::string face_name = r.toString(face, what + ".face");
      con.face = spec.faceIndex(face_name);
      std::string passive_list;
      for (const auto& f : spec.faces)
        if (f.role == FaceRole::Passive) passive_list += (passive_list.empty() ? "" : ", ") + f.name;
      if (con.face < 0)
        r.fail(face, what + ".face: unknown face '" + messageValue(face_name) + "' (expected one of " + passive_list + ")");
      if (spec.face(con.face).role != FaceRole::Passive)
        r.fail(face, what + ".face: '" + messageValue(face_name) + "' is the active face; a dock needs a passive face (" +
                         passive_list + ")");
      const YAML::Node o = r.require(c, "orientation", what);
      const long N = r.toInt(o, what + ".orientation");
      const auto& allowed = spec.face(con.face).orientations;
      if (std::find(allowed.begin(), allowed.end(), N) == allowed.end()) {
        std::string list;
        for (int v : allowed) list += (list.empty() ? "" : ", ") + std::to_string(v);
        r.fail(o, what + ".orientation: " + std::to_string(N) + " is not allowed on " + face_name +
                      " (expected one of " + list + ")");
      }
      con.orientation = static_cast<int>(N);
      if (con.active == con.passive) r.fail(c, "module '" + a.ids[con.active] + "' is docked to itself");
      a.connections.push_back(con);
    }
  }
  finalizeAssembly(a);
  return a;
}

Assembly loadAssembly(const std::string& path, const AssemblyLoadOptions& options) {
  return parseAssembly(readInputFile(path, "assembly file", kMaxYamlFileBytes), path, options);
}

namespace {
nlohmann::ordered_json toJsonValue(const Assembly& a) {
  nlohmann::ordered_json j;
  j["name"] = a.name;
  j["modules"] = a.ids;
  j["base"] = a.ids[a.base];
  const Eigen::Vector3d xyz = a.T_world_base.translation();
  const Eigen::Vector3d rpy = rpyFromRotation(a.T_world_base.linear());
  j["base_pose"] = {{"xyz", {xyz.x(), xyz.y(), xyz.z()}}, {"rpy", {rpy.x(), rpy.y(), rpy.z()}}};
  if (a.support != AssemblySupport::Floor) j["support"] = toString(a.support);  // the default is left out
  j["connections"] = nlohmann::ordered_json::array();
  for (const Connection& c : a.connections)
    j["connections"].push_back({{"active", a.ids[c.active]},
                                {"passive", a.ids[c.passive]},
                                {"face", a.spec->face(c.face).name},
                                {"orientation", c.orientation}});
  return j;
}
}  // namespace

std::string assemblyToJson(const Assembly& a) { return toJsonValue(a).dump(); }

std::string assemblyToYaml(const Assembly& a) {
  const Eigen::Vector3d xyz = a.T_world_base.translation();
  const Eigen::Vector3d rpy = rpyFromRotation(a.T_world_base.linear());
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  auto vec = [&out](const Eigen::Vector3d& v) {
    out << YAML::Flow << YAML::BeginSeq << v.x() + 0.0 << v.y() + 0.0 << v.z() + 0.0 << YAML::EndSeq;
  };
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << a.name;
  out << YAML::Key << "modules" << YAML::Value << YAML::Flow << a.ids;
  out << YAML::Key << "base" << YAML::Value << a.ids[a.base];
  out << YAML::Key << "base_pose" << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "xyz" << YAML::Value;
  vec(xyz);
  out << YAML::Key << "rpy" << YAML::Value;
  vec(rpy);
  out << YAML::EndMap;
  if (a.support != AssemblySupport::Floor) out << YAML::Key << "support" << YAML::Value << toString(a.support);
  out << YAML::Key << "connections" << YAML::Value << YAML::BeginSeq;
  for (const Connection& c : a.connections)
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "active" << YAML::Value << a.ids[c.active] << YAML::Key
        << "passive" << YAML::Value << a.ids[c.passive] << YAML::Key << "face" << YAML::Value
        << a.spec->face(c.face).name << YAML::Key << "orientation" << YAML::Value << c.orientation << YAML::EndMap;
  out << YAML::EndSeq << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace m2r
