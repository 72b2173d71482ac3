#pragma once
// Shared pieces of the m2r command-line tool: argument parsing, loading, atomic file output, JSON.
#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <functional>
#include <ostream>
#include <string>

#include "m2r/topology/assembly.hpp"

namespace m2r::cli {

using Json = nlohmann::ordered_json;

/// Options every command that reads an assembly shares.
struct AssemblyArgs {
  std::string file;
  std::string module_file;  ///< --module: module type for files that name none
};
/// Adds the positional FILE and --module to a subcommand.
void addAssemblyArgs(CLI::App* sub, AssemblyArgs& args);
/// Loads and validates the assembly (InputError on bad input).
Assembly loadAssemblyArg(const AssemblyArgs& args);

/// Parses "a1,a2,..." given to `flag`; `expected` < 0 accepts any length. Throws InputError naming the flag
/// and the offending value.
Eigen::VectorXd parseVector(const std::string& text, const std::string& flag, int expected);

/// Writes `content` to `path` through a temporary file in the same folder and a rename, so that a reader
/// never sees a half-written file. Creates missing parent folders. Throws InputError naming the path and
/// the system's reason if it cannot write (a folder in the way, a path under a regular file, a name too
/// long, no permission, disk full). Every file m2r writes goes through here.
void writeFileAtomic(const std::string& path, const std::string& content);
/// Same, for content too large to hold at once: `write` streams it into the temporary file. If `write`
/// throws, the temporary file is removed and the target left as it was.
void writeFileAtomic(const std::string& path, const std::function<void(std::ostream&)>& write);

/// Pose as a 4x4 row-major nested array.
Json poseJson(const Eigen::Isometry3d& T);
Json vectorJson(const Eigen::VectorXd& v);
Json matrixJson(const Eigen::MatrixXd& m);

/// Prints JSON on stdout: one compact line (pipe through `jq` to read it), full double precision.
void printJson(const Json& j);

/// Registration of every subcommand; each returns its exit code through `exit_code`.
void addValidateCommand(CLI::App& app, int& exit_code);
void addKinematicsCommand(CLI::App& app, int& exit_code);
void addExportCommand(CLI::App& app, int& exit_code);
void addDrawCommand(CLI::App& app, int& exit_code);
// dynamics (docs/dynamics.md)
void addModelCommand(CLI::App& app, int& exit_code);
void addCheckCommand(CLI::App& app, int& exit_code);
void addBenchCommand(CLI::App& app, int& exit_code);
void addPaperCommand(CLI::App& app, int& exit_code);
// topology enumeration (docs/enumeration.md)
void addEnumerateCommand(CLI::App& app, int& exit_code);

}  // namespace m2r::cli
