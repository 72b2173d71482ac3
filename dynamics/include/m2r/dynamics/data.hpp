#pragma once
// Workspace of the dynamics algorithms: every buffer one call needs, sized once for a Model.
//
// One Data per thread; a Data may be reused across calls and algorithms but belongs to the model it was
// built for: it records that model's size, and every algorithm checks it at entry (checkData(), like
// Pinocchio's checkData) before touching a buffer. The algorithms allocate nothing once the Data exists.
#include <vector>

#include "m2r/dynamics/model.hpp"

namespace m2r::dynamics {

struct Data {
  explicit Data(const Model& model);

  // ---- The model this Data was made for ----
  int model_nq = 0;       ///< model.nq at construction
  int model_nbodies = 0;  ///< model.nbodies at construction

  // ---- Results, joint space in MODULE order (see model.hpp) ----
  Eigen::VectorXd tau;         ///< rnea(): joint torques, N m
  Eigen::MatrixXd M;           ///< crba(): joint-space mass matrix, kg m², symmetric (both triangles)
  Eigen::MatrixXd C;           ///< coriolisMatrix(): C(q, q̇), N m s, with Ṁ - 2C skew-symmetric
  Eigen::VectorXd ddq;         ///< aba(): joint accelerations, rad/s²
  Eigen::VectorXd g;           ///< gravity(): N(q) without external wrenches, N m
  Eigen::VectorXd nle;         ///< nonlinearEffects(): C(q, q̇) q̇ + N(q), N m
  Eigen::VectorXd tau_static;  ///< staticHoldingTorques(): torques that hold the assembly still, N m
  Eigen::MatrixXd J_point;     ///< jacobian(): 6 x nq, rows [world linear velocity of the point; world ω]

  // ---- Per body (index 0 = root), body frames ----
  std::vector<Eigen::Isometry3d> T_parent_body;  ///< pose of body b in its parent
  std::vector<Eigen::Isometry3d> T_root_body;    ///< pose of body b in the root frame (coriolisMatrix,
                                                 ///< jacobian)
  std::vector<Vector6d> V;                       ///< body twists [v; w]
  std::vector<Vector6d> A;                       ///< body accelerations V̇ (gravity included as a base
                                                 ///< acceleration of -g, Eq. 9–11)
  std::vector<Vector6d> F;                       ///< rnea(): wrench transmitted by the joint into body b,
                                                 ///< body frame; F[0] is the wrench the world applies to
                                                 ///< the root (base reaction)

  // ---- Scratch (tree order: index = body) ----
  Eigen::VectorXd q_tree, qd_tree, qdd_tree, tau_tree;
  std::vector<BodyInertia> Ic;                   ///< crba(): composite inertias (body frame)
  std::vector<Matrix6d> IA;                      ///< aba(): articulated inertias
  std::vector<Vector6d> pA;                      ///< aba(): bias forces
  std::vector<Vector6d> c;                       ///< aba(): velocity-product accelerations
  std::vector<Vector6d> U;                       ///< aba(): IA s
  std::vector<double> D, u;                      ///< aba()
  std::vector<Vector6d> J, dJ;                   ///< coriolisMatrix(): joint columns and derivatives, root
  std::vector<Matrix6d> Iw, Bw;                  ///< coriolisMatrix(): composite inertia and B, root frame
  std::vector<Eigen::Vector3d> g_body;           ///< staticHoldingTorques(): gravity in each body frame
  std::vector<double> m_sub;                     ///< staticHoldingTorques(): subtree mass
  std::vector<Eigen::Vector3d> h_sub;            ///< staticHoldingTorques(): subtree first moment
  std::vector<Vector6d> f_zero;                  ///< no external wrenches (all zero)
  Eigen::VectorXd q_sample, qd_sample, qdd_sample;  ///< scaledPeaks(), torqueSeries(): one instant of a trajectory
};

/// Throws std::invalid_argument, naming `function`, what the Data was made for and what `model` is, when
/// `data` was made for a model of another size. Every buffer of a Data is sized from model.nq and
/// model.nbodies, so a Data made for a smaller model would be written out of bounds; a Data made for
/// another model of the same size is safe (its buffers are scratch, filled by each call). Allocates
/// nothing when the sizes agree.
void checkData(const Model& model, const Data& data, const char* function);

}  // namespace m2r::dynamics
