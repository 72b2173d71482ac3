// m2r validate FILE: a short summary of a valid assembly, or the first problem found (exit 2).
#include <iostream>

#include "cli_common.hpp"
#include "m2r/topology/kinematic_tree.hpp"

namespace m2r::cli {

void addValidateCommand(CLI::App& app, int& exit_code) {
  auto* sub = app.add_subcommand("validate", "Check an assembly file and print a short summary");
  auto args = std::make_shared<AssemblyArgs>();
  auto json = std::make_shared<bool>(false);
  addAssemblyArgs(sub, *args);
  sub->add_flag("--json", *json, "Print the summary as JSON");
  sub->callback([args, json, &exit_code] {
    const Assembly a = loadAssemblyArg(*args);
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
