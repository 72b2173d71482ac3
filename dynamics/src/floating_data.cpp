#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "floating_common.hpp"

namespace m2r::dynamics {

FloatingData::FloatingData(const Model& model)
    : model_nq(model.nq),
      model_nbodies(model.nbodies),
      tau(Eigen::VectorXd::Zero(6 + model.nq)),
      M(Eigen::MatrixXd::Zero(6 + model.nq, 6 + model.nq)),
      ddq(Eigen::VectorXd::Zero(6 + model.nq)),
      g(Eigen::VectorXd::Zero(6 + model.nq)),
      nle(Eigen::VectorXd::Zero(6 + model.nq)),
      J(Eigen::MatrixXd::Zero(6, 6 + model.nq)),
      T_parent_body(model.nbodies, Eigen::Isometry3d::Identity()),
      T_root_body(model.nbodies, Eigen::Isometry3d::Identity()),
      V(model.nbodies, Vector6d::Zero()),
      A(model.nbodies, Vector6d::Zero()),
      F(model.nbodies, Vector6d::Zero()),
      Ic(model.nbodies),
      IA(model.nbodies, Matrix6d::Zero()),
      pA(model.nbodies, Vector6d::Zero()),
      c(model.nbodies, Vector6d::Zero()),
      U(model.nbodies, Vector6d::Zero()),
      D(model.nbodies, 0.0),
      u(model.nbodies, 0.0),
      f_zero(model.nbodies, Vector6d::Zero()) {}

void checkData(const Model& model, const FloatingData& data, const char* function) {
  if (data.model_nq == model.nq && data.model_nbodies == model.nbodies) return;
  throw std::invalid_argument(std::string(function) + ": the FloatingData was made for a model with " +
                              std::to_string(data.model_nq) + " joints and " + std::to_string(data.model_nbodies) +
                              " bodies, expected one made for this model (" + std::to_string(model.nq) +
                              " joints, " + std::to_string(model.nbodies) +
                              " bodies): make a FloatingData(model) per model");
}

Eigen::VectorXd floatingConfiguration(const Model& model, const Eigen::Isometry3d& T_world_root,
                                      const Eigen::Ref<const Eigen::VectorXd>& alpha) {
  detail::checkSize(model, alpha.size(), "floatingConfiguration", "alpha");
  Eigen::VectorXd q(7 + model.nq);
  q.head<3>() = T_world_root.translation();
  const Eigen::Quaterniond quat(T_world_root.linear());
  q.segment<4>(3) = quat.normalized().coeffs();  // Eigen's coeffs() are (x, y, z, w)
  q.tail(model.nq) = alpha;
  return q;
}

Eigen::Isometry3d floatingRootPose(const Model& model, const Eigen::Ref<const Eigen::VectorXd>& q) {
  detail::checkFloatingSize(model, q.size(), 7, "floatingRootPose", "q");
  Eigen::Isometry3d T;
  detail::readRootPose(q, T, "floatingRootPose");
  return T;
}

namespace detail {

void checkFloatingSize(const Model& model, Eigen::Index size, int extra, const char* function, const char* argument) {
  if (size == model.nq + extra) return;
  throw std::invalid_argument(std::string(function) + ": " + argument + " has " + std::to_string(size) +
                              " entries, expected " + std::to_string(model.nq + extra) + " (" +
                              (extra == 7 ? "root position 3, quaternion (x, y, z, w) 4"
                                          : "root linear 3, root angular 3, in the root frame") +
                              ", then one per module in assembly order)");
}

void readRootPose(const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Isometry3d& T, const char* function) {
  const Eigen::Vector4d c = q.segment<4>(3);
  const double n = c.norm();
  if (!q.head<3>().allFinite()) {
    std::ostringstream os;
    os.precision(17);
    os << function << ": q[0..2], the root position, is (" << q[0] << ", " << q[1] << ", " << q[2]
       << "), expected finite numbers (m)";
    throw std::invalid_argument(os.str());
  }
  if (!(std::abs(n - 1.0) <= 1e-6)) {
    std::ostringstream os;
    os.precision(17);
    os << function << ": q[3..6] must be the root orientation as a unit quaternion (x, y, z, w); it is (" << c[0]
       << ", " << c[1] << ", " << c[2] << ", " << c[3] << ") of norm " << n << ", expected norm 1 (to 1e-6)";
    throw std::invalid_argument(os.str());
  }
  const Eigen::Quaterniond quat(c[3] / n, c[0] / n, c[1] / n, c[2] / n);
  T.linear() = quat.toRotationMatrix();
  T.translation() = q.head<3>();
}

}  // namespace detail
}  // namespace m2r::dynamics
