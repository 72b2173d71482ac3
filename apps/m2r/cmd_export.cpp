// m2r export FILE --format urdf|mjcf -o OUT
#include <iostream>

#include "cli_common.hpp"
#include "m2r/topology/export_mjcf.hpp"
#include "m2r/topology/export_urdf.hpp"

namespace m2r::cli {

void addExportCommand(CLI::App& app, int& exit_code) {
  auto* sub = app.add_subcommand("export", "Write an assembly as URDF (trees) or MJCF (trees, and loops with one weld per closing dock)");
  auto args = std::make_shared<AssemblyArgs>();
  auto format = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  addAssemblyArgs(sub, *args);
  sub->add_option("--format", *format, "Output format")->required()->check(CLI::IsMember({"urdf", "mjcf"}));
  sub->add_option("-o,--output", *out, "Output file (written atomically)")->required();
  sub->callback([args, format, out, &exit_code] {
    checkOutputPath(*out, "-o");
    const Assembly a = loadAssemblyArg(*args);
    const KinematicTree tree = buildKinematicTree(a);
    const std::string text = *format == "urdf" ? exportUrdf(tree) : exportMjcf(tree);
    writeFileAtomic(*out, text);
    std::cout << "wrote " << *out << " (" << *format << ", " << tree.numJoints() << " joints, "
              << tree.numBodies() << " links)\n";
    exit_code = 0;
  });
}

}  // namespace m2r::cli
