// The m2r CLI's dynamics commands (model, check, bench), run as a subprocess: exit codes, the JSON
// contract (names and shapes), and that the printed numbers are the library's.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <set>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include <filesystem>
#include <random>
#include <sstream>

#include "m2r/dynamics/constrained_dynamics.hpp"
#include "m2r/dynamics/coriolis.hpp"
#include "m2r/dynamics/crba.hpp"
#include "m2r/dynamics/feasibility.hpp"
#include "m2r/dynamics/gravity.hpp"
#include "m2r/dynamics/rnea.hpp"
#include "m2r/topology/enumeration.hpp"

namespace m2r {
namespace {

using test::runM2r;
using json = nlohmann::ordered_json;  // keeps the printed key order
const std::string kTwoBranch = "examples/assemblies/two-branch.yaml";

Eigen::VectorXd vec(const json& j) {
  Eigen::VectorXd v(j.size());
  for (size_t i = 0; i < j.size(); ++i) v[static_cast<Eigen::Index>(i)] = j[i].get<double>();
  return v;
}
Eigen::MatrixXd mat(const json& j) {
  Eigen::MatrixXd m(j.size(), j[0].size());
  for (size_t r = 0; r < j.size(); ++r) m.row(static_cast<Eigen::Index>(r)) = vec(j[r]).transpose();
  return m;
}

struct Lib {
  Lib() : a(loadAssembly(std::string(M2R_SOURCE_DIR) + "/" + kTwoBranch)), model(dynamics::buildModel(buildKinematicTree(a))), data(model) {}
  Assembly a;
  dynamics::Model model;
  dynamics::Data data;
};

TEST(CliModel, JsonContractAndLibraryNumbers) {
  const std::string q = "0.1,-0.2,0.3,0,0.2,-0.1", qd = "0.5,0.1,-0.3,0,0.2,0.4", qdd = "1,-1,0.5,0,0.3,-0.2";
  const auto r = runM2r("model " + kTwoBranch + " --q " + q + " --qd " + qd + " --qdd " + qdd +
                        " --gravity 0,0.5,-9.81 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  std::vector<std::string> keys;
  for (auto it = j.begin(); it != j.end(); ++it) keys.push_back(it.key());
  EXPECT_EQ(keys, (std::vector<std::string>{"joints", "M", "C", "N", "tau"}));
  EXPECT_EQ(j["joints"], json({"m1", "m2", "m3", "m4", "m5", "m6"}));
  Lib lib;
  Eigen::VectorXd vq(6), vqd(6), vqdd(6);
  vq << 0.1, -0.2, 0.3, 0, 0.2, -0.1;
  vqd << 0.5, 0.1, -0.3, 0, 0.2, 0.4;
  vqdd << 1, -1, 0.5, 0, 0.3, -0.2;
  const Eigen::Vector3d g(0, 0.5, -9.81);
  EXPECT_LT((mat(j["M"]) - dynamics::crba(lib.model, lib.data, vq)).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((mat(j["C"]) - dynamics::coriolisMatrix(lib.model, lib.data, vq, vqd)).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((vec(j["N"]) - dynamics::gravity(lib.model, lib.data, vq, g)).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((vec(j["tau"]) - dynamics::rnea(lib.model, lib.data, vq, vqd, vqdd, g)).cwiseAbs().maxCoeff(), 1e-12);

  // --paper: the global form; same M and N, and C q̇ equal (not C itself)
  const auto p = runM2r("model " + kTwoBranch + " --q " + q + " --qd " + qd + " --qdd " + qdd + " --gravity 0,0.5,-9.81 --paper --json");
  ASSERT_EQ(p.exit_code, 0) << p.err;
  const json jp = json::parse(p.out);
  EXPECT_LT((mat(jp["M"]) - mat(j["M"])).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT((mat(jp["C"]) * vqd - mat(j["C"]) * vqd).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT((vec(jp["tau"]) - vec(j["tau"])).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(CliModel, OmittedVectorsAreZeroAndBadFlagsExitTwo) {
  const auto r = runM2r("model " + kTwoBranch + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_LT((vec(j["tau"]) - vec(j["N"])).cwiseAbs().maxCoeff(), 1e-15);  // q̇ = q̈ = 0
  const auto bad = runM2r("model " + kTwoBranch + " --q 0.1,0.2 --json");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--q: expected 6 values"), std::string::npos) << bad.err;
  const auto lim = runM2r("model " + kTwoBranch + " --q 2,0,0,0,0,0");
  EXPECT_EQ(lim.exit_code, 2);
  EXPECT_NE(lim.err.find("outside the joint limits"), std::string::npos) << lim.err;
  const auto g = runM2r("model " + kTwoBranch + " --gravity 0,-9.81");
  EXPECT_EQ(g.exit_code, 2);
  EXPECT_NE(g.err.find("--gravity: expected 3 values"), std::string::npos) << g.err;
}

std::string csv(const Eigen::VectorXd& v) {
  std::ostringstream os;
  os.precision(17);
  for (int i = 0; i < v.size(); ++i) os << (i ? "," : "") << v[i];
  return os.str();
}

TEST(CliModel, RingPrintsTheConstrainedModel) {
  const std::string ring_file = "examples/assemblies/ring.yaml";
  const Assembly a = loadAssembly(std::string(M2R_SOURCE_DIR) + "/" + ring_file);
  const dynamics::Model model = dynamics::buildModel(buildKinematicTree(a));
  dynamics::Data data(model);
  dynamics::LoopData ld(model);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.nq);
  const auto r = runM2r("model " + ring_file + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  for (const char* key : {"joints", "M", "C", "N", "tau", "constraint_jacobian", "constraint_rank", "mobility",
                          "constraint_wrench"})
    EXPECT_TRUE(j.contains(key)) << key;
  const Eigen::MatrixXd G = mat(j["constraint_jacobian"]);
  ASSERT_EQ(G.rows(), 6);
  ASSERT_EQ(G.cols(), model.nq);
  EXPECT_LT((G - dynamics::loopJacobian(model, ld, zero)).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_EQ(j["constraint_rank"].get<int>(), dynamics::loopRank(model, ld));
  EXPECT_EQ(j["mobility"].get<int>(), 3);  // the enumerator's mobility of the flat ring
  // tau is the loop's minimum-norm torque: with the constraint wrench it balances the tree's N(q).
  const Eigen::VectorXd tau_ref = dynamics::constrainedInverseDynamics(model, data, ld, zero, zero, zero);
  EXPECT_LT((vec(j["tau"]) - tau_ref).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((vec(j["tau"]) + G.transpose() * vec(j["constraint_wrench"]) - vec(j["N"])).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((G * vec(j["tau"])).cwiseAbs().maxCoeff(), 1e-12);  // no component along the rows of G
  const auto text = runM2r("model " + ring_file);
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("constraint rank 3, mobility 3"), std::string::npos) << text.out;
  // A state off the loop is the user's mistake: exit 2 naming the flag and the dock.
  const auto q_bad = runM2r("model " + ring_file + " --q 0.1,0,0,0,0,0 --json");
  EXPECT_EQ(q_bad.exit_code, 2);
  EXPECT_NE(q_bad.err.find("--q: the loop closed by docking C0 of r6 onto C1 of r1"), std::string::npos) << q_bad.err;
  const auto qd_bad = runM2r("model " + ring_file + " --qd 1,0,0,0,0,0");
  EXPECT_EQ(qd_bad.exit_code, 2);
  EXPECT_NE(qd_bad.err.find("--qd: the loop closed by docking"), std::string::npos) << qd_bad.err;
  const auto qdd_bad = runM2r("model " + ring_file + " --qdd 0,1,0,0,0,0");
  EXPECT_EQ(qdd_bad.exit_code, 2);
  EXPECT_NE(qdd_bad.err.find("--qdd: the loop closed by docking"), std::string::npos) << qdd_bad.err;
}

TEST(CliModel, MovingRingHasZeroTorqueWhenPassive) {
  // A mobile 6-module ring (the first enumerated one with a well-conditioned closed state), moving
  // passively: q̈ from the constrained forward dynamics at τ = 0, so the minimum-norm τ is zero.
  EnumerationRequest req;
  req.modules = 6;
  req.level = EnumerationLevel::NonIsomorphic;
  req.list = true;
  Enumerator e(std::make_shared<ModuleSpec>(defaultModuleSpec()), req);
  RunOptions opt;
  opt.threads = 1;
  std::mt19937_64 rng(4242);
  std::uniform_real_distribution<double> u(-1, 1);
  for (const FoundAssembly& f : enumerate(e, opt).found) {
    if (f.kind != FoundAssembly::Kind::Ring) continue;
    const dynamics::Model model = dynamics::buildModel(buildKinematicTree(f.assembly));
    dynamics::Data data(model);
    dynamics::LoopData ld(model);
    for (int attempt = 0; attempt < 5; ++attempt) {
    Eigen::VectorXd q(model.nq), qd(model.nq);
    for (int i = 0; i < model.nq; ++i) {
      q[i] = 0.8 * u(rng);
      qd[i] = u(rng);
    }
    if (dynamics::projectOntoLoops(model, ld, q, &qd).status != dynamics::LoopProjectionStatus::Converged) continue;
    if (q.cwiseAbs().maxCoeff() > 1.5 || q.cwiseAbs().maxCoeff() < 0.3 || qd.norm() < 0.1) continue;
    dynamics::loopJacobian(model, ld, q);
    const int k = dynamics::loopRank(model, ld);
    if (k == 0 || ld.singular_values[k - 1] < 0.01 * ld.singular_values[0]) continue;
    const Eigen::VectorXd qdd = dynamics::constrainedForwardDynamics(model, data, ld, q, qd, Eigen::VectorXd::Zero(model.nq));
    const auto dir = test::tempDir("cli_moving_ring");
    const std::string file = (dir / "ring.yaml").string();
    std::ofstream(file) << assemblyToYaml(f.assembly);
    const auto r = runM2r("model '" + file + "' --q " + csv(q) + " --qd " + csv(qd) + " --qdd " + csv(qdd) + " --json");
    std::filesystem::remove_all(dir);
    ASSERT_EQ(r.exit_code, 0) << r.err << "\n" << assemblyToYaml(f.assembly);
    const json j = json::parse(r.out);
    EXPECT_EQ(j["mobility"].get<int>(), model.nq - k);
    const double scale = std::max(1.0, vec(j["N"]).cwiseAbs().maxCoeff());
    EXPECT_LT(vec(j["tau"]).cwiseAbs().maxCoeff(), 1e-9 * scale) << r.out;
    return;
    }
  }
  FAIL() << "no mobile ring of 6 modules found";
}

TEST(CliCheck, StaticHoldingJsonContract) {
  // Held by its base (the default is the floor, docs/statics.md; its keys are checked in cli_floor_test).
  const auto r = runM2r("check " + kTwoBranch + " --q 0.5,0,0,0,0,0 --support base --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  for (const char* key : {"feasible", "rating", "peak", "margin", "worst", "max_scale"}) EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["support"], "base");
  EXPECT_TRUE(j["worst"].contains("joint") && j["worst"].contains("t") && j["worst"].contains("tau"));
  Lib lib;
  Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
  q[0] = 0.5;
  const dynamics::FeasibilityResult ref = dynamics::checkStaticHolding(lib.model, lib.data, q);
  EXPECT_EQ(j["feasible"].get<bool>(), ref.feasible);
  EXPECT_LT((vec(j["peak"]) - ref.peak).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((vec(j["margin"]) - ref.margin).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_EQ(j["worst"]["joint"], lib.model.joint_names[ref.worst.joint]);
  EXPECT_DOUBLE_EQ(j["max_scale"].get<double>(), ref.max_scale);
  EXPECT_EQ(j["mode"], "static");
}

TEST(CliCheck, SinusoidsMatchTheLibraryAndPlot) {
  const auto dir = test::tempDir("cli_check");
  const std::string A = "0.1,0.1,0.1,0,-0.1,-0.1", B = "0.5,0.25,0.125,0,0.25,0.125";
  const auto r = runM2r("check " + kTwoBranch + " --support base --A " + A + " --B " + B +
                        " --t-end 10 --dt 0.01 --plot '" + dir.string() + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  Lib lib;
  dynamics::SinusoidTrajectory traj;
  traj.A = (Eigen::VectorXd(6) << 0.1, 0.1, 0.1, 0, -0.1, -0.1).finished();
  traj.B = (Eigen::VectorXd(6) << 0.5, 0.25, 0.125, 0, 0.25, 0.125).finished();
  const dynamics::FeasibilityResult ref = dynamics::checkSinusoid(lib.model, lib.data, traj);
  EXPECT_EQ(j["samples"].get<int>(), 1001);
  EXPECT_LT((vec(j["peak"]) - ref.peak).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_DOUBLE_EQ(j["max_scale"].get<double>(), ref.max_scale);
  EXPECT_DOUBLE_EQ(j["worst"]["t"].get<double>(), ref.worst.t);
  EXPECT_LT((vec(j["speed"]["peak"]) - ref.speed_peak).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_EQ(vec(j["speed"]["limit"]), lib.model.velocity_limit);
  EXPECT_TRUE(j["speed"]["within_limit"].get<bool>());
  for (const char* f : {"torques.csv", "torques.svg", "joints.svg"}) EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  EXPECT_NE(test::readText((dir / "torques.svg").string()).find("<svg"), std::string::npos);
  EXPECT_EQ(test::readText((dir / "torques.csv").string()).find("t,tau_m1,tau_m2"), 0u);
}

TEST(CliCheck, SpeedBeyondTheModuleLimitIsReportedBesideTheTorqueVerdict) {
  // A_1 = 0.5, B_1 = 1: |q̇_1| peaks at (π/2)·0.5·π = 2.47 rad/s, beyond the module file's 1 rad/s.
  const std::string args = "check " + kTwoBranch + " --A 0.5,0,0,0,0,0 --B 1,0,0,0,0,0 --t-end 2 --dt 0.01";
  const auto r = runM2r(args + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  Lib lib;
  EXPECT_FALSE(j["speed"]["within_limit"].get<bool>());
  EXPECT_NEAR(j["speed"]["peak"][0].get<double>(), M_PI * M_PI / 4, 1e-12);
  EXPECT_EQ(j["speed"]["peak"][1].get<double>(), 0.0);
  EXPECT_EQ(j["speed"]["limit"][0].get<double>(), lib.model.velocity_limit[0]);
  const auto text = runM2r(args);
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("m1 turns at up to 2.4674 rad/s, beyond its speed limit of 1 rad/s"), std::string::npos)
      << text.out;
}

TEST(CliCheck, CsvTrajectoryAndBadCsv) {
  const auto dir = test::tempDir("cli_csv");
  const std::string good = (dir / "good.csv").string(), bad = (dir / "bad.csv").string();
  {
    std::ofstream out(good);
    out << "t,q1,q2,q3,q4,q5,q6,qd1,qd2,qd3,qd4,qd5,qd6,qdd1,qdd2,qdd3,qdd4,qdd5,qdd6\n";
    out << "0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0\n";
    out << "0.5,0.2,0,0,0,0,0,0.1,0,0,0,0,0,1,0,0,0,0,0\n";
  }
  {
    std::ofstream out(bad);
    out << "0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0\n";
    out << "0.5,0.2,0,0,0,zero,0,0.1,0,0,0,0,0,1,0,0,0,0,0\n";
  }
  const auto r = runM2r("check " + kTwoBranch + " --trajectory '" + good + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["mode"], "trajectory");
  EXPECT_EQ(j["samples"].get<int>(), 2);
  const auto b = runM2r("check " + kTwoBranch + " --trajectory '" + bad + "'");
  EXPECT_EQ(b.exit_code, 2);
  EXPECT_NE(b.err.find(bad + ":2: column 6: expected a finite number, got 'zero'"), std::string::npos) << b.err;
}

TEST(CliCheck, ConflictingFlagsExitTwo) {
  auto expect2 = [](const std::string& args, const std::string& pattern) {
    const auto r = runM2r("check " + kTwoBranch + " " + args);
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_NE(r.err.find(pattern), std::string::npos) << args << "\n" << r.err;
  };
  expect2("--A 0.1,0.1,0.1,0,0.1,0.1", "sinusoids need both --A and --B");
  expect2("--A 0.1,0.1,0.1,0,0.1,0.1 --B 1,1,1,1,1,1 --trajectory x.csv", "not both");
  expect2("--A 0.1,0.1,0.1,0,0.1,0.1 --B 1,1,1,1,1,1 --q 0,0,0,0,0,0", "--q: applies to static holding only");
  expect2("--A 1.5,0.1,0.1,0,0.1,0.1 --B 1,1,1,1,1,1", "beyond +-90 deg");
  expect2("--A 0.1,0.1,0.1,0,0.1,0.1 --B 1,1,1,1,1,1 --dt 0", "--dt: expected a positive finite step");
  expect2("--trajectory /nonexistent/t.csv", "/nonexistent/t.csv: cannot read the trajectory file: No such file");
}

TEST(CliBench, JsonContract) {
  const auto r = runM2r("bench " + kTwoBranch + " --iterations 200 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  std::vector<std::string> keys;
  for (auto it = j.begin(); it != j.end(); ++it) keys.push_back(it.key());
  EXPECT_EQ(keys, (std::vector<std::string>{"rnea_ns", "crba_ns", "coriolis_ns", "aba_ns", "gravity_ns", "global_form_ns",
                                            "calls"}));
  for (const auto& k : keys) {
    if (k != "calls") {
      EXPECT_GT(j[k].get<double>(), 0.0) << k;
    }
  }
  // The calls actually made: 200 each (well within the 1 s budget on this robot), max(10, 200 / 100) for the
  // global form.
  for (const char* k : {"rnea", "crba", "coriolis", "aba", "gravity"}) EXPECT_EQ(j["calls"][k], 200) << k;
  EXPECT_EQ(j["calls"]["global_form"], 10);
  EXPECT_EQ(runM2r("bench " + kTwoBranch + " --iterations 0").exit_code, 2);
}

}  // namespace
}  // namespace m2r

namespace m2r {
namespace {

TEST(CliPaper, WritesFilesAndChecksEveryClaim) {
  const auto dir = test::tempDir("cli_paper");
  const auto r = test::runM2r("paper --out '" + dir.string() + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::ordered_json::parse(r.out);
  EXPECT_EQ(j["samples"].get<int>(), 1001);
  for (const auto& f : j["files"]) EXPECT_TRUE(std::filesystem::exists(dir / f.get<std::string>())) << f;
  // The verdict of every claim of Section 4 with the reading of examples/assemblies/two-branch.yaml
  // (m5 on m4's C1 at N = 2, A = 0.1, B = 1/4; docs/paper-reproduction.md), and the thresholds it uses.
  const std::vector<std::pair<std::string, std::string>> expected = {
      {"joint1_largest", "reproduced"},        {"joint1_below_rating", "reproduced"},
      {"raising_A_exceeds", "reproduced"},     {"others_far_below", "reproduced"},
      {"tau3_tau6_identical", "reproduced"},   {"tau4_sinusoid_from_joint1", "reproduced"},
      {"period_8s", "reproduced"},             {"symmetric_at_6s", "reproduced"},
      {"com_3_6", "reproduced"},               {"com_2_5", "not reproduced"},
      {"mass_matrix_spd", "reproduced"}};
  ASSERT_EQ(j["claims"].size(), expected.size());
  std::map<std::string, json> claims;
  for (size_t i = 0; i < expected.size(); ++i) {
    const auto& c = j["claims"][i];
    EXPECT_EQ(c["id"].get<std::string>(), expected[i].first);
    EXPECT_EQ(c["verdict"].get<std::string>(), expected[i].second) << expected[i].first << ": " << c["numbers"].dump();
    EXPECT_TRUE(c["thresholds"].contains("test")) << expected[i].first;
    claims[c["id"].get<std::string>()] = c;
  }
  EXPECT_EQ(claims["joint1_below_rating"]["thresholds"]["rating"].get<double>(), 1.5);
  EXPECT_EQ(claims["raising_A_exceeds"]["thresholds"]["bisection_tolerance"].get<double>(), 1e-6);
  EXPECT_EQ(claims["others_far_below"]["thresholds"]["fraction"].get<double>(), 0.5);
  EXPECT_EQ(claims["tau3_tau6_identical"]["thresholds"]["residual"].get<double>(), 1e-6);
  EXPECT_EQ(claims["tau4_sinusoid_from_joint1"]["thresholds"]["sinusoid_fit"].get<double>(), 0.05);
  EXPECT_EQ(claims["tau4_sinusoid_from_joint1"]["thresholds"]["joint1_still"].get<double>(), 1e-3);
  EXPECT_EQ(claims["period_8s"]["thresholds"]["periodic"].get<double>(), 1e-9);
  EXPECT_EQ(claims["symmetric_at_6s"]["thresholds"]["symmetric"].get<double>(), 1e-6);
  EXPECT_EQ(claims["com_3_6"]["thresholds"]["deviation_m"].get<double>(), 1e-3);
  EXPECT_EQ(claims["com_2_5"]["thresholds"]["cross_m"].get<double>(), 1e-6);
  // The numbers behind the verdicts, against the library (RNEA along the same sinusoids): τ_6 = -τ_3 and
  // τ_5 = -τ_2 at every instant (branch 2 is branch 1 displaced along joint 1's axis), the peaks agree.
  Lib lib;
  dynamics::SinusoidTrajectory traj;
  traj.A = (Eigen::VectorXd(6) << 0.1, 0.1, 0.1, 0, -0.1, -0.1).finished();
  traj.B = (Eigen::VectorXd(6) << 0.25, 0.25, 0.25, 0, 0.25, 0.25).finished();
  const Eigen::MatrixXd tau = dynamics::torqueSeries(lib.model, lib.data, dynamics::sample(traj));
  const double size = tau.cwiseAbs().maxCoeff();
  EXPECT_LT((tau.col(5) + tau.col(2)).cwiseAbs().maxCoeff(), 1e-12 * size);
  EXPECT_LT((tau.col(4) + tau.col(1)).cwiseAbs().maxCoeff(), 1e-12 * size);
  for (int m = 0; m < 6; ++m)
    EXPECT_NEAR(j["peak"][m].get<double>(), tau.col(m).cwiseAbs().maxCoeff(), 1e-12 * (1 + size)) << m;
  EXPECT_LT(claims["tau3_tau6_identical"]["numbers"]["max_relative_residual"].get<double>(), 1e-12);
  EXPECT_EQ(claims["tau3_tau6_identical"]["numbers"]["sign"].get<int>(), -1);
  // COM 2/5: the curves are translated copies (c5 - c2 = (l, 0, 0) throughout), so they never cross.
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(claims["com_2_5"]["numbers"]["difference_c5_minus_c2_min_m"][c].get<double>(), c == 0 ? 0.1 : 0, 1e-12);
    EXPECT_NEAR(claims["com_2_5"]["numbers"]["difference_c5_minus_c2_max_m"][c].get<double>(), c == 0 ? 0.1 : 0, 1e-12);
  }
  // The A at which joint 1 reaches its rating brackets the rating (peaks grow with A).
  const double A_star = claims["raising_A_exceeds"]["numbers"]["A_common_at_rating"].get<double>();
  Eigen::VectorXd pk(6);
  dynamics::scaledPeaks(lib.model, lib.data, dynamics::sample(traj), A_star / 0.1, dynamics::kStandardGravity, pk);
  EXPECT_LE(pk[0], 1.5);
  dynamics::scaledPeaks(lib.model, lib.data, dynamics::sample(traj), (A_star + 1e-4) / 0.1, dynamics::kStandardGravity, pk);
  EXPECT_GT(pk[0], 1.5);
  // The trajectory file is one `m2r check --trajectory` reads, and it gives the same peaks.
  const auto c = test::runM2r("check examples/assemblies/two-branch.yaml --support base --trajectory '" +
                              (dir / "trajectory.csv").string() + "' --json");
  ASSERT_EQ(c.exit_code, 0) << c.err;
  const auto jc = nlohmann::ordered_json::parse(c.out);
  for (int m = 0; m < 6; ++m)
    EXPECT_NEAR(jc["peak"][m].get<double>(), j["peak"][m].get<double>(), 1e-9 * (1 + j["peak"][m].get<double>()));
  EXPECT_EQ(test::runM2r("paper --A 2").exit_code, 2);
}

TEST(CliPaper, TheMirroredReadingOfBranch2MissesTheTau36AndCom36Claims) {
  // m5 on m4's C1 at N = 0 (joint 5's axis along joint 2's): the branches mirror each other, and exactly
  // the two claims that need branch 2 to be a displaced copy of branch 1 fail, with 8 of 11 reproduced.
  const auto dir = test::tempDir("cli_paper_mirrored");
  std::ifstream in(std::string(M2R_SOURCE_DIR) + "/" + kTwoBranch);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string from = "{active: m5, passive: m4, face: C1, orientation: 2}";
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, from.size(), "{active: m5, passive: m4, face: C1, orientation: 0}");
  const auto file = dir / "two-branch-n0.yaml";
  std::ofstream(file) << text;
  const auto r = test::runM2r("paper --assembly '" + file.string() + "' --out '" + dir.string() + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::ordered_json::parse(r.out);
  std::set<std::string> failed;
  for (const auto& c : j["claims"])
    if (c["verdict"] != "reproduced") failed.insert(c["id"].get<std::string>());
  EXPECT_EQ(failed, (std::set<std::string>{"tau3_tau6_identical", "com_3_6", "com_2_5"}));
}

TEST(CliPaper, ReadingsOfTheM5DockSingleOutN2OnC1) {
  // Every face and orientation of m5's dock (dock 4; the others as in the file): 12 readings, all valid;
  // only C1 at N = 2 reproduces 10 claims, and none reproduces the COM 2/5 claim.
  const auto r = test::runM2r("paper --readings --vary 4 --full --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::ordered_json::parse(r.out);
  EXPECT_EQ(j["readings"].get<long>(), 12);
  EXPECT_EQ(j["valid"].get<long>(), 12);
  EXPECT_EQ(j["scored"].get<long>(), 12);
  EXPECT_EQ(j["histogram"]["10"].get<long>(), 1);
  EXPECT_FALSE(j["histogram"].contains("11"));
  EXPECT_FALSE(j["per_claim"].contains("com_2_5"));
  ASSERT_GE(j["best"].size(), 1u);
  EXPECT_EQ(j["best"][0]["claims"].get<int>(), 10);
  EXPECT_NE(j["best"][0]["docks"].get<std::string>().find("m5->m4.C1 N2"), std::string::npos) << j["best"][0]["docks"];
  EXPECT_EQ(j["best"][0]["missed"], json::array({"com_2_5"}));
  // the filtered scan agrees on the best reading, and the flag values are checked
  const auto f = test::runM2r("paper --readings --vary 4 --json");
  ASSERT_EQ(f.exit_code, 0) << f.err;
  EXPECT_EQ(nlohmann::ordered_json::parse(f.out)["best"][0]["docks"], j["best"][0]["docks"]);
  EXPECT_EQ(test::runM2r("paper --readings --vary 6").exit_code, 2);
  EXPECT_EQ(test::runM2r("paper --readings --vary 4,4").exit_code, 2);
  EXPECT_EQ(test::runM2r("paper --readings --vary 0").exit_code, 2);
  EXPECT_EQ(test::runM2r("paper --vary 4").exit_code, 2);  // --vary and --full need --readings
  EXPECT_EQ(test::runM2r("paper --full").exit_code, 2);
  EXPECT_EQ(test::runM2r("paper --scan --readings").exit_code, 2);
}

}  // namespace
}  // namespace m2r
