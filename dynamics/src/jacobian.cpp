#include "m2r/dynamics/jacobian.hpp"

#include <stdexcept>
#include <string>

#include "floating_common.hpp"

namespace m2r::dynamics {

namespace {

void checkBody(const Model& model, int body, const char* function) {
  if (body >= 0 && body < model.nbodies) return;
  throw std::invalid_argument(std::string(function) + ": body " + std::to_string(body) +
                              " does not exist, expected a link body index in [0, " +
                              std::to_string(model.nbodies) + ")");
}

/// Poses of the bodies 0..body in the root frame (every ancestor of `body` has a smaller index), for motor
/// angles alpha[0..nq) (module order).
void rootPoses(const Model& model, const double* alpha, int body, std::vector<Eigen::Isometry3d>& T_parent_body,
               std::vector<Eigen::Isometry3d>& T_root_body) {
  T_root_body[0].setIdentity();
  for (int b = 1; b <= body; ++b) {
    detail::jointPose(model, b, model.sign[b] * alpha[model.module[b]], T_parent_body[b]);
    T_root_body[b] = T_root_body[model.parent[b]] * T_parent_body[b];
  }
}

/// The joint columns (at column offset + module) of the Jacobian of p_body in `body`, for the root at
/// T_world_root. Columns of joints off the path are left as they are (zero).
void jointColumns(const Model& model, const Eigen::Isometry3d& T_world_root,
                  const std::vector<Eigen::Isometry3d>& T_root_body, int body, const Eigen::Vector3d& p_world,
                  int offset, Eigen::MatrixXd& J) {
  for (int j = body; j > 0; j = model.parent[j]) {
    const Eigen::Matrix3d R = T_world_root.linear() * T_root_body[j].linear();
    const Eigen::Vector3d o = T_world_root * T_root_body[j].translation();
    const Vector6d& s = model.twist[j];
    const Eigen::Vector3d w = model.sign[j] * (R * s.tail<3>());
    auto col = J.col(offset + model.module[j]);
    col.head<3>() = model.sign[j] * (R * s.head<3>()) + w.cross(p_world - o);
    col.tail<3>() = w;
  }
}

}  // namespace

const Eigen::MatrixXd& jacobian(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q, int body,
                                const Eigen::Vector3d& p_body) {
  checkData(model, data, "jacobian");
  detail::checkSize(model, q.size(), "jacobian", "q");
  checkBody(model, body, "jacobian");
  rootPoses(model, q.data(), body, data.T_parent_body, data.T_root_body);
  const Eigen::Vector3d p_world = model.T_world_root * (data.T_root_body[body] * p_body);
  data.J_point.setZero();
  jointColumns(model, model.T_world_root, data.T_root_body, body, p_world, 0, data.J_point);
  return data.J_point;
}

const Eigen::MatrixXd& jacobianFloating(const Model& model, FloatingData& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                                        int body, const Eigen::Vector3d& p_body) {
  checkData(model, data, "jacobianFloating");
  detail::checkFloatingSize(model, q.size(), 7, "jacobianFloating", "q");
  checkBody(model, body, "jacobianFloating");
  detail::readRootPose(q, data.T_world_root, "jacobianFloating");
  rootPoses(model, q.data() + 7, body, data.T_parent_body, data.T_root_body);
  const Eigen::Isometry3d& T_wr = data.T_world_root;
  const Eigen::Vector3d p_world = T_wr * (data.T_root_body[body] * p_body);
  data.J.setZero();
  // Root twist [v_root; ω_root] (root frame): ṗ = R v_root + (R ω_root) × (p - o_root), ω = R ω_root.
  const Eigen::Matrix3d R = T_wr.linear();
  data.J.topLeftCorner<3, 3>() = R;
  data.J.block<3, 3>(0, 3).noalias() = -hat(p_world - T_wr.translation()) * R;
  data.J.block<3, 3>(3, 3) = R;
  jointColumns(model, T_wr, data.T_root_body, body, p_world, 6, data.J);
  return data.J;
}

}  // namespace m2r::dynamics
