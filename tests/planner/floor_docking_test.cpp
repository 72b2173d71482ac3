// Docking from the floor (planner/floor_docking.hpp): the height h0, which N each face of a resting module
// gives, and the example assemblies rested on the floor checked module by module.
#include "m2r/planner/floor_docking.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "m2r/topology/docking.hpp"
#include "m2r/topology/floor_contact.hpp"
#include "m2r/topology/forward_kinematics.hpp"
#include "m2r/topology/symmetry.hpp"

namespace m2r::planner {
namespace {

const double kPi = std::numbers::pi;

std::shared_ptr<const ModuleSpec> spec() { return std::make_shared<const ModuleSpec>(defaultModuleSpec()); }

// A world made of one assembly rested on the floor at `alpha` (built with topology only, so that this test
// does not depend on the scene code): every module's frame 0 and motor angle, the docks re-indexed as is.
WorldState restedWorld(const Assembly& assembly_in, const Eigen::VectorXd& alpha, RestOnFloorResult* rest_out = nullptr) {
  auto assembly = std::make_shared<Assembly>(assembly_in);
  const KinematicTree tree = buildKinematicTree(std::shared_ptr<const Assembly>(assembly));
  KinematicsData data(tree);
  const RestOnFloorResult rest = restOnFloor(tree, data, alpha);
  if (rest_out) *rest_out = rest;
  WorldState world;
  world.spec = assembly->spec;
  for (int m = 0; m < assembly->size(); ++m) {
    WorldModule wm;
    wm.id = assembly->ids[static_cast<size_t>(m)];
    wm.T_world_module = data.T_world_frame[static_cast<size_t>(m)][0];
    wm.alpha = alpha[m];
    world.modules.push_back(wm);
  }
  world.connections = assembly->connections;
  return world;
}

Assembly oneModule(double yaw = 0) {
  Assembly a;
  a.name = "one";
  a.spec = spec();
  a.ids = {"m"};
  a.T_world_base.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  finalizeAssembly(a);
  return a;
}

TEST(FloorDocking, UprightHeightIsTheWheelHeight) {
  // C0's centre is on the module's y axis at the module centre's height; the wheels are 0.052 below it.
  EXPECT_NEAR(uprightActiveFaceHeight(*spec()), 0.052, 1e-12);
  const Eigen::Isometry3d T = uprightPose(*spec(), Pose2(0.3, -0.2, 0.7));
  EXPECT_TRUE(isUpright(T));
  EXPECT_NEAR(T.translation().z(), 0.052, 1e-12);
  const Pose2 back = floorPose(T);
  EXPECT_NEAR(back.x(), 0.3, 1e-12);
  EXPECT_NEAR(back.y(), -0.2, 1e-12);
  EXPECT_NEAR(back.z(), 0.7, 1e-12);
}

// Why the sequence search's state key does not apply the module's symmetry group (docs/planner.md, "The
// search": duplicate detection): the group is the lattice module's and ignores the wheels, so the same body
// re-described by M²rBot's half turn (frame M·G) is not upright and has its wheels on top. Two states that
// differ by such a re-description rest, hold and move differently on the floor.
TEST(FloorDocking, TheHalfTurnPutsTheWheelsOnTop) {
  const std::shared_ptr<const ModuleSpec> m2rbot = spec();  // held: the loop below reads its wheels
  const ModuleSymmetryGroup group = deriveModuleSymmetry(*m2rbot);
  int half_turn = -1;
  for (int g = 0; g < group.order(); ++g)
    if (group.elements[static_cast<size_t>(g)].axis_sign < 0) half_turn = g;
  ASSERT_GE(half_turn, 0) << "M²rBot's group has the half turn about y";
  const Eigen::Matrix3d G = latticeRotations()[static_cast<size_t>(group.elements[static_cast<size_t>(half_turn)].rotation)].cast<double>();
  const Eigen::Isometry3d T = uprightPose(*m2rbot, Pose2(0.1, 0.2, 0.3));
  Eigen::Isometry3d T_redescribed = T;
  T_redescribed.linear() = T.linear() * G;
  EXPECT_TRUE(isUpright(T));
  EXPECT_FALSE(isUpright(T_redescribed));
  // The wheel contacts in the world: on the floor for the upright description, 0.104 m up, on top of the
  // module, for the re-described one.
  for (const WheelContact& w : m2rbot->wheels.contacts) {
    EXPECT_NEAR((T * w.point).z(), 0.0, 1e-12) << w.name;
    EXPECT_NEAR((T_redescribed * w.point).z(), 2 * uprightActiveFaceHeight(*m2rbot), 1e-12) << w.name;
  }
}

TEST(FloorDocking, EachFaceOfAnUprightModuleGivesOneN) {
  const WorldState world = restedWorld(oneModule(), Eigen::VectorXd::Zero(1));
  const ModuleSpec& s = *world.spec;
  std::map<std::string, int> n_of;
  for (const FloorDock& d : floorDocks(world)) n_of[s.face(d.face).name] = d.orientation;
  ASSERT_EQ(n_of.size(), 3u);
  EXPECT_EQ(n_of["C1"], 0);
  EXPECT_EQ(n_of["C2"], 0);
  EXPECT_EQ(n_of["C3"], 0);
  // C0 is active: never a floor dock.
  EXPECT_FALSE(floorDock(world, 0, s.activeFace()).has_value());
}

TEST(FloorDocking, DockedModuleFacesTheTargetAndPreDockIsStandoffOut) {
  const double yaw = 0.4;
  const WorldState world = restedWorld(oneModule(yaw), Eigen::VectorXd::Zero(1));
  const ModuleSpec& s = *world.spec;
  for (const FloorDock& d : floorDocks(world, 0.07)) {
    SCOPED_TRACE(s.face(d.face).name);
    EXPECT_TRUE(isUpright(d.T_world_active));
    // The docked pose is the one the dock transformation of the module file gives (topology/docking.hpp).
    const Eigen::Isometry3d T_expected = world.modules[0].T_world_module *
                                         T_active_passive(s, d.face, d.orientation).inverse();
    EXPECT_LT((T_expected.matrix() - d.T_world_active.matrix()).norm(), 1e-12);
    // The docked module's centre is one edge from the target's, along the face normal.
    const Eigen::Vector2d c_target = world.modules[0].T_world_module.translation().head<2>();
    EXPECT_NEAR((d.docked.head<2>() - c_target).norm(), s.edge, 1e-12);
    // Pre-dock: standoff further out, same heading; driving forward (+y, towards C0) reaches the dock.
    EXPECT_NEAR((d.pre_dock.head<2>() - d.docked.head<2>()).norm(), 0.07, 1e-12);
    EXPECT_NEAR(d.pre_dock.z(), d.docked.z(), 1e-12);
    const Eigen::Vector2d forward(-std::sin(d.docked.z()), std::cos(d.docked.z()));
    EXPECT_NEAR(forward.dot(d.docked.head<2>() - d.pre_dock.head<2>()), 0.07, 1e-12);
  }
}

TEST(FloorDocking, TurnedJointGivesNPlusMinusOneOnTheArmsAndHidesC2) {
  const auto spec_ptr = spec();  // kept alive: s refers into it
  const ModuleSpec& s = *spec_ptr;
  std::vector<int> c1_of_alpha;
  for (double alpha : {kPi / 2, -kPi / 2}) {
    SCOPED_TRACE(alpha);
    const WorldState world = restedWorld(oneModule(), Eigen::VectorXd::Constant(1, alpha));
    std::map<std::string, int> n_of;
    for (const FloorDock& d : floorDocks(world)) n_of[s.face(d.face).name] = d.orientation;
    EXPECT_EQ(n_of.count("C2"), 0u) << "C2 faces up or down";
    ASSERT_EQ(n_of.count("C1"), 1u);
    ASSERT_EQ(n_of.count("C3"), 1u);
    // A quarter turn of U_b about x turns C1 (-x) and C3 (+x) about their normals by opposite signs.
    const int c1 = n_of["C1"], c3 = n_of["C3"];
    EXPECT_TRUE((c1 == 1 && c3 == 3) || (c1 == 3 && c3 == 1)) << c1 << " " << c3;
    std::printf("alpha %+.4f: C1 N=%d, C3 N=%d\n", alpha, c1, c3);
    c1_of_alpha.push_back(c1);
  }
  // The two signs of alpha give the two different N on each arm.
  ASSERT_EQ(c1_of_alpha.size(), 2u);
  EXPECT_NE(c1_of_alpha[0], c1_of_alpha[1]);
}

TEST(FloorDocking, UsedFaceIsNotDockable) {
  Assembly a = loadAssembly(std::string(M2R_SOURCE_DIR) + "/examples/assemblies/quadruped.yaml");
  const WorldState world = restedWorld(a, Eigen::VectorXd::Zero(a.size()));
  const ModuleSpec& s = *world.spec;
  const int spine1 = a.indexOf("spine1");
  ASSERT_GE(spine1, 0);
  for (const char* face : {"C1", "C2", "C3"}) EXPECT_FALSE(floorDock(world, spine1, s.faceIndex(face))) << face;
}

// The quadruped of examples/ rested on the floor: every module upright; every dock of it is an upright dock,
// i.e. the one floorDock() gives for that face of the rested passive module.
TEST(FloorDocking, QuadrupedIsBuiltFromUprightDocks) {
  Assembly a = loadAssembly(std::string(M2R_SOURCE_DIR) + "/examples/assemblies/quadruped.yaml");
  RestOnFloorResult rest;
  const WorldState world = restedWorld(a, Eigen::VectorXd::Zero(a.size()), &rest);
  EXPECT_TRUE(rest.stable);
  for (const WorldModule& m : world.modules) EXPECT_TRUE(isUpright(m.T_world_module, 1e-9)) << m.id;
  for (const Connection& c : a.connections) {
    WorldState without = world;
    without.connections.clear();
    const auto d = floorDock(without, c.passive, c.face);
    ASSERT_TRUE(d.has_value()) << a.describe(c);
    EXPECT_EQ(d->orientation, c.orientation) << a.describe(c);
    EXPECT_LT((d->T_world_active.matrix() - world.modules[static_cast<size_t>(c.active)].T_world_module.matrix()).norm(),
              1e-9)
        << a.describe(c);
  }
}

// The snake of examples/ (C2 with N = 1 at every dock): every other module is rolled a quarter turn, so
// not every module stands on its wheels, and no N = 1 dock onto C2 is an upright dock.
TEST(FloorDocking, SnakeHasRolledModules) {
  Assembly a = loadAssembly(std::string(M2R_SOURCE_DIR) + "/examples/assemblies/snake.yaml");
  const WorldState world = restedWorld(a, Eigen::VectorXd::Zero(a.size()));
  // N = 1 four times is a full turn about the chain: s1 and s5 upright, s3 upside down, the others on a side.
  std::vector<std::string> upright, upside_down;
  for (const WorldModule& m : world.modules) {
    if (isUpright(m.T_world_module, 1e-9)) upright.push_back(m.id);
    if (std::abs(m.T_world_module.linear()(2, 2) + 1) < 1e-9) upside_down.push_back(m.id);
  }
  EXPECT_EQ(upright, (std::vector<std::string>{"s1", "s5"}));
  EXPECT_EQ(upside_down, (std::vector<std::string>{"s3"}));
  // A free module in front of C2 of an upright module docks with N = 0, never 1.
  const WorldState one = restedWorld(oneModule(), Eigen::VectorXd::Zero(1));
  const auto d = floorDock(one, 0, one.spec->faceIndex("C2"));
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(d->orientation, 0);
}

TEST(FloorDocking, BadIndicesThrow) {
  const WorldState world = restedWorld(oneModule(), Eigen::VectorXd::Zero(1));
  EXPECT_THROW(floorDock(world, 1, 1), std::invalid_argument);
  EXPECT_THROW(floorDock(world, 0, 9), std::invalid_argument);
}

}  // namespace
}  // namespace m2r::planner
