// MuJoCo on our exported MJCF of loop assemblies (topology/export_mjcf.hpp: the spanning tree plus a weld
// equality per closing dock) against our constrained forward dynamics (dynamics/constrained_dynamics.hpp).
// MuJoCo's weld is soft: its constraint force solves (A + R) f = a_ref − a₀ with A = J M⁻¹ Jᵀ and a
// regulariser R = (1 − d)/d · diag(A); the exporter's solimp d = 0.9999 (mjMAXIMP) makes R = 1e-4 diag(A),
// and at a closed state of the loop (r = 0, J q̇ = 0) the reference acceleration a_ref of solref vanishes. So MuJoCo's q̈ is ours up to that regularisation, which lets through about 1e-4 of the
// acceleration the constraints remove: measured below, asserted at kTol relative to that acceleration.
// MuJoCo's constraint acceleration is J q̈ (its reference acceleration corrects the drift): it has no
// velocity-product term J̇ q̇. At rest the two agree; moving, MuJoCo is compared with our loop under
// G q̈ = 0, and the difference to our constrained dynamics checked to be the Ġ q̇ term.
// Solver: Newton, tolerance 1e-12, 1000 iterations (set on the loaded model).
#include <mujoco/mujoco.h>

#include <Eigen/LU>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "loop_test_util.hpp"
#include "m2r/dynamics/aba.hpp"
#include "m2r/dynamics/constrained_dynamics.hpp"
#include "m2r/dynamics/crba.hpp"
#include "m2r/dynamics/gravity.hpp"
#include "m2r/topology/export_mjcf.hpp"
#include "m2r/topology/export_urdf.hpp"

namespace m2r::dynamics::test {
namespace {

/// Tolerance on ‖q̈_MuJoCo − q̈‖∞ relative to the acceleration the constraints take away, ‖a₀ − q̈‖∞ with
/// a₀ = aba(τ) the loop-free tree's: MuJoCo lets through a fraction of it, R/(A + R) ≈ 1e-4 per constraint
/// direction, amplified by the loop's conditioning.
constexpr double kTol = 2e-4;

class MujocoLoop {
 public:
  explicit MujocoLoop(const KinematicTree& tree) : n_(tree.numJoints()) {
    const std::string path = (std::filesystem::temp_directory_path() /
                              ("m2r_mujoco_loop_" + std::to_string(::getpid()) + ".xml")).string();
    {
      std::ofstream out(path);
      out << exportMjcf(tree);
    }
    char error[1000] = "";
    m_ = mj_loadXML(path.c_str(), nullptr, error, sizeof error);
    std::filesystem::remove(path);
    if (!m_) throw std::runtime_error(std::string("MuJoCo rejected the MJCF: ") + error);
    m_->opt.tolerance = 1e-12;
    m_->opt.iterations = 1000;
    d_ = mj_makeData(m_);
    for (int m = 0; m < n_; ++m) {
      const int j = mj_name2id(m_, mjOBJ_JOINT, tree.assembly->ids[m].c_str());
      if (j < 0) throw std::runtime_error("no joint " + tree.assembly->ids[m]);
      qadr_.push_back(m_->jnt_qposadr[j]);
      dadr_.push_back(m_->jnt_dofadr[j]);
    }
  }
  ~MujocoLoop() {
    mj_deleteData(d_);
    mj_deleteModel(m_);
  }
  MujocoLoop(const MujocoLoop&) = delete;
  MujocoLoop& operator=(const MujocoLoop&) = delete;

  int numWelds() const { return m_->neq; }
  /// q̈ under τ (qfrc_applied), module order; also the largest equality residual |efc_pos|.
  Eigen::VectorXd forward(const State& s, double& eq_residual) {
    mj_resetData(m_, d_);
    for (int m = 0; m < n_; ++m) {
      d_->qpos[qadr_[m]] = s.q[m];
      d_->qvel[dadr_[m]] = s.qd[m];
      d_->qfrc_applied[dadr_[m]] = s.tau[m];
    }
    mj_forward(m_, d_);
    eq_residual = 0;
    for (int i = 0; i < d_->nefc; ++i)
      if (d_->efc_type[i] == mjCNSTR_EQUALITY) eq_residual = std::max(eq_residual, std::abs(d_->efc_pos[i]));
    Eigen::VectorXd qdd(n_);
    for (int m = 0; m < n_; ++m) qdd[m] = d_->qacc[dadr_[m]];
    return qdd;
  }

