#include "m2r/dynamics/static_holding.hpp"

#include <limits>

#include "spatial.hpp"

namespace m2r::dynamics {

const Eigen::VectorXd& staticHoldingTorques(const Model& model, Data& data,
                                            const Eigen::Ref<const Eigen::VectorXd>& q,
                                            const Eigen::Vector3d& g_world) {
  checkData(model, data, "staticHoldingTorques");
  detail::checkSize(model, q.size(), "staticHoldingTorques", "q");
  data.g_body[0].noalias() = model.T_world_root.linear().transpose() * g_world;
  for (int b = 1; b < model.nbodies; ++b) {
    Eigen::Isometry3d& T = data.T_parent_body[b];
    detail::jointPose(model, b, model.sign[b] * q[model.module[b]], T);
    data.g_body[b].noalias() = T.linear().transpose() * data.g_body[model.parent[b]];
    data.m_sub[b] = model.inertia_compact[b].m;
    data.h_sub[b] = model.inertia_compact[b].h;
  }
  for (int b = model.nbodies - 1; b >= 1; --b) {
    const Vector6d& S = model.twist[b];
    const Eigen::Vector3d& gb = data.g_body[b];
    const double m = data.m_sub[b];
    const Eigen::Vector3d& h = data.h_sub[b];
    // s · [-m g; -h × g]
    const double tau = -m * S.head<3>().dot(gb) - S.tail<3>().dot(h.cross(gb));
    data.tau_static[model.module[b]] = model.sign[b] * tau;
    const int p = model.parent[b];
    if (p > 0) {
      const Eigen::Isometry3d& T = data.T_parent_body[b];
      data.m_sub[p] += m;
      data.h_sub[p] += T.linear() * h + m * T.translation();
    }
  }
  return data.tau_static;
}

double staticHoldingMargin(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                           const Eigen::Vector3d& g_world) {
  staticHoldingTorques(model, data, q, g_world);
  double margin = std::numeric_limits<double>::infinity();
  for (int k = 0; k < model.nq; ++k) margin = std::min(margin, model.effort[k] - std::abs(data.tau_static[k]));
  return margin;
}

}  // namespace m2r::dynamics
