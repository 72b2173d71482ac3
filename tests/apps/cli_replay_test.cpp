// m2r replay START PLAN as a user runs it (apps/m2r/cmd_replay.cpp): plans written by hand in the documented
// PLAN.json schema (docs/planner.md), as another tool would, with nlohmann-json; exit 0 when the plan holds,
// 1 at the first violation (step, action, instant, what), 2 on bad input naming the file and the line.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"

namespace m2r::test {
namespace {

using json = nlohmann::json;
constexpr double kPi = 3.14159265358979323846;
// modules/m2rbot.yaml: wheels.max_speed and wheels.track.
constexpr double kSpeed = 0.15;
constexpr double kTurnRate = 2 * 0.15 / 0.07;

void writeText(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p);
  out << text;
}

json scene(const std::vector<std::tuple<std::string, double, double>>& modules) {
  json s = {{"name", "s"}, {"floor", {{"size", {4, 4}}}}, {"assemblies", json::array()}};
  for (const auto& [id, x, y] : modules)
    s["assemblies"].push_back({{"assembly", {{"name", id}, {"modules", {id}}}}, {"pose", {{"x", x}, {"y", y}}}});
  return s;
}

json pairScene() {
  return {{"name", "pair"},
          {"assemblies",
           {{{"assembly",
              {{"name", "pair"},
               {"modules", {"g1", "g2"}},
               {"connections", {{{"active", "g2"}, {"passive", "g1"}, {"face", "C2"}, {"orientation", 0}}}}}},
             {"pose", {{"x", 0.5}, {"y", 0.5}}}}}}};
}

/// A at the origin, B at (0.4, 0): B backs up 0.15 m, turns to face -x, drives 0.4 m, turns back, and docks
/// C0 onto A's C2 (N = 0) with a 5 cm straight approach.
json dockPlan() {
  const double t_drive = 0.15 / kSpeed + 2 * (kPi / 2) / kTurnRate + 0.4 / kSpeed;
  json drive = {{"type", "drive"},
                {"module", "B"},
                {"path", {{0.4, 0, 0}, {0.4, -0.15, 0}, {0.4, -0.15, kPi / 2}, {0, -0.15, kPi / 2}, {0, -0.15, 0}}},
                {"t", 0},
                {"duration", t_drive},
                {"planner", ""}};
  json dock = {{"type", "dock"}, {"active", "B"},  {"passive", "A"},
               {"face", "C2"},   {"orientation", 0}, {"approach", {{0, -0.15, 0}, {0, -0.1, 0}}},
               {"t", t_drive},   {"duration", 1 + 0.05 / kSpeed}};
  return {{"format", "m2r-plan"},
          {"version", 1},
          {"start", scene({{"A", 0, 0}, {"B", 0.4, 0}})},
          {"goal", pairScene()},
          {"mapping", {{"A", "g1"}, {"B", "g2"}}},
          {"actions", {drive, dock}}};
}

struct Files {
  std::filesystem::path dir = tempDir("replay");
  std::string path(const std::string& name) const { return (dir / name).string(); }
  Files() { writeText(dir / "two-free.yaml", scene({{"A", 0, 0}, {"B", 0.4, 0}}).dump(2)); }
  ~Files() { std::filesystem::remove_all(dir); }
};

std::string args(const Files& f, const std::string& plan, const std::string& extra = "") {
  return "replay '" + f.path("two-free.yaml") + "' '" + f.path(plan) + "'" + extra;
}

TEST(CliReplay, AHandWrittenPlanHolds) {
  const Files f;
  writeText(f.dir / "plan.json", dockPlan().dump(1));
  auto r = runM2r(args(f, "plan.json", " --json"));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const json j = json::parse(r.out);
  for (const char* k : {"ok", "step", "action", "instant", "what", "checks", "actions", "duration_s"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_TRUE(j["ok"].get<bool>());
  EXPECT_TRUE(j["step"].is_null());
  EXPECT_TRUE(j["action"].is_null());
  EXPECT_EQ(j["actions"], 2);
  EXPECT_GT(j["checks"].get<int>(), 300);  // 0.55 m of drive and approach at 2 mm, two quarter turns at 0.04 rad
  EXPECT_NEAR(j["duration_s"].get<double>(), 0.6 / kSpeed + 2 * (kPi / 2) / kTurnRate + 1, 1e-9);
  r = runM2r(args(f, "plan.json"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("the plan holds: 2 actions"), std::string::npos) << r.out;
}

TEST(CliReplay, AnApproachOneMillimetreShortIsAViolation) {
  const Files f;
  json p = dockPlan();
  p["actions"][1]["approach"][1][1] = -0.101;
  writeText(f.dir / "short.json", p.dump());
  auto r = runM2r(args(f, "short.json", " --json"));
  ASSERT_EQ(r.exit_code, 1) << r.out << r.err;
  const json j = json::parse(r.out);
  EXPECT_FALSE(j["ok"].get<bool>());
  EXPECT_EQ(j["step"], 1);
  EXPECT_EQ(j["action"], "dock");
  EXPECT_NEAR(j["instant"].get<double>(), p["actions"][1]["t"].get<double>() + p["actions"][1]["duration"].get<double>(), 1e-9);
  EXPECT_NE(j["what"].get<std::string>().find("C0 of B is 1 mm and 0 rad away from the docked pose on C2 of A"),
            std::string::npos)
      << j["what"];
  r = runM2r(args(f, "short.json"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("violation at step 1 (dock), t = "), std::string::npos) << r.out;
}

TEST(CliReplay, EndingOutsideTheGoalIsAViolationAtTheEnd) {
  const Files f;
  json p = dockPlan();
  p["actions"] = json::array({p["actions"][0]});  // drives, never docks
  writeText(f.dir / "nodock.json", p.dump());
  const auto r = runM2r(args(f, "nodock.json", " --json"));
  ASSERT_EQ(r.exit_code, 1) << r.out << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["step"], 1);
  EXPECT_EQ(j["action"], "final");
  EXPECT_NE(j["what"].get<std::string>().find("not the goal's"), std::string::npos) << j["what"];
}

TEST(CliReplay, BadInputIsExitTwoWithFileAndLine) {
  const Files f;
  json p = dockPlan();
  p["actions"][1]["type"] = "teleport";
  writeText(f.dir / "bad.json", p.dump(1));
  // dump(1) puts "type" of the second action on its own line: find it.
  const std::string text = readText(f.path("bad.json"));
  const size_t at = text.find("\"teleport\"");
  const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
  auto r = runM2r(args(f, "bad.json"));
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find(f.path("bad.json") + ":" + std::to_string(line) + ": plan.actions[1].type: unknown action type 'teleport'"),
            std::string::npos)
      << r.err;
  // A start with other modules than the plan's.
  writeText(f.dir / "other.yaml", scene({{"A", 0, 0}, {"C", 0.4, 0}}).dump());
  writeText(f.dir / "plan.json", dockPlan().dump());
  r = runM2r("replay '" + f.path("other.yaml") + "' '" + f.path("plan.json") + "'");
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("the start has the modules A, C, but the plan"), std::string::npos) << r.err;
  // Missing files and a bad flag.
  r = runM2r(args(f, "missing.json"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("missing.json"), std::string::npos) << r.err;
  r = runM2r(args(f, "plan.json", " --joint-resolution -1"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  // Not JSON at all.
  writeText(f.dir / "text.json", "{\"format\": \"m2r-plan\",\n \"version\": [1,\n");
  r = runM2r(args(f, "text.json"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("text.json:"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace m2r::test
