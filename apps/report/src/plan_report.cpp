// The plan report (plan_report.hpp): world states replayed for viewing, one figure per action.
#include "m2r/report/plan_report.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "m2r/dynamics/contact_statics.hpp"
#include "m2r/dynamics/model.hpp"
#include "m2r/planner/floor_docking.hpp"
#include "m2r/planner/joint_planner.hpp"
#include "m2r/report/html_report.hpp"
#include "m2r/report/svg_assembly.hpp"
#include "m2r/report/svg_common.hpp"
#include "m2r/report/svg_plot.hpp"
#include "m2r/report/svg_scene.hpp"
#include "m2r/topology/module_pose.hpp"

namespace m2r::report {

using planner::Action;
using planner::ActionType;
using planner::WorldState;

namespace {

int moduleIndex(const WorldState& w, const std::string& id) {
  const int i = w.indexOf(id);
  if (i < 0) throw std::invalid_argument("plan report: the plan names module '" + id + "', which is not in the scene");
  return i;
}

std::vector<int> componentHolding(const WorldState& w, int module) {
  const std::vector<int> of = planner::componentOf(w);
  return planner::components(w).at(static_cast<size_t>(of.at(static_cast<size_t>(module))));
}

// The waypoints of a set_joints action in the order of `component` (modules the action does not list keep
// their current angle).
std::vector<Eigen::VectorXd> pathInComponentOrder(const WorldState& w, const std::vector<int>& component, const Action& a) {
  std::vector<int> pos(component.size(), -1);
  for (size_t k = 0; k < component.size(); ++k) {
    const auto it = std::find(a.assembly.begin(), a.assembly.end(), w.modules[static_cast<size_t>(component[k])].id);
    if (it != a.assembly.end()) pos[k] = static_cast<int>(it - a.assembly.begin());
  }
  std::vector<Eigen::VectorXd> out;
  for (const Eigen::VectorXd& q : a.joint_path) {
    if (q.size() != static_cast<Eigen::Index>(a.assembly.size()))
      throw std::invalid_argument("plan report: a set_joints waypoint has " + std::to_string(q.size()) + " angles for " +
                                  std::to_string(a.assembly.size()) + " modules");
    Eigen::VectorXd c(static_cast<Eigen::Index>(component.size()));
    for (size_t k = 0; k < component.size(); ++k)
      c[static_cast<Eigen::Index>(k)] = pos[k] >= 0 ? q[pos[k]] : w.modules[static_cast<size_t>(component[k])].alpha;
    out.push_back(c);
  }
  return out;
}

std::string num(double v, int decimals = 3) { return formatNumber(v, decimals); }

std::string poseText(const planner::Pose2& p) {
  return "(" + num(p.x()) + " m, " + num(p.y()) + " m, " + num(p.z()) + " rad)";
}

std::string idList(const std::vector<std::string>& ids) {
  std::string s;
  for (size_t i = 0; i < ids.size(); ++i) {
    if (i == 6 && ids.size() > 8) return s + ", … (" + std::to_string(ids.size()) + " modules)";
    s += (i ? ", " : "") + ids[i];
  }
  return s;
}

SceneTopView topView(const WorldState& w, const std::vector<int>& highlight) {
  SceneTopView v;
  v.spec = w.spec.get();
  v.floor_x = w.floor.size_x;
  v.floor_y = w.floor.size_y;
  for (const planner::Obstacle& o : w.obstacles) v.obstacles.push_back({o.name, o.center, o.size, o.yaw});
  for (int i = 0; i < w.size(); ++i) {
    const planner::WorldModule& m = w.modules[static_cast<size_t>(i)];
    TopViewModule t;
    t.id = m.id;
    t.color = i;
    t.T_world_frame[0] = m.T_world_module;
    t.T_world_frame[1] = moduleFramePose(*w.spec, m.T_world_module, m.alpha, 1);
    t.highlight = std::find(highlight.begin(), highlight.end(), i) != highlight.end();
    v.modules.push_back(t);
  }
  return v;
}

// The component's picture: isometric and from the side, each module in its scene colour.
std::string componentPicture(const WorldState& w, const std::vector<int>& component, const std::string& title) {
  const Assembly a = planner::componentAssembly(w, component);
  const KinematicTree tree = buildKinematicTree(a);
  KinematicsData data(tree);
  forwardKinematics(tree, data, planner::componentAlpha(w, component));
  AssemblyDrawOptions opt;
  opt.views = {AssemblyView{Eigen::Vector3d(1, -1, 0.9), "3-D"}, AssemblyView{Eigen::Vector3d(0.02, -1, 0.03), "side"}};
  opt.max_panel_width = 300;
  opt.max_panel_height = 260;
  opt.legend = false;
  opt.floor_line = true;
  opt.module_labels = a.size() <= 8;
  opt.colors = component;
  opt.title = title;
  return drawAssemblySvg(tree, data, opt);
}

std::string stepFigure(int k, const Action& a, const std::vector<std::string>& svgs, const std::string& caption,
                       const std::string& viewer) {
  std::string s = "<figure class=\"step\" id=\"step-" + std::to_string(k + 1) + "\" data-step=\"" + std::to_string(k + 1) +
                  "\" data-type=\"" + planner::toString(a.type) + "\">\n<div class=\"panels\">\n";
  for (const std::string& svg : svgs) s += inlineSvg(svg);
  s += "</div>\n<figcaption>" + xmlEscape(caption);
  if (!viewer.empty()) s += " " + viewerLink(viewer + "#t=" + formatNumber(a.t_start + a.duration));  // reads back exactly: the
                                                                                             // frame at the step's end
  s += "</figcaption>\n</figure>";
  return s;
}

}  // namespace

std::string describeAction(const Action& a) {
  switch (a.type) {
    case ActionType::SetJoints: {
      std::string s = idList(a.assembly) + (a.assembly.size() == 1 ? " turns its joint" : " turn their joints");
      if (!a.joint_path.empty()) {
        s += " along " + std::to_string(a.joint_path.size()) + " waypoints to α = (";
        const Eigen::VectorXd& q = a.joint_path.back();
        for (Eigen::Index i = 0; i < q.size() && i < 8; ++i) s += (i ? ", " : "") + num(q[i]);
        s += std::string(q.size() > 8 ? ", …" : "") + ") rad";
      }
      return s + (a.planner.empty() ? "" : " [" + a.planner + "]");
    }
    case ActionType::Undock:
      return "C0 of " + a.active + " releases" + (a.passive.empty() ? "" : " from " + (a.face.empty() ? "" : a.face + " of ") + a.passive);
    case ActionType::Drive: {
      double length = 0, turn = 0;
      for (size_t i = 1; i < a.drive_path.size(); ++i) {
        length += (a.drive_path[i].head<2>() - a.drive_path[i - 1].head<2>()).norm();
        turn += std::abs(planner::angleDiff(a.drive_path[i].z(), a.drive_path[i - 1].z()));
      }
      std::string s = a.module + " drives " + num(length) + " m and turns " + num(turn) + " rad";
      if (!a.drive_path.empty()) s += " to " + poseText(a.drive_path.back());
      return s + (a.planner.empty() ? "" : " [" + a.planner + "]");
    }
    case ActionType::Dock: {
      std::string s = "C0 of " + a.active + " docks onto " + a.face + " of " + a.passive + " (N = " + std::to_string(a.orientation) + ")";
      if (a.approach.size() >= 2)
        s += " after a " + num(100 * (a.approach.back().head<2>() - a.approach.front().head<2>()).norm(), 3) + " cm approach";
      else
        s += ", the faces already touching (a loop closes)";
      return s;
    }
  }
  return "?";
}

void applyActionForView(WorldState& w, const Action& a) {
  const ModuleSpec& spec = *w.spec;
  switch (a.type) {
    case ActionType::SetJoints: {
      if (a.assembly.empty() || a.joint_path.empty()) return;
      const std::vector<int> comp = componentHolding(w, moduleIndex(w, a.assembly.front()));
      planner::setComponentJoints(w, comp, pathInComponentOrder(w, comp, a).back(), planner::jointTurnRest());
      return;
    }
    case ActionType::Undock: {
      const int i = moduleIndex(w, a.active);
      std::erase_if(w.connections, [&](const Connection& c) { return c.active == i; });
      return;
    }
    case ActionType::Drive: {
      const int i = moduleIndex(w, a.module);
      if (!a.drive_path.empty()) w.modules[static_cast<size_t>(i)].T_world_module = planner::uprightPose(spec, a.drive_path.back());
      return;
    }
    case ActionType::Dock: {
      const int i = moduleIndex(w, a.active), p = moduleIndex(w, a.passive);
      const int face = spec.faceIndex(a.face);
      if (face < 0) throw std::invalid_argument("plan report: the module type has no face '" + a.face + "'");
      if (!a.approach.empty()) w.modules[static_cast<size_t>(i)].T_world_module = planner::uprightPose(spec, a.approach.back());
      Connection c;
      c.active = i;
      c.passive = p;
      c.face = face;
      c.orientation = a.orientation;
      w.connections.push_back(c);
      return;
    }
  }
}

std::vector<Eigen::VectorXd> setJointsPath(const WorldState& w, const Action& a, std::vector<int>& component) {
  component.clear();
  if (a.type != ActionType::SetJoints || a.assembly.empty()) return {};
  component = componentHolding(w, moduleIndex(w, a.assembly.front()));
  return pathInComponentOrder(w, component, a);
}

JointLoadCurve jointLoadAlong(const WorldState& before, const Action& a, const PlanReportOptions& options) {
  JointLoadCurve out;
  if (a.type != ActionType::SetJoints || a.assembly.empty() || a.joint_path.empty()) return out;
  const std::vector<int> comp = componentHolding(before, moduleIndex(before, a.assembly.front()));
  for (int k : comp) out.ids.push_back(before.modules[static_cast<size_t>(k)].id);
  const std::vector<Eigen::VectorXd> path = pathInComponentOrder(before, comp, a);
  double travel = 0;
  for (size_t i = 1; i < path.size(); ++i) travel += (path[i] - path[i - 1]).cwiseAbs().maxCoeff();
  const double resolution = std::max(options.torque_resolution, travel / std::max(1, options.max_torque_samples - 1));
  const std::vector<Eigen::VectorXd> samples = planner::sampleJointPath(path, resolution);

  const Assembly assembly = planner::componentAssembly(before, comp);
  const dynamics::Model model = dynamics::buildModel(buildKinematicTree(assembly));
  dynamics::ContactStaticsData data(model);
  // Rested as the planner and the replay rest a joint turn: from where it began, settling.
  dynamics::ContactStaticsRequest settling;
  settling.rest = planner::jointTurnRest();
  const double v_max = before.spec->joint.velocity;
  out.load.assign(comp.size(), {});
  double t = a.t_start;
  for (size_t s = 0; s < samples.size(); ++s) {
    if (s > 0 && v_max > 0) t += (samples[s] - samples[s - 1]).cwiseAbs().maxCoeff() / v_max;
    out.t.push_back(t);
    dynamics::ContactStaticsResult r;
    bool solved = true;
    try {
      r = dynamics::contactStatics(model, data, samples[s], settling);
    } catch (const InputError&) {
      solved = false;  // a loop that the sampled angles do not close: no state of the assembly
    }
    const bool equilibrium = solved && std::isfinite(r.load_ratio) && r.tau.size() == model.nq;
    if (!solved || !r.stable) ++out.unstable;
    for (size_t j = 0; j < comp.size(); ++j) {
      const auto jj = static_cast<Eigen::Index>(j);
      out.load[j].push_back(equilibrium ? std::abs(r.tau[jj]) / r.rating[jj] : std::numeric_limits<double>::quiet_NaN());
    }
    out.worst = std::max(out.worst, equilibrium ? r.load_ratio : std::numeric_limits<double>::infinity());
  }
  return out;
}

std::string planReportHtml(const PlanReportInput& in, const PlanReportOptions& options) {
  if (in.result == nullptr) throw std::invalid_argument("planReportHtml: no plan result");
  const planner::PlanResult& r = *in.result;
  const planner::Plan& plan = r.plan;
  const planner::Scene& start = in.start ? *in.start : plan.start;
  const planner::Scene& goal = in.goal ? *in.goal : plan.goal;
  const std::string start_name = start.source.empty() ? start.name : start.source;
  const std::string goal_name = goal.source.empty() ? goal.name : goal.source;

  HtmlReport page("Reconfiguration plan: " + start_name + " → " + goal_name);
  page.html("<style>.panels{display:flex;flex-wrap:wrap;gap:8px;align-items:flex-start}</style>");
  std::vector<std::pair<std::string, std::string>> kv = {
      {"verdict", std::string(planner::toString(r.verdict)) + (r.reason.empty() ? "" : ": " + r.reason)},
      {"feasible", r.feasible ? "yes" : "no"},
      {"steps", std::to_string(plan.actions.size())},
      {"docks", std::to_string(plan.docks)},
      {"undocks", std::to_string(plan.undocks)},
      {"docks + undocks", std::to_string(plan.docks + plan.undocks)},
      {"lower bound on docks + undocks", std::to_string(r.lower_bound)},
      {"proven minimal", r.optimal ? "yes" : "no"},
      {"execution time", num(plan.duration(), 4) + " s (the actions' durations at the speed limits and latch times)"},
      {"planning time", num(r.planning_seconds, 4) + " s, " + std::to_string(r.expanded) + " search states expanded"},
      {"seed", std::to_string(plan.seed)},
  };
  if (!in.replay.empty()) kv.push_back({"replay", in.replay});
  if (!in.command.empty()) kv.push_back({"command", in.command});
  page.keyValues(kv);
  for (const auto& [href, text] : in.files) page.link(href, text);
  if (!in.viewer.empty()) page.link(in.viewer, in.viewer + " (the plan in 3-D: every step animated, docs/viewer.md)");

  page.heading("Start and goal", 2, "scenes");
  {
    std::string s = "<figure class=\"scene\" id=\"start-goal\">\n<div class=\"panels\">\n";
    for (const auto* sc : {&start, &goal}) {
      if (!sc->spec) continue;
      const WorldState w = planner::worldFromScene(*sc);
      SceneTopView v = topView(w, {});
      v.title = (sc == &start ? "start: " : "goal: ") + (sc->source.empty() ? sc->name : sc->source);
      v.notes = {std::to_string(w.size()) + " modules in " + std::to_string(sc->assemblies.size()) + " assembl" +
                 (sc->assemblies.size() == 1 ? "y" : "ies") + ", floor " + num(sc->floor.size_x) + " m × " + num(sc->floor.size_y) + " m"};
      s += inlineSvg(drawSceneTopView(v));
    }
    s += "</div>\n<figcaption>The start and the goal from above: footprints of every module frame (light: U_a, dark: U_b), "
         "the line from each module's centre points to its C0 (forward for the wheels).</figcaption>\n</figure>";
    page.html(s);
  }

  if (plan.actions.empty()) {
    page.paragraph(r.feasible ? "The start already is the goal: the plan has no actions."
                              : "No plan: " + std::string(planner::toString(r.verdict)) + (r.reason.empty() ? "." : ": " + r.reason));
    return page.str();
  }

  page.heading("Steps", 2, "steps");
  HtmlTable table;
  table.id = "steps-table";
  table.header = {"step", "t start [s]", "duration [s]", "action", "what"};
  table.numeric = {true, true, true, false, false};
  for (size_t k = 0; k < plan.actions.size(); ++k) {
    const Action& a = plan.actions[k];
    table.rows.push_back({std::to_string(k + 1), num(a.t_start, 3), num(a.duration, 3), planner::toString(a.type), describeAction(a)});
  }
  page.table(table);

  WorldState world = planner::worldFromScene(plan.start);
  for (size_t k = 0; k < plan.actions.size(); ++k) {
    const Action& a = plan.actions[k];
    std::vector<int> moving, changed;
    JointLoadCurve load;
    std::vector<int> undocked_from;
    switch (a.type) {
      case ActionType::SetJoints:
        for (const std::string& id : a.assembly) moving.push_back(moduleIndex(world, id));
        load = jointLoadAlong(world, a, options);
        break;
      case ActionType::Undock: {
        const int i = moduleIndex(world, a.active);
        moving = {i};
        for (const Connection& c : world.connections)
          if (c.active == i) undocked_from.push_back(c.passive);
        break;
      }
      case ActionType::Drive: moving = {moduleIndex(world, a.module)}; break;
      case ActionType::Dock: moving = {moduleIndex(world, a.active), moduleIndex(world, a.passive)}; break;
    }
    applyActionForView(world, a);

    SceneTopView v = topView(world, moving);
    v.title = "step " + std::to_string(k + 1) + ": " + planner::toString(a.type);
    if (a.type == ActionType::Drive) v.paths.push_back({a.module, a.drive_path, false, "#c2185b"});
    if (a.type == ActionType::Dock && a.approach.size() >= 2) {
      v.paths.push_back({a.active, a.approach, true, "#c2185b"});
      v.poses.push_back({a.approach.front(), "pre-dock"});
    }
    v.notes = {"t = " + num(a.t_start, 3) + " … " + num(a.t_start + a.duration, 3) + " s"};
    std::vector<std::string> svgs = {drawSceneTopView(v)};
    // The assemblies the action changed, as they are afterwards.
    std::vector<int> picture_of = {moving.front()};
    for (int p : undocked_from) picture_of.push_back(p);
    std::vector<std::vector<int>> drawn;
    for (int m : picture_of) {
      const std::vector<int> comp = componentHolding(world, m);
      if (std::find(drawn.begin(), drawn.end(), comp) != drawn.end()) continue;
      drawn.push_back(comp);
      std::vector<std::string> ids;
      for (int i : comp) ids.push_back(world.modules[static_cast<size_t>(i)].id);
      svgs.push_back(componentPicture(world, comp, (comp.size() == 1 ? "module " : "assembly ") + idList(ids)));
    }
    std::string caption = "Step " + std::to_string(k + 1) + ": " + describeAction(a) + ".";
    if (!load.t.empty())
      caption += " Largest load ratio along the path: " + (std::isfinite(load.worst) ? num(load.worst, 3) : std::string("no equilibrium")) +
                 (load.unstable ? ", " + std::to_string(load.unstable) + " samples not standing" : "") + ".";
    page.html(stepFigure(static_cast<int>(k), a, svgs, caption, in.viewer));

    if (!load.t.empty()) {
      LinePlot plot;
      plot.title = "Step " + std::to_string(k + 1) + ": joint load along the path (floor contact statics)";
      plot.x.label = "t [s]";
      plot.y.label = "|τ| / rating";
      plot.y.min = 0;
      double top = 1.1;
      for (size_t j = 0; j < load.ids.size(); ++j) {
        PlotSeries s;
        s.name = load.ids[j];
        s.x = load.t;
        s.y = load.load[j];
        s.color = paletteColor(std::find_if(world.modules.begin(), world.modules.end(),
                                            [&](const planner::WorldModule& m) { return m.id == load.ids[j]; }) -
                               world.modules.begin())
                      .hex();
        for (double y : s.y)
          if (std::isfinite(y)) top = std::max(top, y * 1.05);
        plot.series.push_back(s);
      }
      plot.y.max = top;
      if (load.t.front() == load.t.back()) plot.x.max = load.t.front() + 1e-3;
      plot.y_references = {{1.0, "motor rating", "#c0392b"}};
      plot.width = 620;
      plot.height = 300;
      page.html("<figure class=\"torque\" data-step=\"" + std::to_string(k + 1) + "\">\n" + inlineSvg(drawLinePlot(plot)) +
                "<figcaption>" + xmlEscape("Each joint's |τ_i| / rating_i along step " + std::to_string(k + 1) + ", the assembly rested on the floor and " +
                                           "its contact statics solved at " + std::to_string(load.t.size()) + " samples; at most 1 within the rating.") +
                "</figcaption>\n</figure>");
    }
  }
  page.heading("Totals", 2, "totals");
  page.keyValues({{"docks", std::to_string(plan.docks)},
                  {"undocks", std::to_string(plan.undocks)},
                  {"lower bound", std::to_string(r.lower_bound)},
                  {"optimal", r.optimal ? "yes (docks + undocks proven minimal)" : "not proven"},
                  {"duration", num(plan.duration(), 4) + " s"}});
  return page.str();
}

}  // namespace m2r::report
