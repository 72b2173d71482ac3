#pragma once
// Free-floating base: the same Model (model.hpp) with the root body free in space instead of fixed at
// model.T_world_root (docs/dynamics.md, "Floating base"). Pinocchio's free-flyer convention:
//
//   configuration   q = [p_world_root (3); quaternion of R_world_root as (x, y, z, w) (4); α (nq)]  7 + nq
//   velocity        v = [v_root (3); ω_root (3); α̇ (nq)]                                        6 + nq
//   acceleration    a = v̇ = [v̇_root; ω̇_root; α̈]                                                  6 + nq
//   forces          τ = [f_root (3); n_root (3); τ_joints (nq)]                                   6 + nq
//
// v_root and ω_root are the root body's twist V_0 = [v; ω] EXPRESSED IN THE ROOT BODY FRAME (v is the
// velocity of the root frame's origin), as the paper's twists; a_root is its time derivative in that frame
// (the root's spatial acceleration in its own frame). [f_root; n_root] is the wrench on the root, in the root
// frame, about its origin: the force dual of the root twist, so that power = τᵀ v. α are motor angles in
// MODULE order, as every joint-space vector of the fixed-base API. model.T_world_root is not used by the
// floating-base functions: the root pose comes from q (floatingConfiguration() builds q from a pose).
//
// The floating-base functions work on a FloatingData (below), not a Data: one FloatingData per thread,
// sized once for a model; they allocate nothing.
#include <vector>

#include "m2r/dynamics/model.hpp"

namespace m2r::dynamics {

struct FloatingData {
  explicit FloatingData(const Model& model);

  // ---- The model this FloatingData was made for ----
  int model_nq = 0;       ///< model.nq at construction
  int model_nbodies = 0;  ///< model.nbodies at construction

  // ---- Results (6 + nq: base first, in the root frame, then joints in MODULE order) ----
  Eigen::VectorXd tau;  ///< rneaFloating(): [f_root; n_root; τ] (N, N m)
  Eigen::MatrixXd M;    ///< crbaFloating(): (6+nq)², symmetric (both triangles); independent of the root pose
  Eigen::VectorXd ddq;  ///< abaFloating(): [v̇_root; ω̇_root; α̈] (m/s², rad/s²)
  Eigen::VectorXd g;    ///< gravityFloating(): rneaFloating(q, 0, 0)
  Eigen::VectorXd nle;  ///< nonLinearEffectsFloating(): rneaFloating(q, v, 0)
  Eigen::MatrixXd J;    ///< jacobianFloating(): 6 x (6+nq), rows [world linear velocity; world angular]

  // ---- Per body (index 0 = root), body frames, from the last call ----
  Eigen::Isometry3d T_world_root = Eigen::Isometry3d::Identity();  ///< root pose read from q
  std::vector<Eigen::Isometry3d> T_parent_body;  ///< pose of body b in its parent
  std::vector<Eigen::Isometry3d> T_root_body;    ///< jacobianFloating(): pose of body b in the root frame
  std::vector<Vector6d> V;                       ///< body twists [v; w]
  std::vector<Vector6d> A;                       ///< body accelerations, gravity included as a base
                                                 ///< acceleration of -g (as in rnea())
  std::vector<Vector6d> F;  ///< rneaFloating(): wrench the joint transmits into body b (body frame); F[0] is
                            ///< the wrench on the root that the motion needs, = the base rows of the result

