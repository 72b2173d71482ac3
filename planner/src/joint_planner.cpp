// Joint-space motion of one assembly with OMPL in the joint box (joint_planner.hpp; docs/planner.md,
// "Moving joints"). Every motion is the straight line between two joint vectors, checked every
// `resolution` rad in the max-norm; OMPL's motion validator does the same, so a planned path needs no
// conversion, and the simplified path is checked once more at the resolution before it is returned.
#include "m2r/planner/joint_planner.hpp"

#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <ompl/base/MotionValidator.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/spaces/RealVectorStateProjections.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/util/RandomNumbers.h>

#include "ompl_support.hpp"

namespace m2r::planner {

namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

std::string vectorText(const Eigen::VectorXd& v) {
  std::ostringstream out;
  out.precision(17);
  out << "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) out << (i ? ", " : "") << v[i];
  out << "]";
  return out.str();
}

int subSteps(const Eigen::VectorXd& a, const Eigen::VectorXd& b, double resolution) {
  const double span = a.size() == 0 ? 0.0 : (b - a).cwiseAbs().maxCoeff();
  return std::max(1, static_cast<int>(std::ceil(span / resolution - 1e-12)));
}

/// Every state of the straight line a -> b at the resolution, a itself only when `check_first`, and the step
/// between every two consecutive ones when `step` is set.
bool segmentValid(const Eigen::VectorXd& a, const Eigen::VectorXd& b, const JointValidityFn& valid,
                  const JointStepFn& step, double resolution, bool check_first, int* last_valid_step = nullptr,
                  int* steps = nullptr) {
  if (check_first && !valid(a)) return false;
  const int n = subSteps(a, b, resolution);
  if (steps) *steps = n;
  Eigen::VectorXd before = a;
  for (int i = 1; i <= n; ++i) {
    Eigen::VectorXd q = i == n ? b : Eigen::VectorXd(a + (static_cast<double>(i) / n) * (b - a));
    if (!valid(q) || (step && !step(before, q))) {
      if (last_valid_step) *last_valid_step = i - 1;
      return false;
    }
    before = std::move(q);
  }
  return true;
}

// The joint box. Its default projection keeps the first (at most two) joints instead of OMPL's random
// projection of a space of more than two dimensions: RRTConnect and PRM use no projection, and the random
// one costs an SVD (Eigen's JacobiSVD compiled into libompl) and random draws at every setup. Under the
// sanitizers that SVD is not even safe: libompl's Eigen template code binds to the instrumented copy in
// our binaries and frees memory the other one allocated (AddressSanitizer: bad-free).
class JointBoxSpace : public ob::RealVectorStateSpace {
 public:
  using ob::RealVectorStateSpace::RealVectorStateSpace;
  void registerProjections() override {
    std::vector<unsigned int> kept = {0};
    if (getDimension() > 1) kept.push_back(1);
    registerDefaultProjection(std::make_shared<ob::RealVectorOrthogonalProjectionEvaluator>(this, kept));
  }
};

Eigen::VectorXd toVector(const ob::State* state, unsigned n) {
  const auto* rv = state->as<ob::RealVectorStateSpace::StateType>();
  Eigen::VectorXd q(n);
  for (unsigned i = 0; i < n; ++i) q[i] = rv->values[i];
  return q;
}

void fromVector(const Eigen::VectorXd& q, ob::State* state) {
  auto* rv = state->as<ob::RealVectorStateSpace::StateType>();
  for (Eigen::Index i = 0; i < q.size(); ++i) rv->values[i] = q[i];
}

/// OMPL's motion check = the straight line at the max-norm resolution, with its steps (segmentValid).
class JointMotionValidator : public ob::MotionValidator {
 public:
  JointMotionValidator(ob::SpaceInformation* si, JointValidityFn valid, JointStepFn step, double resolution,
                       unsigned n)
      : ob::MotionValidator(si), valid_fn_(std::move(valid)), step_fn_(std::move(step)), resolution_(resolution), n_(n) {}

  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const bool ok = segmentValid(toVector(s1, n_), toVector(s2, n_), valid_fn_, step_fn_, resolution_, false);
    (ok ? valid_ : invalid_)++;
    return ok;
  }

  bool checkMotion(const ob::State* s1, const ob::State* s2, std::pair<ob::State*, double>& last_valid) const override {
    const Eigen::VectorXd a = toVector(s1, n_);
    const Eigen::VectorXd b = toVector(s2, n_);
    int last = 0;
    int n = 1;
    if (segmentValid(a, b, valid_fn_, step_fn_, resolution_, false, &last, &n)) {
      ++valid_;
      return true;
    }
    ++invalid_;
    const double t = static_cast<double>(last) / n;
    if (last_valid.first != nullptr) fromVector(Eigen::VectorXd(a + t * (b - a)), last_valid.first);
    last_valid.second = t;
    return false;
  }

