// The floating-base oracle: DART (the exported URDF with a FreeJoint root) and MuJoCo (the exported MJCF
// with a free joint) must give the same inverse dynamics, mass matrix and forward dynamics as
// rneaFloating, crbaFloating and abaFloating, to 1e-9 relative, on 210 random tree assemblies of 1–16
// modules at random floating states and gravity. The peers' base coordinates are converted as documented
// in floating_peer_models.hpp. Seeded; a failure prints the assembly (YAML) and the state.
#include "floating_peer_models.hpp"
#include "floating_test_util.hpp"

namespace m2r::dynamics::test {
namespace {

constexpr int kAssemblies = 210;
constexpr double kTol = 1e-9;

struct Ours {
  Eigen::VectorXd tau, ddq;
  Eigen::MatrixXd M;
};

Ours ours(const Model& model, FloatingData& data, const FloatingState& s, const Eigen::Vector3d& g) {
  Ours o;
  o.tau = rneaFloating(model, data, s.q, s.v, s.a, g);
  o.M = crbaFloating(model, data, s.q);
  o.ddq = abaFloating(model, data, s.q, s.v, s.tau, g);
  return o;
}

template <class Peer>
void compareOnRandomTrees(std::uint64_t seed0) {
  std::mt19937_64 rng(seed0);
  for (int trial = 0; trial < kAssemblies; ++trial) {
    const int n = 1 + trial % 16;
    const std::uint64_t seed = seed0 + trial;
    const Assembly a = randomAssembly(n, seed, trial % 5 == 0);
    const KinematicTree tree = buildKinematicTree(a);
    ASSERT_TRUE(tree.spec().joint.point.isZero()) << "the peers' link frames must coincide with our body frames";
    const Model model = buildModel(tree);
    FloatingData data(model);
    Peer peer(tree);
    const FloatingState s = randomFloatingState(n, rng);
    const Eigen::Vector3d g = randomGravity(rng);
    const std::string what = describeFloatingCase(seed, a, s) + "g = " + vec(g) + "\n";
    const Ours o = ours(model, data, s, g);
    peer.setState(s.q, s.v, g);
    EXPECT_LT(relErr(peer.inverseDynamics(s.a), o.tau), kTol) << "rneaFloating\n" << what;
    EXPECT_LT(relErr(peer.massMatrix(), o.M), kTol) << "crbaFloating\n" << what;
    peer.setState(s.q, s.v, g);
    EXPECT_LT(relErr(peer.forwardDynamics(s.tau), o.ddq), kTol) << "abaFloating\n" << what;
    if (::testing::Test::HasFailure()) return;  // one printed case is enough
  }
}

TEST(FloatingPeerOracle, DartFreeJointAgreesOnRandomTrees) { compareOnRandomTrees<peers::DartFloatingModel>(810000); }

TEST(FloatingPeerOracle, MujocoFreeJointAgreesOnRandomTrees) {
  compareOnRandomTrees<peers::MujocoFloatingModel>(820000);
}

TEST(FloatingPeerOracle, ExamplesAgreeWithBothPeers) {
  std::mt19937_64 rng(840000);
  for (const char* name : {"two-branch", "quadruped", "snake"}) {
    const Assembly a = loadAssembly(std::string(M2R_SOURCE_DIR) + "/examples/assemblies/" + name + ".yaml");
    const KinematicTree tree = buildKinematicTree(a);
    const Model model = buildModel(tree);
    FloatingData data(model);
    peers::DartFloatingModel dart(tree);
    peers::MujocoFloatingModel mujoco(tree);
    for (int k = 0; k < 5; ++k) {
      const FloatingState s = randomFloatingState(a.size(), rng);
      const std::string what = std::string(name) + "\n" + describeFloatingCase(840000, a, s);
      const Ours o = ours(model, data, s, kStandardGravity);
      dart.setState(s.q, s.v, kStandardGravity);
      mujoco.setState(s.q, s.v, kStandardGravity);
      EXPECT_LT(relErr(dart.inverseDynamics(s.a), o.tau), kTol) << what;
      EXPECT_LT(relErr(mujoco.inverseDynamics(s.a), o.tau), kTol) << what;
      EXPECT_LT(relErr(dart.massMatrix(), o.M), kTol) << what;
      EXPECT_LT(relErr(mujoco.massMatrix(), o.M), kTol) << what;
      dart.setState(s.q, s.v, kStandardGravity);
      mujoco.setState(s.q, s.v, kStandardGravity);
      EXPECT_LT(relErr(dart.forwardDynamics(s.tau), o.ddq), kTol) << what;
      EXPECT_LT(relErr(mujoco.forwardDynamics(s.tau), o.ddq), kTol) << what;
    }
  }
}

TEST(FloatingPeerOracle, DartFreeJointVelocityIsTheRootTwistInTheRootFrame) {
  // The conversion the DART comparison rests on: DART's own root body velocity equals our v_root.
  std::mt19937_64 rng(830000);
  for (int trial = 0; trial < 20; ++trial) {
    const Assembly a = randomAssembly(1 + trial % 8, 830000 + trial);
    const KinematicTree tree = buildKinematicTree(a);
    peers::DartFloatingModel dart(tree);
    const FloatingState s = randomFloatingState(a.size(), rng);
    dart.setState(s.q, s.v, kStandardGravity);
    EXPECT_LT((dart.rootTwist() - s.v.head<6>()).cwiseAbs().maxCoeff(), 1e-12) << describeFloatingCase(830000 + trial, a, s);
    const Eigen::Isometry3d T = dart.skeleton()->getRootBodyNode()->getWorldTransform();
    const Model model = buildModel(tree);
    EXPECT_LT((T.matrix() - floatingRootPose(model, s.q).matrix()).cwiseAbs().maxCoeff(), 1e-12);
  }
}

}  // namespace
}  // namespace m2r::dynamics::test
