// The independent-library oracle: Orocos KDL (tree RNEA) and DART, each loading OUR exported URDF, must
// give the same τ, M, C q̇ and N as m2r to 1e-9 relative, on 200+ random tree assemblies of 1–16 modules
// (random faces, orientations, base module and base pose) at random states. Seeded; a failure prints the
// assembly (YAML) and the state.
#include "m2r/dynamics/coriolis.hpp"
#include "m2r/dynamics/crba.hpp"
#include "m2r/dynamics/gravity.hpp"
#include "m2r/dynamics/rnea.hpp"
#include "peer_models.hpp"
#include "test_util.hpp"

namespace m2r::dynamics::test {
namespace {

constexpr int kAssemblies = 210;
constexpr double kTol = 1e-9;

struct Ours {
  Eigen::VectorXd tau, Cqd, N;
  Eigen::MatrixXd M;
};

Ours ours(const Model& model, Data& data, const State& s, const Eigen::Vector3d& g) {
  Ours o;
  o.tau = rnea(model, data, s.q, s.qd, s.qdd, g);
  o.M = crba(model, data, s.q);
  o.Cqd = coriolisMatrix(model, data, s.q, s.qd) * s.qd;
  o.N = gravity(model, data, s.q, g);
  return o;
}

TEST(PeerOracle, KdlTreeRneaAgreesOnRandomTrees) {
  std::mt19937_64 rng(314159);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < kAssemblies; ++trial) {
    const int n = 1 + trial % 16;
    const std::uint64_t seed = 100000 + trial;
    const Assembly a = randomAssembly(n, seed);
    const KinematicTree tree = buildKinematicTree(a);
    ASSERT_TRUE(tree.spec().joint.point.isZero()) << "the peers' link frames must coincide with our body frames";
    const Model model = buildModel(tree);
    Data data(model);
    peers::KdlModel kdl(tree);
    const State s = randomState(n, rng);
    const Eigen::Vector3d g = randomGravity(rng);
    const std::string what = describeCase(seed, a, s) + "g = " + vec(g) + "\n";
    const Ours o = ours(model, data, s, g);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
    const Eigen::Vector3d g0 = Eigen::Vector3d::Zero();

    EXPECT_LT(relErr(kdl.inverseDynamics(s.q, s.qd, s.qdd, g), o.tau), kTol) << "tau\n" << what;
    Eigen::MatrixXd M(n, n);
    for (int j = 0; j < n; ++j) M.col(j) = kdl.inverseDynamics(s.q, zero, Eigen::VectorXd::Unit(n, j), g0);
    EXPECT_LT(relErr(M, o.M), kTol) << "M\n" << what;
    const double cscale = o.M.cwiseAbs().maxCoeff() * s.qd.squaredNorm();  // C q̇ may vanish (coaxial joints)
    EXPECT_LT(relErr(kdl.inverseDynamics(s.q, s.qd, zero, g0), o.Cqd, cscale), kTol) << "C qd\n" << what;
    EXPECT_LT(relErr(kdl.inverseDynamics(s.q, zero, zero, g), o.N, model.totalMass() * 9.81 * 0.1), kTol)
        << "N\n" << what;

    // External wrenches on every body (body frames), against KDL's f_ext (segment frames = link frames).
    std::vector<Vector6d> f(model.nbodies);
    for (auto& w : f)
      for (int i = 0; i < 6; ++i) w[i] = u(rng);
    EXPECT_LT(relErr(kdl.inverseDynamics(s.q, s.qd, s.qdd, g, f), rnea(model, data, s.q, s.qd, s.qdd, f, g)), kTol)
        << "tau with f_ext\n" << what;
  }
}

TEST(PeerOracle, DartAgreesOnRandomTrees) {
  std::mt19937_64 rng(271828);
  for (int trial = 0; trial < kAssemblies; ++trial) {
    const int n = 1 + trial % 16;
    const std::uint64_t seed = 200000 + trial;
    const Assembly a = randomAssembly(n, seed);
    const KinematicTree tree = buildKinematicTree(a);
    ASSERT_TRUE(tree.spec().joint.point.isZero()) << "the peers' link frames must coincide with our body frames";
    const Model model = buildModel(tree);
    Data data(model);
    peers::DartModel dart(tree);
    const State s = randomState(n, rng);
    const Eigen::Vector3d g = randomGravity(rng);
    const std::string what = describeCase(seed, a, s) + "g = " + vec(g) + "\n";
    const Ours o = ours(model, data, s, g);

    dart.setState(s.q, s.qd, g);
    EXPECT_LT(relErr(dart.inverseDynamics(s.qdd), o.tau), kTol) << "tau\n" << what;
    EXPECT_LT(relErr(dart.massMatrix(), o.M), kTol) << "M\n" << what;
    const double cscale = o.M.cwiseAbs().maxCoeff() * s.qd.squaredNorm();
    EXPECT_LT(relErr(dart.coriolisForces(), o.Cqd, cscale), kTol) << "C qd\n" << what;
    EXPECT_LT(relErr(dart.gravityForces(), o.N, model.totalMass() * 9.81 * 0.1), kTol) << "N\n" << what;
  }
}

TEST(PeerOracle, GeneralJointAxisAgreesWithKdl) {
  // A module type whose joint axis is oblique and off the frame origin takes the general (Rodrigues) path
  // of every algorithm; joint-space τ and M do not depend on where the exporter puts the link frames.
  auto spec = std::make_shared<ModuleSpec>(defaultModuleSpec());
  spec->joint.axis = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
  spec->joint.point = Eigen::Vector3d(0.01, -0.02, 0.015);
  std::mt19937_64 rng(1618);
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 1 + trial % 12;
    const std::uint64_t seed = 300000 + trial;
    RandomAssemblyRequest req;
    req.modules = n;
    req.seed = seed;
    req.random_base_pose = true;
    req.spec = spec;
    const Assembly a = randomTreeAssembly(req);
    const KinematicTree tree = buildKinematicTree(a);
    const Model model = buildModel(tree);
    ASSERT_FALSE(model.joint_is_x);
    Data data(model);
    peers::KdlModel kdl(tree);
    const State s = randomState(n, rng);
    const std::string what = describeCase(seed, a, s) + "(oblique joint axis, see the test)\n";
    const Eigen::Vector3d g = randomGravity(rng);
    const Ours o = ours(model, data, s, g);
    EXPECT_LT(relErr(kdl.inverseDynamics(s.q, s.qd, s.qdd, g), o.tau), kTol) << what;
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
    Eigen::MatrixXd M(n, n);
    for (int j = 0; j < n; ++j) M.col(j) = kdl.inverseDynamics(s.q, zero, Eigen::VectorXd::Unit(n, j), Eigen::Vector3d::Zero());
    EXPECT_LT(relErr(M, o.M), kTol) << what;
    const double cscale = o.M.cwiseAbs().maxCoeff() * s.qd.squaredNorm();
    EXPECT_LT(relErr(kdl.inverseDynamics(s.q, s.qd, zero, Eigen::Vector3d::Zero()), o.Cqd, cscale), kTol) << what;
  }
}

