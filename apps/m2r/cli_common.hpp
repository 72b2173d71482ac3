#pragma once
// Shared pieces of the m2r command-line tool: argument parsing, loading, atomic file output, JSON.
#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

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

/// Refuses, before any work, an output path whose existing target is not a regular file: a device, a FIFO,
/// a socket or a directory (InputError naming `flag` and the path, "not a regular file"; exit 2). A symbolic
/// link is followed: a link to a regular file is accepted and writeFileAtomic() replaces the link's target
/// (the link stays); a link to anything else is refused like its target; a dangling link is replaced by the
/// written file. A missing path is accepted (the writer creates it and its folders).
void checkOutputPath(const std::string& path, const std::string& flag);
/// The same for an output folder and the files a command writes into it: `dir`, if it exists, must be a
/// folder (or a link to one), and each of `files` inside it passes checkOutputPath().
void checkOutputFolder(const std::string& dir, const std::string& flag, const std::vector<std::string>& files);

/// Writes `content` to `path` through a temporary file in the same folder and a rename, so that a reader
/// never sees a half-written file. Creates missing parent folders. Throws InputError naming the path and
/// the system's reason if it cannot write (a folder in the way, a path under a regular file, a name too
/// long, no permission, disk full) or if the existing target is not a regular file (checkOutputPath()).
/// Every file m2r writes goes through here.
void writeFileAtomic(const std::string& path, const std::string& content);
/// Same, for content too large to hold at once: `write` streams it into the temporary file. If `write`
/// throws, the temporary file is removed and the target left as it was.
void writeFileAtomic(const std::string& path, const std::function<void(std::ostream&)>& write);

/// CLI11 checks for options that take one number: CLI11's own (PositiveNumber, Range) let "nan" and "inf"
/// through, these read the text with parseNumber(), so non-finite values, overflow and trailing characters
/// are a parse error (exit 2 naming the flag and the value). Every floating-point option uses one of them.
CLI::Validator finiteNumber();
/// A finite number > 0.
CLI::Validator positiveFiniteNumber();
/// A finite number in [lo, hi] (a sampling resolution, say: below lo the sample count would not fit an int).
CLI::Validator numberInRange(double lo, double hi);
/// A non-empty value: for file and folder options, where an empty value would silently mean "not given".
CLI::Validator nonEmptyText();
/// A seed: a decimal integer in 0..2^64-1 (CLI11 alone would wrap "-3" round to 2^64 - 3).
CLI::Validator seedNumber();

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
// the independent replay of a plan (docs/planner.md, "Replay")
void addReplayCommand(CLI::App& app, int& exit_code);
// reconfiguration planning (docs/planner.md): m2r plan, m2r docks (cmd_plan.cpp)
void addPlanCommand(CLI::App& app, int& exit_code);
void addDocksCommand(CLI::App& app, int& exit_code);
// cmd_simulate.cpp: m2r simulate (the swarm simulator).
void addSimulateCommand(CLI::App& app, int& exit_code);
// the swarm simulator's world files (docs/world-format.md): m2r world (cmd_world.cpp)
void addWorldCommand(CLI::App& app, int& exit_code);
// the 3-D viewer's page (docs/viewer.md): m2r view (cmd_view.cpp)
void addViewCommand(CLI::App& app, int& exit_code);

}  // namespace m2r::cli
