#include "floating_common.hpp"

namespace m2r::dynamics {

const Eigen::VectorXd& rneaFloating(const Model& model, FloatingData& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                                    const Eigen::Ref<const Eigen::VectorXd>& v,
                                    const Eigen::Ref<const Eigen::VectorXd>& a, const Eigen::Vector3d& g_world) {
  return rneaFloating(model, data, q, v, a, data.f_zero, g_world);
}

const Eigen::VectorXd& rneaFloating(const Model& model, FloatingData& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                                    const Eigen::Ref<const Eigen::VectorXd>& v,
                                    const Eigen::Ref<const Eigen::VectorXd>& a, const std::vector<Vector6d>& f_ext,
                                    const Eigen::Vector3d& g_world) {
  checkData(model, data, "rneaFloating");
  detail::checkFloatingSize(model, q.size(), 7, "rneaFloating", "q");
  detail::checkFloatingSize(model, v.size(), 6, "rneaFloating", "v");
  detail::checkFloatingSize(model, a.size(), 6, "rneaFloating", "a");
  detail::checkWrenches(model, f_ext, "rneaFloating");
  detail::readRootPose(q, data.T_world_root, "rneaFloating");
  detail::floatingRnea<true, true>(model, data, q, v, a, f_ext, g_world, data.tau);
  return data.tau;
}

}  // namespace m2r::dynamics
