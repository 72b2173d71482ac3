// PLAN.json (planner/include/m2r/planner/plan.hpp): the writer and the reader agree field by field, the file
// is valid JSON for other tools, and every kind of bad plan is an InputError naming the line of the value.
#include <gtest/gtest.h>

#include <functional>
#include <nlohmann/json.hpp>

#include "m2r/planner/plan.hpp"
#include "planner_test_util.hpp"

namespace m2r::planner {
namespace {

constexpr double kPi = 3.14159265358979323846;

using namespace test;  // planner_test_util.hpp: builtinSpec, assembly, placed

/// A plan with one action of each type and every field set to something that is not its default.
Plan samplePlan() {
  Plan p;
  p.start.name = "start";
  p.start.spec = builtinSpec();
  p.start.assemblies = {placed(assembly({"A"}), 0, 0, 0), placed(assembly({"B"}), 0.4, 0, 0.1),
                        placed(assembly({"C", "D"}, {{1, 0, "C2"}}), -0.5, 0.5, -0.3)};
  finalizeScene(p.start);
  p.goal.name = "goal";
  p.goal.spec = builtinSpec();
  p.goal.assemblies = {placed(assembly({"g1", "g2"}, {{1, 0, "C2"}}), 0, 0, 0),
                       placed(assembly({"g3", "g4"}, {{1, 0, "C2"}}), 1, 1, kPi / 3)};
  finalizeScene(p.goal);
  p.mapping = {{"A", "g1"}, {"B", "g2"}, {"C", "g3"}, {"D", "g4"}};

  Action drive;
  drive.type = ActionType::Drive;
  drive.module = "B";
  drive.drive_path = {Pose2(0.4, 0, 0.1), Pose2(0.4, 0, kPi / 2), Pose2(0.1 / 3, 0, kPi / 2)};
  drive.t_start = 0;
  drive.duration = 2.9471975511965974;
  drive.planner = "RRTConnect";
  Action dock;
  dock.type = ActionType::Dock;
  dock.active = "B";
  dock.passive = "A";
  dock.face = "C2";
  dock.orientation = 3;
  dock.approach = {Pose2(0, -0.15, 0), Pose2(0, -0.1, 1e-17)};
  dock.t_start = drive.duration;
  dock.duration = 1.0 + 1.0 / 3;
  Action joints;
  joints.type = ActionType::SetJoints;
  joints.assembly = {"D", "C"};
  joints.joint_path = {Eigen::Vector2d(0, 0), Eigen::Vector2d(-0.5, 1.25e-7), Eigen::Vector2d(-kPi / 2, 0.1)};
  joints.t_start = dock.t_start + dock.duration;
  joints.duration = kPi / 2;
  joints.planner = "";
  Action undock;
  undock.type = ActionType::Undock;
  undock.active = "D";
  undock.t_start = joints.t_start + joints.duration + 0.25;
  undock.duration = 1;
  p.actions = {drive, dock, joints, undock};
  p.docks = 1;
  p.undocks = 1;
  p.lower_bound = 2;
  p.optimal = true;
  p.seed = 18446744073709551615ull;
  p.planning_seconds = 0.0123;
  return p;
}

void expectSamePlan(const Plan& a, const Plan& b) {
  EXPECT_EQ(sceneToJson(a.start), sceneToJson(b.start));
  EXPECT_EQ(sceneToJson(a.goal), sceneToJson(b.goal));
  EXPECT_EQ(a.mapping, b.mapping);
  ASSERT_EQ(a.actions.size(), b.actions.size());
  for (size_t i = 0; i < a.actions.size(); ++i) {
    SCOPED_TRACE("action " + std::to_string(i));
    const Action& x = a.actions[i];
    const Action& y = b.actions[i];
    EXPECT_EQ(x.type, y.type);
    EXPECT_EQ(x.t_start, y.t_start);
    EXPECT_EQ(x.duration, y.duration);
    EXPECT_EQ(x.assembly, y.assembly);
    ASSERT_EQ(x.joint_path.size(), y.joint_path.size());
    for (size_t k = 0; k < x.joint_path.size(); ++k) EXPECT_EQ(x.joint_path[k], y.joint_path[k]);
    EXPECT_EQ(x.active, y.active);
    EXPECT_EQ(x.passive, y.passive);
    EXPECT_EQ(x.face, y.face);
    EXPECT_EQ(x.orientation, y.orientation);
    EXPECT_EQ(x.approach, y.approach);
    EXPECT_EQ(x.module, y.module);
    EXPECT_EQ(x.drive_path, y.drive_path);
    EXPECT_EQ(x.planner, y.planner);
  }
  EXPECT_EQ(a.docks, b.docks);
  EXPECT_EQ(a.undocks, b.undocks);
  EXPECT_EQ(a.lower_bound, b.lower_bound);
  EXPECT_EQ(a.optimal, b.optimal);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.planning_seconds, b.planning_seconds);
  EXPECT_EQ(a.duration(), b.duration());
}

TEST(PlanJson, RoundTripKeepsEveryField) {
  const Plan p = samplePlan();
  const std::string text = planToJson(p);
  const Plan q = parsePlanJson(text, "plan.json");
  expectSamePlan(p, q);
  // Writing what was read gives the same bytes.
  EXPECT_EQ(planToJson(q), text);
}

TEST(PlanJson, IsPlainJsonInTheDocumentedSchema) {
  const Plan p = samplePlan();
  const nlohmann::json j = nlohmann::json::parse(planToJson(p));
  EXPECT_EQ(j["format"], "m2r-plan");
  EXPECT_EQ(j["version"], 1);
  EXPECT_EQ(j["mapping"]["C"], "g3");
  ASSERT_EQ(j["actions"].size(), 4u);
  EXPECT_EQ(j["actions"][0]["type"], "drive");
  EXPECT_EQ(j["actions"][0]["path"][2][0].get<double>(), 0.1 / 3);
  EXPECT_EQ(j["actions"][1]["type"], "dock");
  EXPECT_EQ(j["actions"][1]["face"], "C2");
  EXPECT_EQ(j["actions"][1]["orientation"], 3);
  EXPECT_EQ(j["actions"][2]["type"], "set_joints");
  EXPECT_EQ(j["actions"][2]["assembly"][0], "D");
  EXPECT_EQ(j["actions"][3]["type"], "undock");
  EXPECT_EQ(j["actions"][3]["active"], "D");
  EXPECT_EQ(j["duration_s"].get<double>(), p.duration());
  EXPECT_EQ(j["seed"].get<std::uint64_t>(), p.seed);
  EXPECT_TRUE(j["start"].contains("assemblies"));
  for (const char* key : {"docks", "undocks", "lower_bound", "optimal", "planning_seconds", "goal"})
    EXPECT_TRUE(j.contains(key)) << key;
}

TEST(PlanJson, EmptyPlanRoundTrips) {
  Plan p = samplePlan();
  p.actions.clear();
  expectSamePlan(p, parsePlanJson(planToJson(p), "p.json"));
}

// ---- Bad plans -----------------------------------------------------------------------------------------

/// The plan's text with the first line containing `marker` changed by `edit`; `line` receives its number.
std::string editLine(const std::string& text, const std::string& marker, const std::function<std::string(std::string)>& edit,
                     int& line) {
  std::string out;
  line = 0;
  int n = 0;
  size_t pos = 0;
  while (pos < text.size()) {
    const size_t eol = text.find('\n', pos);
    std::string l = text.substr(pos, eol == std::string::npos ? std::string::npos : eol - pos);
    ++n;
    if (line == 0 && l.find(marker) != std::string::npos) {
      l = edit(l);
      line = n;
    }
    out += l;
    if (eol == std::string::npos) break;
    out += '\n';
    pos = eol + 1;
  }
  EXPECT_GT(line, 0) << "no line contains " << marker;
  return out;
}

std::function<std::string(std::string)> replace(const std::string& from, const std::string& to) {
  return [from, to](std::string l) {
    const size_t p = l.find(from);
    EXPECT_NE(p, std::string::npos) << "'" << from << "' not in " << l;
    if (p != std::string::npos) l.replace(p, from.size(), to);
    return l;
  };
}

/// Replaces the scalar value of `"key":` on the line.
std::function<std::string(std::string)> setValue(const std::string& key, const std::string& value) {
  return [key, value](std::string l) {
    const std::string k = "\"" + key + "\":";
    const size_t p = l.find(k);
    EXPECT_NE(p, std::string::npos) << k << " not in " << l;
    if (p == std::string::npos) return l;
    const size_t b = p + k.size();
    const size_t e = l.find_first_of(",}", b);
    l.replace(b, e - b, value);
    return l;
  };
}

void expectBad(const std::string& text, int line, const std::string& pattern) {
  try {
    parsePlanJson(text, "bad.json");
    ADD_FAILURE() << "accepted a plan that should fail with: " << pattern;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "bad.json");
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_NE(std::string(e.what()).find(pattern), std::string::npos) << e.what() << "\nexpected: " << pattern;
    if (line > 0) {
      EXPECT_EQ(std::string(e.what()).rfind("bad.json:" + std::to_string(line) + ": ", 0), 0u) << e.what();
    }
  }
}

