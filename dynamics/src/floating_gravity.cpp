#include "floating_common.hpp"

namespace m2r::dynamics {

const Eigen::VectorXd& gravityFloating(const Model& model, FloatingData& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                                       const Eigen::Vector3d& g_world) {
  checkData(model, data, "gravityFloating");
  detail::checkFloatingSize(model, q.size(), 7, "gravityFloating", "q");
  detail::readRootPose(q, data.T_world_root, "gravityFloating");
  detail::floatingRnea<false, false>(model, data, q, data.g, data.g, data.f_zero, g_world, data.g);
  return data.g;
}

const Eigen::VectorXd& nonLinearEffectsFloating(const Model& model, FloatingData& data,
                                                const Eigen::Ref<const Eigen::VectorXd>& q,
                                                const Eigen::Ref<const Eigen::VectorXd>& v,
                                                const Eigen::Vector3d& g_world) {
  checkData(model, data, "nonLinearEffectsFloating");
  detail::checkFloatingSize(model, q.size(), 7, "nonLinearEffectsFloating", "q");
  detail::checkFloatingSize(model, v.size(), 6, "nonLinearEffectsFloating", "v");
  detail::readRootPose(q, data.T_world_root, "nonLinearEffectsFloating");
  detail::floatingRnea<true, false>(model, data, q, v, v, data.f_zero, g_world, data.nle);
  return data.nle;
}

}  // namespace m2r::dynamics
