#include "m2r/planner/seeds.hpp"
#include "m2r/planner/sequence.hpp"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <queue>
#include <set>
#include <sstream>
#include <unordered_map>

#include "m2r/dynamics/contact_statics.hpp"
#include "m2r/dynamics/model.hpp"
#include "m2r/planner/dock_mapping.hpp"
#include "m2r/planner/floor_docking.hpp"
#include "m2r/planner/replay.hpp"
#include "m2r/planner/world_collision.hpp"
#include "m2r/planner/world_state.hpp"
#include "m2r/topology/docking.hpp"
#include "m2r/topology/forward_kinematics.hpp"
#include "m2r/topology/text.hpp"

namespace m2r::planner {
namespace {

using Clock = std::chrono::steady_clock;

constexpr double kPoseTol = 1e-6;
// Cheapest plans the relaxed search hands to the full one to follow (Search::followGuide).
constexpr int kRelaxedPlans = 8;

void appendInt(std::string& out, long long v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
  out += ',';
}

double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::vector<LabelledDock> labelledDocks(const std::vector<Connection>& connections) {
  std::vector<LabelledDock> out;
  out.reserve(connections.size());
  for (const Connection& c : connections) out.push_back({c.active, c.passive, {c.face, c.orientation}});
  return out;
}

// A plan in result.plan (finish): the verdict, its optimality (`proven` by the search, or by the bound)
// and the reason.
void markPlanned(PlanResult& result, bool proven) {
  const int cost = result.plan.docks + result.plan.undocks;
  result.verdict = PlanVerdict::Planned;
  result.feasible = true;
  result.optimal = proven || cost == result.lower_bound;
  result.plan.lower_bound = result.lower_bound;
  result.plan.optimal = result.optimal;
  result.reason = std::to_string(cost) + " docks + undocks (lower bound " + std::to_string(result.lower_bound) + ")";
}

// A move of the combinatorial layer; its geometry is worked out when the state is popped (lazy evaluation).
struct Move {
  enum Kind { Root, Undock, Dock, Close } kind = Root;
  int connection = -1;                  // Undock: index into the parent's connections
  int passive = -1, face = -1, orientation = 0;  // Dock, Close
  int active = -1;                      // Close: the module whose C0 closes the ring; Dock (the relaxed search
                                        // and its guides): the free module that docks (-1: the nearest)
  int joint_module = -1;                // Dock: the target's joint turned first; Undock (the relaxed search and
                                        // the guides it gives): the component's joint turned first (-1: the
                                        // full search tries the plain undock, then each joint)
  double joint_value = 0;
};

struct Node {
  int parent = -1;
  Move move;
  int g = 0, h = 0;
  std::uint64_t seq = 0;
  // Filled by the evaluation.
  bool evaluated = false;
  // The first evaluation checks joint paths as straight lines only; when one of those fails where OMPL might
  // still find a way (a valid goal, several joints), the node goes back into the open list with the same f
  // behind the others of that f, and its second evaluation runs OMPL (Search::run).
  bool ompl_pass = false;
  WorldState world;
  std::vector<Action> actions;
  std::string key;
};

struct OpenEntry {
  double f;
  int g;
  int rank;  // 0: a move without a joint path first (cheap to check, likely valid); 1: a dock after a joint turn
  std::uint64_t seq;
  int node;
  bool deferred = false;  // its joint path needs OMPL (the straight line failed): evaluated again, with OMPL
  // priority_queue: the top is the smallest f, then not deferred, then larger g, then the cheaper move, then
  // older. Any order of equal f keeps A* optimal with a consistent heuristic (every entry of an f is evaluated,
  // OMPL included, before any larger f); this one evaluates the moves that need no OMPL joint path first, so
  // that a plan found among them ends the search before the expensive ones are tried.
  bool operator<(const OpenEntry& o) const {
    if (f != o.f) return f > o.f;
    if (deferred != o.deferred) return deferred;
    if (g != o.g) return g < o.g;
    if (rank != o.rank) return rank > o.rank;
    return seq > o.seq;
  }
};

class Search {
 public:
  Search(const Scene& start, const Scene& goal, const PlanRequest& request, bool use_heuristic, bool relaxed = false)
      : start_(start), goal_(goal), req_(request), use_h_(use_heuristic), relaxed_(relaxed), t0_(Clock::now()),
        spec_(*start.spec), group_(deriveModuleSymmetry(*start.spec)),
        checker_(*start.spec, start.floor, start.obstacles) {}

  PlanResult run();
  /// The relaxed search's cheapest plans, as moves (relaxed searches only; the first is the one run() found).
  const std::vector<std::vector<Move>>& relaxedPlans() const { return relaxed_plans_; }
  /// Move sequences of cost `bound` (the relaxed search's plans) that the full search follows, with every
  /// check, before it searches (followGuide), where `bound` is above its own bound at the start: there it
  /// would first have to exhaust the f-layers below it. Where the two agree (a build from free modules, most
  /// upright pairs) it finds its own plan as fast, and that one is kept (a followed plan may order the same
  /// docks otherwise, e.g. grow two branches in turn).
  void setGuides(std::vector<std::vector<Move>> guides, int bound) {
    guides_ = std::move(guides);
    guide_bound_ = bound;
  }

 private:
  // --- the geometric layer -------------------------------------------------------------------------------
  std::string staticsKey(const WorldState& world, const std::vector<int>& comp) const;
  /// Whether `comp` stands on the floor within its motors' ratings (contact statics; cached by staticsKey).
  bool statics(const WorldState& world, const std::vector<int>& comp, const dynamics::Model* prebuilt = nullptr);
  /// The component at `alpha`, rested anew (settling where `joint_turn`: its joints turned to get there), is
  /// stable, within the ratings and, with check_collision, touches nothing.
  bool restedValid(WorldState& world, const std::vector<int>& comp, const Eigen::VectorXd& alpha, bool check_collision,
                   bool joint_turn);
  bool collisionFree(const WorldState& world, const std::vector<int>& moving);
  /// An OMPL query's budget of `limit` s: what is left of the search, but at least 0.01 s (or `limit`
  /// itself, if shorter).
  double queryBudget(double limit) const {
    return std::max(std::min(0.01, limit), std::min(limit, req_.time_limit - secondsSince(t0_)));
  }
  bool planJoints(const WorldState& world, const std::vector<int>& comp, const Eigen::VectorXd& target,
                  std::uint64_t step, Action& action, WorldState& out);
  std::optional<Pose2> parkingPose(const WorldState& world, int module);
  bool drive(const WorldState& world, int module, const Pose2& from, const Pose2& to, std::uint64_t step, Action& action);
  bool evaluate(Node& node, const Node& parent);
  bool evaluateRelaxed(Node& node, const WorldState& before);
  bool prepare(PlanResult& result);
  bool relaxedGoal(const Node& node);
  // The relaxed search's collision checks: one assembly alone on an unbounded floor.
  WorldCollisionChecker& intrinsicChecker();
  std::unique_ptr<WorldCollisionChecker> intrinsic_checker_;
  bool splitRests(const WorldState& before, int connection);
  bool evalUndock(Node& node, const WorldState& before, std::uint64_t step);
  bool undockAfter(Node& node, WorldState& world, std::uint64_t step);
  bool evalDock(Node& node, const WorldState& before, std::uint64_t step);
  bool stage(WorldState& world, int m, std::uint64_t step, Action& action);
  bool evalClose(Node& node, const WorldState& before);

  // --- the combinatorial layer ---------------------------------------------------------------------------
  std::string stateKey(const std::vector<Connection>& connections, const std::vector<double>& alpha) const;
  std::string labelledKey(const std::vector<Connection>& connections, const std::vector<double>& alpha) const;
  std::string relabelledKey(const std::vector<Connection>& connections, const std::vector<double>& alpha) const;
  std::string nodeKey(const WorldState& world) const;
  int heuristic(const std::vector<Connection>& connections);
  void expand(int index);
  void push(Node node);
  bool finish(int index, PlanResult& result);
  bool followGuide(const std::vector<Move>& moves, PlanResult& result);
  std::vector<Move> movesTo(int index) const;
  std::vector<std::vector<Move>> relaxed_plans_;
  std::vector<std::vector<Move>> guides_;
  int guide_bound_ = -1;
  // Set while a guide is followed: an undock that names no joint is the plain undock only.
  bool exact_moves_ = false;
  // Set while a guide's dock is followed: the motor angle of the free module the guide docks.
  double guide_alpha_ = std::nan("");
  struct RelaxedAnswer {
    enum Status { Solved, DeadEnd, Unknown } status = Unknown;
    int distance = 0;  // Solved: the fewest docks + undocks of a relaxed plan
  };
  RelaxedAnswer relaxedSearch();

