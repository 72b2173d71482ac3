// m2r validate FILE: a short summary of a valid assembly or scene (docs/scene-format.md), or the first problem
// found (exit 2).
#include <iostream>

#include "cli_common.hpp"
#include "floor_cli.hpp"
#include "m2r/planner/scene.hpp"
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

void printScene(const planner::Scene& scene, bool json) {
  std::vector<PlacedSummary> parts;
  for (const auto& pa : scene.assemblies) parts.push_back(summarize(pa));
  if (json) {
    Json j;
    j["name"] = scene.name;
    j["valid"] = true;
    j["kind"] = "scene";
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
    printJson(j);
    return;
  }
  std::cout << scene.source << ": valid scene '" << scene.name << "'\n"
            << "  module type: " << scene.spec->name << "\n"
            << "  floor:       " << formatNumber(scene.floor.size_x) << " x " << formatNumber(scene.floor.size_y)
            << " m, " << scene.obstacles.size() << " obstacle" << (scene.obstacles.size() == 1 ? "" : "s");
  for (size_t k = 0; k < scene.obstacles.size(); ++k) std::cout << (k ? ", " : ": ") << scene.obstacles[k].name;
  std::cout << "\n  assemblies:  " << scene.assemblies.size() << " (" << scene.moduleCount() << " modules)\n";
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
