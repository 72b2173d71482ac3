// m2r kinematics --support floor: the rested poses and the contact set, equal to the library's restOnFloor;
// m2r check --support floor: the contact statics LP's verdict, forces and torques as the library computes
// them, and an equilibrium that anyone can rebuild from the two commands' JSON (docs/statics.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "m2r/dynamics/constrained_dynamics.hpp"
#include "m2r/dynamics/contact_statics.hpp"
#include "m2r/topology/floor_contact.hpp"

namespace m2r {
namespace {

using test::runM2r;
const std::string kExamples = "examples/assemblies/";

TEST(CliKinematicsFloor, RestedPosesAndContactsAreTheLibrarys) {
  const std::string qs = "0.3,-0.2,0.1,0,-0.4,0.25";
  const Eigen::VectorXd q = (Eigen::VectorXd(6) << 0.3, -0.2, 0.1, 0, -0.4, 0.25).finished();
  for (const char* name : {"two-branch", "quadruped", "snake"}) {
    SCOPED_TRACE(name);
    const Assembly a = loadAssembly(kExamples + name + ".yaml");
    const KinematicTree tree = buildKinematicTree(a);
    KinematicsData data(tree);
    const RestOnFloorResult rest = restOnFloor(tree, data, q);
    const auto r = runM2r("kinematics " + kExamples + name + ".yaml --q " + qs + " --support floor --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["support"], "floor");
    EXPECT_EQ(j["stable"].get<bool>(), rest.stable);
    EXPECT_EQ(j["status"], toString(rest.status));
    EXPECT_DOUBLE_EQ(j["margin"].get<double>(), rest.margin);
    for (int m = 0; m < a.size(); ++m)
      for (int r4 = 0; r4 < 4; ++r4)
        for (int c = 0; c < 4; ++c)
          EXPECT_DOUBLE_EQ(j["modules"][m]["T_world_a"][r4][c].get<double>(), data.T_world_frame[m][0].matrix()(r4, c));
    ASSERT_EQ(j["contacts"].size(), rest.contacts.size());
    ASSERT_FALSE(rest.contacts.empty());
    for (size_t i = 0; i < rest.contacts.size(); ++i) {
      const auto& c = j["contacts"][i];
      EXPECT_EQ(c["body"].get<int>(), rest.contacts[i].body);
      EXPECT_LT(c["body"].get<size_t>(), j["bodies"].size());
      EXPECT_DOUBLE_EQ(c["mu"].get<double>(), rest.contacts[i].mu);
      for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(c["point"][k].get<double>(), rest.contacts[i].p_world[k]);
      EXPECT_LE(std::abs(c["point"][2].get<double>()), 1e-6);
    }
    EXPECT_EQ(j["support_polygon"].get<std::vector<int>>(), rest.hull);
  }
}

TEST(CliKinematicsFloor, DefaultIsBaseAndBadSupportIsTwo) {
  const auto base = runM2r("kinematics " + kExamples + "snake.yaml --json");
  ASSERT_EQ(base.exit_code, 0) << base.err;
  const auto j = nlohmann::json::parse(base.out);
  EXPECT_EQ(j["support"], "base");
  EXPECT_FALSE(j.contains("contacts"));
  const auto bad = runM2r("kinematics " + kExamples + "snake.yaml --support ceiling");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--support"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("ceiling"), std::string::npos) << bad.err;
}


using nlohmann::json;

Eigen::Vector3d vec3(const json& j) { return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()}; }
Eigen::VectorXd vecX(const json& j) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(j.size()));
  for (size_t i = 0; i < j.size(); ++i) v[static_cast<Eigen::Index>(i)] = j[i].get<double>();
  return v;
}

struct Case {
  std::string name, q;  // q "" = zeros
};
const std::vector<Case> kStaticCases = {{"snake", ""},
                                        {"snake", "0.3,-0.2,0.1,0,-0.4,0.25"},
                                        {"two-branch", ""},
                                        {"two-branch", "0,0,0,0,1.5,0"},
                                        {"two-branch", "1.5,0,0,0,0,0"},  // balanced on an edge: unstable
                                        {"quadruped", "0.3,-0.2,0.1,0,-0.4,0.25"},
                                        {"ring", ""}};

