#pragma once
// Shared pieces of the dynamics commands (model, check, bench, paper): the state flags, the model, tables and CSVs.
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "cli_common.hpp"
#include "m2r/dynamics/data.hpp"
#include "m2r/dynamics/feasibility.hpp"

namespace m2r::cli {

/// --q, --qd, --qdd, --gravity as given on the command line.
struct StateArgs {
  std::string q, qd, qdd, gravity;
};
/// Adds --q (and --qd, --qdd when `rates`) and --gravity to a subcommand.
void addStateArgs(CLI::App* sub, StateArgs& args, bool rates);

struct DynamicsState {
  Eigen::VectorXd q, qd, qdd;  ///< module order; omitted vectors are zero
  Eigen::Vector3d gravity;     ///< world frame
};
/// Parses and checks the state (InputError naming the flag): sizes, q within the joint limits.
DynamicsState parseState(const StateArgs& args, const dynamics::Model& model);

/// Throws InputError "<quantity> overflowed: ... (inputs: <cause>)" naming the first non-finite entry of
/// `values` (row, column as joint names when they fit) and `cause`, the inputs that drive it as the user gave
/// them (overflowInputs()): a result that double precision cannot hold is the input's fault and must not
/// reach the output as null or inf.
void requireFinite(const Eigen::MatrixXd& values, const std::string& quantity, const dynamics::Model& model,
                   const std::string& cause);

/// requireFinite() on every quantity of a feasibility result (torques, peaks, margins, speeds) and on its
/// amplitude scale, with the same `cause`.
void requireFiniteFeasibility(const dynamics::FeasibilityResult& r, const dynamics::Model& model,
                              const std::string& cause);

/// The inputs a result depends on, as the user gave them, for requireFinite(): "module file F" when the
/// module type is not the built-in one (its masses and inertias feed every dynamic quantity), then each of
/// `flags` that is set (name, given?), else "assembly file F" when nothing else is left to blame.
std::string overflowInputs(const Assembly& a, const std::vector<std::pair<std::string, bool>>& flags);

/// The dynamic model of a loaded assembly (InputError for loops).
dynamics::Model buildDynamicsModel(const Assembly& a);

/// The "speed:" line of a check: the joint whose peak speed is the largest fraction of its limit, its peak
/// and its limit (rad/s). Callers print it when some joint exceeds its limit.
void printSpeedExcess(std::ostream& os, const dynamics::Model& model, const Eigen::VectorXd& speed_peak,
                      const Eigen::VectorXd& speed_limit);

/// A table with one row per joint (module id first) and one column per named vector.
void printJointTable(std::ostream& os, const dynamics::Model& model,
                     const std::vector<std::pair<std::string, Eigen::VectorXd>>& columns);

/// A time series as CSV: the header line, then one row per instant: t[k], then row k of every block in turn
/// (each block has t.size() rows), with `precision` significant digits.
std::string timeSeriesCsv(const std::vector<std::string>& header, const std::vector<double>& t,
                          const std::vector<const Eigen::MatrixXd*>& blocks, int precision);
/// The header of a torque series: t, tau_<module id> for every joint.
std::vector<std::string> torqueCsvHeader(const dynamics::Model& model);

}  // namespace m2r::cli
