// The independent replay of a plan (replay.hpp, docs/planner.md "Replay").
//
// Written apart from the planner on purpose: it keeps its own module poses, dock list and components, and
// decides each action with topology (forward kinematics, docking, canonical forms), dynamics (floor contact
// statics) and its own FCL collision (ReplayCollision below) only; nothing of floor_docking.hpp,
// sequence.hpp or the planner's world_collision.hpp, so that a bug there is caught here, not repeated.
#include "m2r/planner/replay.hpp"

#include <fcl/geometry/shape/box.h>
#include <fcl/narrowphase/collision.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <optional>
#include <set>
#include <sstream>

#include "m2r/dynamics/contact_statics.hpp"
#include "m2r/dynamics/model.hpp"
#include "m2r/planner/world_state.hpp"
#include "m2r/topology/canonical.hpp"
#include "m2r/topology/docking.hpp"
#include "m2r/topology/forward_kinematics.hpp"
#include "m2r/topology/kinematic_tree.hpp"
#include "m2r/topology/symmetry.hpp"
#include "m2r/topology/text.hpp"

namespace m2r::planner {

namespace {

constexpr double kPi = 3.14159265358979323846;
/// Largest turn between two collision samples of a turn in place, rad.
constexpr double kTurnResolution = 0.04;

/// Intervals of a sampled step of `span` resolutions (at least 1). A resolution so fine that the count would
/// pass 10^8 is refused rather than cast past int's range into a wrong (or undefined) count.
int sampleCount(double span) {
  if (!(span <= 1e8)) {
    throw std::invalid_argument("replayPlan: the resolution is too fine for a step of " + std::to_string(span) +
                                " resolutions (at most 1e8 samples per step)");
  }
  return std::max(1, static_cast<int>(std::ceil(span)));
}

/// Thrown inside the replay to stop at the first violation; caught in replayPlan().
struct Violation {
  double offset = 0;  ///< s from the action's start
  std::string what;
};

[[noreturn]] void violate(double offset, const std::string& what) { throw Violation{offset, what}; }

std::string num(double v) { return formatNumber(v, 6); }
std::string mm(double metres) { return formatNumber(metres * 1e3, 3) + " mm"; }
std::string poseText(const Pose2& p) { return "(" + num(p.x()) + ", " + num(p.y()) + ", " + num(p.z()) + ")"; }

double wrapAngle(double a) {
  a = std::remainder(a, 2 * kPi);  // [-pi, pi]
  return a <= -kPi ? a + 2 * kPi : a;
}
double yawDiff(double a, double b) { return wrapAngle(a - b); }

Eigen::Matrix3d Rz(double yaw) { return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

/// The direction a module drives in, in its frame 0 at alpha = 0, from the module file: perpendicular to the
/// axle through its two driven wheels, in the floor plane of the wheels' frame (for M²rBot +y, towards C0:
/// modules/m2rbot.yaml). Forward and backward are both allowed, so the axle's sign does not matter. A module
/// type without exactly two driven wheels drives along +y.
Eigen::Vector2d driveDirection(const ModuleSpec& spec) {
  std::vector<Eigen::Vector3d> driven;
  for (const WheelContact& w : spec.wheels.contacts)
    if (w.driven) driven.push_back(w.point);
  Eigen::Vector3d forward = Eigen::Vector3d::UnitY();
  if (driven.size() == 2) {
    const Eigen::Vector3d f = Eigen::Vector3d::UnitZ().cross(driven[1] - driven[0]);
    if (f.norm() > 1e-12) forward = f.normalized();
  }
  if (spec.wheels.frame == 1) forward = expRevolute(spec.joint.axis, spec.joint.point, 0.0).linear() * forward;
  Eigen::Vector2d d = forward.head<2>();
  return d.norm() > 1e-12 ? d.normalized() : Eigen::Vector2d::UnitY();
}

std::string joinIds(const std::vector<std::string>& ids) {
  std::string s;
  for (const auto& id : ids) s += (s.empty() ? "" : ", ") + id;
  return s;
}

/// Collision of the replay's world, with FCL directly: the module boxes of two different modules (shrunk by
/// the module file's collision_margin on every side, as topology/collision.hpp does, so that docked faces
/// touch without colliding), module boxes against the obstacles (full size), and module box vertices (full
/// size) against the floor (below z = -kFloorTolerance) and its edge (outside the rectangle).
class ReplayCollision {
 public:
  static constexpr double kFloorTolerance = 1e-6;  // m

  ReplayCollision(const ModuleSpec& spec, const FloorSpec& floor, const std::vector<Obstacle>& obstacles)
      : spec_(spec), floor_(floor) {
    for (int f = 0; f < 2; ++f) {
      for (const Box& b : spec.frames[static_cast<size_t>(f)].boxes) {
        FrameBox fb;
        fb.frame = f;
        fb.name = b.name;
        fb.center = b.center;
        fb.size = b.size;
        const Eigen::Vector3d shrunk = (b.size.array() - 2 * spec.collision_margin).max(1e-9).matrix();
        fb.shape = std::make_shared<fcl::Boxd>(shrunk.x(), shrunk.y(), shrunk.z());
        // Bound of the box from the module origin at any motor angle (frame 1 turns about the joint axis).
        const double r = 0.5 * b.size.norm();
        radius_ = std::max(radius_, f == 0 ? b.center.norm() + r
                                           : spec.joint.point.norm() + (b.center - spec.joint.point).norm() + r);
        boxes_.push_back(std::move(fb));
      }
    }
    for (const Obstacle& o : obstacles) {
      Placed p;
      p.name = o.name;
      p.shape = std::make_shared<fcl::Boxd>(o.size.x(), o.size.y(), o.size.z());
      p.T.setIdentity();
      p.T.linear() = Rz(o.yaw);
      p.T.translation() = o.center;
      p.radius = 0.5 * o.size.norm();
      obstacles_.push_back(std::move(p));
    }
  }

  /// The first collision of a module in `moving` (with a module not in `moving`, with another module in
  /// `moving`, with an obstacle, the floor or its edge), as "B.a body and A.b base"; nothing if none.
  std::optional<std::string> check(const WorldState& world, const std::vector<int>& moving) const {
    std::vector<char> is_moving(static_cast<size_t>(world.size()), 0);
    for (int m : moving) is_moving[static_cast<size_t>(m)] = 1;
    for (int m : moving) {
      const auto mine = placedBoxes(world, m);
      if (auto what = floorProblem(world, m, mine)) return what;
      for (int o = 0; o < world.size(); ++o) {
        if (o == m || (is_moving[static_cast<size_t>(o)] && o < m)) continue;  // each moving pair once
        const Eigen::Vector3d d = world.modules[static_cast<size_t>(o)].T_world_module.translation() -
                                  world.modules[static_cast<size_t>(m)].T_world_module.translation();
        if (d.norm() > 2 * radius_) continue;
        const auto theirs = placedBoxes(world, o);
        for (size_t i = 0; i < mine.size(); ++i)
          for (size_t j = 0; j < theirs.size(); ++j)
            if (collide(*boxes_[i].shape, mine[i], *boxes_[j].shape, theirs[j]))
              return boxName(world, m, i) + " and " + boxName(world, o, j);
      }
      for (const Placed& ob : obstacles_) {
        if ((ob.T.translation() - world.modules[static_cast<size_t>(m)].T_world_module.translation()).norm() >
            radius_ + ob.radius)
          continue;
        for (size_t i = 0; i < mine.size(); ++i)
          if (collide(*boxes_[i].shape, mine[i], *ob.shape, ob.T)) return boxName(world, m, i) + " and obstacle " + ob.name;
      }
    }
    return std::nullopt;
  }

 private:
  struct FrameBox {
    int frame = 0;
    std::string name;
    Eigen::Vector3d center, size;
    std::shared_ptr<fcl::Boxd> shape;  // shrunk
  };
  struct Placed {
    std::string name;
    std::shared_ptr<fcl::Boxd> shape;
    Eigen::Isometry3d T;
    double radius = 0;
  };

  std::vector<Eigen::Isometry3d> placedBoxes(const WorldState& world, int m) const {
    const WorldModule& wm = world.modules[static_cast<size_t>(m)];
    const Eigen::Isometry3d T_b = wm.T_world_module * expRevolute(spec_.joint.axis, spec_.joint.point, wm.alpha);
    std::vector<Eigen::Isometry3d> out;
    for (const FrameBox& b : boxes_) {
      Eigen::Isometry3d T = b.frame == 0 ? wm.T_world_module : T_b;
      T.translation() = T * b.center;
      out.push_back(T);
    }
    return out;
  }

  std::string boxName(const WorldState& world, int m, size_t i) const {
    return world.modules[static_cast<size_t>(m)].id + "." + spec_.frames[static_cast<size_t>(boxes_[i].frame)].name +
           " " + boxes_[i].name;
  }

  std::optional<std::string> floorProblem(const WorldState& world, int m, const std::vector<Eigen::Isometry3d>& T) const {
    const double hx = 0.5 * floor_.size_x + kFloorTolerance, hy = 0.5 * floor_.size_y + kFloorTolerance;
    for (size_t i = 0; i < T.size(); ++i) {
      for (int c = 0; c < 8; ++c) {
        const Eigen::Vector3d corner((c & 1 ? 0.5 : -0.5) * boxes_[i].size.x(), (c & 2 ? 0.5 : -0.5) * boxes_[i].size.y(),
                                     (c & 4 ? 0.5 : -0.5) * boxes_[i].size.z());
        const Eigen::Vector3d p = T[i] * corner;
        if (p.z() < -kFloorTolerance) return boxName(world, m, i) + " " + mm(-p.z()) + " below the floor";
        if (std::abs(p.x()) > hx || std::abs(p.y()) > hy)
          return boxName(world, m, i) + " outside the floor (a corner at " + num(p.x()) + ", " + num(p.y()) + ")";
      }
    }
    return std::nullopt;
  }

  static bool collide(const fcl::Boxd& a, const Eigen::Isometry3d& Ta, const fcl::Boxd& b, const Eigen::Isometry3d& Tb) {
    fcl::CollisionRequestd request;
    fcl::CollisionResultd result;
    return fcl::collide(&a, Ta, &b, Tb, request, result) > 0;
  }

  const ModuleSpec& spec_;
  FloorSpec floor_;
  std::vector<FrameBox> boxes_;
  std::vector<Placed> obstacles_;
  double radius_ = 0;  // bound of every box from the module origin, m
};

/// The world as the replay sees it.
class Replayer {
 public:
  Replayer(const Scene& start, const ReplayRequest& request)
      : req_(request), spec_(*start.spec), forward_(driveDirection(*start.spec)),
        collision_(*start.spec, start.floor, start.obstacles) {
    world_.spec = start.spec;
    world_.floor = start.floor;
    world_.obstacles = start.obstacles;
    for (const PlacedAssembly& pa : start.assemblies) {
      const Assembly& a = pa.assembly;
      const KinematicTree tree = buildKinematicTree(a);
      KinematicsData data(tree);
      const Eigen::VectorXd alpha = pa.alpha.size() == a.size() ? pa.alpha : Eigen::VectorXd::Zero(a.size());
      forwardKinematics(tree, data, alpha);
      const int first = world_.size();
      for (int m = 0; m < a.size(); ++m) {
        WorldModule wm;
        wm.id = a.ids[static_cast<size_t>(m)];
        wm.T_world_module = data.T_world_frame[static_cast<size_t>(m)][0];
        wm.alpha = alpha[m];
        index_[wm.id] = world_.size();
        world_.modules.push_back(wm);
      }
      for (Connection c : a.connections) {
        c.active += first;
        c.passive += first;
        world_.connections.push_back(c);
      }
    }
  }

  int checks() const { return checks_; }

  void apply(const Action& a) {
    switch (a.type) {
      case ActionType::Undock: undock(a); break;
      case ActionType::Dock: dock(a); break;
      case ActionType::Drive: drive(a); break;
      case ActionType::SetJoints: setJoints(a); break;
    }
  }

  /// The final configuration against the goal; returns the problem or nothing.
  std::optional<std::string> compareWithGoal(const Plan& plan) {
    const ModuleSymmetryGroup group = deriveModuleSymmetry(spec_);
    CanonicalForm canonical(spec_, group);
    std::multiset<std::string> have, want;
    std::vector<std::vector<int>> comps = components();
    std::vector<std::string> comp_code;
    for (const auto& comp : comps) {
      const Assembly a = assemblyOf(comp, world_.modules[static_cast<size_t>(comp[0])].T_world_module);
      comp_code.push_back(codeOf(canonical, a));
      have.insert(comp_code.back());
    }
    std::vector<std::string> goal_code;
    std::map<std::string, int> goal_assembly;  // goal id -> goal assembly index
    for (size_t g = 0; g < plan.goal.assemblies.size(); ++g) {
      const Assembly& a = plan.goal.assemblies[g].assembly;
      goal_code.push_back(codeOf(canonical, a));
      want.insert(goal_code.back());
      for (const auto& id : a.ids) goal_assembly[id] = static_cast<int>(g);
    }
    if (have != want) {
      std::string sizes_have, sizes_want;
      for (const auto& comp : comps) sizes_have += (sizes_have.empty() ? "" : ", ") + std::to_string(comp.size());
      for (const auto& pa : plan.goal.assemblies)
        sizes_want += (sizes_want.empty() ? "" : ", ") + std::to_string(pa.assembly.size());
      for (size_t k = 0; k < comps.size(); ++k)
        if (want.count(comp_code[k]) < have.count(comp_code[k]))
          return "the final configuration is not the goal's: the assembly of " + joinIds(idsOf(comps[k])) +
                 " matches no goal assembly (final assemblies of " + sizes_have + " modules, goal assemblies of " +
                 sizes_want + ")";
      return "the final configuration is not the goal's (final assemblies of " + sizes_have +
             " modules, goal assemblies of " + sizes_want + ")";
    }
    for (size_t k = 0; k < comps.size(); ++k) {
      int target = -1;
      for (int m : comps[k]) {
        const std::string& id = world_.modules[static_cast<size_t>(m)].id;
        const auto it = plan.mapping.find(id);
        if (it == plan.mapping.end()) return "the mapping gives no goal module for " + id;
        const auto g = goal_assembly.find(it->second);
        if (g == goal_assembly.end()) return "the mapping sends " + id + " to " + it->second + ", not a goal module";
        if (target >= 0 && g->second != target)
          return "the mapping splits the final assembly of " + joinIds(idsOf(comps[k])) + " over two goal assemblies (" +
                 id + " goes to " + it->second + ")";
        target = g->second;
      }
      const Assembly& ga = plan.goal.assemblies[static_cast<size_t>(target)].assembly;
      if (ga.size() != static_cast<int>(comps[k].size()) || goal_code[static_cast<size_t>(target)] != comp_code[k])
        return "the mapping sends the final assembly of " + joinIds(idsOf(comps[k])) +
               " onto the goal assembly of " + joinIds(ga.ids) + ", which is another configuration";
    }
    return std::nullopt;
  }

 private:
  // ---- Bookkeeping -------------------------------------------------------------------------------------

  int moduleIndex(const std::string& id, const std::string& role) const {
    const auto it = index_.find(id);
    if (it == index_.end()) violate(0, "unknown module '" + messageValue(id) + "' as " + role);
    return it->second;
  }
  const std::string& idOf(int m) const { return world_.modules[static_cast<size_t>(m)].id; }
  std::vector<std::string> idsOf(const std::vector<int>& comp) const {
    std::vector<std::string> ids;
    for (int m : comp) ids.push_back(idOf(m));
    return ids;
  }

  /// Connected components by the docks, each ascending, ordered by their first module.
  std::vector<std::vector<int>> components() const {
    std::vector<int> parent(static_cast<size_t>(world_.size()));
    std::iota(parent.begin(), parent.end(), 0);
    auto root = [&](int v) {
      while (parent[static_cast<size_t>(v)] != v) v = parent[static_cast<size_t>(v)] = parent[static_cast<size_t>(parent[static_cast<size_t>(v)])];
      return v;
    };
    for (const Connection& c : world_.connections) parent[static_cast<size_t>(root(c.active))] = root(c.passive);
    std::map<int, std::vector<int>> by_root;
    for (int m = 0; m < world_.size(); ++m) by_root[root(m)].push_back(m);
    std::vector<std::vector<int>> out;
    for (auto& kv : by_root) out.push_back(std::move(kv.second));
    std::sort(out.begin(), out.end());
    return out;
  }
  std::vector<int> componentOf(int m) const {
    for (auto& comp : components())
      if (std::find(comp.begin(), comp.end(), m) != comp.end()) return comp;
    return {m};
  }

  /// The assembly of a component, base = comp[0] at T_world_base; module i is comp[i]. InputError from
  /// finalizeAssembly() (two modules in one lattice cell, an open loop) becomes a violation.
  Assembly assemblyOf(const std::vector<int>& comp, const Eigen::Isometry3d& T_world_base, double offset = 0) const {
    Assembly a;
    a.name = "assembly of " + idOf(comp[0]);
    a.spec = world_.spec;
    a.base = 0;
    a.T_world_base = T_world_base;
    std::map<int, int> local;
    for (size_t i = 0; i < comp.size(); ++i) {
      local[comp[i]] = static_cast<int>(i);
      a.ids.push_back(idOf(comp[i]));
    }
    for (const Connection& c : world_.connections) {
      if (!local.count(c.active)) continue;
      Connection lc = c;
      lc.active = local[c.active];
      lc.passive = local[c.passive];
      lc.line = 0;
      a.connections.push_back(lc);
    }
    try {
      finalizeAssembly(a);
    } catch (const InputError& e) {
      violate(offset, "the assembly of " + joinIds(a.ids) + " is not a valid assembly: " + e.what());
    }
    return a;
  }

  Eigen::VectorXd alphaOf(const std::vector<int>& comp) const {
    Eigen::VectorXd q(static_cast<Eigen::Index>(comp.size()));
    for (size_t i = 0; i < comp.size(); ++i) q[static_cast<Eigen::Index>(i)] = world_.modules[static_cast<size_t>(comp[i])].alpha;
    return q;
  }

  Eigen::Isometry3d T_world_frame(int m, int frame) const {
    const WorldModule& wm = world_.modules[static_cast<size_t>(m)];
    if (frame == 0) return wm.T_world_module;
    return wm.T_world_module * expRevolute(spec_.joint.axis, spec_.joint.point, wm.alpha);
  }
  Eigen::Isometry3d T_world_face(int m, int face) const {
    const FaceSpec& f = spec_.face(face);
    return T_world_frame(m, f.frame) * f.T_frame_face;
  }

  Pose2 pose2(int m) const {
    const Eigen::Isometry3d& T = world_.modules[static_cast<size_t>(m)].T_world_module;
    return {T.translation().x(), T.translation().y(), std::atan2(T.linear()(1, 0), T.linear()(0, 0))};
  }

  const Connection* activeDock(int m) const {
    for (const Connection& c : world_.connections)
      if (c.active == m) return &c;
    return nullptr;
  }
  const Connection* passiveDock(int m, int face) const {
    for (const Connection& c : world_.connections)
      if (c.passive == m && c.face == face) return &c;
    return nullptr;
  }
  std::string describe(const Connection& c) const {
    return "C0 of " + idOf(c.active) + " onto " + spec_.face(c.face).name + " of " + idOf(c.passive) + " (N=" +
           std::to_string(c.orientation) + ")";
  }

  // ---- The checks --------------------------------------------------------------------------------------

  /// A component resting on the floor: its contact statics with the base's attitude kept.
  struct Rest {
    std::shared_ptr<const KinematicTree> tree;
    std::unique_ptr<dynamics::Model> model;
    std::unique_ptr<dynamics::ContactStaticsData> data;
  };
  Rest restModel(const std::vector<int>& comp, double offset) const {
    Rest r;
    const Assembly a = assemblyOf(comp, world_.modules[static_cast<size_t>(comp[0])].T_world_module, offset);
    r.tree = std::make_shared<const KinematicTree>(buildKinematicTree(a));
    r.model = std::make_unique<dynamics::Model>(dynamics::buildModel(r.tree));
    r.data = std::make_unique<dynamics::ContactStaticsData>(*r.model);
    return r;
  }

  /// Rests the component at motor angles q (component order), writes the rested poses and angles into the
  /// world and checks the floor statics (stable, load ratio <= 1). Returns the statics result. A joint turn
  /// (`joint_turn`, r built where it began) settles the component as it rocks onto a new support
  /// (jointTurnRest(), docs/planner.md, "Moving joints on the floor").
  dynamics::ContactStaticsResult restAndCheck(Rest& r, const std::vector<int>& comp, const Eigen::VectorXd& q,
                                              double offset, const std::string& context, bool joint_turn = false) {
    ++checks_;
    dynamics::ContactStaticsResult s;
    dynamics::ContactStaticsRequest request;
    if (joint_turn && req_.settle) request.rest = jointTurnRest();
    try {
      s = dynamics::contactStatics(*r.model, *r.data, q, request);
    } catch (const InputError& e) {
      violate(offset, context + ": " + e.what());
    }
    for (size_t i = 0; i < comp.size(); ++i) {
      WorldModule& wm = world_.modules[static_cast<size_t>(comp[i])];
      wm.T_world_module = r.data->kinematics.T_world_frame[i][0];
      wm.alpha = q[static_cast<Eigen::Index>(i)];
    }
    if (!s.feasible) {
      const std::string who = comp.size() == 1 ? idOf(comp[0]) : "the assembly of " + joinIds(idsOf(comp));
      std::string why;
      switch (s.status) {
        case dynamics::ContactStaticsStatus::Unstable: why = who + " does not stand on the floor: " + s.rest.reason; break;
        case dynamics::ContactStaticsStatus::NoEquilibrium:
          why = who + " has no equilibrium on the floor (no admissible contact forces)";
          break;
        default: {
          const int j = s.binding_joint;
          why = who + " overloads the joint of " + idOf(comp[static_cast<size_t>(j)]) + ": load ratio " +
                formatNumber(s.load_ratio, 3) + " (" + formatNumber(std::abs(s.tau[j]), 3) + " N·m of " +
                formatNumber(s.rating[j], 3) + " N·m)";
        }
      }
      violate(offset, context + ": " + why);
    }
    return s;
  }

  void collisionCheck(const std::vector<int>& moving, double offset, const std::string& context) {
    ++checks_;
    if (const auto what = collision_.check(world_, moving)) violate(offset, context + ": collision of " + *what);
  }

  void requireUpright(int m, double offset, const std::string& context) const {
    const Eigen::Vector3d z = world_.modules[static_cast<size_t>(m)].T_world_module.linear().col(2);
    const double tilt = std::atan2(z.head<2>().norm(), z.z());
    if (tilt > req_.pose_tolerance)
      violate(offset, context + ": " + idOf(m) + " is not upright (its U_a z axis is " + num(tilt) +
                          " rad from the vertical)");
  }

  /// A free module resting on its four wheels (and nothing else).
  void requireOnWheels(int m, double offset, const std::string& context) {
    requireUpright(m, offset, context);
    const std::vector<int> comp{m};
    Rest r = restModel(comp, offset);
    const auto s = restAndCheck(r, comp, alphaOf(comp), offset, context);
    for (const FloorContact& c : s.rest.contacts)
      if (c.feature != FloorFeature::Wheel)
        violate(offset, context + ": " + idOf(m) + " does not rest on its wheels alone (a box corner of frame " +
                            spec_.frames[static_cast<size_t>(c.frame)].name + " touches the floor)");
  }

  /// Checks a straight step p0 -> p1 along the heading; returns its length.
  double straightStep(const Pose2& p0, const Pose2& p1, double offset, const std::string& context) const {
    const Eigen::Vector2d d = p1.head<2>() - p0.head<2>();
    const double turn = yawDiff(p1.z(), p0.z());
    const Eigen::Vector2d h = Eigen::Rotation2Dd(p0.z()) * forward_;
    const double sideways = std::abs(h.x() * d.y() - h.y() * d.x());
    if (std::abs(turn) > req_.pose_tolerance || sideways > req_.pose_tolerance)
      violate(offset, context + ": the step from " + poseText(p0) + " to " + poseText(p1) +
                          " is neither a turn in place nor a straight segment along the heading (it turns " + num(turn) +
                          " rad and moves " + mm(sideways) + " sideways)");
    return d.norm();
  }

  /// Samples of one drive step (ends included), each with its share of the step (0..1).
  std::vector<std::pair<Pose2, double>> sampleStep(const Pose2& p0, const Pose2& p1, bool is_turn) const {
    std::vector<std::pair<Pose2, double>> out;
    const double turn = yawDiff(p1.z(), p0.z());
    const double length = (p1.head<2>() - p0.head<2>()).norm();
    const int n = sampleCount(is_turn ? std::abs(turn) / kTurnResolution : length / req_.drive_resolution);
    for (int k = 0; k <= n; ++k) {
      const double s = static_cast<double>(k) / n;
      Pose2 p;
      if (is_turn) {
        p << p0.x(), p0.y(), p0.z() + s * turn;
      } else {
        p << p0.head<2>() + s * (p1.head<2>() - p0.head<2>()), p0.z();
      }
      out.emplace_back(p, s);
    }
    return out;
  }

  /// Moves module m along an executable path (first pose = its pose), every sample collision-checked
  /// against everything else; returns the time at the wheel limits. `scale` maps limit time to the action's.
  struct DrivePlan {
    std::vector<std::pair<Pose2, Pose2>> steps;
    std::vector<bool> turn;
    std::vector<double> time;  // s at the limits per step
    double total = 0;
  };
  DrivePlan checkDrivePath(int m, const std::vector<Pose2>& path, const std::string& context) const {
    const Pose2 here = pose2(m);
    const Pose2& p0 = path.front();
    const double start_off = std::max((p0.head<2>() - here.head<2>()).norm(), std::abs(yawDiff(p0.z(), here.z())));
    if (start_off > req_.pose_tolerance)
      violate(0, context + ": the path starts at " + poseText(p0) + ", but " + idOf(m) + " is at " + poseText(here));
    const double v = spec_.wheels.max_speed;
    const double turn_rate = 2.0 * v / spec_.wheels.track;
    DrivePlan dp;
    for (size_t k = 1; k < path.size(); ++k) {
      const Pose2& a = path[k - 1];
      const Pose2& b = path[k];
      const bool is_turn = (b.head<2>() - a.head<2>()).norm() <= req_.pose_tolerance;
      double t = 0;
      if (is_turn) {
        t = std::abs(yawDiff(b.z(), a.z())) / turn_rate;
      } else {
        // A step that is not executable is reported at its start, at the speed limits.
        t = straightStep(a, b, dp.total, context + " (step " + std::to_string(k) + ")") / v;
      }
      dp.steps.emplace_back(a, b);
      dp.turn.push_back(is_turn);
      dp.time.push_back(t);
      dp.total += t;
    }
    return dp;
  }

  void checkDuration(const Action& a, double needed, const std::string& context, const std::string& limit) const {
    if (a.duration < needed - req_.time_tolerance)
      violate(0, context + " takes " + formatNumber(a.duration, 4) + " s, but needs at least " +
                     formatNumber(needed, 4) + " s at " + limit);
  }

  /// Drives module m along the checked path, collision-checking every sample; leaves m at the last pose.
  void runDrive(int m, const DrivePlan& dp, double duration, const std::string& context) {
    WorldModule& wm = world_.modules[static_cast<size_t>(m)];
    const Eigen::Isometry3d T0 = wm.T_world_module;
    const double yaw0 = pose2(m).z();
    const double scale = dp.total > 0 ? duration / dp.total : 0;
    double elapsed = 0;
    const std::vector<int> self{m};
    Eigen::Isometry3d T = T0;
    auto place = [&](const Pose2& p) {
      T.linear() = Rz(p.z() - yaw0) * T0.linear();
      T.translation() << p.x(), p.y(), T0.translation().z();
    };
    for (size_t k = 0; k < dp.steps.size(); ++k) {
      for (const auto& [p, s] : sampleStep(dp.steps[k].first, dp.steps[k].second, dp.turn[k])) {
        if (k > 0 && s == 0) continue;
        place(p);
        wm.T_world_module = T;
        ++checks_;
        if (const auto what = collision_.check(world_, self))
          violate((elapsed + s * dp.time[k]) * scale, context + ": at " + poseText(p) + " collision of " + *what);
      }
      elapsed += dp.time[k];
    }
    if (!dp.steps.empty()) place(dp.steps.back().second);
    wm.T_world_module = T;
  }

  void drive(const Action& a) {
    const std::string context = "drive of " + a.module;
    const int m = moduleIndex(a.module, "the driving module");
    if (componentOf(m).size() > 1)
      violate(0, context + ": " + a.module + " is docked (in the assembly of " + joinIds(idsOf(componentOf(m))) + ")" +
                     "; only a free module drives");
    if (a.drive_path.empty()) violate(0, context + ": the path is empty");
    requireOnWheels(m, 0, context);
    const DrivePlan dp = checkDrivePath(m, a.drive_path, context);
    checkDuration(a, dp.total, context,
                  "the wheel speed limit (" + num(spec_.wheels.max_speed) + " m/s, turns at " +
                      num(2.0 * spec_.wheels.max_speed / spec_.wheels.track) + " rad/s)");
    runDrive(m, dp, a.duration, context);
  }

  void dock(const Action& a) {
    const std::string context = "dock of C0 of " + a.active + " onto " + a.face + " of " + a.passive;
    const int am = moduleIndex(a.active, "the active module");
    const int pm = moduleIndex(a.passive, "the passive module");
    if (am == pm) violate(0, context + ": a module cannot dock onto itself");
    const int face = spec_.faceIndex(a.face);
    if (face < 0 || spec_.face(face).role != FaceRole::Passive)
      violate(0, context + ": '" + messageValue(a.face) + "' is not a passive face of " + spec_.name);
    if (const Connection* c = activeDock(am)) violate(0, context + ": C0 of " + a.active + " is not free (" + describe(*c) + ")");
    if (const Connection* c = passiveDock(pm, face))
      violate(0, context + ": " + a.face + " of " + a.passive + " is occupied (" + describe(*c) + ")");
    const auto& allowed = spec_.face(face).orientations;
    if (std::find(allowed.begin(), allowed.end(), a.orientation) == allowed.end())
      violate(0, context + ": orientation N=" + std::to_string(a.orientation) + " is not allowed on " + a.face);

    if (!a.approach.empty()) {
      if (a.approach.size() != 2) violate(0, context + ": the approach has " + std::to_string(a.approach.size()) + " poses, not 2");
      if (componentOf(am).size() > 1)
        violate(0, context + ": " + a.active + " is docked (in the assembly of " + joinIds(idsOf(componentOf(am))) + ")" +
                       "; only a free module approaches");
      requireOnWheels(am, 0, context);
      const std::string ctx = context + " (approach)";
      const DrivePlan dp = checkDrivePath(am, a.approach, ctx);
      for (bool t : dp.turn)
        if (t && std::abs(yawDiff(a.approach[1].z(), a.approach[0].z())) > req_.pose_tolerance)
          violate(0, ctx + ": the approach turns; it must be straight along the heading");
      checkDuration(a, dp.total, ctx, "the wheel speed limit (" + num(spec_.wheels.max_speed) + " m/s)");
      runDrive(am, dp, a.duration, ctx);
    }

    // The faces back to back: C0's frame times the docked face-to-face pose must be the passive face frame.
    const Eigen::Isometry3d want = T_world_face(am, spec_.activeFace()) * T_activeFace_passiveFace(spec_, a.orientation);
    const Eigen::Isometry3d have = T_world_face(pm, face);
    const double dp = (want.translation() - have.translation()).norm();
    const double dr = Eigen::AngleAxisd(want.linear().transpose() * have.linear()).angle();
    if (dp > req_.pose_tolerance || dr > req_.pose_tolerance)
      violate(a.duration, context + ": " + (a.approach.empty() ? "without an approach, " : "after the approach, ") +
                              "C0 of " + a.active + " is " + mm(dp) + " and " + num(dr) + " rad away from the docked pose on " +
                              a.face + " of " + a.passive + " (N=" + std::to_string(a.orientation) + ")");

    Connection c;
    c.active = am;
    c.passive = pm;
    c.face = face;
    c.orientation = a.orientation;
    world_.connections.push_back(c);
    const std::vector<int> comp = componentOf(am);
    Rest r = restModel(comp, a.duration);
    restAndCheck(r, comp, alphaOf(comp), a.duration, context);
    collisionCheck(comp, a.duration, context);
  }

  void undock(const Action& a) {
    const std::string context = "undock of C0 of " + a.active;
    const int am = moduleIndex(a.active, "the active module");
    const Connection* c = activeDock(am);
    if (!c) violate(0, context + ": C0 of " + a.active + " is not docked; there is nothing to release");
    const int pm = c->passive;
    world_.connections.erase(world_.connections.begin() + (c - world_.connections.data()));
    std::vector<std::vector<int>> parts{componentOf(am)};
    if (std::find(parts[0].begin(), parts[0].end(), pm) == parts[0].end()) parts.push_back(componentOf(pm));
    std::sort(parts.begin(), parts.end());
    std::vector<int> moved;
    for (const auto& part : parts) {
      if (part.size() == 1) {
        requireOnWheels(part[0], a.duration, context);
      } else {
        Rest r = restModel(part, a.duration);
        restAndCheck(r, part, alphaOf(part), a.duration, context);
      }
      moved.insert(moved.end(), part.begin(), part.end());
    }
    collisionCheck(moved, a.duration, context);
  }

  void setJoints(const Action& a) {
    const std::string context = "set_joints of " + joinIds(a.assembly);
    if (a.assembly.empty()) violate(0, context + ": no modules listed");
    std::vector<int> listed;
    for (const auto& id : a.assembly) listed.push_back(moduleIndex(id, "a module of the assembly"));
    const std::vector<int> comp = componentOf(listed[0]);
    std::vector<int> sorted = listed;
    std::sort(sorted.begin(), sorted.end());
    if (sorted != comp)
      violate(0, context + ": the modules listed are not one assembly (the assembly of " + a.assembly[0] + " is " +
                     joinIds(idsOf(comp)) + ")");
    // Row entry i is module listed[i]; component position of each.
    std::vector<Eigen::Index> pos(listed.size());
    for (size_t i = 0; i < listed.size(); ++i)
      pos[i] = std::find(comp.begin(), comp.end(), listed[i]) - comp.begin();
    const Eigen::Index n = static_cast<Eigen::Index>(comp.size());
    std::vector<Eigen::VectorXd> path;  // component order
    for (size_t k = 0; k < a.joint_path.size(); ++k) {
      const Eigen::VectorXd& row = a.joint_path[k];
      if (row.size() != n)
        violate(0, context + ": path row " + std::to_string(k) + " has " + std::to_string(row.size()) +
                       " angles for " + std::to_string(n) + " modules");
      Eigen::VectorXd q(n);
      for (Eigen::Index i = 0; i < n; ++i) {
        const double v = row[i];
        if (!std::isfinite(v)) violate(0, context + ": path row " + std::to_string(k) + " holds a non-finite angle");
        if (v < spec_.joint.lower - req_.pose_tolerance || v > spec_.joint.upper + req_.pose_tolerance)
          violate(0, context + ": path row " + std::to_string(k) + " puts the joint of " + a.assembly[static_cast<size_t>(i)] +
                         " at " + num(v) + " rad, outside its limits [" + num(spec_.joint.lower) + ", " +
                         num(spec_.joint.upper) + "]");
        q[pos[static_cast<size_t>(i)]] = v;
      }
      path.push_back(q);
    }
    if (path.empty()) violate(0, context + ": the path is empty");
    const Eigen::VectorXd current = alphaOf(comp);
    const double off = (path[0] - current).cwiseAbs().maxCoeff();
    if (off > req_.pose_tolerance)
      violate(0, context + ": the path starts " + num(off) + " rad away from the assembly's current angles");
    std::vector<double> seg_time;
    double total = 0;
    for (size_t k = 1; k < path.size(); ++k) {
      seg_time.push_back((path[k] - path[k - 1]).cwiseAbs().maxCoeff() / spec_.joint.velocity);
      total += seg_time.back();
    }
    checkDuration(a, total, context, "the joint speed limit (" + num(spec_.joint.velocity) + " rad/s)");
    const double scale = total > 0 ? a.duration / total : 0;

    Rest r = restModel(comp, 0);
    // The settling must be a rocking: the rested attitude turns by at most kJointTurnMaxJump per
    // kJointTurnSample of joint motion (world_state.hpp); a larger jump between two samples is a fall.
    const double max_jump = kJointTurnMaxJump * req_.joint_resolution / kJointTurnSample;
    std::optional<Eigen::Matrix3d> R_before;
    auto sample = [&](const Eigen::VectorXd& q, double offset) {
      restAndCheck(r, comp, q, offset, context, true);
      const Eigen::Matrix3d R_now = world_.modules[static_cast<size_t>(comp[0])].T_world_module.linear();
      if (R_before) {
        const double jump = Eigen::AngleAxisd(R_before->transpose() * R_now).angle();
        if (jump > max_jump)
          violate(offset, context + ": the assembly of " + joinIds(idsOf(comp)) + " falls onto another support: its " +
                              "attitude turns " + num(jump) + " rad between two samples (a rocking turns at most " +
                              num(max_jump) + ")");
      }
      R_before = R_now;
      collisionCheck(comp, offset, context);
    };
    sample(path[0], 0);
    double elapsed = 0;
    for (size_t k = 1; k < path.size(); ++k) {
      const double step = (path[k] - path[k - 1]).cwiseAbs().maxCoeff();
      const int m = sampleCount(step / req_.joint_resolution);
      for (int j = 1; j <= m; ++j) {
        const double s = static_cast<double>(j) / m;
        const Eigen::VectorXd q = path[k - 1] + s * (path[k] - path[k - 1]);
        sample(q, (elapsed + s * seg_time[k - 1]) * scale);
      }
      elapsed += seg_time[k - 1];
    }
  }

  /// Canonical code of an assembly with its kind ("tree:" or "ring:"), as text for comparisons.
  std::string codeOf(CanonicalForm& canonical, const Assembly& a) const {
    try {
      return configurationCode(canonical, spec_, a);
    } catch (const std::invalid_argument& e) {
      violate(0, e.what());
    }
  }

  const ReplayRequest& req_;
  const ModuleSpec& spec_;
  const Eigen::Vector2d forward_;  // drive direction in the module frame (driveDirection())
  WorldState world_;
  std::map<std::string, int> index_;
  ReplayCollision collision_;
  int checks_ = 0;
};

}  // namespace

std::string configurationCode(CanonicalForm& canonical, const ModuleSpec& spec, const Assembly& a) {
  if (a.isTree()) return "tree:" + slotString(canonical.canonicalCode(treeFromAssembly(a)));
  if (a.loop_connections.size() > 1)
    throw std::invalid_argument("the assembly of " + joinIds(a.ids) + " has " + std::to_string(a.loop_connections.size()) +
                                " loops; configuration codes cover trees and single rings only");
  const Connection& closing = a.connections[static_cast<size_t>(a.loop_connections[0])];
  std::vector<LabelledDock> docks;
  for (size_t i = 0; i < a.connections.size(); ++i) {
    if (static_cast<int>(i) == a.loop_connections[0]) continue;
    const Connection& c = a.connections[i];
    docks.push_back({c.active, c.passive, DockLabel{c.face, c.orientation}});
  }
  std::vector<int> order;
  RingDescription ring;
  ring.tree = treeFromDocks(spec, a.size(), docks, &order);
  ring.closing_module = static_cast<int>(std::find(order.begin(), order.end(), closing.passive) - order.begin());
  ring.closing = DockLabel{closing.face, closing.orientation};
  return "ring:" + slotString(canonical.ringCode(ring));
}

std::string configurationCode(const ModuleSpec& spec, const Assembly& a) {
  CanonicalForm canonical(spec, deriveModuleSymmetry(spec));
  return configurationCode(canonical, spec, a);
}

ReplayResult replayPlan(const Scene& start, const Plan& plan, const ReplayRequest& request) {
  ReplayResult result;
  if (!start.spec) throw std::invalid_argument("replayPlan: the start scene has no module type");
  for (const double r : {request.drive_resolution, request.joint_resolution}) {
    if (!(std::isfinite(r) && r > 0)) throw std::invalid_argument("replayPlan: a resolution must be finite and > 0");
  }
  Replayer replay(start, request);
  double previous_end = 0;
  for (size_t i = 0; i < plan.actions.size(); ++i) {
    const Action& a = plan.actions[i];
    try {
      if (!std::isfinite(a.t_start) || !std::isfinite(a.duration) || a.duration < 0)
        violate(0, std::string(toString(a.type)) + ": start time and duration must be finite and the duration >= 0");
      if (a.t_start < previous_end - request.time_tolerance)
        violate(0, std::string(toString(a.type)) + " starts at " + formatNumber(a.t_start, 4) +
                       " s, before the previous action ends at " + formatNumber(previous_end, 4) + " s");
      replay.apply(a);
    } catch (const Violation& v) {
      result.ok = false;
      result.step = static_cast<int>(i);
      result.instant = a.t_start + v.offset;
      result.what = v.what;
      result.checks = replay.checks();
      return result;
    }
    previous_end = std::max(previous_end, a.t_start + a.duration);
  }
  try {
    if (const auto problem = replay.compareWithGoal(plan)) violate(0, *problem);
  } catch (const Violation& v) {
    result.ok = false;
    result.step = static_cast<int>(plan.actions.size());
    result.instant = plan.duration();
    result.what = v.what;
    result.checks = replay.checks();
    return result;
  }
  result.ok = true;
  result.checks = replay.checks();
  return result;
}

}  // namespace m2r::planner
