// m2r model FILE [--q ..] [--qd ..] [--qdd ..] [--gravity gx,gy,gz] [--paper] [--json]
// The closed-form model at one state: M(q), C(q, q̇), N(q) and τ = M q̈ + C q̇ + N (docs/dynamics.md).
#include <iomanip>
#include <iostream>

#include "cli_common.hpp"
#include "dynamics_cli.hpp"
#include "m2r/dynamics/coriolis.hpp"
#include "m2r/dynamics/crba.hpp"
#include "m2r/dynamics/global_form.hpp"
#include "m2r/dynamics/gravity.hpp"
#include "m2r/dynamics/rnea.hpp"

namespace m2r::cli {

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
  sub->add_flag("--json", *json, "Print JSON: {joints, M, C, N, tau}");
  sub->callback([args, st, paper, json, &exit_code] {
    const Assembly a = loadAssemblyArg(*args);
    const dynamics::Model model = buildDynamicsModel(a);
    const DynamicsState s = parseState(*st, model);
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
    const Eigen::VectorXd tau = M * s.qdd + C * s.qd + N;
    const bool q = !st->q.empty(), qd = !st->qd.empty(), qdd = !st->qdd.empty(), g = !st->gravity.empty();
    requireFinite(M, "the mass matrix M(q)", model, overflowInputs(a, {{"--q", q}}));
    requireFinite(C, "the Coriolis matrix C(q, qd)", model, overflowInputs(a, {{"--q", q}, {"--qd", qd}}));
    requireFinite(N, "the gravity torque N(q)", model, overflowInputs(a, {{"--q", q}, {"--gravity", g}}));
    requireFinite(tau, "the torque tau = M qdd + C qd + N", model,
                  overflowInputs(a, {{"--q", q}, {"--qd", qd}, {"--qdd", qdd}, {"--gravity", g}}));
    if (*json) {
      Json j;
      j["joints"] = model.joint_names;
      j["M"] = matrixJson(M);
      j["C"] = matrixJson(C);
      j["N"] = vectorJson(N);
      j["tau"] = vectorJson(tau);
      printJson(j);
    } else {
      std::cout << "assembly: " << a.name << " (" << model.nq << " joints, " << model.totalMass() << " kg)\n"
                << "form:     " << (*paper ? "paper global form, Eq. 23-25" : "CRBA, Coriolis (skew), RNEA") << "\n"
                << std::setprecision(6);
      printJointTable(std::cout, model, {{"q [rad]", s.q}, {"qd [rad/s]", s.qd}, {"qdd [rad/s2]", s.qdd},
                                         {"N [N m]", N}, {"tau [N m]", tau}});
      std::cout << "M(q) [kg m2]:\n" << M << "\nC(q,qd) [N m s]:\n" << C << "\n";
    }
    exit_code = 0;
  });
}

}  // namespace m2r::cli
