#pragma once
// A test double of swarm::Physics for the sensor tests: the modules stand where a planner::WorldState puts
// them and never move; every module is the square of side `edge` around its frame origin turned by its floor
// yaw, every obstacle its box's footprint turned by its yaw (no floor edges). Ray casts are analytic
// (slab test on each rectangle, in the floor plane as the planar physics casts them), so the sensors can be
// checked against plane geometry without a physics engine.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

#include "m2r/planner/floor_docking.hpp"
#include "m2r/swarm/physics.hpp"

namespace m2r::swarm::test {

class BoxWorldPhysics final : public Physics {
 public:
  explicit BoxWorldPhysics(planner::WorldState world) : world_(std::move(world)) {}

  const char* name() const override { return "box-world"; }
  int moduleCount() const override { return world_.size(); }
  void setWheels(int, const WheelCommand&) override {}
  void setJointTarget(int, double) override {}
  void lock(const Connection&) override {}
  void release(int) override {}
  void kill(int) override {}
  void step(double dt) override { t_ += dt; }
  double time() const override { return t_; }
  Eigen::Isometry3d T_world_module(int module) const override { return at(module).T_world_module; }
  double alpha(int module) const override { return at(module).alpha; }
  MotorState motorState(int) const override { return MotorState::Idle; }
  double speed(int) const override { return 0; }
  std::vector<Connection> connections() const override { return world_.connections; }
  planner::WorldState worldState() const override { return world_; }

  RayHit rayCast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double max_range,
                 int ignore) const override {
    const Eigen::Vector2d o = origin.head<2>();
    const Eigen::Vector2d d = direction.head<2>().normalized();
    RayHit best;
    best.distance = max_range;
    double nearest = std::numeric_limits<double>::infinity();
    auto consider = [&](double t, int module, int obstacle) {
      if (t <= max_range && t < nearest) {
        nearest = t;
        best = RayHit{true, t, module, obstacle};
      }
    };
    const double h = world_.spec->edge / 2;
    for (int m = 0; m < world_.size(); ++m) {
      if (m == ignore) continue;
      const Pose2 p = planner::floorPose(at(m).T_world_module);
      const double t = rayRectangle(o, d, p.head<2>(), Eigen::Vector2d(h, h), p.z());
      consider(t, m, -1);
    }
    for (int k = 0; k < static_cast<int>(world_.obstacles.size()); ++k) {
      const planner::Obstacle& b = world_.obstacles[static_cast<size_t>(k)];
      const double t = rayRectangle(o, d, b.center.head<2>(), b.size.head<2>() / 2, b.yaw);
      consider(t, -1, k);
    }
    return best;
  }

  std::vector<int> modulesNear(const Eigen::Vector2d& xy, double radius) const override {
    std::vector<int> out;
    for (int m = 0; m < world_.size(); ++m)
      if ((at(m).T_world_module.translation().head<2>() - xy).norm() <= radius) out.push_back(m);
    return out;
  }

  /// Something within `travel` straight ahead of C0's centre (one ray along C0's normal).
  bool activeFaceContact(int module, double travel) const override {
    const ModuleSpec& spec = *world_.spec;
    const Eigen::Isometry3d T = at(module).T_world_module * spec.face(spec.activeFace()).T_frame_face;
    return rayCast(T.translation(), T.linear().col(2), travel, module).hit;
  }

  planner::WorldState& world() { return world_; }

  /// Distance along the unit ray (o, d) to the rectangle of half sizes `half` centred at c turned by yaw,
  /// +infinity when it misses or when o lies inside it (as Box2D reports a ray that starts in a shape).
  static double rayRectangle(const Eigen::Vector2d& o, const Eigen::Vector2d& d, const Eigen::Vector2d& c,
                             const Eigen::Vector2d& half, double yaw) {
    const double cy = std::cos(yaw), sy = std::sin(yaw);
    const Eigen::Vector2d rel = o - c;
    const Eigen::Vector2d lo(cy * rel.x() + sy * rel.y(), -sy * rel.x() + cy * rel.y());
    const Eigen::Vector2d ld(cy * d.x() + sy * d.y(), -sy * d.x() + cy * d.y());
    double enter = -std::numeric_limits<double>::infinity(), exit = std::numeric_limits<double>::infinity();
    for (int i = 0; i < 2; ++i) {
      if (ld(i) == 0) {
        if (std::abs(lo(i)) > half(i)) return std::numeric_limits<double>::infinity();
        continue;
      }
      double t0 = (-half(i) - lo(i)) / ld(i), t1 = (half(i) - lo(i)) / ld(i);
      if (t0 > t1) std::swap(t0, t1);
      enter = std::max(enter, t0);
      exit = std::min(exit, t1);
    }
    if (enter > exit || enter < 0) return std::numeric_limits<double>::infinity();
    return enter;
  }

 private:
  const planner::WorldModule& at(int module) const {
    if (module < 0 || module >= world_.size()) throw std::out_of_range("BoxWorldPhysics: module index");
    return world_.modules[static_cast<size_t>(module)];
  }

  planner::WorldState world_;
  double t_ = 0;
};

}  // namespace m2r::swarm::test
