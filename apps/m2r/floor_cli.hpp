#pragma once
// Shared pieces of the commands that rest an assembly on the floor (check, kinematics, draw):
// the --support flag, the floor model, the contacts as JSON (docs/statics.md).
#include <cmath>
#include <string>

#include "cli_common.hpp"
#include "m2r/dynamics/contact_statics.hpp"
#include "m2r/topology/floor_contact.hpp"

namespace m2r::cli {

/// Adds --support base|floor to a subcommand (an unknown value is exit 2 naming the flag and the values).
CLI::Option* addSupportArg(CLI::App* sub, std::string& support, const std::string& description);

/// The support in use: the flag's value if given, else the assembly file's `support` key.
AssemblySupport resolveSupport(const std::string& flag, const Assembly& a);

/// The dynamic model for the floor statics: the spanning tree's model and its loop-closing docks (the
/// contact LP takes each loop's wrench as free unknowns, so rings are welcome).
dynamics::Model buildFloorModel(const Assembly& a);

/// For a loop assembly: throws InputError naming `flag` when the loops do not close at motor angles q
/// (a ring's joints are coupled: only joint vectors that keep every closing dock docked are states of it).
/// `at` says which instant ("" for a single joint vector). Trees pass.
void requireClosedLoops(const dynamics::Model& model, const Eigen::VectorXd& q, const std::string& flag,
                        const std::string& at);

/// One contact as JSON: "body" (index into `m2r kinematics`' "bodies", KinematicTree::bodies), "frame"
/// ("m1.a"), "feature" ("wheel driven_left", "box body corner 3"), "point" (world, m), "mu".
Json floorContactJson(const KinematicTree& tree, const FloorContact& c);

/// True when the contact LP found admissible forces (s*, τ and the forces are reported): not only for the
/// statuses Feasible and Overloaded, also for Unstable when an equilibrium exists.
inline bool hasEquilibrium(const dynamics::ContactStaticsResult& r, int nq) {
  return std::isfinite(r.load_ratio) && r.tau.size() == nq;
}

/// [x, y, z]
Json vec3Json(const Eigen::Vector3d& v);

/// A number that may be +-inf or nan as JSON: null then.
Json finiteOrNull(double v);

}  // namespace m2r::cli
