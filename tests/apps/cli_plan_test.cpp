// m2r plan and m2r replay as a user runs them (apps/m2r/cmd_plan.cpp): plan + replay round trips on small
// cases (exit 0, the JSON keys, the plan file readable by another JSON reader and by m2r replay, --final
// valid for m2r validate), a tampered plan that replay rejects, bad input (exit 2 naming the file and the
// line, or the flag), an infeasible goal (exit 0, feasible false, a reason), and the report.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"

namespace m2r::test {
namespace {

using nlohmann::json;

void writeText(const std::filesystem::path& p, const std::string& s) { std::ofstream(p) << s; }

// Two free modules on the floor, and the pair they can build: m2's C0 on m1's C2 with N = 0, a face every
// upright module offers at the upright C0 height (docs/planner.md, "Docking from the floor").
const char* kTwoFree = R"(name: two free
floor: {size: [2, 2]}
assemblies:
  - assembly: {name: a, modules: [m1]}
    pose: {x: 0, y: 0, yaw: 0}
  - assembly: {name: b, modules: [m2]}
    pose: {x: 0.25, y: 0.3, yaw: 1.0}
)";
const char* kPair = R"(name: pair
modules: [m1, m2]
base: m1
connections:
  - {active: m2, passive: m1, face: C2, orientation: 0}
)";
// The same two modules docked on the other side face.
const char* kPairSide = R"(name: pair-side
modules: [m1, m2]
base: m1
connections:
  - {active: m2, passive: m1, face: C1, orientation: 0}
)";

struct Files {
  std::filesystem::path dir;
  std::string path(const std::string& name) const { return (dir / name).string(); }
};

Files makeFiles() {
  Files f{tempDir("cli_plan")};
  writeText(f.dir / "two-free.yaml", kTwoFree);
  writeText(f.dir / "pair.yaml", kPair);
  writeText(f.dir / "pair-side.yaml", kPairSide);
  return f;
}

json parseJson(const std::string& out) {
  try {
    return json::parse(out);
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not JSON: " << e.what() << "\n" << out;
    return json::object();
  }
}

void expectPlanKeys(const json& j) {
  for (const char* k : {"feasible", "verdict", "reason", "steps", "docks", "undocks", "lower_bound", "relaxed_bound",
                        "gap", "optimal", "planning_seconds", "duration_s", "expanded", "seed"})
    EXPECT_TRUE(j.contains(k)) << k << " missing in " << j.dump();
  // The relaxed search's bound is part of lower_bound (null where it did not finish).
  if (j.contains("relaxed_bound") && !j["relaxed_bound"].is_null() && j.contains("lower_bound")) {
    EXPECT_LE(j["relaxed_bound"].get<int>(), j["lower_bound"].get<int>()) << j.dump();
  }
}

// Plans START -> GOAL, checks the JSON and the files, replays the plan; returns the --json object.
json planAndReplay(const Files& f, const std::string& start, const std::string& goal, const std::string& tag,
                   const std::string& flags = "") {
  const std::string plan = f.path(tag + ".plan.json"), fin = f.path(tag + ".final.yaml");
  const auto r = runM2r("plan '" + f.path(start) + "' '" + f.path(goal) + "' --seed 3 --time-limit 20 -o '" + plan +
                        "' --final '" + fin + "' --json" + flags);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const json j = parseJson(r.out);
  expectPlanKeys(j);
  EXPECT_TRUE(j.value("feasible", false)) << j.dump();
  EXPECT_EQ(j.value("verdict", ""), "planned");
  // The plan is plain JSON with the documented top-level keys and action types.
  const json p = parseJson(readText(plan));
  for (const char* k : {"start", "goal", "mapping", "actions"}) EXPECT_TRUE(p.contains(k)) << k;
  EXPECT_EQ(p["actions"].size(), j["steps"].get<size_t>());
  int docks = 0, undocks = 0;
  for (const json& a : p["actions"]) {
    const std::string type = a.value("type", "");
    EXPECT_TRUE(type == "set_joints" || type == "undock" || type == "drive" || type == "dock") << type;
    docks += type == "dock";
    undocks += type == "undock";
  }
  EXPECT_EQ(docks, j["docks"].get<int>());
  EXPECT_EQ(undocks, j["undocks"].get<int>());
  EXPECT_GE(docks + undocks, j["lower_bound"].get<int>());
  EXPECT_EQ(j["gap"].get<int>(), docks + undocks - j["lower_bound"].get<int>());
  // Replayed by the separate checker.
  const auto rp = runM2r("replay '" + f.path(start) + "' '" + plan + "' --json");
  EXPECT_EQ(rp.exit_code, 0) << rp.out << rp.err;
  const json rj = parseJson(rp.out);
  EXPECT_TRUE(rj.value("ok", false)) << rp.out;
  EXPECT_GT(rj.value("checks", 0), 0);
  // The final scene is a valid scene.
  const auto v = runM2r("validate '" + fin + "'");
  EXPECT_EQ(v.exit_code, 0) << v.out << v.err;
  return j;
}

