// The URDF exporter against independent readers: urdfdom parses it, Orocos KDL (via kdl_parser) builds a
// tree from it, and KDL's forward kinematics must put every link where ours puts the link body, at zero
// and at random joint vectors, on the examples and on random trees.
#include <gtest/gtest.h>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/tree.hpp>
#include <kdl/treefksolverpos_recursive.hpp>
#include <kdl_parser/kdl_parser.hpp>
#include <urdf_parser/urdf_parser.h>

#include <filesystem>
#include <random>

#include "m2r/topology/errors.hpp"
#include "m2r/topology/export_urdf.hpp"
#include "m2r/topology/forward_kinematics.hpp"
#include "m2r/topology/random_assembly.hpp"
#include "topology_test_util.hpp"

namespace m2r {
namespace {

Eigen::Isometry3d toEigen(const KDL::Frame& F) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) T.linear()(r, c) = F.M(r, c);
    T.translation()(r) = F.p(r);
  }
  return T;
}

Eigen::VectorXd randomAngles(const ModuleSpec& spec, int n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> d(spec.joint.lower, spec.joint.upper);
  Eigen::VectorXd q(n);
  for (int i = 0; i < n; ++i) q[i] = d(rng);
  return q;
}

// Checks one assembly: structure through urdfdom, poses through KDL.
void checkAgainstUrdfReaders(const Assembly& a, std::mt19937_64& rng, int samples) {
  const KinematicTree tree = buildKinematicTree(a);
  const std::string xml = exportUrdf(tree);
  SCOPED_TRACE("assembly:\n" + assemblyToYaml(a));

  // urdfdom: structure, names, limits, total mass.
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(xml);
  ASSERT_TRUE(model) << "urdfdom rejected the URDF:\n" << xml;
  EXPECT_EQ(model->getRoot()->name, "world");
  EXPECT_EQ(static_cast<int>(model->links_.size()), tree.numBodies() + 1);
  EXPECT_EQ(static_cast<int>(model->joints_.size()), a.size() + 1);
  double mass = 0;
  for (const auto& [name, link] : model->links_)
    if (link->inertial) mass += link->inertial->mass;
  EXPECT_NEAR(mass, a.size() * a.spec->mass(), 1e-12);
  for (int m = 0; m < a.size(); ++m) {
    const auto j = model->getJoint(a.ids[m]);
    ASSERT_TRUE(j) << "no joint named after module " << a.ids[m];
    EXPECT_EQ(j->type, urdf::Joint::REVOLUTE);
    ASSERT_TRUE(j->limits);
    EXPECT_DOUBLE_EQ(j->limits->lower, a.spec->joint.lower);
    EXPECT_DOUBLE_EQ(j->limits->upper, a.spec->joint.upper);
    EXPECT_DOUBLE_EQ(j->limits->effort, a.spec->joint.effort);
    EXPECT_EQ(j->child_link_name, linkName(tree, tree.body_of_module[m]));
  }

  // KDL: forward kinematics of every segment against ours.
  KDL::Tree kdl;
  ASSERT_TRUE(kdl_parser::treeFromString(xml, kdl));
  EXPECT_EQ(static_cast<int>(kdl.getNrOfJoints()), a.size());
  KDL::TreeFkSolverPos_recursive fk(kdl);
  KinematicsData data(tree);
  for (int s = 0; s < samples; ++s) {
    const Eigen::VectorXd alpha = s == 0 ? Eigen::VectorXd::Zero(a.size()) : randomAngles(*a.spec, a.size(), rng);
    forwardKinematics(tree, data, alpha);
    KDL::JntArray q(kdl.getNrOfJoints());
    for (const auto& [name, element] : kdl.getSegments()) {
      const KDL::Joint& joint = GetTreeElementSegment(element).getJoint();
      if (joint.getType() == KDL::Joint::None) continue;
      const int m = a.indexOf(joint.getName());
      ASSERT_GE(m, 0) << "KDL joint " << joint.getName() << " is no module id";
      q(GetTreeElementQNr(element)) = alpha[m];
    }
    for (int k = 0; k < tree.numBodies(); ++k) {
      KDL::Frame F;
      ASSERT_GE(fk.JntToCart(q, F, linkName(tree, k)), 0);
      const Eigen::Isometry3d T_kdl = toEigen(F);
      const double dp = (T_kdl.translation() - data.T_world_body[k].translation()).norm();
      const double dR = (T_kdl.linear() - data.T_world_body[k].linear()).norm();
      EXPECT_LT(dp, 1e-12) << "link " << linkName(tree, k) << " at alpha = " << alpha.transpose();
      EXPECT_LT(dR, 1e-12) << "link " << linkName(tree, k) << " at alpha = " << alpha.transpose();
    }
  }
}

TEST(ExportUrdf, ExamplesAgreeWithUrdfdomAndKdl) {
  std::mt19937_64 rng(20261213);
  for (const char* name : {"two-branch", "quadruped", "snake"}) {
    SCOPED_TRACE(name);
    const Assembly a = loadAssembly(std::string(M2R_SOURCE_DIR) + "/examples/assemblies/" + name + ".yaml");
    checkAgainstUrdfReaders(a, rng, 10);
  }
}

// Ids and names with XML's special characters, "--" and non-ASCII UTF-8 (from a source path with "--" too):
// urdfdom and KDL read the file and find every joint under its id.
TEST(ExportUrdf, AwkwardNamesAreEscaped) {
  const std::string text = test::awkwardNamesAssembly();
  const Assembly a = parseAssembly(text, "/tmp/a--b/<x>--.yaml");
  std::mt19937_64 rng(99);
  checkAgainstUrdfReaders(a, rng, 3);
  const std::string xml = exportUrdf(buildKinematicTree(a));
  const size_t c0 = xml.find("<!--"), c1 = xml.find("-->");
  ASSERT_NE(c1, std::string::npos);
  EXPECT_EQ(xml.substr(c0 + 4, c1 - c0 - 4).find("--"), std::string::npos) << xml.substr(c0, c1 - c0 + 3);
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(xml);
  ASSERT_TRUE(model);
  EXPECT_EQ(model->getName(), a.name);
}

TEST(ExportUrdf, RandomTreesAgreeWithKdl) {
  const std::uint64_t seed = 7001;
  std::mt19937_64 rng(seed);
  for (int i = 0; i < 60; ++i) {
    RandomAssemblyRequest req;
    req.modules = 1 + i % 16;
    req.seed = seed + i;
    req.random_base_pose = i % 2 == 1;
    SCOPED_TRACE("seed " + std::to_string(req.seed) + ", " + std::to_string(req.modules) + " modules");
    checkAgainstUrdfReaders(randomTreeAssembly(req), rng, 5);
    if (HasFatalFailure()) return;
  }
}

TEST(ExportUrdf, LoopAssemblyIsRefusedWithAReason) {
  const Assembly ring = loadAssembly(std::string(M2R_SOURCE_DIR) + "/examples/assemblies/ring.yaml");
  const KinematicTree tree = buildKinematicTree(ring);
  try {
    exportUrdf(tree);
    FAIL() << "a loop was exported to URDF";
  } catch (const InputError& e) {

    EXPECT_NE(std::string(e.what()).find("loop"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("ring.yaml"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace m2r
