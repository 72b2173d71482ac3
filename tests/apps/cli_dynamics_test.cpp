// The m2r CLI's dynamics commands (model, check, bench), run as a subprocess: exit codes, the JSON
// contract (names and shapes), and that the printed numbers are the library's.
#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "m2r/dynamics/coriolis.hpp"
#include "m2r/dynamics/crba.hpp"
#include "m2r/dynamics/feasibility.hpp"
#include "m2r/dynamics/gravity.hpp"
#include "m2r/dynamics/rnea.hpp"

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
  const auto ring = runM2r("model examples/assemblies/ring.yaml --json");
  EXPECT_EQ(ring.exit_code, 2);
  EXPECT_NE(ring.err.find("tree assemblies only"), std::string::npos) << ring.err;
  EXPECT_NE(ring.err.find("ring.yaml:"), std::string::npos) << ring.err;
}

TEST(CliCheck, StaticHoldingJsonContract) {
  const auto r = runM2r("check " + kTwoBranch + " --q 0.5,0,0,0,0,0 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  for (const char* key : {"feasible", "rating", "peak", "margin", "worst", "max_scale"}) EXPECT_TRUE(j.contains(key)) << key;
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
  const auto r = runM2r("check " + kTwoBranch + " --A " + A + " --B " + B + " --t-end 10 --dt 0.01 --plot '" +
                        dir.string() + "' --json");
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
  EXPECT_EQ(keys, (std::vector<std::string>{"rnea_ns", "crba_ns", "coriolis_ns", "aba_ns", "gravity_ns", "global_form_ns"}));
  for (const auto& k : keys) EXPECT_GT(j[k].get<double>(), 0.0) << k;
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
  std::set<std::string> ids;
  for (const auto& c : j["claims"]) {
    ids.insert(c["id"].get<std::string>());
    const std::string v = c["verdict"].get<std::string>();
    EXPECT_TRUE(v == "reproduced" || v == "not reproduced" || v == "not checkable") << v;
  }
  for (const char* id : {"joint1_largest", "joint1_below_rating", "raising_A_exceeds", "others_far_below",
                         "tau3_tau6_identical", "tau4_sinusoid_from_joint1", "period_8s", "symmetric_at_6s"})
    EXPECT_TRUE(ids.count(id)) << id;
  // The trajectory file is one `m2r check --trajectory` reads, and it gives the same peaks.
  const auto c = test::runM2r("check examples/assemblies/two-branch.yaml --trajectory '" + (dir / "trajectory.csv").string() + "' --json");
  ASSERT_EQ(c.exit_code, 0) << c.err;
  const auto jc = nlohmann::ordered_json::parse(c.out);
  for (int m = 0; m < 6; ++m)
    EXPECT_NEAR(jc["peak"][m].get<double>(), j["peak"][m].get<double>(), 1e-9 * (1 + j["peak"][m].get<double>()));
  EXPECT_EQ(test::runM2r("paper --A 2").exit_code, 2);
}

}  // namespace
}  // namespace m2r