TEST(CliPlan, TwoFreeModulesDockIntoAPairInOneDockProvenMinimal) {
  const Files f = makeFiles();
  const json j = planAndReplay(f, "two-free.yaml", "pair.yaml", "build");
  EXPECT_EQ(j["docks"], 1);
  EXPECT_EQ(j["undocks"], 0);
  EXPECT_EQ(j["lower_bound"], 1);
  EXPECT_TRUE(j["optimal"].get<bool>());
  EXPECT_GT(j["duration_s"].get<double>(), 0);
  std::filesystem::remove_all(f.dir);
}

TEST(CliPlan, MovingADockToAnotherFaceTakesAnUndockAndADock) {
  const Files f = makeFiles();
  const json j = planAndReplay(f, "pair.yaml", "pair-side.yaml", "move");
  EXPECT_EQ(j["docks"].get<int>() + j["undocks"].get<int>(), 2);
  EXPECT_EQ(j["lower_bound"], 2);
  EXPECT_EQ(j["relaxed_bound"], 2);  // the relaxed search found the same cheapest count
  EXPECT_TRUE(j["optimal"].get<bool>());
  std::filesystem::remove_all(f.dir);
}

// --every-undock-variant (PlanRequest::every_undock_variant; its effect on the minimum is
// Sequence.JointPathsAreSearchedAmongMotionsThatRock): the same cheapest plan here, replayed.
TEST(CliPlan, EveryUndockVariantPlansTheSameMinimumHere) {
  const Files f = makeFiles();
  const json j = planAndReplay(f, "pair.yaml", "pair-side.yaml", "variants", " --every-undock-variant");
  EXPECT_EQ(j["docks"].get<int>() + j["undocks"].get<int>(), 2);
  EXPECT_TRUE(j["optimal"].get<bool>());
  std::filesystem::remove_all(f.dir);
}

// --toppling-budget (PlanRequest::toppling_budget; its effect is Sequence.ToppledStraightLinesGetAShareOfTheJointBudget):
// the whole budget plans the same minimum here, replayed.
TEST(CliPlan, TopplingBudgetIsAShareOfTheJointBudget) {
  const Files f = makeFiles();
  for (const std::string share : {"1", "0"}) {
    const json j = planAndReplay(f, "pair.yaml", "pair-side.yaml", "toppling" + share, " --toppling-budget " + share);
    EXPECT_EQ(j["docks"].get<int>() + j["undocks"].get<int>(), 2) << share;
    EXPECT_TRUE(j["optimal"].get<bool>()) << share;
  }
  // --full-budget-joints 0: every OMPL joint query gets the share (Sequence.WideJointQueriesGetAShareOfTheJointBudget).
  const json j = planAndReplay(f, "pair.yaml", "pair-side.yaml", "wide0", " --full-budget-joints 0");
  EXPECT_EQ(j["docks"].get<int>() + j["undocks"].get<int>(), 2);
  EXPECT_TRUE(j["optimal"].get<bool>());
  std::filesystem::remove_all(f.dir);
}