 private:
  JointValidityFn valid_fn_;
  JointStepFn step_fn_;
  double resolution_;
  unsigned n_;
};

}  // namespace

const char* toString(JointPlanStatus status) {
  switch (status) {
    case JointPlanStatus::Solved: return "solved";
    case JointPlanStatus::StartInvalid: return "start invalid";
    case JointPlanStatus::GoalInvalid: return "goal invalid";
    case JointPlanStatus::Timeout: return "timeout";
  }
  return "?";
}

std::vector<Eigen::VectorXd> sampleJointPath(const std::vector<Eigen::VectorXd>& path, double resolution) {
  if (!(resolution > 0.0) || !std::isfinite(resolution))
    throw std::invalid_argument("sampleJointPath: resolution must be a positive number of rad, got " +
                                std::to_string(resolution));
  std::vector<Eigen::VectorXd> samples;
  for (std::size_t k = 0; k < path.size(); ++k) {
    if (path[k].size() != path[0].size())
      throw std::invalid_argument("sampleJointPath: waypoint " + std::to_string(k) + " has " +
                                  std::to_string(path[k].size()) + " joints, waypoint 0 has " +
                                  std::to_string(path[0].size()));
    if (!path[k].allFinite())
      throw std::invalid_argument("sampleJointPath: waypoint " + std::to_string(k) +
                                  " is not finite: " + vectorText(path[k]));
    if (k == 0) {
      samples.push_back(path[0]);
      continue;
    }
    const int n = subSteps(path[k - 1], path[k], resolution);
    for (int i = 1; i <= n; ++i)
      samples.push_back(i == n ? path[k]
                               : Eigen::VectorXd(path[k - 1] + (static_cast<double>(i) / n) * (path[k] - path[k - 1])));
  }
  return samples;
}

double jointPathDuration(const std::vector<Eigen::VectorXd>& path, const Eigen::VectorXd& velocity_limit) {
  if (!((velocity_limit.array() > 0.0).all()) || !velocity_limit.allFinite())
    throw std::invalid_argument("jointPathDuration: every velocity limit must be a positive number of rad/s, got " +
                                vectorText(velocity_limit));
  double seconds = 0.0;
  for (std::size_t k = 0; k < path.size(); ++k) {
    if (path[k].size() != velocity_limit.size())
      throw std::invalid_argument("jointPathDuration: waypoint " + std::to_string(k) + " has " +
                                  std::to_string(path[k].size()) + " joints, the velocity limits " +
                                  std::to_string(velocity_limit.size()));
    if (!path[k].allFinite())
      throw std::invalid_argument("jointPathDuration: waypoint " + std::to_string(k) +
                                  " is not finite: " + vectorText(path[k]));
    if (k > 0 && velocity_limit.size() > 0)
      seconds += ((path[k] - path[k - 1]).cwiseAbs().array() / velocity_limit.array()).maxCoeff();
  }
  return seconds;
}

