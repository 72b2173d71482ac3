// The enumeration's feasible-level verdicts from the automatic model (enumeration_verdicts.hpp).
#include "m2r/dynamics/enumeration_verdicts.hpp"

#include <algorithm>
#include <map>
#include <memory>

#include "m2r/dynamics/contact_statics.hpp"
#include "m2r/dynamics/data.hpp"
#include "m2r/dynamics/model.hpp"
#include "m2r/dynamics/static_holding.hpp"

namespace m2r::dynamics {

namespace {

constexpr double kMotionA = 0.02;    // 1.8°: the paper example's 0.1 swings the corners of U_b's base box below the wheels
constexpr double kMotionB = 0.25;    // 1/s, the paper example's
constexpr double kMotionEnd = 8.0;   // s: one period
constexpr double kMotionDt = 0.5;    // s: 17 instants

// The contact-statics workspaces of one search (one shard), per model size: docs/statics.md ("Workspace")
// allows one for every model with the same joints and bodies, and the LP then starts from the previous
// basis. Kept in the search's workspace slot, so that every shard starts afresh (FloorVerdictFn).
ContactStaticsData& searchWorkspace(const Model& model, std::shared_ptr<void>& slot) {
  using Cache = std::map<std::pair<int, int>, std::unique_ptr<ContactStaticsData>>;
  if (!slot) slot = std::make_shared<Cache>();
  auto& w = (*static_cast<Cache*>(slot.get()))[{model.nq, model.nbodies}];
  if (!w) w = std::make_unique<ContactStaticsData>(model);
  return *w;
}

}  // namespace

JointTrajectory standardMotion(int joints) {
  SinusoidTrajectory traj;
  traj.A = Eigen::VectorXd::Constant(joints, kMotionA);
  traj.B = Eigen::VectorXd::Constant(joints, kMotionB);
  traj.t_end = kMotionEnd;
  traj.dt = kMotionDt;
  return sample(traj);
}

void useLoadCase(EnumerationRequest& req, LoadCase load_case, bool exact) {
  if (req.level != EnumerationLevel::Feasible) return;
  const Eigen::Vector3d g = kStandardGravity;
  req.gravity = g;
  req.load_case = load_case;
  if (load_case == LoadCase::Cantilever) {
    req.static_torques = [g](const KinematicTree& tree, Eigen::VectorXd& tau) {
      const Model model = buildModel(tree);
      Data data(model);
      tau = staticHoldingTorques(model, data, Eigen::VectorXd::Zero(model.nq), g);
    };
    return;
  }
  ContactStaticsRequest r;
  r.gravity = g;
  r.rest = req.rest;
  req.exact_load_ratio = exact;
  if (load_case == LoadCase::Floor) {
    req.floor_verdict = [r](const KinematicTree& tree, std::shared_ptr<void>& slot) {
      const Model model = buildModel(tree);
      const ContactStaticsResult res = contactStatics(model, searchWorkspace(model, slot), Eigen::VectorXd::Zero(model.nq), r);
      return FloorVerdict{res.stable, res.load_ratio};
    };
  } else {
    req.floor_verdict = [r](const KinematicTree& tree, std::shared_ptr<void>& slot) {
      const Model model = buildModel(tree);
      const FloorTrajectoryResult res =
          checkTrajectoryOnFloor(model, searchWorkspace(model, slot), standardMotion(model.nq), true, r);
      const bool stable = std::all_of(res.stable.begin(), res.stable.end(), [](bool b) { return b; });
      return FloorVerdict{stable, res.worst_load_ratio};
    };
  }
}

}  // namespace m2r::dynamics