TEST(PeerOracle, ExamplesAgreeWithBothPeers) {
  std::mt19937_64 rng(42);
  for (const char* name : {"two-branch", "quadruped", "snake"}) {
    const Assembly a = loadAssembly(std::string(M2R_SOURCE_DIR) + "/examples/assemblies/" + name + ".yaml");
    const KinematicTree tree = buildKinematicTree(a);
    const Model model = buildModel(tree);
    Data data(model);
    peers::KdlModel kdl(tree);
    peers::DartModel dart(tree);
    for (int k = 0; k < 5; ++k) {
      const State s = randomState(a.size(), rng);
      const std::string what = std::string(name) + "\n" + describeCase(42, a, s);
      const Eigen::VectorXd tau = rnea(model, data, s.q, s.qd, s.qdd);
      EXPECT_LT(relErr(kdl.inverseDynamics(s.q, s.qd, s.qdd, kStandardGravity), tau), kTol) << what;
      dart.setState(s.q, s.qd, kStandardGravity);
      EXPECT_LT(relErr(dart.inverseDynamics(s.qdd), tau), kTol) << what;
      EXPECT_LT(relErr(dart.massMatrix(), crba(model, data, s.q)), kTol) << what;
    }
  }
}

}  // namespace
}  // namespace m2r::dynamics::test
