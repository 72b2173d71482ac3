#include "m2r/dynamics/data.hpp"

#include <stdexcept>
#include <string>

namespace m2r::dynamics {

Data::Data(const Model& model)
    : model_nq(model.nq),
      model_nbodies(model.nbodies),
      tau(Eigen::VectorXd::Zero(model.nq)),
      M(Eigen::MatrixXd::Zero(model.nq, model.nq)),
      C(Eigen::MatrixXd::Zero(model.nq, model.nq)),
      ddq(Eigen::VectorXd::Zero(model.nq)),
      g(Eigen::VectorXd::Zero(model.nq)),
      nle(Eigen::VectorXd::Zero(model.nq)),
      tau_static(Eigen::VectorXd::Zero(model.nq)),
      J_point(Eigen::MatrixXd::Zero(6, model.nq)),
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

void checkData(const Model& model, const Data& data, const char* function) {
  if (data.model_nq == model.nq && data.model_nbodies == model.nbodies) return;
  throw std::invalid_argument(std::string(function) + ": the Data was made for a model with " +
                              std::to_string(data.model_nq) + " joints and " + std::to_string(data.model_nbodies) +
                              " bodies, expected one made for this model (" + std::to_string(model.nq) +
                              " joints, " + std::to_string(model.nbodies) + " bodies): make a Data(model) per model");
}

}  // namespace m2r::dynamics