JointPlanResult planJointPath(const Eigen::VectorXd& lower, const Eigen::VectorXd& upper, const Eigen::VectorXd& start,
                              const Eigen::VectorXd& goal, const JointValidityFn& valid,
                              const JointPlanRequest& request) {
  const auto t0 = std::chrono::steady_clock::now();
  const Eigen::Index n = lower.size();
  if (upper.size() != n || start.size() != n || goal.size() != n)
    throw std::invalid_argument("planJointPath: lower, upper, start and goal must have one entry per joint, got " +
                                std::to_string(lower.size()) + ", " + std::to_string(upper.size()) + ", " +
                                std::to_string(start.size()) + ", " + std::to_string(goal.size()));
  if (!valid) throw std::invalid_argument("planJointPath: the validity function is empty");
  if (!lower.allFinite() || !upper.allFinite() || !((lower.array() <= upper.array()).all()))
    throw std::invalid_argument("planJointPath: the joint box must be finite with lower <= upper, got lower " +
                                vectorText(lower) + ", upper " + vectorText(upper));
  for (const Eigen::VectorXd* q : {&start, &goal}) {
    const char* which = q == &start ? "start" : "goal";
    if (!q->allFinite() || !((q->array() >= lower.array()).all()) || !((q->array() <= upper.array()).all()))
      throw std::invalid_argument(std::string("planJointPath: the ") + which + " " + vectorText(*q) +
                                  " is outside the joint box [" + vectorText(lower) + ", " + vectorText(upper) + "]");
  }
  if (!(request.resolution > 0.0) || !std::isfinite(request.resolution))
    throw std::invalid_argument("planJointPath: request.resolution must be a positive number of rad, got " +
                                std::to_string(request.resolution));
  if (!(request.time_limit > 0.0) || !std::isfinite(request.time_limit))
    throw std::invalid_argument("planJointPath: request.time_limit must be a positive number of s, got " +
                                std::to_string(request.time_limit));
  if (request.planner != "RRTConnect" && request.planner != "PRM")
    throw std::invalid_argument("planJointPath: unknown planner '" + request.planner + "'; expected RRTConnect or PRM");

  JointPlanResult result;
  int checks = 0;
  const JointValidityFn counted = [&valid, &checks](const Eigen::VectorXd& q) {
    ++checks;
    return valid(q);
  };
  const auto finish = [&]() -> JointPlanResult {
    result.checks = checks;
    result.planning_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return result;
  };

  if (!counted(start)) {
    result.status = JointPlanStatus::StartInvalid;
    result.reason = "the start " + vectorText(start) + " is invalid";
    return finish();
  }
  if (!counted(goal)) {
    result.status = JointPlanStatus::GoalInvalid;
    result.reason = "the goal " + vectorText(goal) + " is invalid";
    return finish();
  }
  if (n == 0 || segmentValid(start, goal, counted, request.step_valid, request.resolution, false)) {
    result.status = JointPlanStatus::Solved;
    result.solved = true;
    result.path = {start, goal};
    return finish();
  }

  std::vector<Eigen::VectorXd> waypoints;
  {
    std::lock_guard<std::mutex> lock(detail::omplMutex());
    detail::silenceOmpl();
    ompl::RNG::setSeed(detail::omplSeed(request.seed));
    const auto dims = static_cast<unsigned>(n);
    auto space = std::make_shared<JointBoxSpace>(dims);
    ob::RealVectorBounds bounds(dims);
    for (unsigned i = 0; i < dims; ++i) {
      bounds.setLow(i, lower[i]);
      bounds.setHigh(i, upper[i]);
    }
    space->setBounds(bounds);
    if (space->getMaximumExtent() > 0.0)
      space->setLongestValidSegmentFraction(std::min(1.0, request.resolution / space->getMaximumExtent()));
    og::SimpleSetup setup(space);
    setup.setStateValidityChecker([&counted, dims](const ob::State* state) { return counted(toVector(state, dims)); });
    const ob::SpaceInformationPtr& si = setup.getSpaceInformation();
    si->setMotionValidator(
        std::make_shared<JointMotionValidator>(si.get(), counted, request.step_valid, request.resolution, dims));
    ob::ScopedState<> s(space), g(space);
    fromVector(start, s.get());
    fromVector(goal, g.get());
    setup.setStartAndGoalStates(s, g);
    ob::PlannerPtr planner = detail::makePlanner(request.planner, si);
    result.planner = planner->getName();
    setup.setPlanner(planner);
    setup.setup();
    const ob::PlannerStatus status = setup.solve(detail::solveCondition(request.time_limit, request.max_iterations));
    if (status != ob::PlannerStatus::EXACT_SOLUTION || !setup.haveExactSolutionPath()) {
      result.status = JointPlanStatus::Timeout;
      result.reason = "OMPL's " + result.planner + " found no path " +
                      detail::budgetText(request.time_limit, request.max_iterations) + " (" + status.asString() + ")";
      return finish();
    }
    og::PathGeometric path = setup.getSolutionPath();
    if (request.simplify) {
      og::PathSimplifier simplifier(si);
      detail::simplifyChecked(simplifier, path, [&](og::PathGeometric& trial) {
        const std::vector<ob::State*>& states = trial.getStates();
        for (std::size_t k = 0; k + 1 < states.size(); ++k)
          if (!segmentValid(toVector(states[k], dims), toVector(states[k + 1], dims), counted, request.step_valid,
                            request.resolution, false))
            return false;
        return true;
      });
    }
    for (const ob::State* state : path.getStates()) waypoints.push_back(toVector(state, dims));
  }
  // The ends are the request's vectors exactly (OMPL copies them; a planner may add the goal it sampled).
  if ((waypoints.front() - start).cwiseAbs().maxCoeff() > 0.0) waypoints.insert(waypoints.begin(), start);
  waypoints.front() = start;
  if ((waypoints.back() - goal).cwiseAbs().maxCoeff() > 0.0) waypoints.push_back(goal);
  waypoints.back() = goal;
  for (std::size_t k = 0; k + 1 < waypoints.size(); ++k) {
    if (!segmentValid(waypoints[k], waypoints[k + 1], counted, request.step_valid, request.resolution, k == 0)) {
      result.status = JointPlanStatus::Timeout;
      result.reason = "the simplified OMPL path is invalid between " + vectorText(waypoints[k]) + " and " +
                      vectorText(waypoints[k + 1]) + " when checked again";
      return finish();
    }
  }
  result.status = JointPlanStatus::Solved;
  result.solved = true;
  result.path = std::move(waypoints);
  return finish();
}

}  // namespace m2r::planner
