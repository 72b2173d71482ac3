// The hot calls allocate nothing once a Data exists. Every heap allocation of the process goes through
// malloc & co. (operator new, Eigen, std::vector), which this test interposes with a counter (glibc).
#include <gtest/gtest.h>

#include <cerrno>
#include <cstddef>
#include <random>

#include "m2r/dynamics/aba.hpp"
#include "m2r/dynamics/coriolis.hpp"
#include "m2r/dynamics/crba.hpp"
#include "m2r/dynamics/energy.hpp"
#include "m2r/dynamics/feasibility.hpp"
#include "m2r/dynamics/floating_base.hpp"
#include "m2r/dynamics/gravity.hpp"
#include "m2r/dynamics/jacobian.hpp"
#include "m2r/dynamics/rnea.hpp"
#include "m2r/dynamics/static_holding.hpp"
#include "test_util.hpp"

#if defined(__SANITIZE_ADDRESS__)
#define M2R_COUNT_MALLOC 0  // the sanitizer owns malloc
#else
#define M2R_COUNT_MALLOC 1
namespace {
bool g_counting = false;
long g_allocations = 0;
}  // namespace
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);
void* malloc(std::size_t n) {
  if (g_counting) ++g_allocations;
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  if (g_counting) ++g_allocations;
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  if (g_counting) ++g_allocations;
  return __libc_realloc(p, n);
}
void* memalign(std::size_t al, std::size_t n) {
  if (g_counting) ++g_allocations;
  return __libc_memalign(al, n);
}
void* aligned_alloc(std::size_t al, std::size_t n) {
  if (g_counting) ++g_allocations;
  return __libc_memalign(al, n);
}
int posix_memalign(void** p, std::size_t al, std::size_t n) {
  if (g_counting) ++g_allocations;
  *p = __libc_memalign(al, n);
  return *p ? 0 : ENOMEM;
}
void free(void* p) { __libc_free(p); }
}
#endif