Eigen::VectorXd parseQ(const std::string& q, int n) {
  Eigen::VectorXd v = Eigen::VectorXd::Zero(n);
  std::stringstream in(q);
  std::string item;
  for (int i = 0; i < n && std::getline(in, item, ','); ++i) v[i] = std::stod(item);
  return v;
}

// The floor is the default support of these files (none says `support: base`): `m2r check --json` prints
// the library's contactStatics result, keeps the keys of --support base, and its contacts are exactly
// those of `m2r kinematics --support floor` (same order, same body indexing).
TEST(CliCheckFloor, StaticVerdictForcesAndTorquesAreTheLibrarys) {
  for (const Case& c : kStaticCases) {
    SCOPED_TRACE(c.name + " q = " + c.q);
    const std::string file = kExamples + c.name + ".yaml";
    const Assembly a = loadAssembly(file);
    const dynamics::Model model = dynamics::buildModel(buildKinematicTree(a));
    dynamics::ContactStaticsData data(model);
    const Eigen::VectorXd q = parseQ(c.q, a.size());
    const dynamics::ContactStaticsResult ref = dynamics::contactStatics(model, data, q);
    const std::string qflag = c.q.empty() ? "" : " --q " + c.q;
    const auto r = runM2r("check " + file + qflag + " --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json j = json::parse(r.out);
    for (const char* key : {"feasible", "rating", "peak", "margin", "worst", "max_scale", "scale_limit",
                            "first_violation", "mode", "samples", "speed", "support", "stable", "load_ratio", "contacts"})
      EXPECT_TRUE(j.contains(key)) << key;
    EXPECT_EQ(j["support"], "floor");
    EXPECT_EQ(j["mode"], "static");
    EXPECT_EQ(j["feasible"].get<bool>(), ref.feasible);
    EXPECT_EQ(j["stable"].get<bool>(), ref.stable);
    EXPECT_EQ(j["status"], dynamics::toString(ref.status));
    EXPECT_EQ(j["stability"]["status"], toString(ref.rest.status));
    EXPECT_DOUBLE_EQ(j["stability"]["margin"].get<double>(), ref.rest.margin);
    const bool eq = std::isfinite(ref.load_ratio);
    if (eq) {
      EXPECT_DOUBLE_EQ(j["load_ratio"].get<double>(), ref.load_ratio);
      EXPECT_EQ(j["binding_joint"], model.joint_names[ref.binding_joint]);
      EXPECT_EQ(vecX(j["tau"]), ref.tau);
      EXPECT_EQ(vecX(j["peak"]), ref.tau.cwiseAbs());
      EXPECT_EQ(vecX(j["margin"]), ref.rating - ref.tau.cwiseAbs());
      EXPECT_EQ(j["worst"]["joint"], model.joint_names[ref.binding_joint]);
      EXPECT_LE(j["residual"].get<double>(), 1e-9);
    } else {
      EXPECT_TRUE(j["load_ratio"].is_null());
      EXPECT_TRUE(j["tau"].is_null());
      EXPECT_FALSE(j["feasible"].get<bool>());
    }
    ASSERT_EQ(j["contacts"].size(), ref.rest.contacts.size());
    for (size_t k = 0; k < ref.rest.contacts.size(); ++k) {
      const json& jc = j["contacts"][k];
      EXPECT_EQ(jc["body"].get<int>(), ref.rest.contacts[k].body);
      EXPECT_EQ(vec3(jc["point"]), ref.rest.contacts[k].p_world);
      EXPECT_EQ(jc["mu"].get<double>(), ref.rest.contacts[k].mu);
      if (eq) {
        EXPECT_EQ(vec3(jc["force"]), ref.forces[k].force_world);
      } else {
        EXPECT_TRUE(jc["force"].is_null());
      }
    }
    EXPECT_EQ(j.contains("loop_wrenches"), !a.isTree());
    if (!a.isTree()) {
      ASSERT_EQ(j["loop_wrenches"].size(), model.loops.size());
      for (size_t l = 0; l < model.loops.size(); ++l)
        EXPECT_EQ(vecX(j["loop_wrenches"][l]["wrench"]), ref.loop_wrenches[l]);
    }
    // The same contacts, in the same order, as m2r kinematics --support floor.
    const auto k = runM2r("kinematics " + file + qflag + " --support floor --json");
    ASSERT_EQ(k.exit_code, 0) << k.err;
    const json jk = json::parse(k.out);
    ASSERT_EQ(jk["contacts"].size(), j["contacts"].size());
    for (size_t i = 0; i < j["contacts"].size(); ++i)
      for (const char* key : {"body", "frame", "feature", "point", "mu"})
        EXPECT_EQ(jk["contacts"][i][key], j["contacts"][i][key]) << key << " " << i;
  }
}

// The equilibrium rebuilt from the two commands' output alone: the bodies' masses and COMs and the
// contact points from `m2r kinematics --support floor`, the forces from `m2r check`. The forces carry the
// weight (their sum is minus the total weight) and have no moment about the COM, to 1e-9 relative; each
// force is in its friction pyramid and pushes (f_z >= 0). A ring's loop wrench is internal and drops out.
TEST(CliCheckFloor, KinematicsAndCheckOutputRebuildTheEquilibrium) {
  for (const Case& c : kStaticCases) {
    SCOPED_TRACE(c.name + " q = " + c.q);
    const std::string file = kExamples + c.name + ".yaml";
    const std::string qflag = c.q.empty() ? "" : " --q " + c.q;
    const auto k = runM2r("kinematics " + file + qflag + " --support floor --json");
    const auto r = runM2r("check " + file + qflag + " --json");
    ASSERT_EQ(k.exit_code, 0) << k.err;
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json jk = json::parse(k.out), jc = json::parse(r.out);
    if (jc["load_ratio"].is_null()) continue;  // no equilibrium: nothing to rebuild (the edge case above)
    const Eigen::Vector3d g(0, 0, -9.81);
    double mass = 0;
    Eigen::Vector3d first_moment = Eigen::Vector3d::Zero();
    for (const json& b : jk["bodies"]) {
      mass += b["mass"].get<double>();
      first_moment += b["mass"].get<double>() * vec3(b["com"]);
    }
    const Eigen::Vector3d com = first_moment / mass;
    EXPECT_LT((com - vec3(jk["com"])).norm(), 1e-12);
    Eigen::Vector3d force = Eigen::Vector3d::Zero(), moment = Eigen::Vector3d::Zero();
    double reach = 0;
    for (size_t i = 0; i < jk["contacts"].size(); ++i) {
      const Eigen::Vector3d p = vec3(jk["contacts"][i]["point"]);
      const Eigen::Vector3d f = vec3(jc["contacts"][i]["force"]);
      const double mu = jk["contacts"][i]["mu"].get<double>();
      ASSERT_LT(jk["contacts"][i]["body"].get<size_t>(), jk["bodies"].size());
      EXPECT_GE(f.z(), -1e-12);
      EXPECT_LE(std::abs(f.x()), mu * f.z() + 1e-9);
      EXPECT_LE(std::abs(f.y()), mu * f.z() + 1e-9);
      force += f;
      moment += (p - com).cross(f);
      reach = std::max(reach, (p - com).norm());
    }
    const double weight = mass * g.norm();
    EXPECT_LT((force + mass * g).norm(), 1e-9 * weight) << force.transpose();
    EXPECT_LT(moment.norm(), 1e-9 * weight * reach) << moment.transpose();
  }
}

// Along a trajectory: the verdict and the worst instant of checkTrajectoryOnFloor (dynamic: the motion's
// inertial terms; --quasi-static: statics at every instant), the peaks from the LP at every instant.
TEST(CliCheckFloor, TrajectoryIsCheckTrajectoryOnFloor) {
  // Joints m2, m3, m5, m6 move parts that do not touch the floor, so that every instant rests on the same
  // contacts (a moving contact set would rest on fewer points: the base's attitude is kept, docs/statics.md).
  const std::string file = kExamples + "two-branch.yaml";
  const Assembly a = loadAssembly(file);
  const dynamics::Model model = dynamics::buildModel(buildKinematicTree(a));
  dynamics::ContactStaticsData data(model);
  dynamics::SinusoidTrajectory sin;
  sin.A = (Eigen::VectorXd(6) << 0, 0.3, 0.3, 0, 0.6, 0.3).finished();
  sin.B = (Eigen::VectorXd(6) << 1, 2, 1, 1, 0.5, 1).finished();
  sin.t_end = 2;
  sin.dt = 0.05;
  const dynamics::JointTrajectory traj = dynamics::sample(sin);
  for (const bool dynamic : {true, false}) {
    SCOPED_TRACE(dynamic ? "dynamic" : "quasi-static");
    const dynamics::FloorTrajectoryResult ref = dynamics::checkTrajectoryOnFloor(model, data, traj, dynamic);
    const auto r = runM2r("check " + file + " --A 0,0.3,0.3,0,0.6,0.3 --B 1,2,1,1,0.5,1 --t-end 2 --dt 0.05" +
                          (dynamic ? "" : " --quasi-static") + " --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json j = json::parse(r.out);
    EXPECT_EQ(j["mode"], "sinusoid");
    EXPECT_EQ(j["dynamic"].get<bool>(), dynamic);
    EXPECT_EQ(j["samples"].get<size_t>(), traj.t.size());
    EXPECT_EQ(j["feasible"].get<bool>(), ref.feasible);
    ASSERT_TRUE(std::isfinite(ref.worst_load_ratio));
    // s* is the LP's optimum (unique); its minimiser τ need not be: compare s* and what s* implies.
    const double s_star = j["load_ratio"].get<double>();
    EXPECT_NEAR(s_star, ref.worst_load_ratio, 1e-9 * ref.worst_load_ratio);
    const double t_worst = j["t"].get<double>();
    const auto at = std::find(ref.t.begin(), ref.t.end(), t_worst);
    ASSERT_NE(at, ref.t.end());
    EXPECT_NEAR(ref.load_ratio[static_cast<size_t>(at - ref.t.begin())], ref.worst_load_ratio, 1e-9 * ref.worst_load_ratio);
    const Eigen::VectorXd tau = vecX(j["tau"]), rating = vecX(j["rating"]), peak = vecX(j["peak"]);
    EXPECT_NEAR((tau.cwiseAbs().array() / rating.array()).maxCoeff(), s_star, 1e-12);
    EXPECT_EQ(j["worst"]["tau"].get<double>(), tau[a.indexOf(j["binding_joint"].get<std::string>())]);
    // The peaks over the instants: no joint beyond the worst s* of its rating, one joint at it.
    EXPECT_NEAR((peak.array() / rating.array()).maxCoeff(), s_star, 1e-12);
    EXPECT_EQ(vecX(j["margin"]), rating - peak);
    int unstable = 0;
    for (int k = 0; k < traj.samples(); ++k) unstable += ref.stable[static_cast<size_t>(k)] ? 0 : 1;
    EXPECT_EQ(j["unstable_instants"].get<int>(), unstable);
    EXPECT_EQ(j["stable"].get<bool>(), unstable == 0);
    EXPECT_EQ(j["no_equilibrium_instants"].get<int>(), 0);
    if (dynamic) {  // --plot: the LP's torques at every instant, one CSV row each
      const auto dir = test::tempDir("cli_floor_plot");
      const auto p = runM2r("check " + file + " --A 0,0.3,0.3,0,0.6,0.3 --B 1,2,1,1,0.5,1 --t-end 2 --dt 0.05 --plot '" +
                            dir.string() + "'");
      ASSERT_EQ(p.exit_code, 0) << p.err;
      for (const char* f : {"torques.csv", "torques.svg", "joints.svg"}) EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
      const std::string csv = test::readText((dir / "torques.csv").string());
      EXPECT_EQ(csv.find("t,tau_m1,tau_m2"), 0u);
      EXPECT_EQ(static_cast<size_t>(std::count(csv.begin(), csv.end(), '\n')), traj.t.size() + 1);
      std::filesystem::remove_all(dir);
    }
    EXPECT_TRUE(j["max_scale"].is_null());
  }
}

// The file's `support: base` makes --support base the default; the flag overrides the file either way.
TEST(CliCheckFloor, FileSupportKeyIsTheDefaultAndTheFlagOverridesIt) {
  const auto dir = test::tempDir("cli_support");
  const std::string text = test::readText(kExamples + "two-branch.yaml");
  const std::string fixed = (dir / "fixed.yaml").string();
  std::ofstream(fixed) << "support: base\n" << text;
  auto support = [](const std::string& args) {
    const auto r = runM2r("check " + args + " --q 0,0,0,0,1.5,0 --json");
    EXPECT_EQ(r.exit_code, 0) << args << "\n" << r.err;
    return r.exit_code == 0 ? json::parse(r.out) : json();
  };
  const json by_file = support(fixed), by_flag = support(kExamples + "two-branch.yaml --support base");
  EXPECT_EQ(by_file["support"], "base");
  EXPECT_EQ(by_file["peak"], by_flag["peak"]);
  EXPECT_EQ(by_file["max_scale"], by_flag["max_scale"]);
  EXPECT_FALSE(by_file.contains("contacts"));
  // load_ratio under the base: max |tau| / rating.
  EXPECT_DOUBLE_EQ(by_flag["load_ratio"].get<double>(), (vecX(by_flag["peak"]).array() / vecX(by_flag["rating"]).array()).maxCoeff());
  EXPECT_EQ(support(fixed + " --support floor")["support"], "floor");
  EXPECT_EQ(support(kExamples + "two-branch.yaml")["support"], "floor");
  std::ofstream(fixed) << "support: wall\n" << text;
  const auto bad = runM2r("check " + fixed);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("fixed.yaml:1: support: unknown value 'wall'"), std::string::npos) << bad.err;
  std::filesystem::remove_all(dir);
}

// Verdicts, not errors: an assembly balanced on an edge (unstable, no equilibrium), gravity pointing up
// (the floor cannot pull), an overloaded one (stronger gravity) all exit 0 and say so.
TEST(CliCheckFloor, InfeasibleAndUnstableAreVerdictsWithExitZero) {
  const std::string file = kExamples + "two-branch.yaml";
  struct V {
    std::string args, status;
    bool stable;
  };
  for (const V& v : {V{"--q 1.5,0,0,0,0,0", "unstable", false}, V{"--gravity 0,0,9.81", "no equilibrium", true},
                     V{"--q 0,0,0,0,1.5,0 --gravity 0,0,-30", "overloaded", true}}) {
    SCOPED_TRACE(v.args);
    const auto r = runM2r("check " + file + " " + v.args + " --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json j = json::parse(r.out);
    EXPECT_FALSE(j["feasible"].get<bool>());
    EXPECT_EQ(j["status"], v.status);
    EXPECT_EQ(j["stable"].get<bool>(), v.stable);
    if (v.status == "overloaded") {
      EXPECT_GT(j["load_ratio"].get<double>(), 1);
    }
    const auto t = runM2r("check " + file + " " + v.args);
    ASSERT_EQ(t.exit_code, 0) << t.err;
    EXPECT_NE(t.out.find("verdict:  NOT feasible"), std::string::npos) << t.out;
  }
  const auto ok = runM2r("check " + file);
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  for (const char* text : {"support:  floor", "stability: stable, margin", "load ratio s* =", "binding joint",
                           "contacts: 8", "box body corner", "verdict:  feasible"})
    EXPECT_NE(ok.out.find(text), std::string::npos) << text << "\n" << ok.out;
}

// A ring held by its base: the least-loaded torques of the actuated loop (constrainedMinMaxTorque), as
// the library computes them; the loop can only help (λ = 0 is admissible), so s* is at most the load ratio
// of the same chain with its closing dock removed, held the same way.
TEST(CliCheckFloor, RingHeldByItsBaseIsTheConstrainedMinMaxTorque) {
  const std::string ring = kExamples + "ring.yaml";
  const Assembly a = loadAssembly(ring);
  const dynamics::Model model = dynamics::buildModel(buildKinematicTree(a));
  dynamics::Data data(model);
  dynamics::LoopData ld(model);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.nq);
  const dynamics::MinMaxTorqueResult ref = dynamics::constrainedMinMaxTorque(model, data, ld, zero, zero, zero);
  ASSERT_EQ(ref.status, dynamics::MinMaxTorqueStatus::Optimal);
  const auto r = runM2r("check " + ring + " --support base --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["support"], "base");
  EXPECT_DOUBLE_EQ(j["load_ratio"].get<double>(), ref.load_ratio);
  EXPECT_EQ(vecX(j["tau"]), ref.tau);
  EXPECT_EQ(vecX(j["peak"]), ref.tau.cwiseAbs());
  EXPECT_NEAR((ref.tau.cwiseAbs().array() / model.effort.array()).maxCoeff(), ref.load_ratio, 1e-12);
  EXPECT_EQ(j["feasible"].get<bool>(), ref.load_ratio <= 1);
  EXPECT_EQ(j["loop_wrenches"].size(), 1u);
  EXPECT_EQ(j["mobility"].get<int>(), model.nq - j["loop_rank"].get<int>());
  EXPECT_TRUE(j["max_scale"].is_null());
  // The open chain: the ring's file without its closing dock.
  const auto dir = test::tempDir("cli_ring_open");
  std::string text = test::readText(ring);
  text = text.substr(0, text.find("  - {active: r6, passive: r1"));
  const std::string open = (dir / "open.yaml").string();
  std::ofstream(open) << text;
  const auto o = runM2r("check " + open + " --support base --json");
  ASSERT_EQ(o.exit_code, 0) << o.err;
  const double open_ratio = json::parse(o.out)["load_ratio"].get<double>();
  EXPECT_LE(ref.load_ratio, open_ratio + 1e-12);
  EXPECT_LT(ref.load_ratio, open_ratio);  // here the loop does help: the chain's far end hangs free
  // Along a motion that keeps the loop closed (all zeros), the same numbers at every instant.
  const auto t = runM2r("check " + ring + " --support base --A 0,0,0,0,0,0 --B 1,1,1,1,1,1 --t-end 0.1 --dt 0.05 --json");
  ASSERT_EQ(t.exit_code, 0) << t.err;
  EXPECT_EQ(json::parse(t.out)["samples"].get<int>(), 3);
  EXPECT_NEAR(json::parse(t.out)["load_ratio"].get<double>(), ref.load_ratio, 1e-12);
  std::filesystem::remove_all(dir);
}

// Rings: on the floor they are checked (the loop's wrench is an unknown of the LP); joint angles that open
// the loop are refused.
// Bad --support values and contradicting flags exit 2 naming the flag.
TEST(CliCheckFloor, RingsAndBadInputs) {
  const std::string ring = kExamples + "ring.yaml";
  const auto floor = runM2r("check " + ring + " --json");
  ASSERT_EQ(floor.exit_code, 0) << floor.err;
  EXPECT_EQ(json::parse(floor.out)["loop_wrenches"].size(), 1u);
  struct Bad {
    std::string args;
    std::vector<std::string> says;
  };
  const std::string tb = kExamples + "two-branch.yaml";
  const auto paper_dir = test::tempDir("cli_paper_ring");
  for (const Bad& b : std::vector<Bad>{
           {"check " + ring + " --q 0.3,0,0,0,0,0", {"--q", "does not meet"}},
           {"check " + ring + " --A 0.3,0,0,0,0,0 --B 1,1,1,1,1,1", {"--A, --B", "at t = ", "does not meet"}},
           {"check " + tb + " --support ceiling", {"--support", "ceiling", "base", "floor"}},
           {"check " + tb + " --quasi-static", {"--quasi-static", "trajectory"}},
           {"check " + tb + " --support base --A 0.1,0,0,0,0,0 --B 1,1,1,1,1,1 --quasi-static", {"--quasi-static", "floor"}},
           {"kinematics " + tb + " --support wall", {"--support", "wall"}},
           {"draw " + tb + " --support sky -o x.svg", {"--support", "sky"}},
           {"draw --module-only --support floor -o x.svg", {"--support", "--module-only"}},
           // The commands that treat trees only say so for a loop (docs/statics.md, "Loops on the command line").
           {"paper --assembly " + ring + " --out " + paper_dir.string(), {"ring.yaml:", "m2r paper", "tree"}},
       }) {
    SCOPED_TRACE(b.args);
    const auto r = runM2r(b.args);
    EXPECT_EQ(r.exit_code, 2) << r.out;
    for (const std::string& s : b.says) EXPECT_NE(r.err.find(s), std::string::npos) << s << "\n" << r.err;
  }
  std::filesystem::remove_all(paper_dir);
  // m2r bench times a ring's spanning tree and says so; the same keys as for a tree, plus the note.
  const auto bench = runM2r("bench " + ring + " --iterations 20 --json");
  ASSERT_EQ(bench.exit_code, 0) << bench.err;
  const json jb = json::parse(bench.out);
  EXPECT_TRUE(jb["spanning_tree_of_loop"].get<bool>());
  for (const char* key : {"rnea_ns", "crba_ns", "aba_ns", "calls"}) EXPECT_TRUE(jb.contains(key)) << key;
  EXPECT_NE(runM2r("bench " + ring + " --iterations 20").out.find("the spanning tree's algorithms are timed"),
            std::string::npos);
}

}  // namespace
}  // namespace m2r
