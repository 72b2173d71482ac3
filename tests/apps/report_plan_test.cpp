// Tests of the plan report (apps/report/src/plan_report.cpp) on a hand-made plan: two free modules, one
// turns its joint, the other drives to the pre-dock pose floorDock() gives and docks, then the pair moves
// its joints and the dock is released. Checked: the page is well-formed, self-contained, one figure per
// action in order with its type, one torque plot per set_joints, the drive path and the approach drawn
// where the plan puts them, the viewer's world state against floorDock()'s docked pose, and the joint load
// curve against the contact statics' own load ratio. The page is also opened in headless Chromium.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <numbers>

#include <nlohmann/json.hpp>

#include "../support/free_module.hpp"
#include "cli_run.hpp"
#include "m2r/planner/floor_docking.hpp"
#include "m2r/planner/joint_planner.hpp"
#include "m2r/report/plan_report.hpp"
#include "m2r/report/svg_scene.hpp"
#include "m2r/report/viewer_data.hpp"
#include "m2r/topology/text.hpp"
#include "report_test_xml.hpp"

namespace m2r::report {
namespace {

using planner::Action;
using planner::ActionType;
using planner::Pose2;

double turnTime(double a, double b) { return std::abs(planner::angleDiff(a, b)) / planner::DriveLimits{}.turnRate(); }

// The plan: turn m1's joint there and back, drive m2 to the pre-dock pose of m1's first floor dock (turn,
// straight, turn), dock, turn both joints a little, undock.
struct HandPlan {
  planner::PlanResult result;
  planner::FloorDock dock;
};

HandPlan handPlan() {
  HandPlan h;
  planner::Plan& p = h.result.plan;
  p.start = test::twoFreeModules();
  p.goal = p.start;
  const planner::WorldState w0 = planner::worldFromScene(p.start);
  const auto docks = planner::floorDocks(w0);
  EXPECT_FALSE(docks.empty());
  for (const auto& d : docks)
    if (w0.modules[static_cast<size_t>(d.passive)].id == "m1") {
      h.dock = d;
      break;
    }
  const double v = defaultModuleSpec().joint.velocity;
  double t = 0;
  auto push = [&](Action a) {
    a.t_start = t;
    t += a.duration;
    p.actions.push_back(a);
  };
  Action j1;
  j1.type = ActionType::SetJoints;
  j1.assembly = {"m1"};
  j1.joint_path = {Eigen::VectorXd::Constant(1, 0.0), Eigen::VectorXd::Constant(1, 0.6), Eigen::VectorXd::Constant(1, 0.0)};
  j1.duration = planner::jointPathDuration(j1.joint_path, Eigen::VectorXd::Constant(1, v));
  j1.planner = "RRTConnect";
  push(j1);

  const Pose2 from(0.4, 0.3, 0.5), to = h.dock.pre_dock;
  const double heading = std::atan2(to.y() - from.y(), to.x() - from.x());
  Action drive;
  drive.type = ActionType::Drive;
  drive.module = "m2";
  drive.drive_path = {from, Pose2(from.x(), from.y(), heading), Pose2(to.x(), to.y(), heading), to};
  drive.duration = turnTime(from.z(), heading) + (to - from).head<2>().norm() / planner::DriveLimits{}.max_speed +
                   turnTime(heading, to.z());
  push(drive);

  Action dock;
  dock.type = ActionType::Dock;
  dock.active = "m2";
  dock.passive = "m1";
  dock.face = defaultModuleSpec().face(h.dock.face).name;
  dock.orientation = h.dock.orientation;
  dock.approach = {h.dock.pre_dock, h.dock.docked};
  dock.duration = 0.05 / planner::DriveLimits{}.max_speed + 1.0;
  push(dock);

  Action j2;
  j2.type = ActionType::SetJoints;
  j2.assembly = {"m2", "m1"};  // not the component's order: the report reorders
  Eigen::VectorXd a0 = Eigen::VectorXd::Zero(2), a1(2);
  a1 << 0.2, -0.3;
  j2.joint_path = {a0, a1};
  j2.duration = planner::jointPathDuration(j2.joint_path, Eigen::VectorXd::Constant(2, v));
  push(j2);

  Action undock;
  undock.type = ActionType::Undock;
  undock.active = "m2";
  undock.duration = 1.0;
  push(undock);

  p.docks = 1;
  p.undocks = 1;
  p.lower_bound = 0;
  p.seed = 7;
  h.result.verdict = planner::PlanVerdict::Planned;
  h.result.feasible = true;
  h.result.lower_bound = 0;
  h.result.expanded = 3;
  return h;
}

TEST(PlanReport, ViewerWorldDocksWhereFloorDockSays) {
  const HandPlan h = handPlan();
  planner::WorldState w = planner::worldFromScene(h.result.plan.start);
  for (size_t k = 0; k < 3; ++k) applyActionForView(w, h.result.plan.actions[k]);
  const int m2 = w.indexOf("m2");
  EXPECT_LT((w.modules[static_cast<size_t>(m2)].T_world_module.matrix() - h.dock.T_world_active.matrix()).cwiseAbs().maxCoeff(), 1e-9);
  ASSERT_EQ(w.connections.size(), 1u);
  EXPECT_EQ(w.connections[0].active, m2);
  EXPECT_EQ(w.connections[0].face, h.dock.face);
  EXPECT_EQ(planner::components(w).size(), 1u);
  applyActionForView(w, h.result.plan.actions[3]);
  EXPECT_NEAR(w.modules[static_cast<size_t>(m2)].alpha, 0.2, 1e-12);
  EXPECT_NEAR(w.modules[static_cast<size_t>(w.indexOf("m1"))].alpha, -0.3, 1e-12);
  applyActionForView(w, h.result.plan.actions[4]);
  EXPECT_TRUE(w.connections.empty());
  EXPECT_EQ(planner::components(w).size(), 2u);

  Action bad;
  bad.type = ActionType::Drive;
  bad.module = "nobody";
  bad.drive_path = {Pose2::Zero()};
  EXPECT_THROW(applyActionForView(w, bad), std::invalid_argument);
}

TEST(PlanReport, JointLoadMaxOverJointsIsTheLoadRatioAndTimeFollowsTheSpeedLimit) {
  const HandPlan h = handPlan();
  planner::WorldState w = planner::worldFromScene(h.result.plan.start);
  for (size_t k = 0; k < 3; ++k) applyActionForView(w, h.result.plan.actions[k]);
  const Action& a = h.result.plan.actions[3];
  const JointLoadCurve c = jointLoadAlong(w, a);
  ASSERT_EQ(c.ids.size(), 2u);
  ASSERT_GE(c.t.size(), 2u);
  EXPECT_NEAR(c.t.front(), a.t_start, 1e-12);
  // The samples cover the path at the speed limit: the last one is at the end of the action.
  EXPECT_NEAR(c.t.back(), a.t_start + a.duration, 1e-9);
  for (size_t k = 1; k < c.t.size(); ++k) EXPECT_GT(c.t[k], c.t[k - 1]);
  // s* = max_i |τ_i| / rating_i at the LP's optimum (contact_statics.hpp): the worst sample's largest joint load is
  // the worst load ratio.
  double worst = 0;
  for (const auto& j : c.load) {
    for (double y : j) {
      if (std::isfinite(y)) worst = std::max(worst, y);
    }
  }
  if (std::isfinite(c.worst)) {
    EXPECT_NEAR(worst, c.worst, 1e-9);
  }
  EXPECT_GT(worst, 0);
}

std::unique_ptr<test::XmlNode> page(const std::string& html) { return test::parseXml(html, true); }

TEST(PlanReport, OneFigurePerActionInOrderAndATorquePlotPerSetJoints) {
  const HandPlan h = handPlan();
  PlanReportInput in;
  in.result = &h.result;
  in.command = "m2r plan a.yaml b.yaml --report <dir>";
  in.replay = "the plan holds";
  const std::string html = planReportHtml(in);
  const auto root = page(html);  // throws (fails the test) if the page is not well-formed
  const auto steps = root->withClass("figure", "step");
  const auto& actions = h.result.plan.actions;
  ASSERT_EQ(steps.size(), actions.size());
  for (size_t k = 0; k < actions.size(); ++k) {
    EXPECT_EQ(steps[k]->attr("data-step"), std::to_string(k + 1));
    EXPECT_EQ(steps[k]->attr("data-type"), planner::toString(actions[k].type));
    // Each holds the top view and at least one assembly picture.
    EXPECT_GE(steps[k]->all("svg").size(), 2u) << "step " << k + 1;
    EXPECT_EQ(steps[k]->withClass("g", "map").size(), 1u);
  }
  // The undock step draws both parts.
  EXPECT_EQ(steps[4]->all("svg").size(), 3u);
  const auto torque = root->withClass("figure", "torque");
  ASSERT_EQ(torque.size(), 2u);
  EXPECT_EQ(torque[0]->attr("data-step"), "1");
  EXPECT_EQ(torque[1]->attr("data-step"), "4");
  // The drive step shows the drive path at the plan's poses (read back through the map's scale and origin).
  {
    const auto maps = steps[1]->withClass("g", "map");
    std::istringstream o(maps[0]->attr("data-origin"));
    double ox, oy;
    o >> ox >> oy;
    const double s = std::stod(maps[0]->attr("data-scale"));
    const auto paths = steps[1]->withClass("polyline", "drive-path");
    ASSERT_EQ(paths.size(), 1u);
    EXPECT_EQ(paths[0]->attr("data-module"), "m2");
    const auto pts = test::parsePoints(paths[0]->attr("points"));
    ASSERT_EQ(pts.size(), actions[1].drive_path.size());
    for (size_t i = 0; i < pts.size(); ++i) {
      EXPECT_NEAR((pts[i].x() - ox) / s, actions[1].drive_path[i].x(), 0.01 / s + 1e-9);
      EXPECT_NEAR((oy - pts[i].y()) / s, actions[1].drive_path[i].y(), 0.01 / s + 1e-9);
    }
    // m2 is the highlighted module.
    for (const auto* f : steps[1]->withClass("polygon", "footprint")) EXPECT_EQ(f->hasClass("highlight"), f->attr("data-module") == "m2");
  }
  // The dock step: the approach dashed, the pre-dock pose marked.
  EXPECT_EQ(steps[2]->withClass("polyline", "drive-path").size(), 1u);
  EXPECT_TRUE(steps[2]->withClass("polyline", "drive-path")[0]->has("stroke-dasharray"));
  EXPECT_EQ(steps[2]->withClass("g", "pose-marker").size(), 1u);
  // The step table: one row per action.
  std::vector<const test::XmlNode*> tables;
  for (const auto* t : root->all("table"))
    if (t->attr("id") == "steps-table") tables.push_back(t);
  ASSERT_EQ(tables.size(), 1u);
  EXPECT_EQ(tables[0]->all("tbody").at(0)->all("tr").size(), actions.size());
  // Self-contained: nothing is fetched.
  for (const auto* e : root->all())
    for (const char* attr : {"src", "href"}) {
      const std::string v = e->attr(attr);
      EXPECT_TRUE(v.empty() || v[0] == '#' || v.find(':') == std::string::npos) << e->name << " " << attr << "=" << v;
    }
  EXPECT_EQ(root->all("script").size(), 0u);
  EXPECT_NE(html.find("the plan holds"), std::string::npos);
}

// With a viewer page beside it, every step's figure links to the viewer at the step's end time.
TEST(PlanReport, StepFiguresLinkToTheViewerAtTheirEnd) {
  const HandPlan h = handPlan();
  PlanReportInput in;
  in.result = &h.result;
  in.viewer = "view.html";
  const auto root = page(planReportHtml(in));
  const auto steps = root->withClass("figure", "step");
  const auto& actions = h.result.plan.actions;
  ASSERT_EQ(steps.size(), actions.size());
  const ViewerJson full_track = planViewerData(h.result.plan, "full")["track"];
  for (size_t k = 0; k < actions.size(); ++k) {
    const auto links = steps[k]->withClass("a", "viewer");
    ASSERT_EQ(links.size(), 1u) << "step " << k + 1;
    const std::string href = links[0]->attr("href");
    ASSERT_EQ(href.rfind("view.html#t=", 0), 0u) << href;
    // The page seeks to the last frame at or before the link's time: that is the step's end frame, the last
    // frame of the track of the plan cut after this step (a prefix of the whole track).
    const double t_link = std::strtod(href.c_str() + 12, nullptr);
    planner::Plan prefix = h.result.plan;
    prefix.actions.resize(k + 1);
    const size_t end_frame = planViewerData(prefix, "prefix")["track"]["t"].size() - 1;
    const auto t = full_track["t"].get<std::vector<double>>();
    size_t seek = 0;
    for (size_t f = 0; f < t.size(); ++f)
      if (t[f] <= t_link) seek = f;
    EXPECT_EQ(seek, end_frame) << "step " << k + 1 << ": " << href << " (t_end " << m2r::formatNumber(actions[k].t_start + actions[k].duration)
                               << ") seeks frame " << seek << " at t " << m2r::formatNumber(t[seek]);
  }
  bool top = false;
  for (const auto* e : root->all("a")) top = top || (e->attr("href") == "view.html" && !e->hasClass("viewer"));
  EXPECT_TRUE(top) << "a link to the viewer page at the top";
  // Without one, no links.
  in.viewer.clear();
  EXPECT_TRUE(page(planReportHtml(in))->withClass("a", "viewer").empty());
}

// m2r plan --report DIR writes DIR/view.html, the plan's viewer, and each step's link is a time of its track.
TEST(PlanReport, CliReportWritesTheViewerPageItLinks) {
  const auto dir = test::tempDir("report_plan_view");
  const auto r = test::runM2r("plan examples/scenes/six-free.yaml examples/scenes/caterpillar.yaml --time-limit 5 --report '" +
                              dir.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_TRUE(std::filesystem::exists(dir / "view.html"));
  const std::string view = test::readText((dir / "view.html").string());
  const std::string open = "<script type=\"application/json\" id=\"m2r-data\">";
  const size_t a = view.find(open);
  ASSERT_NE(a, std::string::npos);
  const auto d = nlohmann::json::parse(view.substr(a + open.size(), view.find("</script>", a) - a - open.size()));
  EXPECT_EQ(d["kind"], "plan");
  const auto t = d["track"]["t"].get<std::vector<double>>();
  const auto root = page(test::readText((dir / "index.html").string()));
  const auto steps = root->withClass("figure", "step");
  ASSERT_EQ(steps.size(), d["plan"]["actions"].size());
  for (size_t k = 0; k < steps.size(); ++k) {
    const auto links = steps[k]->withClass("a", "viewer");
    ASSERT_EQ(links.size(), 1u);
    const double at = std::stod(links[0]->attr("href").substr(12));
    const nlohmann::json& act = d["plan"]["actions"][k];
    EXPECT_NEAR(at, act["t_start"].get<double>() + act["duration"].get<double>(), 1e-6);
    EXPECT_TRUE(std::any_of(t.begin(), t.end(), [&](double x) { return std::abs(x - at) <= 1e-6; }))
        << "step " << k + 1 << ": no frame of the viewer's track at t = " << at;
  }
  std::filesystem::remove_all(dir);
}

TEST(PlanReport, AVerdictWithoutPlanShowsTheReasonAndTheScenes) {
  planner::PlanResult r;
  r.verdict = planner::PlanVerdict::GoalInfeasible;
  r.reason = "the goal overloads m3's joint: load ratio 1.42";
  const planner::Scene s = test::twoFreeModules();
  PlanReportInput in;
  in.result = &r;
  in.start = &s;
  in.goal = &s;
  const std::string html = planReportHtml(in);
  const auto root = page(html);
  EXPECT_EQ(root->withClass("figure", "step").size(), 0u);
  EXPECT_EQ(root->withClass("figure", "scene").size(), 1u);
  EXPECT_NE(html.find("load ratio 1.42"), std::string::npos);
}

TEST(PlanReportChromium, ReportOpensInHeadlessChromiumWithOneFigurePerStep) {
  auto chromium = [](const std::string& call) {
    return std::system((std::string("bash -c 'source \"") + M2R_SOURCE_DIR + "/tests/apps/render/chromium.sh\" && " + call + "'").c_str());
  };
  if (chromium("[[ -n $M2R_CHROMIUM ]]") != 0) GTEST_SKIP() << "chromium not installed (scripts/setup-deps.sh installs it)";
  const HandPlan h = handPlan();
  PlanReportInput in;
  in.result = &h.result;
  // M2R_REPORT_OUT=DIR keeps the page and its screenshot there for a human to look at.
  const char* keep = std::getenv("M2R_REPORT_OUT");
  const auto dir = keep ? std::filesystem::path(keep) : test::tempDir("plan_report");
  std::filesystem::create_directories(dir);
  const std::string file = (dir / "index.html").string(), dom = (dir / "dom.html").string(), png = (dir / "shot.png").string();
  std::ofstream(file) << planReportHtml(in);
  ASSERT_EQ(chromium("m2r_chromium_dom \"" + file + "\" \"" + dom + "\""), 0) << test::readText(dom + ".log");
  const std::string html = test::readText(dom);
  size_t figures = 0;
  for (size_t at = html.find("<figure class=\"step\""); at != std::string::npos; at = html.find("<figure class=\"step\"", at + 1)) ++figures;
  EXPECT_EQ(figures, h.result.plan.actions.size());
  EXPECT_NE(html.find("<figure class=\"torque\""), std::string::npos);
  ASSERT_EQ(chromium("m2r_chromium_screenshot \"" + file + "\" \"" + png + "\" 1200 1600"), 0) << test::readText(png + ".log");
  std::ifstream shot(png, std::ios::binary | std::ios::ate);
  EXPECT_GT(static_cast<long>(shot.tellg()), 20000) << "a near-blank screenshot";
  if (!keep) std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace m2r::report