/// `text` with the line holding `marker` edited fails with `pattern`, naming that line.
void expectBadEdit(const std::string& text, const std::string& marker, const std::function<std::string(std::string)>& edit,
                   const std::string& pattern) {
  int line = 0;
  const std::string bad = editLine(text, marker, edit, line);
  expectBad(bad, line, pattern);
}

TEST(PlanJson, BadActionsNameTheirLine) {
  const std::string text = planToJson(samplePlan());
  expectBadEdit(text, "\"type\":\"undock\"", replace("\"undock\"", "\"teleport\""), "unknown action type 'teleport'");
  expectBadEdit(text, "\"type\":\"undock\"", replace("\"active\":\"D\",", ""), "plan.actions[3]: missing key 'active'");
  expectBadEdit(text, "\"type\":\"dock\"", replace("\"passive\":\"A\"", "\"passive\":\"Z\""),
                "plan.actions[1].passive: unknown module 'Z'");
  expectBadEdit(text, "\"type\":\"set_joints\"", replace("\"assembly\":[\"D\",\"C\"]", "\"assembly\":[\"D\",\"m9\"]"),
                "plan.actions[2].assembly[1]: unknown module 'm9'");
  expectBadEdit(text, "\"type\":\"drive\"", replace("\"path\":[[", "\"path\":[[1.0],["),
                "plan.actions[0].path[0]: expected 3 numbers, got a list of 1");
  expectBadEdit(text, "\"type\":\"set_joints\"", replace("\"path\":[[", "\"path\":[[1.0,2.0,3.0],["),
                "plan.actions[2].path[0]: expected 2 numbers, got a list of 3");
  expectBadEdit(text, "\"type\":\"dock\"", setValue("duration", "-1.0"),
                "plan.actions[1].duration: expected a number >= 0, got '-1.0'");
  expectBadEdit(text, "\"type\":\"dock\"", setValue("t", "1e999"),
                "plan.actions[1].t: expected a finite number, got '1e999'");
  expectBadEdit(text, "\"type\":\"set_joints\"", replace("\"path\":[[0.0,", "\"path\":[[.nan,"),
                "expected a finite number, got '.nan'");
  expectBadEdit(text, "\"type\":\"undock\"", setValue("t", "0.5"),
                "plan.actions[3].t: times must not decrease, got 0.5 s after");
  expectBadEdit(text, "\"type\":\"dock\"", setValue("face", "\"C0\""),
                "expected a passive face of the module type, got 'C0'");
  expectBadEdit(text, "\"type\":\"dock\"", setValue("orientation", "1.5"),
                "plan.actions[1].orientation: expected an integer, got '1.5'");
  expectBadEdit(text, "\"type\":\"drive\"", replace("\"module\":", "\"speed\":2,\"module\":"), "unknown key 'speed'");
}