  // ---- Scratch ----
  std::vector<BodyInertia> Ic;  ///< crbaFloating(): composite inertias (body frame)
  std::vector<Matrix6d> IA;     ///< abaFloating(): articulated inertias
  std::vector<Vector6d> pA;     ///< abaFloating(): bias forces
  std::vector<Vector6d> c;      ///< abaFloating(): velocity-product accelerations
  std::vector<Vector6d> U;      ///< abaFloating(): IA s
  std::vector<double> D, u;     ///< abaFloating()
  std::vector<Vector6d> f_zero; ///< no external wrenches (all zero)
};

/// Throws std::invalid_argument, naming `function`, when `data` was made for a model of another size (as
/// checkData() in data.hpp). Allocates nothing when the sizes agree.
void checkData(const Model& model, const FloatingData& data, const char* function);

/// q = [p_world_root; (x, y, z, w) of R_world_root; alpha] (7 + nq) for a root pose and motor angles
/// (rad, module order). floatingConfiguration(model, model.T_world_root, α) is the fixed base's pose.
/// Throws std::invalid_argument when alpha does not have model.nq entries.
Eigen::VectorXd floatingConfiguration(const Model& model, const Eigen::Isometry3d& T_world_root,
                                      const Eigen::Ref<const Eigen::VectorXd>& alpha);

/// The root pose a floating configuration q (7 + nq) encodes. The position must be finite and the quaternion
/// of unit norm to 1e-6 (it is then normalized); every floating-base function reads q this way and throws
/// std::invalid_argument naming itself and the offending entries otherwise, or when q has the wrong size.
Eigen::Isometry3d floatingRootPose(const Model& model, const Eigen::Ref<const Eigen::VectorXd>& q);

/// Floating-base inverse dynamics: the generalized forces [f_root; n_root; τ] (6 + nq, see above) that
/// produce the acceleration a at (q, v) under gravity g_world (world frame, m/s²). The same RNEA as rnea()
/// (Eq. 9–17) with V_0 = v_root and V̇_0 = a_root - [R_world_rootᵀ g; 0] instead of a fixed root; the base
/// rows are the root's F[0]. With v = a = 0 at the fixed base's pose the joint rows equal rnea() and the
/// base rows equal the fixed base's reaction data.F[0] (docs/dynamics.md). Result in data.tau; also fills
/// data.T_parent_body, V, A, F. Allocates nothing. Throws std::invalid_argument on wrong sizes.
const Eigen::VectorXd& rneaFloating(const Model& model, FloatingData& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                                    const Eigen::Ref<const Eigen::VectorXd>& v,
                                    const Eigen::Ref<const Eigen::VectorXd>& a,
                                    const Eigen::Vector3d& g_world = kStandardGravity);

/// Same with an external wrench acting ON each link body (root first, nbodies entries, body frames, about
/// the body frame origin; as rnea()).
const Eigen::VectorXd& rneaFloating(const Model& model, FloatingData& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                                    const Eigen::Ref<const Eigen::VectorXd>& v,
                                    const Eigen::Ref<const Eigen::VectorXd>& a, const std::vector<Vector6d>& f_ext,
                                    const Eigen::Vector3d& g_world = kStandardGravity);

/// Floating-base mass matrix (6 + nq)² by the composite rigid body algorithm: the base block is the whole
/// assembly's composite inertia in the root frame, the base-joint block the joint columns' wrenches Ic_j s_j
/// carried to the root, the joint block equals crba(). Depends on α only (body-frame base velocity), q's
/// root pose is checked and ignored. Result in data.M; also fills data.T_parent_body and data.Ic.
/// Allocates nothing.
const Eigen::MatrixXd& crbaFloating(const Model& model, FloatingData& data, const Eigen::Ref<const Eigen::VectorXd>& q);

/// Floating-base forward dynamics by the articulated body algorithm: a = [v̇_root; ω̇_root; α̈] (6 + nq)
/// produced by tau = [f_root; n_root; τ] at (q, v) under gravity. The base is unactuated: its six entries
/// are a wrench applied to the root (usually zero). Inverts rneaFloating(). Result in data.ddq; also fills
/// data.T_parent_body, V, A (A[0] = a_root - [R_world_rootᵀ g; 0]) and the articulated inertias.
/// Allocates nothing.
const Eigen::VectorXd& abaFloating(const Model& model, FloatingData& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                                   const Eigen::Ref<const Eigen::VectorXd>& v,
                                   const Eigen::Ref<const Eigen::VectorXd>& tau,
                                   const Eigen::Vector3d& g_world = kStandardGravity);

/// Same with an external wrench acting on each body (root first, body frames; see rneaFloating()).
const Eigen::VectorXd& abaFloating(const Model& model, FloatingData& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                                   const Eigen::Ref<const Eigen::VectorXd>& v,
                                   const Eigen::Ref<const Eigen::VectorXd>& tau, const std::vector<Vector6d>& f_ext,
                                   const Eigen::Vector3d& g_world = kStandardGravity);

/// rneaFloating(q, 0, 0): the generalized forces that hold the assembly still against gravity (6 + nq).
/// Result in data.g. Allocates nothing.
const Eigen::VectorXd& gravityFloating(const Model& model, FloatingData& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                                       const Eigen::Vector3d& g_world = kStandardGravity);

/// rneaFloating(q, v, 0): C(q, v) v + N(q) (6 + nq). Result in data.nle. Allocates nothing.
const Eigen::VectorXd& nonLinearEffectsFloating(const Model& model, FloatingData& data,
                                                const Eigen::Ref<const Eigen::VectorXd>& q,
                                                const Eigen::Ref<const Eigen::VectorXd>& v,
                                                const Eigen::Vector3d& g_world = kStandardGravity);

/// Jacobian of a point of a link body, floating base: 6 x (6 + nq) with [ṗ_world; ω_world] = J v, where
/// ṗ_world is the WORLD-frame velocity of the point p_body (m, in body `body`'s frame) and ω_world the
/// body's angular velocity in the WORLD frame. Columns 0–5 are the root twist's (body-frame v_root, ω_root),
/// column 6 + m module m's joint (motor angle α_m). Result in data.J; also fills data.T_root_body up to
/// `body`. Allocates nothing. Throws std::invalid_argument for a body outside [0, nbodies) or wrong sizes.
const Eigen::MatrixXd& jacobianFloating(const Model& model, FloatingData& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                                        int body, const Eigen::Vector3d& p_body);

}  // namespace m2r::dynamics
