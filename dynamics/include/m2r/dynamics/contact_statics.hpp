#pragma once
// Contact statics on the floor: the torques the motors must hold when the assembly rests on the floor
// (docs/statics.md, "Contact statics").
//
// The assembly is rested on the floor (restOnFloor(), topology/floor_contact.hpp). Unknowns: one force
// f_k = [f_x, f_y, f_z] (world frame, floor on robot) per contact k, with f_z >= 0 and the 4-face friction
// pyramid |f_x| <= mu_k f_z, |f_y| <= mu_k f_z; one free wrench per loop-closing dock (Model::loops); the joint
// torques τ. Equilibrium of the free-floating assembly with its base at rest: the wrench the world would
// have to apply to the root (RNEA's F[0] with every contact force and loop wrench as an external wrench) is
// zero, and τ is RNEA's joint torque with those wrenches. The load ratio
//   s* = min over admissible forces of max_i |τ_i| / rating_i
// is a linear program, solved with CLP (coinor-libclp). Feasible iff stable and s* <= 1.
#include <limits>
#include <memory>
#include <vector>

#include "m2r/dynamics/data.hpp"
#include "m2r/dynamics/trajectory.hpp"
#include "m2r/topology/floor_contact.hpp"

namespace m2r::dynamics {

struct ContactStaticsRequest {
  Eigen::Vector3d gravity = kStandardGravity;  ///< world frame, m/s²
  RestOnFloorRequest rest;                     ///< contact tolerance and stability margin
  /// Motor rating per module, N m; empty: model.effort.
  Eigen::VectorXd rating;
  /// When only the verdict matters: a stable rest whose joints carry, within their ratings, the torques of
  /// one admissible equilibrium tried first (vertical forces spread linearly over the supporting contacts,
  /// docs/statics.md, "A certificate before the LP") is Feasible without the LP. `load_ratio`, `tau`,
  /// `forces` and `binding_joint` are then that equilibrium's: a load ratio <= 1 that may exceed s*.
  /// Every other answer is the LP's, exactly as without it.
  bool verdict_only = false;
};

enum class ContactStaticsStatus {
  Feasible,       ///< stable and s* <= 1
  Overloaded,     ///< stable, an equilibrium exists, but s* > 1
  Unstable,       ///< rest.stable is false (tips, degenerate support or no geometry); load ratio still reported
                  ///< when an equilibrium exists
  NoEquilibrium,  ///< no admissible contact forces balance the assembly (the LP is infeasible)
};

/// A short lower-case name: "feasible", "overloaded", "unstable", "no equilibrium".
const char* toString(ContactStaticsStatus status);

struct ContactForce {
  FloorContact contact;                                   ///< body, world point, mu (from restOnFloor())
  Eigen::Vector3d force_world = Eigen::Vector3d::Zero();  ///< floor on robot, N
};

struct ContactStaticsResult {
  ContactStaticsStatus status = ContactStaticsStatus::NoEquilibrium;
  bool feasible = false;       ///< status == Feasible
  bool stable = false;         ///< rest.stable
  RestOnFloorResult rest;      ///< the resting pose and contact set
  /// s*, +infinity for NoEquilibrium.
  double load_ratio = std::numeric_limits<double>::infinity();
  /// Module index attaining max |τ_i| / rating_i (-1 without equilibrium). Of several joints at s* (to the
  /// LP's tolerance, 1e-10 relative), the one whose bound limits s* most (largest weight in the LP's dual);
  /// at s* = 0 the first joint at the maximum.
  int binding_joint = -1;
  Eigen::VectorXd tau;         ///< N m, module order (empty without equilibrium)
  Eigen::VectorXd rating;      ///< N m, module order
  Eigen::VectorXd margin;      ///< rating - |tau|, N m
  /// One per rest.contacts entry, same order (zero forces without equilibrium). A contact that is a convex
  /// combination of other contacts of its body on the floor plane (same mu) carries no force: the LP uses
  /// the hull vertices only, which changes no s* (docs/statics.md, "Redundant contacts").
  std::vector<ContactForce> forces;
  std::vector<Vector6d> loop_wrenches; ///< one per Model::loops entry: [f; n] on the active frame, in it
  /// Largest absolute entry of the equilibrium residual of the reported forces: RNEA rerun with them as
  /// external wrenches, max(|root wrench|, |τ_RNEA - tau|), N / N m. 0 without equilibrium.
  double residual = 0;
  /// The verdict came from the equilibrium tried before the LP (ContactStaticsRequest::verdict_only):
  /// load_ratio is then that equilibrium's, not s*.
  bool certified = false;
};

/// Workspace: the dynamics Data, the kinematics data and the LP solver, reused across calls (one per thread).
/// After a call `kinematics` holds the rested poses the reported contacts and forces refer to. Like Data it
/// may serve another model of the same size (nq and nbodies); the LP then starts from the basis of the
/// previous call whenever the row count (6 + 2 nq) agrees, which makes trajectories and sweeps fast.
/// Throws std::invalid_argument when the model has no kinematic tree.
struct ContactStaticsData {
  explicit ContactStaticsData(const Model& model);
  ~ContactStaticsData();
  ContactStaticsData(ContactStaticsData&&) noexcept;
  ContactStaticsData& operator=(ContactStaticsData&&) noexcept;