 private:
  int n_;
  mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
  std::vector<int> qadr_, dadr_;
};

/// Closed states (loopTestStates: q = 0 at rest and projected random closed states with G q̇ = 0, so that
/// MuJoCo's reference acceleration nearly vanishes), each also at rest.
std::vector<State> closedStates(const Model& model, std::mt19937_64& rng, int random_states) {
  std::vector<State> out = loopTestStates(model, rng, random_states);
  const size_t moving = out.size();
  for (size_t i = 1; i < moving; ++i) {
    out.push_back(out[i]);
    out.back().qd.setZero();
  }
  return out;
}

/// The loop's q̈ with the constraint G q̈ = 0 instead of G q̈ = −Ġ q̇: what an acceleration constraint
/// without the velocity-product term gives (null-space solution, as in constrained_dynamics_test.cpp).
Eigen::VectorXd withoutGdotQd(const Model& model, const State& s) {
  Data data(model);
  LoopData ld(model);
  const Eigen::MatrixXd M = crba(model, data, s.q);
  const Eigen::VectorXd h = nonlinearEffects(model, data, s.q, s.qd);
  loopJacobian(model, ld, s.q);
  Eigen::FullPivLU<Eigen::MatrixXd> lu(ld.G);
  lu.setThreshold(kLoopRankTolerance);
  if (lu.rank() == model.nq) return Eigen::VectorXd::Zero(model.nq);
  const Eigen::MatrixXd Z = lu.kernel();
  return Z * (Z.transpose() * M * Z).ldlt().solve(Z.transpose() * (s.tau - h));
}

TEST(MujocoLoop, WeldedRingsAccelerateLikeOurConstrainedDynamics) {
  std::mt19937_64 rng(9101);
  std::vector<Assembly> rings{exampleRing()};
  for (int n = 4; n <= 6; ++n)
    for (Assembly& a : enumeratedRings(n)) rings.push_back(std::move(a));
  double worst = 0, worst_eq = 0, worst_moving = 0;
  int cases = 0, moving = 0;
  for (const Assembly& a : rings) {
    const KinematicTree tree = buildKinematicTree(a);
    const Model model = buildModel(tree);
    MujocoLoop mj(tree);
    ASSERT_EQ(mj.numWelds(), static_cast<int>(model.loops.size()));
    Data data(model);
    LoopData ld(model);
    for (const State& s : closedStates(model, rng, 3)) {
      ++cases;
      const std::string what = describeCase(9101, a, s);
      const Eigen::VectorXd ours = constrainedForwardDynamics(model, data, ld, s.q, s.qd, s.tau);
      double eq = 0;
      const Eigen::VectorXd theirs = mj.forward(s, eq);
      const Eigen::VectorXd a0 = aba(model, data, s.q, s.qd, s.tau);
      const bool at_rest = s.qd.isZero(0.0);
      // Moving, MuJoCo's weld constrains J q̈ = a_ref without the velocity-product term J̇ q̇: compare it
      // with our loop under G q̈ = 0, and ours with that by the Ġ q̇ term alone.
      const Eigen::VectorXd reference = at_rest ? ours : withoutGdotQd(model, s);
      const double err =
          (theirs - reference).cwiseAbs().maxCoeff() / std::max((a0 - reference).cwiseAbs().maxCoeff(), 1e-300);
      if (!at_rest) {
        ++moving;
        // Our KKT with γ = −Ġ q̇ minus the G q̈ = 0 solution is the Ġ q̇ correction M⁻¹Gᵀ(GM⁻¹Gᵀ)⁺(−Ġq̇):
        // G applied to it gives back −Ġ q̇ (projected onto the range of G).
        loopJacobianDerivative(model, ld, s.q, s.qd);
        const Eigen::VectorXd dq = ours - reference;
        EXPECT_LT((ld.G * dq + ld.Gdot_qd).cwiseAbs().maxCoeff(), 1e-8 * std::max(1.0, ld.Gdot_qd.norm())) << what;
        worst_moving = std::max(worst_moving, (theirs - ours).cwiseAbs().maxCoeff() /
                                                  std::max((a0 - ours).cwiseAbs().maxCoeff(), 1e-300));
      }
      worst = std::max(worst, err);
      worst_eq = std::max(worst_eq, eq);
      EXPECT_LT(eq, 1e-9) << "MuJoCo's weld is not closed where ours is\n" << what;
      EXPECT_LT(err, kTol) << "reference " << reference.transpose() << "\nmujoco    " << theirs.transpose() << "\n"
                           << what;
    }
  }
  std::cout << cases << " closed states on " << rings.size() << " rings (" << moving
            << " moving): worst relative q̈ difference " << worst << ", worst weld residual " << worst_eq
            << "; moving states against our full constrained dynamics (with Ġ q̇): " << worst_moving << "\n";
  EXPECT_GE(moving, 5);
}

}  // namespace
}  // namespace m2r::dynamics::test
