#include "m2r/planner/floor_docking.hpp"

#include <cmath>
#include <stdexcept>

#include "m2r/topology/docking.hpp"
#include "m2r/topology/floor_contact.hpp"
#include "m2r/topology/forward_kinematics.hpp"

namespace m2r::planner {
namespace {

// The one-module assembly rested on its wheels at alpha = 0, frame 0 upright at the origin.
RestOnFloorResult restOneModule(const ModuleSpec& spec) {
  auto assembly = std::make_shared<Assembly>();
  assembly->name = "free module";
  assembly->spec = std::make_shared<const ModuleSpec>(spec);
  assembly->ids = {"m"};
  finalizeAssembly(*assembly);
  const KinematicTree tree = buildKinematicTree(std::shared_ptr<const Assembly>(assembly));
  KinematicsData data(tree);
  return restOnFloor(tree, data, Eigen::VectorXd::Zero(1));
}

// Height of an upright module's frame-0 origin above the floor, m (0.052 for M²rBot: its wheel points).
double uprightOriginHeight(const ModuleSpec& spec) { return restOneModule(spec).T_world_base.translation().z(); }

// World pose of one frame of a module: frame 1 turns about the joint by alpha.
Eigen::Isometry3d T_world_frame(const ModuleSpec& spec, const WorldModule& m, int frame) {
  if (frame == 0) return m.T_world_module;
  return m.T_world_module * expRevolute(spec.joint.axis, spec.joint.point, m.alpha);
}

bool faceUsed(const WorldState& world, int passive, int face) {
  for (const Connection& c : world.connections) {
    if (c.passive == passive && c.face == face) return true;
  }
  return false;
}

}  // namespace

double uprightActiveFaceHeight(const ModuleSpec& spec) {
  const Eigen::Isometry3d T_world_module = restOneModule(spec).T_world_base;
  const FaceSpec& active = spec.face(spec.activeFace());
  return (T_world_module * active.T_frame_face).translation().z();
}

bool isUpright(const Eigen::Isometry3d& T_world_module, double tol) {
  return std::abs(T_world_module.linear()(2, 2) - 1.0) <= tol;
}

Eigen::Isometry3d uprightPose(const ModuleSpec& spec, const Pose2& pose) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(pose.z(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(pose.x(), pose.y(), uprightOriginHeight(spec));
  return T;
}

double forwardYaw(const ModuleSpec& spec) {
  const Eigen::Vector3d n = spec.face(spec.activeFace()).T_frame_face.linear().col(2);
  return std::atan2(n.y(), n.x());
}

Pose2 floorPose(const Eigen::Isometry3d& T_world_module) {
  const Eigen::Matrix3d& R = T_world_module.linear();
  return Pose2(T_world_module.translation().x(), T_world_module.translation().y(), std::atan2(R(1, 0), R(0, 0)));
}

namespace {

std::optional<FloorDock> floorDockAt(const WorldState& world, int passive, int face, double standoff, double tol,
                                     double h0) {
  const ModuleSpec& spec = *world.spec;
  const FaceSpec& f = spec.face(face);
  if (f.role != FaceRole::Passive || faceUsed(world, passive, face)) return std::nullopt;
  const Eigen::Isometry3d T_world_face =
      T_world_frame(spec, world.modules[static_cast<size_t>(passive)], f.frame) * f.T_frame_face;
  const Eigen::Vector3d normal = T_world_face.linear().col(2);
  if (std::abs(normal.z()) > tol || std::abs(T_world_face.translation().z() - h0) > tol) return std::nullopt;
  const FaceSpec& active = spec.face(spec.activeFace());
  for (int n : f.orientations) {
    const Eigen::Isometry3d T_world_active =
        T_world_face * T_activeFace_passiveFace(spec, n).inverse() * active.T_frame_face.inverse();
    if (!isUpright(T_world_active, tol)) continue;
    FloorDock dock;
    dock.passive = passive;
    dock.face = face;
    dock.orientation = n;
    dock.T_world_active = T_world_active;
    dock.docked = floorPose(T_world_active);
    const Eigen::Vector2d out = normal.head<2>().normalized();
    dock.pre_dock = dock.docked;
    dock.pre_dock.head<2>() += standoff * out;
    return dock;
  }
  return std::nullopt;
}

}  // namespace

std::optional<FloorDock> floorDock(const WorldState& world, int passive, int face, double standoff, double tol) {
  if (!world.spec) throw std::invalid_argument("floorDock: the world has no module spec");
  if (passive < 0 || passive >= world.size()) {
    throw std::invalid_argument("floorDock: module index " + std::to_string(passive) + " outside 0.." +
                                std::to_string(world.size() - 1));
  }
  if (face < 0 || face >= static_cast<int>(world.spec->faces.size())) {
    throw std::invalid_argument("floorDock: face index " + std::to_string(face) + " outside the module's faces");
  }
  return floorDockAt(world, passive, face, standoff, tol, uprightActiveFaceHeight(*world.spec));
}

std::optional<FloorDock> floorDockAtHeight(const WorldState& world, int passive, int face, double h0, double standoff,
                                           double tol) {
  if (!world.spec) throw std::invalid_argument("floorDockAtHeight: the world has no module spec");
  if (passive < 0 || passive >= world.size() || face < 0 || face >= static_cast<int>(world.spec->faces.size())) {
    throw std::invalid_argument("floorDockAtHeight: module " + std::to_string(passive) + " or face " +
                                std::to_string(face) + " out of range");
  }
  return floorDockAt(world, passive, face, standoff, tol, h0);
}

std::vector<FloorDock> floorDocks(const WorldState& world, double standoff, double tol) {
  if (!world.spec) throw std::invalid_argument("floorDocks: the world has no module spec");
  const double h0 = uprightActiveFaceHeight(*world.spec);
  std::vector<FloorDock> docks;
  for (int m = 0; m < world.size(); ++m) {
    for (int face = 0; face < static_cast<int>(world.spec->faces.size()); ++face) {
      if (auto d = floorDockAt(world, m, face, standoff, tol, h0)) docks.push_back(*d);
    }
  }
  return docks;
}

}  // namespace m2r::planner