  Data dynamics;
  KinematicsData kinematics;
  struct Solver;                   ///< the LP (CLP), private to contact_statics.cpp
  std::unique_ptr<Solver> solver;
};

/// Rests the assembly on the floor at motor angles q (rad, module order) with the base's attitude of
/// model.T_world_root, and solves the contact statics LP. Expected outcomes are statuses. Throws
/// std::invalid_argument on wrong sizes, a rating that is not positive and finite, non-finite gravity or a
/// workspace made for another size; InputError (naming the assembly file and the dock's line) when q does
/// not close a loop of a loop assembly (closure error > 1e-6); std::runtime_error if CLP stops without a
/// verdict.
ContactStaticsResult contactStatics(const Model& model, ContactStaticsData& data,
                                    const Eigen::Ref<const Eigen::VectorXd>& q,
                                    const ContactStaticsRequest& request = {});

/// The same LP with the joint motion's inertial terms: τ0 from RNEA at (q, q̇, q̈) with the base at rest
/// on the floor (zero base twist and acceleration), i.e. the floating-base inverse dynamics whose base rows
/// must be supplied by the contact forces.
ContactStaticsResult contactDynamics(const Model& model, ContactStaticsData& data,
                                     const Eigen::Ref<const Eigen::VectorXd>& q,
                                     const Eigen::Ref<const Eigen::VectorXd>& qd,
                                     const Eigen::Ref<const Eigen::VectorXd>& qdd,
                                     const ContactStaticsRequest& request = {});

/// contactStatics() (quasi-static, dynamic = false: q only) or contactDynamics() at every sample of a
/// trajectory; the assembly is rested anew at each sample (base attitude kept, contact set recomputed).
struct FloorTrajectoryResult {
  bool feasible = true;           ///< every instant feasible
  double worst_load_ratio = 0;    ///< max over instants of s* (+inf if some instant has no equilibrium)
  int worst_sample = -1;          ///< the instant attaining it (first on ties)
  int first_infeasible = -1;      ///< first instant that is not Feasible, -1 if none
  ContactStaticsResult worst;     ///< the full result at worst_sample
  std::vector<double> t;          ///< s, per sample
  std::vector<double> load_ratio; ///< s* per sample
  std::vector<bool> stable;       ///< per sample
};

FloorTrajectoryResult checkTrajectoryOnFloor(const Model& model, ContactStaticsData& data,
                                             const JointTrajectory& traj, bool dynamic,
                                             const ContactStaticsRequest& request = {});

}  // namespace m2r::dynamics
