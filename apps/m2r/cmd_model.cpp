// m2r model FILE [--q ..] [--qd ..] [--qdd ..] [--gravity gx,gy,gz] [--paper] [--json]
// The closed-form model at one state: M(q), C(q, q̇), N(q) and τ = M q̈ + C q̇ + N (docs/dynamics.md). For a
// loop assembly the constrained model: the spanning tree's M, C, N, the closing docks' constraint Jacobian
// G(q), its rank and the mobility, and τ the minimum-norm torque of the loop with its constraint wrench
// (docs/dynamics.md, "Closed loops").
#include <iomanip>
#include <iostream>

#include "cli_common.hpp"
#include "dynamics_cli.hpp"
#include "m2r/dynamics/constrained_dynamics.hpp"
#include "m2r/dynamics/coriolis.hpp"
#include "m2r/dynamics/crba.hpp"
#include "m2r/dynamics/global_form.hpp"
#include "m2r/dynamics/gravity.hpp"
#include "m2r/dynamics/rnea.hpp"
#include "m2r/topology/text.hpp"

namespace m2r::cli {

namespace {

/// The state must lie on the loops (to kLoopStateTolerance): --q closes every dock, --qd moves along them,
/// --qdd keeps them closed. Otherwise an InputError naming the flag, the first dock that does not hold and
/// by how much.
constexpr double kLoopStateTolerance = 1e-6;

void checkLoopState(const Assembly& a, const dynamics::Model& model, dynamics::LoopData& ld,
                    const DynamicsState& s, bool qd_given, bool qdd_given) {
  auto check = [&](const Eigen::VectorXd& e, const char* flag, const std::string& what, const char* unit,
                   const std::string& hint) {
    for (size_t l = 0; l < model.loops.size(); ++l) {
      const double err = e.segment<6>(6 * static_cast<Eigen::Index>(l)).cwiseAbs().maxCoeff();
      if (err <= kLoopStateTolerance) continue;
      throw InputError(std::string(flag) + ": the loop closed by docking " +
                       a.describe(a.connections[model.loops[l].connection]) + " " + what + " (error " +
                       formatNumber(err) + " " + unit + ", allowed " + formatNumber(kLoopStateTolerance) +
                       "; hint: " + hint + ")");
    }
  };
  check(dynamics::loopResidual(model, ld, s.q), "--q", "does not close at this q", "m or rad",
        "the assembly file's loops close at q = 0");
  dynamics::loopJacobianDerivative(model, ld, s.q, s.qd);
  if (qd_given)
    check(ld.G * s.qd, "--qd", "opens at this qd (G qd != 0)", "m/s or rad/s",
          "qd must lie in the null space of the constraint_jacobian that --json prints");
  if (qdd_given)
    check(ld.G * s.qdd + ld.Gdot_qd, "--qdd", "opens at this qdd (G qdd + Gdot qd != 0)", "m/s2 or rad/s2",
          "qdd = 0 holds the loop at rest; a moving loop needs G qdd = -Gdot qd");
  else if (qd_given)
    check(ld.Gdot_qd, "--qd", "opens at this qd with qdd = 0 (Gdot qd != 0)", "m/s2 or rad/s2",
          "give a --qdd with G qdd = -Gdot qd; at a singular configuration no qdd may exist");
}

}  // namespace

void addModelCommand(CLI::App& app, int& exit_code) {
  auto* sub = app.add_subcommand("model", "Dynamic model at a state: M(q), C(q,qd), N(q) and tau (module order)");
  auto args = std::make_shared<AssemblyArgs>();
  auto st = std::make_shared<StateArgs>();
  auto paper = std::make_shared<bool>(false);
  auto json = std::make_shared<bool>(false);
  addAssemblyArgs(sub, *args);
  addStateArgs(sub, *st, true);
  sub->add_flag("--paper", *paper,
                "Evaluate M, C, N with the paper's global matrix form (Eq. 23-25; its C is not the skew-symmetric "
                "factorisation) instead of CRBA / Coriolis / RNEA");
  sub->add_flag("--json", *json,
                "Print JSON: {joints, M, C, N, tau}; a loop assembly adds constraint_jacobian, constraint_rank, "
                "mobility, constraint_wrench");
  sub->callback([args, st, paper, json, &exit_code] {
    const Assembly a = loadAssemblyArg(*args);
    // Loops welcome: the constrained model (no requireTree()).
    const dynamics::Model model = dynamics::buildModel(buildKinematicTree(a));
    const DynamicsState s = parseState(*st, model);
    const bool loops = !model.loops.empty();
    dynamics::LoopData ld(model);
    if (loops) checkLoopState(a, model, ld, s, !st->qd.empty(), !st->qdd.empty());
    Eigen::MatrixXd M, C;
    Eigen::VectorXd N;
    if (*paper) {
      dynamics::GlobalForm gf(model);
      dynamics::globalForm(model, gf, s.q, s.qd, s.gravity);
      M = gf.M;
      C = gf.C;
      N = gf.N;
    } else {
      dynamics::Data data(model);
      M = dynamics::crba(model, data, s.q);
      C = dynamics::coriolisMatrix(model, data, s.q, s.qd);
      N = dynamics::gravity(model, data, s.q, s.gravity);
    }
    Eigen::VectorXd tau = M * s.qdd + C * s.qd + N;
    if (loops) {
      dynamics::Data data(model);
      tau = dynamics::constrainedInverseDynamics(model, data, ld, s.q, s.qd, s.qdd, s.gravity);
      dynamics::loopJacobian(model, ld, s.q);
      dynamics::loopRank(model, ld);
    }
    const bool q = !st->q.empty(), qd = !st->qd.empty(), qdd = !st->qdd.empty(), g = !st->gravity.empty();
    requireFinite(M, "the mass matrix M(q)", model, overflowInputs(a, {{"--q", q}}));
    requireFinite(C, "the Coriolis matrix C(q, qd)", model, overflowInputs(a, {{"--q", q}, {"--qd", qd}}));
    requireFinite(N, "the gravity torque N(q)", model, overflowInputs(a, {{"--q", q}, {"--gravity", g}}));
    requireFinite(tau, "the torque tau = M qdd + C qd + N", model,
                  overflowInputs(a, {{"--q", q}, {"--qd", qd}, {"--qdd", qdd}, {"--gravity", g}}));
    if (loops)
      requireFinite(ld.lambda, "the constraint wrench", model,
                    overflowInputs(a, {{"--q", q}, {"--qd", qd}, {"--qdd", qdd}, {"--gravity", g}}));
    if (*json) {
      Json j;
      j["joints"] = model.joint_names;
      j["M"] = matrixJson(M);
      j["C"] = matrixJson(C);
      j["N"] = vectorJson(N);
      j["tau"] = vectorJson(tau);
      if (loops) {
        j["constraint_jacobian"] = matrixJson(ld.G);
        j["constraint_rank"] = ld.rank;
        j["mobility"] = ld.mobility;
        j["constraint_wrench"] = vectorJson(ld.lambda);
      }
      printJson(j);
    } else {
      std::cout << "assembly: " << a.name << " (" << model.nq << " joints, " << model.totalMass() << " kg)\n"
                << "form:     " << (*paper ? "paper global form, Eq. 23-25" : "CRBA, Coriolis (skew), RNEA") << "\n"
                << std::setprecision(6);
      printJointTable(std::cout, model, {{"q [rad]", s.q}, {"qd [rad/s]", s.qd}, {"qdd [rad/s2]", s.qdd},
                                         {"N [N m]", N}, {"tau [N m]", tau}});
      std::cout << "M(q) [kg m2]:\n" << M << "\nC(q,qd) [N m s]:\n" << C << "\n";
      if (loops)
        std::cout << "loops:    " << model.loops.size() << " closing dock(s); constraint rank " << ld.rank
                  << ", mobility " << ld.mobility << " (of " << model.nq << " joints)\n"
                  << "tau:      the minimum-norm torque of the loop; constraint wrench [N, N m] "
                  << ld.lambda.transpose() << "\n"
                  << "G(q) (constraint Jacobian, rows [v; w] per dock in its passive frame):\n"
                  << ld.G << "\n";
    }
    exit_code = 0;
  });
}

}  // namespace m2r::cli