  const Scene& start_;
  const Scene& goal_;
  PlanRequest req_;
  bool use_h_;
  // The relaxed search (PlanRequest::relaxed_time_limit, evaluateRelaxed): the same moves with only the
  // checks that depend on the assemblies involved alone; every joint variant of an undock and every kind of
  // free module of a dock is a successor of its own, and the state key holds every module's attitude.
  bool relaxed_;
  Clock::time_point t0_;
  const ModuleSpec& spec_;
  ModuleSymmetryGroup group_;
  WorldCollisionChecker checker_;
  std::unique_ptr<DockMapper> mapper_;
  WorldState goal_world_;
  WorldState start_world_;
  std::vector<LabelledDock> goal_docks_;
  double weight_ = 1.0;
  DriveLimits limits_;
  double forward_yaw_ = 0;  // direction of travel in the module frame (towards C0), rad
  double h0_ = 0;           // uprightActiveFaceHeight(spec), m
  double z_upright_ = 0;    // height of an upright module's frame origin, m
  double goal_spread_ = 0;  // largest floor distance between two module origins of a goal assembly, m (stage)
  std::vector<char> inert_;  // by module index: PlanRequest::inert
  bool inert(int m) const { return !inert_.empty() && inert_[static_cast<size_t>(m)]; }
  // A component with an inert module: no joint of it moves (a set_joints action names the whole component,
  // and an inert motor holds its angle).
  bool holdsInert(const std::vector<int>& comp) const {
    return std::any_of(comp.begin(), comp.end(), [this](int m) { return inert(m); });
  }
  // A single module released where it is: on its wheels at the floor (it is not dropped).
  bool standsOnWheels(const WorldModule& m) const {
    return isUpright(m.T_world_module, kPoseTol) && std::abs(m.T_world_module.translation().z() - z_upright_) <= kPoseTol;
  }
  // Module `alpha` touches something of `world` (but `ignore`) at the pre-dock pose of `fd`, along the
  // straight approach (every 5 mm) or docked.
  bool approachCollides(WorldCollisionChecker& checker, const WorldState& world, const FloorDock& fd, double alpha,
                        const std::vector<int>& ignore) const {
    const auto probe = checker.probeModule(world, alpha, ignore);
    if (probe.check(fd.T_world_active).collision) return true;
    const int steps = std::max(1, static_cast<int>(std::ceil(req_.standoff / 0.005)));
    for (int s = 0; s < steps; ++s) {
      const Pose2 p = fd.pre_dock + (fd.docked - fd.pre_dock) * (static_cast<double>(s) / steps);
      if (probe.check(upright(p)).collision) return true;
    }
    return false;
  }
  Eigen::Isometry3d upright(const Pose2& p) const {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(p.z(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T.translation() = Eigen::Vector3d(p.x(), p.y(), z_upright_);
    return T;
  }

  std::vector<Node> nodes_;
  std::priority_queue<OpenEntry> open_;
  std::unordered_map<std::string, int> best_open_g_;   // predicted key -> smallest g pushed
  std::unordered_map<std::string, int> closed_;        // evaluated key -> g
  std::uint64_t seq_ = 0;
  int expanded_ = 0;

  std::map<std::pair<int, int>, std::unique_ptr<dynamics::ContactStaticsData>> statics_data_;
  std::unordered_map<std::string, bool> statics_cache_;
  std::set<std::string> failed_joint_plans_;
  int evaluated_ = 0;
  int evaluations_ = 0;  // evaluate() calls: evaluated_ plus the second, OMPL passes (PlanRequest::max_evaluations)
  // planJoints: straight lines only (the first evaluation of a node); set when such a line failed where OMPL
  // could still plan (the node is then deferred, see Node::ompl_pass).
  bool straight_only_ = false;
  bool straight_failed_ = false;
  int deferred_ = 0;
  int toppling_queries_ = 0;  // PlanResult::toppling_queries
  int wide_queries_ = 0;      // PlanResult::wide_queries
};

std::string Search::stateKey(const std::vector<Connection>& connections, const std::vector<double>& alpha) const {
  return relaxed_ ? labelledKey(connections, alpha) : relabelledKey(connections, alpha);
}

std::string Search::labelledKey(const std::vector<Connection>& connections, const std::vector<double>& alpha) const {
  std::vector<std::array<int, 4>> docks;
  for (const Connection& c : connections) docks.push_back({c.active, c.passive, c.face, c.orientation});
  std::sort(docks.begin(), docks.end());
  std::string key;
  key.reserve(docks.size() * 8 + alpha.size() * 4);
  for (const auto& d : docks) {
    for (int v : d) appendInt(key, v);
    key += ';';
  }
  key += '|';
  // The joint grid (and any start angle) to 1e-6 rad.
  for (double a : alpha) appendInt(key, std::llround(a * 1e6));
  return key;
}

// Each tree written from its root (the one module whose C0 is free) down, a module as its angle (and 'i' when
// inert) followed by what is docked at each of its passive faces in face order (face, N, the child's text):
// modules are identical, so two states that differ only in which module is where get one text. A dock's
// predicted child (active -1, any free module) is '?'. A component with a cycle (a ring: every C0 is used,
// so there is no root) is written with its module indices, as labelledKey() writes everything. The module's
// symmetry group is not applied: mirror images stay two keys, which costs search but never a plan.
std::string Search::relabelledKey(const std::vector<Connection>& connections, const std::vector<double>& alpha) const {
  const int n = static_cast<int>(alpha.size());
  const int nf = static_cast<int>(spec_.faces.size());
  std::vector<int> child(static_cast<size_t>(n * nf), -2), orientation(static_cast<size_t>(n * nf), 0);
  std::vector<char> c0_used(static_cast<size_t>(n), 0), written(static_cast<size_t>(n), 0);
  for (const Connection& c : connections) {
    const size_t slot = static_cast<size_t>(c.passive * nf + c.face);
    child[slot] = c.active;
    orientation[slot] = c.orientation;
    if (c.active >= 0) c0_used[static_cast<size_t>(c.active)] = 1;
  }
  const std::function<void(int, std::string&)> write = [&](int u, std::string& out) {
    written[static_cast<size_t>(u)] = 1;
    out += '(';
    appendInt(out, std::llround(alpha[static_cast<size_t>(u)] * 1e6));
    if (inert(u)) out += 'i';
    for (int f = 0; f < nf; ++f) {
      const size_t slot = static_cast<size_t>(u * nf + f);
      if (child[slot] == -2) continue;
      out += 'f';
      appendInt(out, f);
      appendInt(out, orientation[slot]);
      if (child[slot] < 0) {
        out += "?";
      } else {
        write(child[slot], out);
      }
    }
    out += ')';
  };
  std::vector<std::string> trees;
  for (int u = 0; u < n; ++u) {
    if (c0_used[static_cast<size_t>(u)]) continue;
    trees.emplace_back();
    write(u, trees.back());
  }
  std::sort(trees.begin(), trees.end());
  std::string key;
  for (const std::string& t : trees) key += t;
  // The rings' modules, if any, by index.
  std::vector<Connection> rest;
  for (const Connection& c : connections)
    if (!written[static_cast<size_t>(c.passive)]) rest.push_back(c);
  if (!rest.empty()) {
    std::vector<double> ring_alpha;
    for (int u = 0; u < n; ++u) ring_alpha.push_back(written[static_cast<size_t>(u)] ? 0.0 : alpha[static_cast<size_t>(u)]);
    key += '#';
    key += labelledKey(rest, ring_alpha);
  }
  return key;
}

// The key of an evaluated state. The relaxed search adds every module's attitude up to its yaw (world up in
// the module frame): without it two states of the same docks and angles whose assemblies rest in different
// attitudes would be one, and a state the full search reaches could be missed.
std::string Search::nodeKey(const WorldState& world) const {
  std::vector<double> a;
  for (const WorldModule& m : world.modules) a.push_back(m.alpha);
  std::string key = stateKey(world.connections, a);
  if (relaxed_) {
    key += '^';
    for (const WorldModule& m : world.modules) {
      const Eigen::Vector3d up = m.T_world_module.linear().transpose().col(2);
      for (int i = 0; i < 3; ++i) appendInt(key, std::llround(up[i] * 1e6));
    }
  }
  return key;
}

int Search::heuristic(const std::vector<Connection>& connections) {
  if (!use_h_) return 0;
  return mapper_->lowerBound(labelledDocks(connections));
}

// Key of a component as the floor sees it: its docks, angles and the base attitude.
std::string Search::staticsKey(const WorldState& world, const std::vector<int>& comp) const {
  std::string key;
  key.reserve(128);
  std::vector<char> in(static_cast<size_t>(world.size()), 0);
  for (int m : comp) in[static_cast<size_t>(m)] = 1;
  for (const Connection& c : world.connections) {
    if (!in[static_cast<size_t>(c.active)]) continue;
    for (int v : {c.active, c.passive, c.face, c.orientation}) appendInt(key, v);
    key += ';';
  }
  key += '|';
  for (int m : comp) appendInt(key, std::llround(world.modules[static_cast<size_t>(m)].alpha * 1e6));
  const Eigen::Matrix3d& R = world.modules[static_cast<size_t>(comp[0])].T_world_module.linear();
  for (int i = 0; i < 9; ++i) appendInt(key, std::llround(R(i / 3, i % 3) * 1e6));
  return key;
}

bool Search::statics(const WorldState& world, const std::vector<int>& comp, const dynamics::Model* prebuilt) {
  const std::string k = staticsKey(world, comp);
  if (auto it = statics_cache_.find(k); it != statics_cache_.end()) return it->second;
  bool ok = false;
  try {
    std::unique_ptr<dynamics::Model> built;
    if (!prebuilt) built = std::make_unique<dynamics::Model>(dynamics::buildModel(buildKinematicTree(componentAssembly(world, comp))));
    const dynamics::Model& model = prebuilt ? *prebuilt : *built;
    auto& data = statics_data_[{model.nq, model.nbodies}];
    if (!data) data = std::make_unique<dynamics::ContactStaticsData>(model);
    // A prebuilt model is planJoints': rested as the joint turn rests it, from its base (where the turn
    // began), settling; a model built here is built where the component already rests.
    dynamics::ContactStaticsRequest request;
    if (prebuilt) request.rest = jointTurnRest();
    // Only the verdict is used: most states are proven feasible without the LP (docs/statics.md,
    // "A certificate before the LP").
    request.verdict_only = true;
    const dynamics::ContactStaticsResult r = dynamics::contactStatics(model, *data, componentAlpha(world, comp), request);
    ok = r.feasible;
  } catch (const std::exception&) {
    ok = false;  // an assembly the model rejects (cells overlapping at zero angles, an open loop)
  }
  statics_cache_.emplace(k, ok);
  return ok;
}

bool Search::collisionFree(const WorldState& world, const std::vector<int>& moving) {
  WorldCollisionRequest r;
  r.moving = moving;
  return !checker_.check(world, r).collision;
}

// Rests `comp` at `alpha` in `world` (base attitude kept, then settled after a joint turn) and checks it
// stands, holds and touches nothing.
bool Search::restedValid(WorldState& world, const std::vector<int>& comp, const Eigen::VectorXd& alpha,
                         bool check_collision, bool joint_turn) {
  RestOnFloorResult rest;
  try {
    rest = setComponentJoints(world, comp, alpha, joint_turn ? jointTurnRest() : RestOnFloorRequest{});
  } catch (const std::exception&) {
    return false;
  }
  if (!rest.stable) return false;
  if (comp.size() > 1 && !statics(world, comp)) return false;
  return !check_collision || collisionFree(world, comp);
}

bool Search::planJoints(const WorldState& world, const std::vector<int>& comp, const Eigen::VectorXd& target,
                        std::uint64_t step, Action& action, WorldState& out) {
  const Eigen::VectorXd start = componentAlpha(world, comp);
  const Eigen::Index n = start.size();
  const Eigen::VectorXd lower = Eigen::VectorXd::Constant(n, spec_.joint.lower);
  const Eigen::VectorXd upper = Eigen::VectorXd::Constant(n, spec_.joint.upper);
  // A failed attempt is not repeated: the same component, angles, attitude and target fail again.
  std::string key = staticsKey(world, comp) + '>';
  for (Eigen::Index i = 0; i < n; ++i) appendInt(key, std::llround(target[i] * 1e6));
  if (failed_joint_plans_.count(key)) return false;
  // The component's tree and model built once for every state the joint planner checks.
  WorldState scratch = world;
  std::shared_ptr<const KinematicTree> tree;
  std::unique_ptr<dynamics::Model> model;
  try {
    tree = std::make_shared<const KinematicTree>(
        buildKinematicTree(std::shared_ptr<const Assembly>(std::make_shared<Assembly>(componentAssembly(world, comp)))));
    model = std::make_unique<dynamics::Model>(dynamics::buildModel(tree));
  } catch (const std::exception&) {
    return false;
  }
  KinematicsData kin(*tree);
  // collisionFree(scratch, comp) at every state, the rest of the world gathered once (world_collision.hpp).
  const WorldCollisionChecker::GroupProbe group_probe = checker_.probeGroup(scratch, comp);
  Eigen::Matrix3d R_world_base = Eigen::Matrix3d::Identity();  // of the last state checked that stands
  bool settled = false;                                          // some state checked stands only settled
  // Every state checked, by its bits: whether it is valid and, where it stands, its rested attitude. OMPL's
  // validity checker, its motion validator, the simplifier, the final check and pathHolds ask for many
  // states more than once (about a third of the calls on a six-module search); each is worked out once.
  struct Checked {
    bool valid = false;
    bool stands = false;
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    bool settled = false;
  };
  std::unordered_map<std::string, Checked> checked;
  const auto bitsOf = [](const Eigen::VectorXd& q) {
    return std::string(reinterpret_cast<const char*>(q.data()), sizeof(double) * static_cast<size_t>(q.size()));
  };
  const JointValidityFn valid = [&](const Eigen::VectorXd& q) {
    std::string bits = bitsOf(q);
    if (const auto it = checked.find(bits); it != checked.end()) {
      if (it->second.stands) {
        R_world_base = it->second.R;
        settled = settled || it->second.settled;
      }
      return it->second.valid;
    }
    Checked c;
    const RestOnFloorResult rest = restOnFloor(*tree, kin, q, jointTurnRest());
    if (rest.stable) {
      c.stands = true;
      c.R = rest.T_world_base.linear();
      c.settled = rest.tilt > 0;
      R_world_base = c.R;
      settled = settled || c.settled;
      for (size_t k = 0; k < comp.size(); ++k) {
        WorldModule& m = scratch.modules[static_cast<size_t>(comp[k])];
        m.T_world_module = kin.T_world_frame[k][0];
        m.alpha = q[static_cast<Eigen::Index>(k)];
      }
      c.valid = !group_probe.check(scratch).collision && (comp.size() == 1 || statics(scratch, comp, model.get()));
    }
    checked.emplace(std::move(bits), c);
    return c.valid;
  };
  const double step_resolution = req_.joints.resolution;
  // Whether the rotation from Ra to Rb is by more than `angle` (< π): its cosine, (trace - 1) / 2, is less.
  const auto turnsMore = [](const Eigen::Matrix3d& Ra, const Eigen::Matrix3d& Rb, double angle) {
    return 0.5 * ((Ra.transpose() * Rb).trace() - 1.0) < std::cos(angle);
  };
  // The joint planner's step check: two consecutive states of a motion, both valid, rock smoothly, as
  // rocksSmoothly below checks a whole path: the attitude turns by at most kJointTurnMaxJump per
  // kJointTurnSample of joint motion, and where either state stands settled, the states between them
  // kJointTurnSample apart do too. OMPL then searches among paths that rock rather than fall.
  const JointStepFn step_valid = [&](const Eigen::VectorXd& from, const Eigen::VectorXd& to) {
    if (!valid(from)) return false;
    const Checked ra = checked.find(bitsOf(from))->second;
    const auto b = checked.find(bitsOf(to));
    if (b == checked.end() || !b->second.stands) return false;  // `to` was checked just before and did not stand
    const Checked rb = b->second;
    if (turnsMore(ra.R, rb.R, kJointTurnMaxJump * step_resolution / kJointTurnSample)) return false;
    if (!ra.settled && !rb.settled) return true;
    // The states between, as the replay samples them (sampleJointPath); the ends' attitudes are known.
    const std::vector<Eigen::VectorXd> fine = sampleJointPath({from, to}, kJointTurnSample);
    Eigen::Matrix3d R_before = ra.R;
    for (size_t i = 1; i + 1 < fine.size(); ++i) {
      if (!valid(fine[i]) || turnsMore(R_before, R_world_base, kJointTurnMaxJump)) return false;
      R_before = R_world_base;
    }
    return !turnsMore(R_before, rb.R, kJointTurnMaxJump);
  };
  // The path sampled `resolution` apart, every state valid and the settling continuous: the rested base
  // attitude turns by at most kJointTurnMaxJump per kJointTurnSample of joint motion (more is a fall onto
  // another support). A path along which the assembly settles is checked again at kJointTurnSample, as the
  // replay checks it: a fall can hide between two samples of the coarser resolution. Without settling
  // the resolution's guarantee holds as before (docs/planner.md, "Moving joints", "Resolution and what it guarantees").
  const auto rocksSmoothly = [&](const std::vector<Eigen::VectorXd>& path, double resolution) {
    const double max_jump = kJointTurnMaxJump * resolution / kJointTurnSample;
    Eigen::Matrix3d R_before = Eigen::Matrix3d::Identity();
    bool first = true;
    for (const Eigen::VectorXd& q : sampleJointPath(path, resolution)) {
      if (!valid(q)) return false;
      if (!first && turnsMore(R_before, R_world_base, max_jump)) return false;
      R_before = R_world_base;
      first = false;
    }
    return true;
  };
  JointPlanRequest jr = req_.joints;
  jr.seed = mixSeed(req_.seed, 2 * step + 1);
  jr.step_valid = step_valid;
  jr.time_limit = queryBudget(jr.time_limit);
  // A path found (a straight line or OMPL's): it rocks smoothly at the planner's resolution and, where it
  // settles, at the replay's.
  const auto pathHolds = [&](const std::vector<Eigen::VectorXd>& path) {
    settled = false;
    return rocksSmoothly(path, jr.resolution) && (!settled || rocksSmoothly(path, kJointTurnSample));
  };
  JointPlanResult r;
  try {
    if (n == 1 || straight_only_) {
      // One joint: the straight line is the only path, no sampling planner can do better. Several joints in
      // a node's first evaluation: the straight line (checked by pathHolds, as every path found is); OMPL waits
      // for the node's second evaluation.
      r.path = {start, target};
      r.solved = pathHolds(r.path);
      if (!r.solved && n > 1) {
        straight_failed_ = true;
        return false;  // not a failed joint plan: OMPL has not run
      }
    } else {
      // Where the component has more than PlanRequest::full_budget_joints joints, or the straight line passes
      // a state at which it cannot stand, OMPL gets PlanRequest::toppling_budget of its budget (docs/planner.md,
      // "Where the straight line topples", "Where OMPL seldom succeeds").
      if (req_.toppling_budget < 1.0) {
        bool cut = n > req_.full_budget_joints;
        if (cut) {
          ++wide_queries_;
        } else {
          const auto stands = [&](const Eigen::VectorXd& q) {
            if (const auto it = checked.find(bitsOf(q)); it != checked.end()) return it->second.stands;
            return restOnFloor(*tree, kin, q, jointTurnRest()).stable;
          };
          const std::vector<Eigen::VectorXd> line = sampleJointPath({start, target}, jr.resolution);
          cut = !std::all_of(line.begin(), line.end(), stands);
          toppling_queries_ += cut ? 1 : 0;
        }
        if (cut) {
          jr.time_limit = std::max(std::min(1e-3, jr.time_limit), jr.time_limit * req_.toppling_budget);  // at least 1 ms, never more than the whole
          if (jr.max_iterations > 0)
            jr.max_iterations = std::max(1u, static_cast<unsigned>(std::lround(jr.max_iterations * req_.toppling_budget)));
        }
      }
      r = planJointPath(lower, upper, start, target, valid, jr);
      r.solved = r.solved && pathHolds(r.path);
    }
  } catch (const std::exception&) {
    r.solved = false;
  }
  if (!r.solved) {
    failed_joint_plans_.insert(key);
    return false;
  }
  action = Action{};
  action.type = ActionType::SetJoints;
  for (int m : comp) action.assembly.push_back(world.modules[static_cast<size_t>(m)].id);
  action.joint_path = r.path;
  action.planner = r.planner;
  action.duration = jointPathDuration(r.path, Eigen::VectorXd::Constant(n, spec_.joint.velocity));
  out = world;
  return restedValid(out, comp, target, false, true);
}

// The nearest free slot of the floor's border (0.15 m in from the edge, slots 0.15 m apart, facing inwards)
// at least 0.2 m from every other module and touching nothing.
std::optional<Pose2> Search::parkingPose(const WorldState& world, int module) {
  const double inset = 0.15, pitch = 0.15, clearance = 0.2;
  const double hx = world.floor.size_x / 2 - inset, hy = world.floor.size_y / 2 - inset;
  if (hx <= 0 || hy <= 0) return std::nullopt;
  std::vector<Pose2> slots;
  for (double x = -hx; x <= hx + 1e-9; x += pitch) {
    slots.emplace_back(x, -hy, 0.0);                 // bottom edge, facing +y
    slots.emplace_back(x, hy, M_PI);                 // top edge, facing -y
  }
  for (double y = -hy + pitch; y <= hy - pitch + 1e-9; y += pitch) {
    slots.emplace_back(-hx, y, -M_PI / 2);           // left edge, facing +x
    slots.emplace_back(hx, y, M_PI / 2);             // right edge, facing -x
  }
  const Eigen::Vector2d here = world.modules[static_cast<size_t>(module)].T_world_module.translation().head<2>();
  std::sort(slots.begin(), slots.end(), [&](const Pose2& a, const Pose2& b) {
    const double da = (a.head<2>() - here).squaredNorm(), db = (b.head<2>() - here).squaredNorm();
    if (da != db) return da < db;
    return std::tie(a.x(), a.y()) < std::tie(b.x(), b.y());
  });
  const auto probe = checker_.probeModule(world, world.modules[static_cast<size_t>(module)].alpha, {module});
  for (const Pose2& s : slots) {
    bool clear = true;
    for (int m = 0; m < world.size() && clear; ++m) {
      if (m == module) continue;
      clear = (world.modules[static_cast<size_t>(m)].T_world_module.translation().head<2>() - s.head<2>()).norm() >= clearance;
    }
    if (!clear) continue;
    if (probe.check(upright(s)).collision) continue;
    return s;
  }
  return std::nullopt;
}

bool Search::drive(const WorldState& world, int module, const Pose2& from, const Pose2& to, std::uint64_t step,
                   Action& action) {
  const double alpha = world.modules[static_cast<size_t>(module)].alpha;
  // planDrive takes a pose's yaw as the direction of travel (drive_planner.cpp: heading (cos yaw, sin yaw));
  // plans, the replay and the world describe a module by its frame's yaw, and the module drives towards
  // C0. The two differ by forward_yaw_; converted here, at the one call.
  const auto toDrive = [&](const Pose2& p) { return Pose2(p.x(), p.y(), p.z() + forward_yaw_); };
  const auto fromDrive = [&](const Pose2& p) { return Pose2(p.x(), p.y(), p.z() - forward_yaw_); };
  const auto probe = checker_.probeModule(world, alpha, {module});
  const PoseValidityFn valid = [&](const Pose2& p) { return !probe.check(upright(fromDrive(p))).collision; };
  // The probe's clearance lets the checks skip the samples of open floor (drive_planner.hpp); same answers.
  const PoseClearanceFn clearance = [&](const Pose2& p) { return probe.clearance(upright(fromDrive(p))); };
  DriveRequest dr = req_.drive;
  dr.clearance = clearance;
  dr.clearance_reach = probe.reach();
  dr.seed = mixSeed(req_.seed, 2 * step);
  dr.bounds = Eigen::Vector4d(-world.floor.size_x / 2, -world.floor.size_y / 2, world.floor.size_x / 2,
                              world.floor.size_y / 2);
  dr.time_limit = queryBudget(dr.time_limit);
  DriveResult r;
  try {
    r = planDrive(toDrive(from), toDrive(to), valid, limits_, dr);
  } catch (const std::exception&) {
    return false;
  }
  if (!r.solved) return false;
  // planDrive checks a turn in place every resolution / 0.05 m rad (0.1 rad); the replay samples every
  // drive at its own, finer resolution (replay.hpp: 2 mm and 0.04 rad), and a brief contact between two of
  // the planner's samples fails the plan there (seen on a 10-module pair: a turn sweeping an arm past a
  // docked module). So the path is checked once more here at the replay's resolution.
  try {
    if (!drivePathValid(r.path, valid, ReplayRequest{}.drive_resolution, clearance, probe.reach())) return false;
  } catch (const std::exception&) {
    return false;
  }
  action = Action{};
  action.type = ActionType::Drive;
  action.module = world.modules[static_cast<size_t>(module)].id;
  for (const Pose2& p : r.path) action.drive_path.push_back(fromDrive(p));
  action.drive_path.front() = from;
  action.drive_path.back() = to;
  action.planner = r.planner;
  action.duration = r.duration;
  return true;
}

// The release of one dock, both parts resting; a single-module part backs off by `standoff` and parks.
bool Search::undockAfter(Node& node, WorldState& world, std::uint64_t step) {
  const Connection c = world.connections[static_cast<size_t>(node.move.connection)];
  world.connections.erase(world.connections.begin() + node.move.connection);
  const std::vector<int> comp_of = componentOf(world);
  const auto comps = components(world);
  const std::vector<int>& pa = comps[static_cast<size_t>(comp_of[static_cast<size_t>(c.active)])];
  const std::vector<int>& pp = comps[static_cast<size_t>(comp_of[static_cast<size_t>(c.passive)])];
  std::vector<int> moved;
  for (const std::vector<int>* part : {&pa, &pp}) {
    if (part->size() == 1) {
      // One module: it stands on its wheels where it is (it is not dropped: the floor must already carry it).
      if (!standsOnWheels(world.modules[static_cast<size_t>((*part)[0])])) return false;
    } else if (!restedValid(world, *part, componentAlpha(world, *part), false, false)) {
      return false;
    }
    moved.insert(moved.end(), part->begin(), part->end());
  }
  if (!collisionFree(world, moved)) return false;
  Action undock;
  undock.type = ActionType::Undock;
  undock.active = world.modules[static_cast<size_t>(c.active)].id;
  undock.duration = req_.timing.latch;
  node.actions.push_back(undock);
  // Single parts drive away: the active one backs straight off its partner first.
  int k = 0;
  for (const std::vector<int>* part : {&pa, &pp}) {
    if (part->size() != 1 || inert((*part)[0])) continue;  // an inert module stays where it is released
    const int m = (*part)[0];
    Pose2 pose = floorPose(world.modules[static_cast<size_t>(m)].T_world_module);
    if (m == c.active) {
      const Pose2 back(pose.x() + std::sin(pose.z()) * req_.standoff, pose.y() - std::cos(pose.z()) * req_.standoff,
                       pose.z());
      const auto probe = checker_.probeModule(world, world.modules[static_cast<size_t>(m)].alpha, {m});
      for (int i = 1; i <= 10; ++i)
        if (probe.check(upright(pose + (back - pose) * (i / 10.0))).collision) return false;
      Action retreat;
      retreat.type = ActionType::Drive;
      retreat.module = world.modules[static_cast<size_t>(m)].id;
      retreat.drive_path = {pose, back};
      retreat.duration = req_.standoff / limits_.max_speed;
      node.actions.push_back(retreat);
      world.modules[static_cast<size_t>(m)].T_world_module = upright(back);
      pose = back;
    }
    const auto park = parkingPose(world, m);
    if (!park) return false;
    Action go;
    if (!drive(world, m, pose, *park, step * 4 + static_cast<std::uint64_t>(k++), go)) return false;
    node.actions.push_back(go);
    world.modules[static_cast<size_t>(m)].T_world_module = upright(*park);
  }
  return true;
}

// Whether undocking connection `ci` leaves parts that rest: a single module upright on its wheels where it
// is, a larger part stable and within the ratings (no collision or drive checked: a cheap filter).
bool Search::splitRests(const WorldState& before, int ci) {
  WorldState world = before;
  const Connection c = world.connections[static_cast<size_t>(ci)];
  world.connections.erase(world.connections.begin() + ci);
  const std::vector<int> comp_of = componentOf(world);
  const auto comps = components(world);
  for (int end : {c.active, c.passive}) {
    const std::vector<int>& part = comps[static_cast<size_t>(comp_of[static_cast<size_t>(end)])];
    if (part.size() == 1) {
      if (!standsOnWheels(world.modules[static_cast<size_t>(part[0])])) return false;
    } else if (!restedValid(world, part, componentAlpha(world, part), false, false)) {
      return false;
    }
  }
  return true;
}

bool Search::evalUndock(Node& node, const WorldState& before, std::uint64_t step) {
  if (node.move.joint_module < 0) {
    WorldState world = before;
    const size_t mark = node.actions.size();
    if (undockAfter(node, world, step)) {
      node.world = std::move(world);
      return true;
    }
    node.actions.resize(mark);
    if (exact_moves_ || req_.every_undock_variant) return false;  // the joint variants are moves of their own
  }
  // One joint of the component to a grid value first (e.g. to bring a leaf upright onto the floor): the
  // move's joint where it names one, else the first that works.
  const Connection c = before.connections[static_cast<size_t>(node.move.connection)];
  const auto comps = components(before);
  const std::vector<int> comp = comps[static_cast<size_t>(componentOf(before)[static_cast<size_t>(c.active)])];
  const size_t turnable = holdsInert(comp) ? 0 : comp.size();  // no joint of an assembly with an inert module
  for (size_t k = 0; k < turnable; ++k) {
    for (double v : req_.joint_grid) {
      const Eigen::VectorXd alpha0 = componentAlpha(before, comp);
      if (std::abs(alpha0[static_cast<Eigen::Index>(k)] - v) < 1e-9) continue;
      if (node.move.joint_module >= 0 && (comp[k] != node.move.joint_module || std::abs(node.move.joint_value - v) > 1e-9))
        continue;
      if (secondsSince(t0_) > req_.time_limit || req_.stop.eval()) return false;
      Eigen::VectorXd target = alpha0;
      target[static_cast<Eigen::Index>(k)] = v;
      WorldState probe = before;
      if (!restedValid(probe, comp, target, true, true) || !splitRests(probe, node.move.connection)) continue;
      Action joints;
      WorldState moved;
      if (!planJoints(before, comp, target, step * 64 + k * 4 + 1, joints, moved)) continue;
      node.actions.clear();
      node.actions.push_back(joints);
      if (undockAfter(node, moved, step)) {
        node.world = std::move(moved);
        return true;
      }
    }
  }
  return false;
}

// Drives the free module `m` to the free pose nearest to the build site (PlanRequest::build_site, by default
// the floor's centre; a grid 0.15 m apart, 0.3 m in from the edges, its yaw kept, at least 0.3 m from every
// other module and touching nothing) when that pose is more than 0.05 m nearer to the site than where it
// stands; true (with the drive in `action` and `world` updated) when it moved.
//
// A pose with room for the goal comes first (the goal's spread around it clear, see roomy below), since an
// assembly grows from the module it starts at and one started beside a wall of other bodies could not be
// finished (a crowded floor: the simulator's self-assembly, docs/swarm.md). Where it already stands with
// that room and no pose with room is 0.05 m nearer the site, it stays; where no pose has the room, the rule
// above applies alone.
bool Search::stage(WorldState& world, int m, std::uint64_t step, Action& action) {
  // Only a module on its wheels drives (one lying on a side is docked where it lies).
  if (!isUpright(world.modules[static_cast<size_t>(m)].T_world_module, kPoseTol)) return false;
  const double inset = 0.3, pitch = 0.15, clearance = 0.3;
  const double hx = world.floor.size_x / 2 - inset, hy = world.floor.size_y / 2 - inset;
  if (hx < 0 || hy < 0) return false;
  const Pose2 here = floorPose(world.modules[static_cast<size_t>(m)].T_world_module);
  const Eigen::Vector2d site = req_.build_site;
  const double here_d = (here.head<2>() - site).norm();
  const double fx = world.floor.size_x / 2, fy = world.floor.size_y / 2;
  // Room for the goal at pose p: the floor within the goal's spread (plus an edge) of p is inside the floor
  // and clear of obstacles and of every other module, so the goal fits whichever of its modules p becomes
  // and whichever way it grows, with room to drive round it. Free modules count: they leave only to dock,
  // so one that stands where the assembly grows walls it in (ten free modules in a cluster around their
  // build site found no plan at any budget; counted, the copy is started beside the cluster). Room only
  // for the goal's own footprint, tried as a second grade, packed the copies of a crowded floor so close
  // that their later approaches were blocked (234 of 270 docks of the 300-module run of docs/performance.md
  // against 265).
  const double room = goal_spread_ + spec_.edge;
  const auto roomy = [&](const Pose2& p) {
    if (std::abs(p.x()) > fx - room || std::abs(p.y()) > fy - room) return false;
    for (const Obstacle& o : world.obstacles)
      if ((o.center.head<2>() - p.head<2>()).norm() - 0.5 * o.size.head<2>().norm() < room) return false;
    for (int k = 0; k < world.size(); ++k)
      if (k != m && (world.modules[static_cast<size_t>(k)].T_world_module.translation().head<2>() - p.head<2>()).norm() < room)
        return false;
    return true;
  };
  std::vector<Pose2> slots;
  for (double x = -std::floor(hx / pitch) * pitch; x <= hx + 1e-9; x += pitch)
    for (double y = -std::floor(hy / pitch) * pitch; y <= hy + 1e-9; y += pitch) slots.emplace_back(x, y, here.z());
  std::sort(slots.begin(), slots.end(), [&site](const Pose2& a, const Pose2& b) {
    const double da = (a.head<2>() - site).squaredNorm(), db = (b.head<2>() - site).squaredNorm();
    if (da != db) return da < db;
    return std::tie(a.x(), a.y()) < std::tie(b.x(), b.y());
  });
  const auto probe = checker_.probeModule(world, world.modules[static_cast<size_t>(m)].alpha, {m});
  const auto usable = [&](const Pose2& s) {
    for (int k = 0; k < world.size(); ++k)
      if (k != m && (world.modules[static_cast<size_t>(k)].T_world_module.translation().head<2>() - s.head<2>()).norm() < clearance)
        return false;
    return !probe.check(upright(s)).collision;
  };
  const auto driveTo = [&](const Pose2& s) {
    if (!drive(world, m, here, s, step, action)) return false;
    world.modules[static_cast<size_t>(m)].T_world_module = upright(s);
    return true;
  };
  // The nearest pose with room, unless the module has room where it stands and no such pose is 0.05 m
  // nearer the site; when no pose has room and the module has none where it stands, the rule without room.
  const bool here_roomy = roomy(here);
  for (const Pose2& s : slots) {
    if (!roomy(s)) continue;
    if (here_roomy && (s.head<2>() - site).norm() > here_d - 0.05) return false;
    if (!usable(s)) continue;
    return driveTo(s);  // a failed drive: docked where it stands
  }
  if (here_roomy) return false;
  for (const Pose2& s : slots) {
    if ((s.head<2>() - site).norm() > here_d - 0.05) return false;
    if (!usable(s)) continue;
    return driveTo(s);
  }
  return false;
}

bool Search::evalDock(Node& node, const WorldState& given, std::uint64_t step) {
  const auto comps = components(given);
  const std::vector<int> cof = componentOf(given);
  const std::vector<int> target_comp = comps[static_cast<size_t>(cof[static_cast<size_t>(node.move.passive)])];
  // A free target (the first dock of a new assembly) first drives towards the build site, where the
  // assembly has room to grow (an assembly started at the border runs off the floor; docs/planner.md).
  WorldState before = given;
  if (target_comp.size() == 1 && !inert(node.move.passive)) {
    Action go;
    if (stage(before, node.move.passive, step * 4 + 3, go)) node.actions.push_back(go);
  }
  WorldState world = before;
  // The free modules (upright, alone, not the target), nearest to the pre-dock pose first.
  const auto freeNearest = [&](const WorldState& w, const Pose2& pre_dock) {
    std::vector<std::pair<double, int>> free;
    for (const auto& comp : comps) {
      if (comp.size() != 1 || comp[0] == node.move.passive || inert(comp[0])) continue;
      if (node.move.active >= 0 && comp[0] != node.move.active) continue;  // a move that names its module
      if (!std::isnan(guide_alpha_) && std::abs(w.modules[static_cast<size_t>(comp[0])].alpha - guide_alpha_) > 1e-9)
        continue;  // a followed guide: a module of the guide's kind (followGuide)
      const WorldModule& m = w.modules[static_cast<size_t>(comp[0])];
      if (!isUpright(m.T_world_module, kPoseTol)) continue;
      free.push_back({(m.T_world_module.translation().head<2>() - pre_dock.head<2>()).norm(), comp[0]});
    }
    std::sort(free.begin(), free.end());
    return free;
  };
  // w with module a at fd's docked pose and its C0 latched by the move's dock.
  const auto dockedWorld = [&](const WorldState& w, const FloorDock& fd, int a) {
    WorldState docked = w;
    docked.modules[static_cast<size_t>(a)].T_world_module = fd.T_world_active;
    Connection c;
    c.active = a;
    c.passive = node.move.passive;
    c.face = node.move.face;
    c.orientation = node.move.orientation;
    docked.connections.push_back(c);
    return docked;
  };
  // Module a docked at fd in w: it touches nothing there, at the pre-dock pose and along the approach
  // (checked at 5 mm), and the merged assembly holds (contact statics). Only a's joint angle and which module
  // is left out of the collision depend on a.
  const auto dockFits = [&](const WorldState& w, const FloorDock& fd, int a) {
    if (approachCollides(checker_, w, fd, w.modules[static_cast<size_t>(a)].alpha, {a})) return false;
    const WorldState docked = dockedWorld(w, fd, a);
    std::vector<int> merged = target_comp;
    merged.push_back(a);
    std::sort(merged.begin(), merged.end());
    return statics(docked, merged);
  };
  if (node.move.joint_module >= 0) {
    Eigen::VectorXd target = componentAlpha(before, target_comp);
    const auto pos = std::find(target_comp.begin(), target_comp.end(), node.move.joint_module) - target_comp.begin();
    target[pos] = node.move.joint_value;
    // Fail fast before OMPL: the joint path ends in the component rested at the target angles (planJoints
    // below: setComponentJoints), so that world must be valid (stable, within the ratings, touching nothing:
    // the joint path's goal check), give the face at the move's N, and take the nearest free module docked
    // (the first candidate's checks of the loop below). The same checks, made before the path is planned.
    WorldState probe = before;
    if (!restedValid(probe, target_comp, target, true, true)) return false;
    const auto pfd = floorDockAtHeight(probe, node.move.passive, node.move.face, h0_, req_.standoff);
    if (!pfd || pfd->orientation != node.move.orientation) return false;
    const auto free = freeNearest(probe, pfd->pre_dock);
    if (free.empty() || !dockFits(probe, *pfd, free[0].second)) return false;
    Action joints;
    if (!planJoints(before, target_comp, target, step * 64 + 1, joints, world)) return false;
    node.actions.push_back(joints);
  }
  const auto fd = floorDockAtHeight(world, node.move.passive, node.move.face, h0_, req_.standoff);
  if (!fd || fd->orientation != node.move.orientation) return false;
  const auto free = freeNearest(world, fd->pre_dock);
  const size_t mark = node.actions.size();
  for (size_t i = 0; i < free.size() && i < 2; ++i) {
    const int a = free[i].second;
    node.actions.resize(mark);
    if (!dockFits(world, *fd, a)) return false;
    Action go;
    const Pose2 from = floorPose(world.modules[static_cast<size_t>(a)].T_world_module);
    if (!drive(world, a, from, fd->pre_dock, step * 4 + i, go)) continue;
    node.actions.push_back(go);
    Action dock;
    dock.type = ActionType::Dock;
    dock.active = world.modules[static_cast<size_t>(a)].id;
    dock.passive = world.modules[static_cast<size_t>(node.move.passive)].id;
    dock.face = spec_.face(node.move.face).name;
    dock.orientation = node.move.orientation;
    dock.approach = {fd->pre_dock, fd->docked};
    dock.duration = req_.standoff / limits_.max_speed + req_.timing.latch;
    node.actions.push_back(dock);
    node.world = dockedWorld(world, *fd, a);
    return true;
  }
  return false;
}

bool Search::evalClose(Node& node, const WorldState& before) {
  WorldState world = before;
  Connection c;
  c.active = node.move.active;
  c.passive = node.move.passive;
  c.face = node.move.face;
  c.orientation = node.move.orientation;
  world.connections.push_back(c);
  const auto comps = components(world);
  const std::vector<int> comp = comps[static_cast<size_t>(componentOf(world)[static_cast<size_t>(c.active)])];
  if (!statics(world, comp)) return false;
  Action dock;
  dock.type = ActionType::Dock;
  dock.active = world.modules[static_cast<size_t>(c.active)].id;
  dock.passive = world.modules[static_cast<size_t>(c.passive)].id;
  dock.face = spec_.face(c.face).name;
  dock.orientation = c.orientation;
  dock.duration = req_.timing.latch;
  node.actions.push_back(dock);
  node.world = std::move(world);
  return true;
}

// The relaxed search's evaluation: the world after the move with the checks of the full evaluation
// (evalUndock, evalDock, evalClose) that depend on the assemblies involved alone, each at the move's end:
// the joint turned first, the component rested anew (attitude of its base kept, dropped) stable, within
// the ratings and clear of itself and the floor; a released single module upright at the floor; the face
// dockable from the floor at the move's N, the docking module clear of the target's assembly at the
// pre-dock pose, along the approach and docked, the merged assembly within the ratings; a closed ring
// within the ratings. What depends on where things stand on the floor (other assemblies, obstacles, the
// floor's edge, drives, parking) and the joint paths between the ends are not checked.
bool Search::evaluateRelaxed(Node& node, const WorldState& before) {
  WorldState world = before;
  const Move& mv = node.move;
  const auto comps0 = components(world);
  const std::vector<int> cof0 = componentOf(world);
  const auto holds = [&](const WorldState& w, const std::vector<int>& comp, const RestOnFloorResult& rest) {
    if (!rest.stable) return false;
    if (comp.size() > 1 && !statics(w, comp)) return false;
    return !intrinsicChecker().check(componentWorld(w, comp)).collision;
  };
  if (mv.kind != Move::Close && mv.joint_module >= 0) {
    const std::vector<int>& comp = comps0[static_cast<size_t>(cof0[static_cast<size_t>(mv.joint_module)])];
    Eigen::VectorXd target = componentAlpha(world, comp);
    target[std::find(comp.begin(), comp.end(), mv.joint_module) - comp.begin()] = mv.joint_value;
    // A lone module's one joint has the straight line as its only path (planJoints): checked at the joint
    // planner's resolution, coarser than the full search's (which also checks that it rocks smoothly), each
    // state rested from where the turn began as there; a larger component only at the path's end.
    std::vector<Eigen::VectorXd> line = {target};
    if (comp.size() == 1) line = sampleJointPath({componentAlpha(world, comp), target}, req_.joints.resolution);
    const WorldState began = world;
    for (const Eigen::VectorXd& q : line) {
      world = began;
      RestOnFloorResult rest;
      try {
        rest = setComponentJoints(world, comp, q, jointTurnRest());
      } catch (const std::exception&) {
        return false;
      }
      if (!holds(world, comp, rest)) return false;
    }
  }
  if (mv.kind == Move::Undock) {
    const Connection c = world.connections[static_cast<size_t>(mv.connection)];
    world.connections.erase(world.connections.begin() + mv.connection);
    const auto comps = components(world);
    const std::vector<int> cof = componentOf(world);
    for (int end : {c.active, c.passive}) {
      const std::vector<int>& part = comps[static_cast<size_t>(cof[static_cast<size_t>(end)])];
      if (part.size() == 1) {
        if (!standsOnWheels(world.modules[static_cast<size_t>(part[0])])) return false;
        continue;
      }
      RestOnFloorResult rest;
      try {
        rest = setComponentJoints(world, part, componentAlpha(world, part));
      } catch (const std::exception&) {
        return false;
      }
      if (!holds(world, part, rest)) return false;
    }
  } else if (mv.kind == Move::Dock) {
    const auto fd = floorDockAtHeight(world, mv.passive, mv.face, h0_, req_.standoff);
    if (!fd || fd->orientation != mv.orientation) return false;
    std::vector<int> target = comps0[static_cast<size_t>(cof0[static_cast<size_t>(mv.passive)])];
    if (approachCollides(intrinsicChecker(), componentWorld(world, target), *fd,
                         world.modules[static_cast<size_t>(mv.active)].alpha, {}))
      return false;
    world.modules[static_cast<size_t>(mv.active)].T_world_module = fd->T_world_active;
    world.connections.push_back({mv.active, mv.passive, mv.face, mv.orientation});
    target.push_back(mv.active);
    std::sort(target.begin(), target.end());
    if (!statics(world, target)) return false;
  } else if (mv.kind == Move::Close) {
    world.connections.push_back({mv.active, mv.passive, mv.face, mv.orientation});
    const std::vector<int>& comp = comps0[static_cast<size_t>(cof0[static_cast<size_t>(mv.active)])];
    if (!statics(world, comp)) return false;
  }
  node.world = std::move(world);
  return true;
}

// The relaxed search's goal test: the configuration is the goal's, and where the goal's angles differ, a
// component that can move its joints (more than one module, none inert) holds them.
bool Search::relaxedGoal(const Node& node) {
  const auto iso = findIsomorphism(group_, static_cast<int>(spec_.faces.size()), node.world.size(),
                                   labelledDocks(node.world.connections), goal_docks_);
  if (!iso) return false;
  for (const auto& comp : components(node.world)) {
    if (comp.size() > 1 && !holdsInert(comp)) continue;
    for (int u : comp) {
      const double want = group_.elements[static_cast<size_t>(iso->element[static_cast<size_t>(u)])].axis_sign *
                          goal_world_.modules[static_cast<size_t>(iso->goal_of[static_cast<size_t>(u)])].alpha;
      if (std::abs(node.world.modules[static_cast<size_t>(u)].alpha - want) >= 1e-9) return false;
    }
  }
  return true;
}

WorldCollisionChecker& Search::intrinsicChecker() {
  if (!intrinsic_checker_) {
    FloorSpec unbounded;
    unbounded.size_x = unbounded.size_y = 1e6;
    intrinsic_checker_ = std::make_unique<WorldCollisionChecker>(spec_, unbounded, std::vector<Obstacle>{});
  }
  return *intrinsic_checker_;
}

bool Search::evaluate(Node& node, const Node& parent) {
  const std::uint64_t step = node.seq;
  switch (node.move.kind) {
    case Move::Undock: return evalUndock(node, parent.world, step);
    case Move::Dock: return evalDock(node, parent.world, step);
    case Move::Close: return evalClose(node, parent.world);
    case Move::Root: return true;
  }
  return false;
}

void Search::push(Node node) {
  // The predicted key: the graph after the move and the angles the move sets (a dock's free module is any).
  const Node& parent = nodes_[static_cast<size_t>(node.parent)];
  std::vector<Connection> conns = parent.world.connections;
  std::vector<double> alpha;
  for (const WorldModule& m : parent.world.modules) alpha.push_back(m.alpha);
  std::string tag;
  if (node.move.kind == Move::Undock) {
    conns.erase(conns.begin() + node.move.connection);
  } else if (node.move.kind == Move::Dock) {
    Connection c;
    c.active = -1;
    c.passive = node.move.passive;
    c.face = node.move.face;
    c.orientation = node.move.orientation;
    conns.push_back(c);
  } else if (node.move.kind == Move::Close) {
    Connection c;
    c.active = node.move.active;
    c.passive = node.move.passive;
    c.face = node.move.face;
    c.orientation = node.move.orientation;
    conns.push_back(c);
  }
  if (node.move.joint_module >= 0) alpha[static_cast<size_t>(node.move.joint_module)] = node.move.joint_value;
  // For the heuristic a dock's active module is one of the free ones: any will do for K (free modules
  // keep no dock), so the first free module stands for it.
  if (node.move.kind == Move::Dock) {
    const auto comps = components(parent.world);
    int stand_in = -1;
    for (const auto& comp : comps)
      if (comp.size() == 1 && comp[0] != node.move.passive) {
        stand_in = comp[0];
        break;
      }
    if (stand_in < 0) return;
    std::vector<Connection> with = conns;
    with.back().active = stand_in;
    node.h = heuristic(with);
  } else {
    node.h = heuristic(conns);
  }
  // The relaxed search keys states by attitude too (nodeKey), which the move alone does not predict: its
  // duplicates are dropped once evaluated (closed_).
  if (!relaxed_) {
    const std::string pkey = stateKey(conns, alpha);
    if (auto it = best_open_g_.find(pkey); it != best_open_g_.end() && it->second <= node.g) return;
    best_open_g_[pkey] = node.g;
  }
  node.seq = ++seq_;
  const double f = node.g + weight_ * node.h;
  nodes_.push_back(std::move(node));
  const int rank = nodes_.back().move.joint_module >= 0 ? 1 : 0;
  open_.push({f, nodes_.back().g, rank, nodes_.back().seq, static_cast<int>(nodes_.size()) - 1, false});
}

void Search::expand(int index) {
  ++expanded_;
  const WorldState& world = nodes_[static_cast<size_t>(index)].world;
  const int g = nodes_[static_cast<size_t>(index)].g;
  const auto comps = components(world);
  const std::vector<int> cof = componentOf(world);
  std::vector<Node> out;
  // Undocks.
  for (size_t c = 0; c < world.connections.size(); ++c) {
    if (inert(world.connections[c].active)) continue;  // its latch cannot run
    Node n;
    n.parent = index;
    n.move.kind = Move::Undock;
    n.move.connection = static_cast<int>(c);
    n.g = g + 1;
    out.push_back(n);
    // Each joint that may be turned to a grid value before this undock: a successor of its own in the
    // relaxed search (which must offer every alternative the full search may take) and, with
    // every_undock_variant, in the full search. Otherwise the undock turns the first joint that works
    // when the plain undock fails (evalUndock).
    if (!relaxed_ && !req_.every_undock_variant) continue;
    const std::vector<int>& comp = comps[static_cast<size_t>(cof[static_cast<size_t>(world.connections[c].active)])];
    if (holdsInert(comp)) continue;
    for (int m : comp)
      for (double v : req_.joint_grid) {
        if (std::abs(world.modules[static_cast<size_t>(m)].alpha - v) < 1e-9) continue;
        n.move.joint_module = m;
        n.move.joint_value = v;
        out.push_back(n);
      }
  }
  // Docks: only when some free module is there to drive.
  int free_count = 0;
  for (const auto& comp : comps) free_count += comp.size() == 1 && !inert(comp[0]) ? 1 : 0;
  if (free_count > 0) {
    for (const FloorDock& d : floorDocks(world, req_.standoff)) {
      // A free target needs another free module to drive to it (one that can act: an inert target needs one).
      if (comps[static_cast<size_t>(cof[static_cast<size_t>(d.passive)])].size() == 1 && !inert(d.passive) && free_count < 2) continue;
      Node n;
      n.parent = index;
      n.move.kind = Move::Dock;
      n.move.passive = d.passive;
      n.move.face = d.face;
      n.move.orientation = d.orientation;
      n.g = g + 1;
      out.push_back(std::move(n));
    }
    // The same with the target module's joint turned to a grid value first: other faces, other N.
    for (int p = 0; p < world.size(); ++p) {
      const std::vector<int>& comp = comps[static_cast<size_t>(cof[static_cast<size_t>(p)])];
      if ((comp.size() == 1 && free_count < 2) || holdsInert(comp)) continue;
      for (double v : req_.joint_grid) {
        if (std::abs(world.modules[static_cast<size_t>(p)].alpha - v) < 1e-9) continue;
        WorldState probe = world;
        Eigen::VectorXd target = componentAlpha(world, comp);
        target[std::find(comp.begin(), comp.end(), p) - comp.begin()] = v;
        RestOnFloorResult rest;
        try {
          rest = setComponentJoints(probe, comp, target, jointTurnRest());
        } catch (const std::exception&) {
          continue;
        }
        if (!rest.stable) continue;
        for (int face = 0; face < static_cast<int>(spec_.faces.size()); ++face) {
          const auto d = floorDockAtHeight(probe, p, face, h0_, req_.standoff);
          if (!d) continue;
          Node n;
          n.parent = index;
          n.move.kind = Move::Dock;
          n.move.passive = p;
          n.move.face = face;
          n.move.orientation = d->orientation;
          n.move.joint_module = p;
          n.move.joint_value = v;
          n.g = g + 1;
          out.push_back(std::move(n));
        }
      }
    }
  }
  // Ring closures: a free C0 back to back with a free passive face of its own assembly.
  const int active_face = spec_.activeFace();
  std::vector<char> c0_used(static_cast<size_t>(world.size()), 0);
  for (const Connection& c : world.connections) c0_used[static_cast<size_t>(c.active)] = 1;
  for (int a = 0; a < world.size(); ++a) {
    if (c0_used[static_cast<size_t>(a)] || comps[static_cast<size_t>(cof[static_cast<size_t>(a)])].size() < 3 || inert(a)) continue;
    const Eigen::Isometry3d T_c0 = world.modules[static_cast<size_t>(a)].T_world_module * spec_.face(active_face).T_frame_face;
    for (int p : comps[static_cast<size_t>(cof[static_cast<size_t>(a)])]) {
      if (p == a) continue;
      const WorldModule& pm = world.modules[static_cast<size_t>(p)];
      for (int face = 0; face < static_cast<int>(spec_.faces.size()); ++face) {
        const FaceSpec& f = spec_.face(face);
        if (f.role != FaceRole::Passive) continue;
        bool used = false;
        for (const Connection& c : world.connections) used = used || (c.passive == p && c.face == face);
        if (used) continue;
        const Eigen::Isometry3d T_frame =
            f.frame == 0 ? pm.T_world_module : pm.T_world_module * expRevolute(spec_.joint.axis, spec_.joint.point, pm.alpha);
        const Eigen::Isometry3d T_face = T_frame * f.T_frame_face;
        if ((T_face.translation() - T_c0.translation()).norm() > kPoseTol) continue;
        for (int N : f.orientations) {
          const Eigen::Isometry3d want = T_c0 * T_activeFace_passiveFace(spec_, N);
          if ((want.linear() - T_face.linear()).norm() > 1e-6) continue;
          Node n;
          n.parent = index;
          n.move.kind = Move::Close;
          n.move.active = a;
          n.move.passive = p;
          n.move.face = face;
          n.move.orientation = N;
          n.g = g + 1;
          out.push_back(std::move(n));
        }
      }
    }
  }
  // The relaxed search docks every free upright module in turn, where the full search takes the nearest
  // that can drive. Free modules are not alike even at one motor angle: a component rests with the attitude
  // of its lowest-indexed module kept (setComponentJoints), so which index docks decides which part stays
  // put at every later joint turn.
  if (relaxed_) {
    std::vector<Node> docks;
    for (Node& n : out) {
      if (n.move.kind != Move::Dock) {
        docks.push_back(std::move(n));
        continue;
      }
      for (const auto& comp : comps) {
        if (comp.size() != 1 || comp[0] == n.move.passive || inert(comp[0])) continue;
        if (!isUpright(world.modules[static_cast<size_t>(comp[0])].T_world_module, kPoseTol)) continue;
        Node d = n;
        d.move.active = comp[0];
        docks.push_back(std::move(d));
      }
    }
    out = std::move(docks);
  }
  for (Node& n : out) push(std::move(n));
}

// The moves from the root to node `index`.
std::vector<Move> Search::movesTo(int index) const {
  std::vector<Move> moves;
  for (int i = index; i > 0; i = nodes_[static_cast<size_t>(i)].parent) moves.push_back(nodes_[static_cast<size_t>(i)].move);
  std::reverse(moves.begin(), moves.end());
  return moves;
}

// Follows `moves` from the root with the full evaluation of each (OMPL included) and the goal test at the
// end: a relaxed plan (relaxedPlans) made real. False at the first move that fails, or when the end is not
// the goal; the followed nodes stay out of the open list.
bool Search::followGuide(const std::vector<Move>& given, PlanResult& result) {
  std::vector<Move> moves = given;
  int at = 0;
  struct Following {  // exact_moves_ and guide_alpha_ hold only while the guide is followed
    Search& s;
    explicit Following(Search& search) : s(search) { s.exact_moves_ = true; }
    ~Following() {
      s.exact_moves_ = false;
      s.guide_alpha_ = std::nan("");
    }
  } following(*this);
  for (size_t i = 0; i < moves.size(); ++i) {
    Move mv = moves[i];
    if (secondsSince(t0_) > req_.time_limit || req_.stop.eval() ||
        (req_.max_evaluations > 0 && evaluations_ >= req_.max_evaluations))
      return false;
    // A dock is made by the nearest free module of the guide's kind (its motor angle), as the search
    // would: free modules of one angle are alike to the relaxed search, so the rest of the guide swaps
    // the two modules' indices.
    const int guided = mv.kind == Move::Dock ? mv.active : -1;
    if (guided >= 0) {
      guide_alpha_ = nodes_[static_cast<size_t>(at)].world.modules[static_cast<size_t>(guided)].alpha;
      mv.active = -1;
    }
    Node n;
    n.parent = at;
    n.move = mv;
    n.g = nodes_[static_cast<size_t>(at)].g + 1;
    n.seq = ++seq_;
    ++evaluated_;
    ++evaluations_;
    const bool ok = evaluate(n, nodes_[static_cast<size_t>(at)]);
    guide_alpha_ = std::nan("");
    if (!ok) return false;
    if (guided >= 0) {
      const int used = n.world.connections.back().active;
      const auto swap = [&](int& m) { m = m == used ? guided : m == guided ? used : m; };
      for (size_t j = i + 1; j < moves.size(); ++j) {
        swap(moves[j].passive);
        swap(moves[j].active);
        swap(moves[j].joint_module);
      }
    }
    n.evaluated = true;
    n.key = nodeKey(n.world);
    nodes_.push_back(std::move(n));
    at = static_cast<int>(nodes_.size()) - 1;
  }
  return nodes_[static_cast<size_t>(at)].world.connections.size() == goal_docks_.size() && finish(at, result);
}

bool Search::finish(int index, PlanResult& result) {
  const Node& node = nodes_[static_cast<size_t>(index)];
  const int n = node.world.size();
  const auto iso = findIsomorphism(group_, static_cast<int>(spec_.faces.size()), n, labelledDocks(node.world.connections),
                                   goal_docks_);
  if (!iso) return false;
  // The goal's joint angles, read in each module's description (the element's axis sign).
  std::vector<Action> tail;
  WorldState world = node.world;
  for (const auto& comp : components(world)) {
    Eigen::VectorXd target(static_cast<Eigen::Index>(comp.size()));
    for (size_t k = 0; k < comp.size(); ++k) {
      const int u = comp[k];
      const int e = iso->element[static_cast<size_t>(u)];
      target[static_cast<Eigen::Index>(k)] =
          group_.elements[static_cast<size_t>(e)].axis_sign * goal_world_.modules[static_cast<size_t>(iso->goal_of[static_cast<size_t>(u)])].alpha;
    }
    const Eigen::VectorXd current = componentAlpha(world, comp);
    if ((current - target).cwiseAbs().maxCoeff() < 1e-9) continue;
    if (comp.size() == 1 || holdsInert(comp)) return false;  // a free module's joint is not part of the search
    Action joints;
    WorldState moved;
    if (!planJoints(world, comp, target, node.seq * 64 + 63, joints, moved)) return false;
    world = std::move(moved);
    tail.push_back(joints);
  }
  // The plan: the actions from the root down.
  std::vector<int> chain;
  for (int i = index; i >= 0; i = nodes_[static_cast<size_t>(i)].parent) chain.push_back(i);
  std::reverse(chain.begin(), chain.end());
  Plan& plan = result.plan;
  plan.start = start_;
  plan.goal = goal_;
  double t = 0;
  for (int i : chain) {
    for (Action a : nodes_[static_cast<size_t>(i)].actions) {
      a.t_start = t;
      t += a.duration;
      plan.docks += a.type == ActionType::Dock ? 1 : 0;
      plan.undocks += a.type == ActionType::Undock ? 1 : 0;
      plan.actions.push_back(std::move(a));
    }
  }
  for (Action a : tail) {
    a.t_start = t;
    t += a.duration;
    plan.actions.push_back(std::move(a));
  }
  for (int u = 0; u < n; ++u)
    plan.mapping[world.modules[static_cast<size_t>(u)].id] =
        goal_world_.modules[static_cast<size_t>(iso->goal_of[static_cast<size_t>(u)])].id;
  plan.seed = req_.seed;
  result.final_scene = sceneFromWorld(world, goal_.name.empty() ? "final" : goal_.name);
  return true;
}

// The relaxed search's A* from the start (relaxed_ only): weight 1 and the same consistent heuristic, so
// the first goal popped is a cheapest relaxed plan; the loop goes on through the entries of that f for
// other plans of the same cost (up to kRelaxedPlans), which the full search follows in turn.
Search::RelaxedAnswer Search::relaxedSearch() {
  Node root;
  root.world = start_world_;
  root.evaluated = true;
  root.key = nodeKey(root.world);
  root.h = heuristic(root.world.connections);
  nodes_.push_back(std::move(root));
  open_.push({static_cast<double>(nodes_[0].h), 0, 0, 0, 0, false});
  RelaxedAnswer answer;
  answer.status = RelaxedAnswer::DeadEnd;
  while (!open_.empty()) {
    const OpenEntry top = open_.top();
    if (answer.status == RelaxedAnswer::Solved && top.f > answer.distance) break;  // no other plan this cheap
    if ((req_.max_evaluations > 0 && evaluations_ >= req_.max_evaluations) || secondsSince(t0_) > req_.time_limit ||
        req_.stop.eval()) {
      if (answer.status != RelaxedAnswer::Solved) answer.status = RelaxedAnswer::Unknown;
      break;
    }
    open_.pop();
    Node& node = nodes_[static_cast<size_t>(top.node)];
    if (!node.evaluated) {
      ++evaluations_;
      if (!evaluateRelaxed(node, nodes_[static_cast<size_t>(node.parent)].world)) continue;
      node.evaluated = true;
      node.key = nodeKey(node.world);
    }
    if (auto it = closed_.find(node.key); it != closed_.end() && it->second <= node.g) continue;
    closed_[node.key] = node.g;
    if (node.world.connections.size() == goal_docks_.size() && relaxedGoal(node)) {
      answer.status = RelaxedAnswer::Solved;
      answer.distance = node.g;
      relaxed_plans_.push_back(movesTo(top.node));
      if (static_cast<int>(relaxed_plans_.size()) >= kRelaxedPlans) break;
      continue;
    }
    expand(top.node);
  }
  return answer;
}

// What every search needs before its first state: the module's constants, the start and goal checked
// (Mismatch, GoalInfeasible: false with the verdict in `result`), the goal's docks, the bound, the weight.
bool Search::prepare(PlanResult& result) {
  const int n = start_.moduleCount();
  limits_.max_speed = spec_.wheels.max_speed;
  limits_.track = spec_.wheels.track;
  {
    forward_yaw_ = forwardYaw(spec_);
  }
  h0_ = uprightActiveFaceHeight(spec_);
  z_upright_ = uprightPose(spec_, Pose2::Zero()).translation().z();
  // Mismatch: module count and module type.
  if (n != goal_.moduleCount()) {
    result.verdict = PlanVerdict::Mismatch;
    result.reason = "the start has " + std::to_string(n) + " modules, the goal " + std::to_string(goal_.moduleCount());
    result.planning_seconds = secondsSince(t0_);
    return false;
  }
  const ModuleSpec& gs = *goal_.spec;
  if (gs.name != spec_.name || gs.mass() != spec_.mass() || gs.edge != spec_.edge || gs.faces.size() != spec_.faces.size() ||
      gs.joint.effort != spec_.joint.effort) {
    result.verdict = PlanVerdict::Mismatch;
    result.reason = "the start's modules are " + spec_.name + " (" + spec_.source + "), the goal's " + gs.name + " (" +
                    gs.source + ")";
    result.planning_seconds = secondsSince(t0_);
    return false;
  }
  // The goal on the floor, assembly by assembly: the automatic model and contact statics.
  for (const PlacedAssembly& pa : goal_.assemblies) {
    if (pa.assembly.size() < 2) continue;
    const dynamics::Model model = dynamics::buildModel(buildKinematicTree(pa.assembly));
    dynamics::ContactStaticsData data(model);
    const Eigen::VectorXd alpha = pa.alpha.size() == pa.assembly.size() ? pa.alpha : Eigen::VectorXd::Zero(pa.assembly.size());
    const dynamics::ContactStaticsResult r = dynamics::contactStatics(model, data, alpha);
    if (!r.feasible) {
      result.verdict = PlanVerdict::GoalInfeasible;
      std::ostringstream why;
      why << "goal assembly '" << pa.assembly.name << "' " << (r.stable ? "" : "does not stand on the floor (" + r.rest.reason + ")");
      if (r.binding_joint >= 0) {
        why << (r.stable ? "" : "; ") << "joint of " << pa.assembly.ids[static_cast<size_t>(r.binding_joint)]
            << " at load ratio " << formatNumber(r.load_ratio, 4);
      } else {
        why << (r.stable ? "" : "; ") << "no contact forces balance it";
      }
      result.reason = why.str();
      result.planning_seconds = secondsSince(t0_);
      return false;
    }
  }
  goal_world_ = worldFromScene(goal_);
  goal_spread_ = floorSpread(goal_world_);
  goal_docks_ = labelledDocks(goal_world_.connections);
  mapper_ = std::make_unique<DockMapper>(group_, static_cast<int>(spec_.faces.size()), n, goal_docks_);
  const bool exact = n <= req_.exact_max_modules;
  weight_ = (exact || !use_h_ || relaxed_) ? 1.0 : req_.anytime_weight;
  start_world_ = worldFromScene(start_);
  if (!req_.inert.empty()) {
    inert_.assign(static_cast<size_t>(start_world_.size()), 0);
    for (const std::string& id : req_.inert)
      if (const int m = start_world_.indexOf(id); m >= 0) inert_[static_cast<size_t>(m)] = 1;
  }
  return true;
}

PlanResult Search::run() {
  PlanResult result;
  if (!prepare(result)) return result;
  // The search's counts and time, as every answer of the full search reports them.
  const auto report = [&] {
    result.expanded = expanded_;
    result.evaluated = evaluations_;
    result.toppling_queries = toppling_queries_;
    result.wide_queries = wide_queries_;
    result.planning_seconds = secondsSince(t0_);
    result.plan.planning_seconds = result.planning_seconds;
  };
  if (relaxed_) {
    // The relaxed search from the start: its cheapest plans (up to kRelaxedPlans) for the full search to
    // follow, or the proof that there is none.
    const RelaxedAnswer a = relaxedSearch();
    result.expanded = expanded_;
    result.evaluated = evaluations_;
    result.planning_seconds = secondsSince(t0_);
    if (a.status == RelaxedAnswer::Solved) {
      // Read by planReconfigurationWith for its bound and guides, never returned: there is no plan.
      result.verdict = PlanVerdict::Planned;
      result.feasible = true;
      result.optimal = true;
      result.lower_bound = a.distance;
    } else if (a.status == RelaxedAnswer::DeadEnd) {
      result.verdict = PlanVerdict::Unreachable;
      result.reason = "no sequence of the planner's actions reaches the goal, even without the checks that depend on "
                      "where assemblies stand: the relaxed search expanded " + std::to_string(expanded_) +
                      " states and checked " + std::to_string(evaluations_) + " successors before no state was left";
    } else {
      result.verdict = PlanVerdict::NoPlanInTime;
      result.reason = "the relaxed search ended at its budget (" + std::to_string(expanded_) + " states expanded)";
    }
    return result;
  }

  Node root;
  root.world = start_world_;
  root.evaluated = true;
  root.key = nodeKey(root.world);
  root.h = mapper_->lowerBound(labelledDocks(root.world.connections));
  result.lower_bound = root.h;
  nodes_.push_back(std::move(root));
  open_.push({static_cast<double>(nodes_[0].h), 0, 0, 0, 0, false});

  // The relaxed plans, where their cost is above this bound (setGuides).
  if (guide_bound_ > result.lower_bound)
    for (const std::vector<Move>& guide : guides_) {
      if (!followGuide(guide, result)) continue;
      markPlanned(result, false);
      report();
      return result;
    }

  bool timed_out = false;
  while (!open_.empty()) {
    if (req_.stop.eval()) {
      timed_out = true;
      result.verdict = PlanVerdict::NoPlanInTime;
      result.reason = "stopped before a plan was found (" + std::to_string(expanded_) + " states expanded)";
      break;
    }
    if (secondsSince(t0_) > req_.time_limit) {
      timed_out = true;
      result.verdict = PlanVerdict::NoPlanInTime;
      result.reason = "no plan within the time limit of " + formatNumber(req_.time_limit, 4) + " s (" +
                      std::to_string(expanded_) + " states expanded)";
      break;
    }
    if (req_.max_evaluations > 0 && evaluations_ >= req_.max_evaluations) {
      timed_out = true;
      result.verdict = PlanVerdict::NoPlanInTime;
      result.reason = "no plan within the budget of " + std::to_string(req_.max_evaluations) +
                      " evaluated successors (" + std::to_string(expanded_) + " states expanded)";
      break;
    }
    const OpenEntry top = open_.top();
    open_.pop();
    Node& node = nodes_[static_cast<size_t>(top.node)];
    if (!node.evaluated) {
      if (!node.ompl_pass) ++evaluated_;
      ++evaluations_;
      const Node& parent = nodes_[static_cast<size_t>(node.parent)];
      straight_only_ = !node.ompl_pass;
      straight_failed_ = false;
      const bool ok = evaluate(node, parent);
      straight_only_ = false;
      if (!ok) {
        if (straight_failed_ && !node.ompl_pass) {
          node.ompl_pass = true;
          node.actions.clear();
          ++deferred_;
          OpenEntry again = top;
          again.deferred = true;
          open_.push(again);
        }
        continue;
      }
      node.evaluated = true;
      node.key = nodeKey(node.world);
    }
    if (auto it = closed_.find(node.key); it != closed_.end() && it->second <= node.g) continue;
    closed_[node.key] = node.g;
    if (node.world.connections.size() == goal_docks_.size() && finish(top.node, result)) {
      // Weight 1 with a consistent heuristic (or none): the first goal popped is a cheapest one.
      markPlanned(result, weight_ == 1.0);
      break;
    }
    expand(top.node);
  }
  if (!timed_out && !result.feasible) {
    result.verdict = PlanVerdict::Unreachable;
    result.reason = "no sequence of the planner's actions reaches the goal: the search expanded " +
                    std::to_string(expanded_) + " states and checked " + std::to_string(evaluated_) +
                    " successors (those that failed their geometric checks included) before no state was left";
  }
  report();
  return result;
}

}  // namespace

PlanResult detail::planReconfigurationWith(const Scene& start, const Scene& goal, const PlanRequest& request,
                                           bool use_heuristic) {
  if (!start.spec || !goal.spec) throw std::invalid_argument("planReconfiguration: a scene has no module spec");
  if (!(request.toppling_budget >= 0.0 && request.toppling_budget <= 1.0))
    throw std::invalid_argument("planReconfiguration: toppling_budget must be in [0, 1], got " +
                                std::to_string(request.toppling_budget));
  if (request.full_budget_joints < 0)
    throw std::invalid_argument("planReconfiguration: full_budget_joints must be >= 0, got " +
                                std::to_string(request.full_budget_joints));
  for (const auto& [name, limit] : {std::pair<const char*, double>{"joints.time_limit", request.joints.time_limit},
                                    std::pair<const char*, double>{"drive.time_limit", request.drive.time_limit}})
    if (!(limit > 0.0 && std::isfinite(limit)))
      throw std::invalid_argument(std::string("planReconfiguration: ") + name +
                                  " must be a positive finite number of seconds, got " + std::to_string(limit));
  // The relaxed search first (docs/planner.md, "The relaxed search"): every plan of the full search is one
  // of its plans, so where it finds none the goal is unreachable, and its cheapest cost bounds every plan.
  // Its cheapest plans are followed first.
  PlanResult relaxed;
  std::unique_ptr<Search> relaxed_search;
  // Not with a budget of evaluations: a search bounded by a count must end at the same point on every
  // machine, and the relaxed search usually ends by its time.
  if (use_heuristic && request.relaxed_time_limit > 0 && request.max_evaluations <= 0) {
    PlanRequest rr = request;
    rr.time_limit = std::min(request.relaxed_time_limit, request.time_limit / 4);
    rr.max_evaluations = request.relaxed_max_evaluations;
    relaxed_search = std::make_unique<Search>(start, goal, rr, true, true);
    relaxed = relaxed_search->run();
    if (relaxed.verdict == PlanVerdict::Unreachable || relaxed.verdict == PlanVerdict::GoalInfeasible ||
        relaxed.verdict == PlanVerdict::Mismatch) {
      relaxed.plan.planning_seconds = relaxed.planning_seconds;
      return relaxed;
    }
    if (relaxed.verdict != PlanVerdict::Planned) relaxed_search.reset();  // ended at its budget
  }
  PlanRequest full = request;
  full.time_limit = std::max(0.0, request.time_limit - relaxed.planning_seconds);
  Search search(start, goal, full, use_heuristic);
  if (relaxed_search) search.setGuides(relaxed_search->relaxedPlans(), relaxed.lower_bound);
  PlanResult r = search.run();
  r.planning_seconds += relaxed.planning_seconds;
  r.plan.planning_seconds = r.planning_seconds;
  r.relaxed_bound = relaxed.verdict == PlanVerdict::Planned ? relaxed.lower_bound : -1;
  if (r.relaxed_bound >= r.lower_bound) {
    r.lower_bound = r.relaxed_bound;
    if (r.feasible) {
      const int cost = r.plan.docks + r.plan.undocks;
      // Every plan is a relaxed plan, so the bound cannot exceed a plan's cost; if it ever did (a check of
      // evaluateRelaxed stricter than the full one), the plan's cost is what is proven.
      r.lower_bound = std::min(r.lower_bound, cost);
      markPlanned(r, r.optimal);
    }
  }
  return r;
}

PlanResult planReconfiguration(const Scene& start, const Scene& goal, const PlanRequest& request) {
  return detail::planReconfigurationWith(start, goal, request, true);
}

}  // namespace m2r::planner
