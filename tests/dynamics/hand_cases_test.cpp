// Cases small enough to compute by hand from the module file's numbers (modules/m2rbot.yaml):
// each frame 0.5 kg, U_a's COM at (0, +l/4, 0), U_b's at (0, -l/4, 0), l = 0.1 m, joint axis x through the
// module centre, Ixx of a frame about its COM = m (b² + c²) / 12 = 0.5 (0.05² + 0.1²) / 12.
#include <cmath>

#include "m2r/dynamics/coriolis.hpp"
#include "m2r/dynamics/crba.hpp"
#include "m2r/dynamics/gravity.hpp"
#include "m2r/dynamics/rnea.hpp"
#include "m2r/dynamics/static_holding.hpp"
#include "m2r/topology/assembly.hpp"
#include "test_util.hpp"

namespace m2r::dynamics::test {
namespace {

constexpr double kG = 9.81, kL = 0.1, kFrameMass = 0.5;
const double kIxxCom = kFrameMass * (0.05 * 0.05 + 0.1 * 0.1) / 12.0;

std::shared_ptr<const ModuleSpec> builtin() {
  return std::shared_ptr<const ModuleSpec>(&defaultModuleSpec(), [](const ModuleSpec*) {});
}

TEST(HandCases, OneModule) {
  Assembly a;
  a.name = "one";
  a.spec = builtin();
  a.ids = {"m1"};
  a.T_world_base.translation() = Eigen::Vector3d(0, 0, kL / 2);
  finalizeAssembly(a);
  const Model model = buildModel(buildKinematicTree(a));
  Data data(model);
  ASSERT_EQ(model.nq, 1);
  for (double alpha : {-1.2, -0.3, 0.0, 0.4, 1.5}) {
    SCOPED_TRACE("alpha = " + std::to_string(alpha));
    Eigen::VectorXd q(1), qd(1), qdd(1);
    q << alpha;
    qd << 0.7;
    qdd << -2.0;
    // U_b swings about x; its COM at Rx(α) (0, -l/4, 0). Holding torque on U_b about +x:
    // τ = -(gravity moment) = -(r × m g)_x = m g r_y with r_y = -(l/4) cos α.
    const double tau_hold = kFrameMass * kG * (-(kL / 4) * std::cos(alpha));
    // Inertia about the axis: parallel-axis theorem, Ixx_com + m (l/4)².
    const double J = kIxxCom + kFrameMass * (kL / 4) * (kL / 4);
    EXPECT_NEAR(gravity(model, data, q)[0], tau_hold, 1e-14);
    EXPECT_NEAR(staticHoldingTorques(model, data, q)[0], tau_hold, 1e-14);
    EXPECT_NEAR(crba(model, data, q)(0, 0), J, 1e-16);
    EXPECT_NEAR(coriolisMatrix(model, data, q, qd)(0, 0), 0.0, 1e-16);  // one axis: no velocity products
    EXPECT_NEAR(rnea(model, data, q, qd, qdd)[0], J * qdd[0] + tau_hold, 1e-14);
  }
}

TEST(HandCases, StraightHorizontalChainHoldingItself) {
  // m_i's C0 (+y of U_a) on m_{i+1}'s C2 (-y of U_b), N = 0: T = Transy(l) (Table 1), so the chain runs
  // along world +y, horizontal, with every joint axis along world x. Module k's centre is at y_k = k l.
  for (int n : {1, 2, 3, 5, 8}) {
    SCOPED_TRACE("modules = " + std::to_string(n));
    Assembly a;
    a.name = "chain";
    a.spec = builtin();
    for (int i = 0; i < n; ++i) a.ids.push_back("m" + std::to_string(i + 1));
    a.T_world_base.translation() = Eigen::Vector3d(0, 0, kL / 2);
    for (int i = 0; i + 1 < n; ++i) {
      Connection c;
      c.active = i;
      c.passive = i + 1;
      c.face = a.spec->faceIndex("C2");
      c.orientation = 0;
      a.connections.push_back(c);
    }
    finalizeAssembly(a);
    const Model model = buildModel(buildKinematicTree(a));
    Data data(model);
    const Eigen::VectorXd q = Eigen::VectorXd::Zero(n);
    const Eigen::VectorXd tau = gravity(model, data, q);
    // Frame COMs along y: U_a of module k at k l + l/4, U_b at k l - l/4.
    // Module 0 (the base): its joint moves only its own U_b (C1..C3 free), which hangs at -l/4.
    EXPECT_NEAR(tau[0], kFrameMass * kG * (-kL / 4), 1e-13);
    // Module k >= 1: its U_b is welded to module k-1's U_a (towards the base), so its joint moves U_a of
    // module k and both frames of every module beyond. Holding torque on that outer part about +x is
    // Σ m g r (r = y_i - y_k); the motor acts on U_a with the opposite sign of α, hence τ_k = -Σ m g r.
    for (int k = 1; k < n; ++k) {
      double sum = kFrameMass * kG * (kL / 4);  // U_a of module k
      for (int i = k + 1; i < n; ++i)
        sum += kFrameMass * kG * ((i - k) * kL - kL / 4) + kFrameMass * kG * ((i - k) * kL + kL / 4);
      EXPECT_NEAR(tau[k], -sum, 1e-12) << "module " << k;
      EXPECT_NEAR(staticHoldingTorques(model, data, q)[k], -sum, 1e-12) << "module " << k;
    }
    // The base module's joint in the longest chain tested carries all of it: for n = 8, module 1 holds
    // 7 modules' worth, well above the 1.5 N m rating (the reason the paper limits joint 1).
    if (n == 8) {
      EXPECT_LT(staticHoldingMargin(model, data, q), 0.0);
    }
  }
}

}  // namespace
}  // namespace m2r::dynamics::test