// --joint-time-limit and --drive-time-limit (PlanRequest::joints.time_limit, drive.time_limit): the same
// minimum here, replayed, and the report's command line repeats them.
TEST(CliPlan, PerQueryTimeLimitsAreFlags) {
  const Files f = makeFiles();
  const json j = planAndReplay(f, "pair.yaml", "pair-side.yaml", "limits", " --joint-time-limit 0.05 --drive-time-limit 0.2");
  EXPECT_EQ(j["docks"].get<int>() + j["undocks"].get<int>(), 2);
  EXPECT_TRUE(j["optimal"].get<bool>());
  const std::string dir = f.path("limits-report");
  const auto r = runM2r("plan '" + f.path("two-free.yaml") + "' '" + f.path("pair.yaml") +
                        "' --seed 3 --joint-time-limit 0.05 --drive-time-limit 0.2 --no-replay --report '" + dir + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string html = readText(dir + "/index.html");
  EXPECT_NE(html.find("--joint-time-limit 0.05"), std::string::npos);
  EXPECT_NE(html.find("--drive-time-limit 0.2"), std::string::npos);
  std::filesystem::remove_all(f.dir);
}

TEST(CliPlan, StartEqualToGoalIsAnEmptyPlan) {
  const Files f = makeFiles();
  const auto r = runM2r("plan '" + f.path("pair.yaml") + "' '" + f.path("pair.yaml") + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = parseJson(r.out);
  expectPlanKeys(j);
  EXPECT_TRUE(j["feasible"].get<bool>());
  EXPECT_EQ(j["steps"], 0);
  EXPECT_EQ(j["lower_bound"], 0);
  std::filesystem::remove_all(f.dir);
}

TEST(CliPlan, TextOutputListsTheSteps) {
  const Files f = makeFiles();
  const auto r = runM2r("plan '" + f.path("two-free.yaml") + "' '" + f.path("pair.yaml") + "' --seed 3");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("planned"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("1. ["), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("dock: C0 of"), std::string::npos) << r.out;
  std::filesystem::remove_all(f.dir);
}

TEST(CliPlan, ATamperedPlanFailsReplayWithTheStep) {
  const Files f = makeFiles();
  const std::string plan = f.path("p.json");
  ASSERT_EQ(runM2r("plan '" + f.path("two-free.yaml") + "' '" + f.path("pair.yaml") + "' --seed 3 -o '" + plan + "'").exit_code, 0);
  json p = json::parse(readText(plan));
  // Drop every action: the replay ends in the start, which is not the goal.
  p["actions"] = json::array();
  writeText(f.dir / "empty.json", p.dump());
  const auto r = runM2r("replay '" + f.path("two-free.yaml") + "' '" + f.path("empty.json") + "' --json");
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  const json j = parseJson(r.out);
  EXPECT_FALSE(j.value("ok", true));
  EXPECT_FALSE(j.value("what", "").empty());
  std::filesystem::remove_all(f.dir);
}

TEST(CliPlan, InfeasibleGoalIsAVerdictNotAnError) {
  const Files f = makeFiles();
  // Five modules whose last two stick out sideways from the top of a three-module row (an n = 5 tree of
  // `m2r enumerate --level non_isomorphic`): m2r check finds m3 overloaded on the floor (s* = 2.04).
  writeText(f.dir / "overloaded.yaml", R"(name: overloaded
modules: [m1, m2, m3, m4, m5]
base: m1
connections:
  - {active: m2, passive: m1, face: C3, orientation: 0}
  - {active: m3, passive: m2, face: C3, orientation: 0}
  - {active: m4, passive: m3, face: C2, orientation: 1}
  - {active: m5, passive: m4, face: C2, orientation: 0}
)");
  writeText(f.dir / "five-free.yaml", R"(name: five free
floor: {size: [3, 3]}
assemblies:
  - {assembly: {name: a, modules: [m1]}, pose: {x: -0.6, y: -0.6}}
  - {assembly: {name: b, modules: [m2]}, pose: {x: -0.2, y: -0.6}}
  - {assembly: {name: c, modules: [m3]}, pose: {x: 0.2, y: -0.6}}
  - {assembly: {name: d, modules: [m4]}, pose: {x: 0.6, y: -0.6}}
  - {assembly: {name: e, modules: [m5]}, pose: {x: -0.6, y: 0.6}}
)");
  // The oracle: the floor check of the goal on its own.
  const auto chk = runM2r("check '" + f.path("overloaded.yaml") + "' --support floor --json");
  ASSERT_EQ(chk.exit_code, 0) << chk.err;
  const json c = parseJson(chk.out);
  ASSERT_EQ(c.value("status", ""), "overloaded") << chk.out;
  const std::string joint = c.value("binding_joint", "");
  const std::string report = f.path("infeasible-report");
  const auto r = runM2r("plan '" + f.path("five-free.yaml") + "' '" + f.path("overloaded.yaml") + "' --time-limit 5 --json --report '" +
                        report + "' -o '" + f.path("none.json") + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = parseJson(r.out);
  expectPlanKeys(j);
  EXPECT_FALSE(j["feasible"].get<bool>()) << j.dump();
  EXPECT_EQ(j["verdict"], "goal infeasible") << j.dump();
  EXPECT_TRUE(j["gap"].is_null()) << j.dump();
  EXPECT_EQ(j["steps"], 0);
  // The reason names the binding joint.
  EXPECT_NE(j["reason"].get<std::string>().find(joint), std::string::npos) << j.dump() << " (m2r check: " << joint << ")";
  // No plan file for a verdict without a plan; the report says why.
  EXPECT_FALSE(std::filesystem::exists(f.path("none.json")));
  EXPECT_NE(readText(report + "/index.html").find("goal infeasible"), std::string::npos);
  std::filesystem::remove_all(f.dir);
}

TEST(CliPlan, BadInputExitsTwoNamingTheFileAndLine) {
  const Files f = makeFiles();
  writeText(f.dir / "bad.yaml", "name: bad\nfloor: {size: [2, 2]}\nassemblies:\n  - assembly: {name: a, modules: [m1]}\n    pose: {x: abc}\n");
  auto r = runM2r("plan '" + f.path("bad.yaml") + "' '" + f.path("pair.yaml") + "'");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.err.find("bad.yaml:5"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("abc"), std::string::npos) << r.err;
  // A missing file.
  r = runM2r("plan '" + f.path("nothere.yaml") + "' '" + f.path("pair.yaml") + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("nothere.yaml"), std::string::npos) << r.err;
  // Bad flags.
  // Empty file and folder values would otherwise read as "not given": refused, naming the flag.
  for (const std::string flags : {"--time-limit -1", "--time-limit 0", "--time-limit nan", "--seed abc", "--seed -3",
                                  "-o ''", "--final ''", "--report ''", "--module ''", "--toppling-budget 1.5",
                                  "--toppling-budget -0.1", "--toppling-budget nan", "--toppling-budget x",
                                  "--full-budget-joints -1", "--full-budget-joints 1.5", "--full-budget-joints x",
                                  "--joint-time-limit 0", "--joint-time-limit -0.1", "--joint-time-limit nan",
                                  "--joint-time-limit inf", "--drive-time-limit 0", "--drive-time-limit x",
                                  "--drive-time-limit ''"}) {
    r = runM2r("plan '" + f.path("two-free.yaml") + "' '" + f.path("pair.yaml") + "' " + flags);
    EXPECT_EQ(r.exit_code, 2) << flags << ": " << r.out;
    EXPECT_NE(r.err.find(flags.substr(0, flags.find(' '))), std::string::npos) << flags << ": " << r.err;
  }
  // A plan file that is not a plan: replay names it and the line.
  writeText(f.dir / "notaplan.json", "{\"start\": {},\n \"actions\": [{\"type\": \"jump\"}]}\n");
  r = runM2r("replay '" + f.path("two-free.yaml") + "' '" + f.path("notaplan.json") + "'");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.err.find("notaplan.json"), std::string::npos) << r.err;
  // Replay resolutions outside [1e-5, 1]: a finer one would overflow the sample count.
  for (const std::string flags : {"--drive-resolution 1e-300", "--joint-resolution 2", "--drive-resolution ''"}) {
    r = runM2r("replay '" + f.path("two-free.yaml") + "' '" + f.path("notaplan.json") + "' " + flags);
    EXPECT_EQ(r.exit_code, 2) << flags << ": " << r.out;
    EXPECT_NE(r.err.find(flags.substr(0, flags.find(' '))), std::string::npos) << flags << ": " << r.err;
  }
  // m2r docks: an empty face or output.
  for (const std::string flags : {"--face ''", "-o ''"}) {
    r = runM2r("docks '" + f.path("two-free.yaml") + "' " + flags);
    EXPECT_EQ(r.exit_code, 2) << flags << ": " << r.out;
  }
  // An output folder in the way of -o.
  std::filesystem::create_directories(f.dir / "taken");
  r = runM2r("plan '" + f.path("two-free.yaml") + "' '" + f.path("pair.yaml") + "' -o '" + f.path("taken") + "'");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.err.find("taken"), std::string::npos) << r.err;
  std::filesystem::remove_all(f.dir);
}

TEST(CliPlan, ReportHasOneFigurePerStepAndItsFiles) {
  const Files f = makeFiles();
  const std::string dir = f.path("report");
  const auto r = runM2r("plan '" + f.path("two-free.yaml") + "' '" + f.path("pair.yaml") + "' --seed 3 --report '" + dir + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = parseJson(r.out);
  const std::string html = readText(dir + "/index.html");
  size_t figures = 0;
  for (size_t at = html.find("<figure class=\"step\""); at != std::string::npos; at = html.find("<figure class=\"step\"", at + 1)) ++figures;
  EXPECT_EQ(figures, j["steps"].get<size_t>());
  EXPECT_NE(html.find("the plan holds"), std::string::npos) << "the report's replay verdict";
  EXPECT_TRUE(std::filesystem::exists(dir + "/plan.json"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/final.yaml"));
  std::filesystem::remove_all(f.dir);
}

TEST(CliDocks, ALoneModuleOffersItsThreePassiveFacesWithNZero) {
  const Files f = makeFiles();
  writeText(f.dir / "one.yaml", "name: one\nassemblies:\n  - {assembly: {name: a, modules: [m1]}, pose: {x: 0.2, y: -0.1, yaw: 0.5}}\n");
  const auto r = runM2r("docks '" + f.path("one.yaml") + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = parseJson(r.out);
  EXPECT_NEAR(j["h0"].get<double>(), 0.052, 1e-9);
  ASSERT_EQ(j["docks"].size(), 3u);
  // Oracle (modules/m2rbot.yaml): C1, C2, C3 face -x, -y, +x of the module at its yaw; the docked module's
  // centre is one edge (0.1 m) out along the normal, the pre-dock pose the standoff (0.05 m) further, and the
  // docked module faces the target: its +y (towards C0) is minus the normal.
  const double yaw = 0.5;
  const Eigen::Rotation2Dd R(yaw);
  const std::map<std::string, Eigen::Vector2d> normal = {{"C1", R * Eigen::Vector2d(-1, 0)}, {"C2", R * Eigen::Vector2d(0, -1)},
                                                         {"C3", R * Eigen::Vector2d(1, 0)}};
  for (const json& d : j["docks"]) {
    const std::string face = d["face"];
    ASSERT_TRUE(normal.count(face)) << face;
    EXPECT_EQ(d["passive"], "m1");
    EXPECT_EQ(d["orientation"], 0);
    const Eigen::Vector2d n = normal.at(face), c(0.2, -0.1);
    const Eigen::Vector2d pre(d["pre_dock"][0].get<double>(), d["pre_dock"][1].get<double>());
    const Eigen::Vector2d docked(d["docked"][0].get<double>(), d["docked"][1].get<double>());
    EXPECT_NEAR((docked - (c + 0.1 * n)).norm(), 0, 1e-9) << face;
    EXPECT_NEAR((pre - (c + 0.15 * n)).norm(), 0, 1e-9) << face;
    const double y = d["pre_dock"][2].get<double>();
    EXPECT_NEAR((Eigen::Vector2d(-std::sin(y), std::cos(y)) + n).norm(), 0, 1e-9) << face;
  }
  // One face drawn: a free module at the pre-dock pose, the normal, the approach.
  const std::string svg = f.path("dock.svg");
  const auto one = runM2r("docks '" + f.path("one.yaml") + "' --face m1:C3 -o '" + svg + "'");
  ASSERT_EQ(one.exit_code, 0) << one.err;
  const std::string pic = readText(svg);
  EXPECT_NE(pic.find("class=\"pose-marker\""), std::string::npos);
  EXPECT_NE(pic.find("class=\"arrow\""), std::string::npos);
  EXPECT_NE(pic.find("data-module=\"free\""), std::string::npos);
  // A face that is not dockable, and one that does not exist: exit 2 naming the flag.
  for (const char* face : {"m1:C0", "m7:C1", "m1:C9", "C1"}) {
    const auto bad = runM2r("docks '" + f.path("one.yaml") + "' --face " + face);
    EXPECT_EQ(bad.exit_code, 2) << face;
    EXPECT_NE(bad.err.find("--face"), std::string::npos) << bad.err;
  }
  std::filesystem::remove_all(f.dir);
}

TEST(CliPlanChromium, ReportOpensInHeadlessChromiumWithOneFigurePerStep) {
  // The render tests' headless-Chromium helpers (fresh profile, no network): tests/apps/render/chromium.sh.
  auto chromium = [](const std::string& call) {
    return std::system((std::string("bash -c 'source \"") + M2R_SOURCE_DIR + "/tests/apps/render/chromium.sh\" && " + call + "'").c_str());
  };
  if (chromium("[[ -n $M2R_CHROMIUM ]]") != 0) GTEST_SKIP() << "chromium not installed (scripts/setup-deps.sh installs it)";
  const Files f = makeFiles();
  const std::string dir = f.path("report");
  const auto r = runM2r("plan '" + f.path("pair.yaml") + "' '" + f.path("pair-side.yaml") + "' --seed 3 --report '" + dir + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = parseJson(r.out);
  ASSERT_GT(j["steps"].get<int>(), 0);
  const std::string page = dir + "/index.html", dom = f.path("dom.html"), png = f.path("shot.png");
  ASSERT_EQ(chromium("m2r_chromium_dom \"" + page + "\" \"" + dom + "\""), 0) << readText(dom + ".log");
  const std::string html = readText(dom);
  size_t figures = 0;
  for (size_t at = html.find("<figure class=\"step\""); at != std::string::npos; at = html.find("<figure class=\"step\"", at + 1)) ++figures;
  EXPECT_EQ(figures, j["steps"].get<size_t>());
  EXPECT_NE(html.find("id=\"steps-table\""), std::string::npos);
  ASSERT_EQ(chromium("m2r_chromium_screenshot \"" + page + "\" \"" + png + "\" 1200 1600"), 0) << readText(png + ".log");
  std::ifstream shot(png, std::ios::binary | std::ios::ate);
  EXPECT_GT(static_cast<long>(shot.tellg()), 20000) << "a near-blank screenshot";
  std::filesystem::remove_all(f.dir);
}

}  // namespace
}  // namespace m2r::test
