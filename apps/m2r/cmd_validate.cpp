// m2r validate FILE: a short summary of a valid assembly, scene (docs/scene-format.md) or world
// (docs/world-format.md: the scene plus the simulation settings, noise, faults and goal), or the first problem
// found (exit 2).
#include <iostream>

#include "cli_common.hpp"
#include "floor_cli.hpp"
#include "m2r/planner/scene.hpp"
#include "m2r/swarm/world.hpp"
#include "m2r/topology/input_file.hpp"
#include "m2r/topology/kinematic_tree.hpp"
#include "m2r/topology/text.hpp"

namespace m2r::cli {

namespace {

// One assembly of a scene: ids, docks, structure, how it rests and what its motors hold there.
struct PlacedSummary {
  const planner::PlacedAssembly* placed = nullptr;
  dynamics::ContactStaticsResult statics;
};

PlacedSummary summarize(const planner::PlacedAssembly& pa) {
  PlacedSummary s;
  s.placed = &pa;
  const dynamics::Model model = buildFloorModel(pa.assembly);
  dynamics::ContactStaticsData data(model);
  s.statics = dynamics::contactStatics(model, data, pa.alpha);
  return s;
}

std::string idList(const Assembly& a) {
  std::string out;
  for (const auto& id : a.ids) out += (out.empty() ? "" : ", ") + id;
  return out;
}

std::string optionalNumber(const std::optional<double>& v, const std::string& unit) {
  return v ? formatNumber(*v, 6) + unit : std::string("module default");
}

Json worldJson(const swarm::World& w) {
  Json j;
  const swarm::SimSettings& s = w.simulation;
  j["simulation"] = {{"time_step", s.time_step},
                     {"seed", s.seed},
                     {"duration", s.duration},
                     {"record_rate", s.record_rate},
                     {"behaviour", swarm::toString(s.behaviour)}};
  auto opt = [](const std::optional<double>& v) { return v ? Json(*v) : Json(nullptr); };
  j["noise"] = {{"ultrasonic", opt(w.noise.ultrasonic)},
                {"infrared_bearing", opt(w.noise.infrared_bearing)},
                {"infrared_intensity", opt(w.noise.infrared_intensity)}};
  Json deaths = Json::array();
  for (const auto& d : w.faults.deaths) deaths.push_back({{"module", d.module}, {"time", d.time}});
  j["faults"] = {{"dock_failure", w.faults.dock_failure}, {"sensor_dropout", w.faults.sensor_dropout}, {"deaths", deaths}};
  switch (w.goal.kind) {
    case swarm::GoalSpec::Kind::None: j["goal"] = {{"kind", "none"}}; break;
    case swarm::GoalSpec::Kind::Scene:
      j["goal"] = {{"kind", "scene"},
                   {"name", w.goal.scene.name},
                   {"assemblies", static_cast<int>(w.goal.scene.assemblies.size())},
                   {"modules", w.goal.scene.moduleCount()}};
      break;
    case swarm::GoalSpec::Kind::Copies:
      j["goal"] = {{"kind", "copies"},
                   {"assembly", w.goal.assembly.name},
                   {"count", w.goal.count},
                   {"modules", w.goal.count * w.goal.assembly.size()}};
      break;
  }
  return j;
}

void printWorldSettings(const swarm::World& w) {
  const swarm::SimSettings& s = w.simulation;
  std::cout << "  simulation:  time step " << formatNumber(s.time_step, 6) << " s, seed " << s.seed << ", duration "
            << formatNumber(s.duration, 3) << " s, record rate " << formatNumber(s.record_rate, 3)
            << " Hz, behaviour " << swarm::toString(s.behaviour) << "\n"
            << "  noise:       ultrasonic " << optionalNumber(w.noise.ultrasonic, " m") << ", infrared bearing "
            << optionalNumber(w.noise.infrared_bearing, " rad") << ", infrared intensity "
            << optionalNumber(w.noise.infrared_intensity, "") << "\n"
            << "  faults:      dock failure " << formatNumber(w.faults.dock_failure, 6) << ", sensor dropout "
            << formatNumber(w.faults.sensor_dropout, 6) << ", " << w.faults.deaths.size() << " death"
            << (w.faults.deaths.size() == 1 ? "" : "s");
  for (size_t k = 0; k < w.faults.deaths.size(); ++k)
    std::cout << (k ? ", " : ": ") << w.faults.deaths[k].module << " at " << formatNumber(w.faults.deaths[k].time, 3)
              << " s";
  std::cout << "\n  goal:        ";
  switch (w.goal.kind) {
    case swarm::GoalSpec::Kind::None: std::cout << "none"; break;
    case swarm::GoalSpec::Kind::Scene:
      std::cout << "the configuration of scene '" << w.goal.scene.name << "' (" << w.goal.scene.assemblies.size()
                << " assemblies, " << w.goal.scene.moduleCount() << " modules)";
      break;
    case swarm::GoalSpec::Kind::Copies:
      std::cout << w.goal.count << " cop" << (w.goal.count == 1 ? "y" : "ies") << " of '" << w.goal.assembly.name
                << "' (" << w.goal.assembly.size() << " modules each)";
      break;
  }
  std::cout << "\n";
}

void printScene(const planner::Scene& scene, bool json, const swarm::World* world = nullptr) {
  std::vector<PlacedSummary> parts;
  for (const auto& pa : scene.assemblies) parts.push_back(summarize(pa));
  if (json) {
    Json j;
    j["name"] = scene.name;
    j["valid"] = true;
    j["kind"] = world ? "world" : "scene";
    j["module_type"] = scene.spec->name;
    j["modules"] = scene.moduleCount();
    j["floor"] = {{"size", {scene.floor.size_x, scene.floor.size_y}}};
    j["obstacles"] = Json::array();
    for (const auto& o : scene.obstacles) j["obstacles"].push_back(o.name);
    j["assemblies"] = Json::array();
    for (const PlacedSummary& p : parts) {
      const planner::PlacedAssembly& pa = *p.placed;
      const Assembly& a = pa.assembly;
      const auto& st = p.statics;
      Json e;
      e["name"] = a.name;
      e["ids"] = a.ids;
      e["modules"] = a.size();
      e["docks"] = static_cast<int>(a.connections.size());
      e["structure"] = a.isTree() ? "tree" : "loop";
      e["loops"] = static_cast<int>(a.loop_connections.size());
      e["base"] = a.ids[a.base];
      e["pose"] = {{"x", pa.x}, {"y", pa.y}, {"yaw", pa.yaw}};
      e["joints"] = vectorJson(pa.alpha);
      e["resting"] = {{"status", toString(st.rest.status)},
                      {"stable", st.stable},
                      {"margin", finiteOrNull(st.rest.margin)},
                      {"contacts", static_cast<int>(st.rest.contacts.size())}};
      e["statics"] = {{"status", dynamics::toString(st.status)},
                      {"feasible", st.feasible},
                      {"load_ratio", finiteOrNull(st.load_ratio)},
                      {"binding_joint", st.binding_joint >= 0 ? Json(a.ids[st.binding_joint]) : Json(nullptr)}};
      j["assemblies"].push_back(e);
    }
    if (world) {
      const Json settings = worldJson(*world);
      for (auto it = settings.begin(); it != settings.end(); ++it) j[it.key()] = it.value();
    }
    printJson(j);
    return;
  }
  std::cout << scene.source << ": valid " << (world ? "world" : "scene") << " '" << scene.name << "'\n"
            << "  module type: " << scene.spec->name << "\n"
            << "  floor:       " << formatNumber(scene.floor.size_x) << " x " << formatNumber(scene.floor.size_y)
            << " m, " << scene.obstacles.size() << " obstacle" << (scene.obstacles.size() == 1 ? "" : "s");
  for (size_t k = 0; k < scene.obstacles.size(); ++k) std::cout << (k ? ", " : ": ") << scene.obstacles[k].name;
  std::cout << "\n";
  if (world) printWorldSettings(*world);
  std::cout << "  assemblies:  " << scene.assemblies.size() << " (" << scene.moduleCount() << " modules)\n";
  for (size_t k = 0; k < parts.size(); ++k) {
    const planner::PlacedAssembly& pa = *parts[k].placed;
    const Assembly& a = pa.assembly;
    const auto& st = parts[k].statics;
    std::cout << "  [" << k << "] '" << a.name << "': " << idList(a) << "\n"
              << "      modules:   " << a.size() << ", docks: " << a.connections.size() << ", structure: "
              << (a.isTree() ? std::string("tree")
                             : "loop (" + std::to_string(a.loop_connections.size()) + " closing dock" +
                                   (a.loop_connections.size() > 1 ? "s" : "") + ")")
              << ", base: " << a.ids[a.base] << "\n"
              << "      pose:      x " << formatNumber(pa.x, 4) << " m, y " << formatNumber(pa.y, 4) << " m, yaw "
              << formatNumber(pa.yaw, 4) << " rad\n"
              << "      resting:   " << toString(st.rest.status) << " on " << st.rest.contacts.size()
              << " contacts (margin " << formatNumber(st.rest.margin * 1e3, 1) << " mm)\n"
              << "      statics:   " << dynamics::toString(st.status);
    if (std::isfinite(st.load_ratio))
      std::cout << ", load ratio " << formatNumber(st.load_ratio, 3)
                << (st.binding_joint >= 0 ? " (joint " + a.ids[st.binding_joint] + ")" : std::string());
    std::cout << "\n";
  }
}

}  // namespace

void addValidateCommand(CLI::App& app, int& exit_code) {
  auto* sub = app.add_subcommand("validate", "Check an assembly or scene file and print a short summary");
  auto args = std::make_shared<AssemblyArgs>();
  auto json = std::make_shared<bool>(false);
  addAssemblyArgs(sub, *args);
  sub->add_flag("--json", *json, "Print the summary as JSON");
  sub->callback([args, json, &exit_code] {
    const std::string text = readInputFile(args->file, "assembly or scene file", kMaxYamlFileBytes);
    if (swarm::isWorldText(text)) {
      planner::SceneLoadOptions opt;
      if (!args->module_file.empty())
        opt.default_spec = std::make_shared<const ModuleSpec>(loadModuleSpec(args->module_file));
      const swarm::World world = swarm::parseWorld(text, args->file, opt);
      printScene(world.scene, *json, &world);
      exit_code = 0;
      return;
    }
    if (planner::isSceneText(text)) {
      planner::SceneLoadOptions opt;
      if (!args->module_file.empty())
        opt.default_spec = std::make_shared<const ModuleSpec>(loadModuleSpec(args->module_file));
      printScene(planner::parseScene(text, args->file, opt), *json);
      exit_code = 0;
      return;
    }
    AssemblyLoadOptions aopt;
    if (!args->module_file.empty())
      aopt.default_spec = std::make_shared<const ModuleSpec>(loadModuleSpec(args->module_file));
    const Assembly a = parseAssembly(text, args->file, aopt);
    const KinematicTree tree = buildKinematicTree(a);
    std::string loops;
    for (int k : a.loop_connections) loops += (loops.empty() ? "" : "; ") + a.describe(a.connections[k]);
    if (*json) {
      Json j;
      j["name"] = a.name;
      j["valid"] = true;
      j["modules"] = a.size();
      j["joints"] = tree.numJoints();
      j["link_bodies"] = tree.numBodies();
      j["structure"] = a.isTree() ? "tree" : "loop";
      j["loops"] = static_cast<int>(a.loop_connections.size());
      j["base"] = a.ids[a.base];
      j["module_type"] = a.spec->name;
      printJson(j);
    } else {
      std::cout << a.source << ": valid assembly '" << a.name << "'\n"
                << "  modules:     " << a.size() << " (" << a.spec->name << ")\n"
                << "  joints:      " << tree.numJoints() << "\n"
                << "  link bodies: " << tree.numBodies() << "\n"
                << "  structure:   " << (a.isTree() ? "tree" : "loop (" + std::to_string(a.loop_connections.size()) +
                                                             " closing dock" + (a.loop_connections.size() > 1 ? "s" : "") +
                                                             ": " + loops + ")")
                << "\n"
                << "  base:        " << a.ids[a.base] << "\n";
    }
    exit_code = 0;
  });
}

}  // namespace m2r::cli
