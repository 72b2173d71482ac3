#include "m2r/dynamics/data.hpp"

namespace m2r::dynamics {

Data::Data(const Model& model)
    : tau(Eigen::VectorXd::Zero(model.nq)),
      M(Eigen::MatrixXd::Zero(model.nq, model.nq)),
      C(Eigen::MatrixXd::Zero(model.nq, model.nq)),
      ddq(Eigen::VectorXd::Zero(model.nq)),
      g(Eigen::VectorXd::Zero(model.nq)),
      nle(Eigen::VectorXd::Zero(model.nq)),
      tau_static(Eigen::VectorXd::Zero(model.nq)),
      T_parent_body(model.nbodies, Eigen::Isometry3d::Identity()),
      T_root_body(model.nbodies, Eigen::Isometry3d::Identity()),
      V(model.nbodies, Vector6d::Zero()),
      A(model.nbodies, Vector6d::Zero()),
      F(model.nbodies, Vector6d::Zero()),
      q_tree(Eigen::VectorXd::Zero(model.nbodies)),
      qd_tree(Eigen::VectorXd::Zero(model.nbodies)),
      qdd_tree(Eigen::VectorXd::Zero(model.nbodies)),
      tau_tree(Eigen::VectorXd::Zero(model.nbodies)),
      Ic(model.nbodies),
      IA(model.nbodies, Matrix6d::Zero()),
      pA(model.nbodies, Vector6d::Zero()),
      c(model.nbodies, Vector6d::Zero()),
      U(model.nbodies, Vector6d::Zero()),
      D(model.nbodies, 0.0),
      u(model.nbodies, 0.0),
      J(model.nbodies, Vector6d::Zero()),
      dJ(model.nbodies, Vector6d::Zero()),
      Iw(model.nbodies, Matrix6d::Zero()),
      Bw(model.nbodies, Matrix6d::Zero()),
      g_body(model.nbodies, Eigen::Vector3d::Zero()),
      m_sub(model.nbodies, 0.0),
      h_sub(model.nbodies, Eigen::Vector3d::Zero()),
      f_zero(model.nbodies, Vector6d::Zero()),
      q_sample(Eigen::VectorXd::Zero(model.nq)),
      qd_sample(Eigen::VectorXd::Zero(model.nq)),
      qdd_sample(Eigen::VectorXd::Zero(model.nq)) {}

}  // namespace m2r::dynamics