namespace m2r::dynamics::test {
namespace {

#if M2R_COUNT_MALLOC
template <class F>
long allocationsOf(F&& f) {
  g_allocations = 0;
  g_counting = true;
  f();
  g_counting = false;
  return g_allocations;
}
#endif

TEST(NoAllocation, CounterSeesAllocations) {
#if !M2R_COUNT_MALLOC
  GTEST_SKIP() << "malloc is owned by the sanitizer";
#else
  // The counter itself must work, or the test below could not fail.
  EXPECT_GE(allocationsOf([] { Eigen::VectorXd v(1000); v.setZero(); }), 1);
  EXPECT_GE(allocationsOf([] { std::vector<double> v(10); }), 1);
#endif
}

TEST(NoAllocation, HotCallsAllocateNothing) {
#if !M2R_COUNT_MALLOC
  GTEST_SKIP() << "malloc is owned by the sanitizer";
#else
  std::mt19937_64 rng(17);
  for (int n : {1, 6, 16, 48}) {
    const std::uint64_t seed = 300 + n;
    const Assembly a = randomAssembly(n, seed);
    const Model model = buildModel(buildKinematicTree(a));
    Data data(model);
    const State s = randomState(n, rng);
    const std::vector<Vector6d> f(model.nbodies, Vector6d::Constant(0.1));
    const Eigen::Vector3d g(0, 0, -9.81);
    SCOPED_TRACE(describeCase(seed, a, s));
    EXPECT_EQ(allocationsOf([&] { rnea(model, data, s.q, s.qd, s.qdd); }), 0) << "rnea";
    EXPECT_EQ(allocationsOf([&] { rnea(model, data, s.q, s.qd, s.qdd, f, g); }), 0) << "rnea with f_ext";
    EXPECT_EQ(allocationsOf([&] { crba(model, data, s.q); }), 0) << "crba";
    EXPECT_EQ(allocationsOf([&] { coriolisMatrix(model, data, s.q, s.qd); }), 0) << "coriolisMatrix";
    EXPECT_EQ(allocationsOf([&] { aba(model, data, s.q, s.qd, s.tau); }), 0) << "aba";
    EXPECT_EQ(allocationsOf([&] { aba(model, data, s.q, s.qd, s.tau, f, g); }), 0) << "aba with f_ext";
    EXPECT_EQ(allocationsOf([&] { gravity(model, data, s.q, g); }), 0) << "gravity";
    EXPECT_EQ(allocationsOf([&] { nonlinearEffects(model, data, s.q, s.qd, g); }), 0) << "nonlinearEffects";
    EXPECT_EQ(allocationsOf([&] { staticHoldingTorques(model, data, s.q, g); }), 0) << "staticHoldingTorques";
    EXPECT_EQ(allocationsOf([&] { staticHoldingMargin(model, data, s.q, g); }), 0) << "staticHoldingMargin";
    EXPECT_EQ(allocationsOf([&] { kineticEnergy(model, data, s.q, s.qd); }), 0) << "kineticEnergy";
    EXPECT_EQ(allocationsOf([&] { potentialEnergy(model, data, s.q, g); }), 0) << "potentialEnergy";
    SinusoidTrajectory traj;
    traj.A = Eigen::VectorXd::Constant(n, 0.1);
    traj.B = Eigen::VectorXd::Constant(n, 0.5);
    const JointTrajectory samples = sample(traj);
    Eigen::VectorXd peak(n);
    // The inner loop of checkTrajectory's and checkSinusoid's bisection.
    EXPECT_EQ(allocationsOf([&] { scaledPeaks(model, data, samples, 0.7, g, peak); }), 0) << "scaledPeaks";
    EXPECT_EQ(allocationsOf([&] { jacobian(model, data, s.q, model.nbodies - 1, Eigen::Vector3d(0.01, 0.02, 0.03)); }),
              0)
        << "jacobian";

    // Floating base.
    FloatingData fdata(model);
    const Eigen::VectorXd fq = floatingConfiguration(model, model.T_world_root, s.q);
    Eigen::VectorXd fv(6 + n), fa(6 + n), ftau(6 + n);
    fv << 0.1, -0.2, 0.3, 0.4, -0.5, 0.6, s.qd;
    fa << 1, 2, -3, 0.5, -0.5, 0.25, s.qdd;
    ftau << 0.1, 0.2, 0.3, 0.01, 0.02, 0.03, s.tau;
    EXPECT_EQ(allocationsOf([&] { rneaFloating(model, fdata, fq, fv, fa, g); }), 0) << "rneaFloating";
    EXPECT_EQ(allocationsOf([&] { rneaFloating(model, fdata, fq, fv, fa, f, g); }), 0) << "rneaFloating with f_ext";
    EXPECT_EQ(allocationsOf([&] { crbaFloating(model, fdata, fq); }), 0) << "crbaFloating";
    EXPECT_EQ(allocationsOf([&] { abaFloating(model, fdata, fq, fv, ftau, g); }), 0) << "abaFloating";
    EXPECT_EQ(allocationsOf([&] { abaFloating(model, fdata, fq, fv, ftau, f, g); }), 0) << "abaFloating with f_ext";
    EXPECT_EQ(allocationsOf([&] { gravityFloating(model, fdata, fq, g); }), 0) << "gravityFloating";
    EXPECT_EQ(allocationsOf([&] { nonLinearEffectsFloating(model, fdata, fq, fv, g); }), 0)
        << "nonLinearEffectsFloating";
    EXPECT_EQ(allocationsOf([&] { jacobianFloating(model, fdata, fq, model.nbodies - 1, Eigen::Vector3d(0.01, 0, 0)); }),
              0)
        << "jacobianFloating";
    EXPECT_EQ(allocationsOf([&] { floatingRootPose(model, fq); }), 0) << "floatingRootPose";
  }
#endif
}

}  // namespace
}  // namespace m2r::dynamics::test