TEST(PlanJson, BadTopLevelNamesItsLine) {
  const std::string text = planToJson(samplePlan());
  expectBadEdit(text, "\"format\"", setValue("format", "\"other\""), "plan.format: expected 'm2r-plan', got 'other'");
  expectBadEdit(text, "\"version\"", setValue("version", "2"), "plan.version: this m2r reads version 1, got '2'");
  expectBadEdit(text, "\"mapping\"", replace("\"g3\"", "\"g7\""), "unknown module 'g7' (not in the goal scene)");
  expectBadEdit(text, "\"mapping\"", replace("\"g3\"", "\"g1\""), "goal module 'g1' is the image of two modules");
  expectBadEdit(text, "\"mapping\"", replace(",\"C\":\"g3\"", ""), "start module 'C' has no goal module");
  expectBadEdit(text, "\"seed\"", setValue("seed", "-3"), "plan.seed: expected an integer >= 0, got '-3'");
  expectBadEdit(text, "\"optimal\"", setValue("optimal", "\"yes\""), "plan.optimal: expected true or false");
  // A missing key is reported at the top-level mapping (line 1).
  expectBadEdit(text, "\"actions\"", replace("\"actions\"", "\"steps\""), "unknown key 'steps'");
  // A syntax error (the file cut short) names the line where the parser stopped.
  const std::string cut = text.substr(0, text.find("\"type\":\"dock\""));
  try {
    parsePlanJson(cut, "cut.json");
    ADD_FAILURE() << "accepted a truncated plan";
  } catch (const InputError& e) {
    EXPECT_GT(e.line(), 0) << e.what();
    EXPECT_NE(std::string(e.what()).find("syntax error"), std::string::npos) << e.what();
  }
  expectBad("", 0, "empty");
  expectBad("[1, 2]", 1, "expected a mapping at the top level");
}

TEST(PlanJson, BadSceneInsideThePlanNamesThePlanFileAndLine) {
  const std::string text = planToJson(samplePlan());
  // An unknown key in the embedded goal scene: the scene reader's message, naming the plan file and the goal's line.
  int line = 0;
  const std::string bad = editLine(text, "\"goal\"", replace("\"goal\": {", "\"goal\": {\"bogus\": 1, "), line);
  try {
    parsePlanJson(bad, "bad.json");
    ADD_FAILURE() << "accepted a bad scene";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "bad.json");
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_NE(std::string(e.what()).find("bogus"), std::string::npos) << e.what();
  }
}

TEST(PlanJson, LoadPlanReadsAFile) {
  const Plan p = samplePlan();
  const std::string path = ::testing::TempDir() + "/m2r_plan_test.json";
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    ASSERT_NE(f, nullptr);
    const std::string text = planToJson(p);
    std::fwrite(text.data(), 1, text.size(), f);
    std::fclose(f);
  }
  expectSamePlan(p, loadPlan(path));
  EXPECT_THROW(loadPlan(path + ".missing"), InputError);
}

}  // namespace
}  // namespace m2r::planner
