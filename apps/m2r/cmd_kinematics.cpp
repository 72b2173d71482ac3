// m2r kinematics FILE [--q a1,...] [--support base|floor] --json: poses of every module frame, link-body COMs,
// self-collision; with --support floor the poses after resting on the floor and what touches it.
#include <iostream>

#include "cli_common.hpp"
#include "floor_cli.hpp"
#include "m2r/topology/collision.hpp"
#include "m2r/topology/errors.hpp"
#include "m2r/topology/floor_contact.hpp"
#include "m2r/topology/text.hpp"

namespace m2r::cli {

void addKinematicsCommand(CLI::App& app, int& exit_code) {
  auto* sub = app.add_subcommand("kinematics", "Forward kinematics and self-collision at a joint vector");
  auto args = std::make_shared<AssemblyArgs>();
  auto q_text = std::make_shared<std::string>();
  // CLI11 writes into these after this function returns, so each lives as long as the callback that owns it.
  auto json = std::make_shared<bool>(false);
  auto support = std::make_shared<std::string>("base");
  addAssemblyArgs(sub, *args);
  sub->add_option("--q", *q_text, "Motor angles alpha [rad], one per module in file order (default: zeros)");
  sub->add_flag("--json", *json, "Print JSON (the only output format; kept for symmetry with other commands)");
  addSupportArg(sub, *support,
                "base: the base's frame 0 at the file's pose (default, whatever the file's `support`); floor: the "
                "same attitude, dropped onto z = 0, with the contacts m2r check puts its forces on (docs/statics.md)");
  sub->callback([args, q_text, json, support, &exit_code] {
    const Assembly a = loadAssemblyArg(*args);
    const KinematicTree tree = buildKinematicTree(a);
    Eigen::VectorXd q = Eigen::VectorXd::Zero(a.size());
    if (!q_text->empty()) q = parseVector(*q_text, "--q", a.size());
    const JointSpec& joint = a.spec->joint;
    for (int i = 0; i < a.size(); ++i)
      if (q[i] < joint.lower - 1e-12 || q[i] > joint.upper + 1e-12)
        throw InputError("--q: angle " + formatNumber(q[i]) + " of module '" + a.ids[i] + "' is outside the joint limits [" +
                         formatNumber(joint.lower) + ", " + formatNumber(joint.upper) + "] rad");
    KinematicsData data(tree);
    forwardKinematics(tree, data, q);
    for (int i = 0; i < a.size(); ++i)
      for (int f = 0; f < 2; ++f)
        if (!data.T_world_frame[i][f].matrix().allFinite())
          throw InputError(a.source, 0, "the pose of module '" + a.ids[i] + "' overflowed (base_pose, --q)");
    const bool floor = *support == "floor";
    RestOnFloorResult rest;
    if (floor) rest = restOnFloor(tree, data, q);  // the same attitude, dropped onto z = 0: still finite
    CollisionChecker checker(tree);
    const CollisionResult col = checker.check(data);

    Json j;
    j["modules"] = Json::array();
    for (int i = 0; i < a.size(); ++i)
      j["modules"].push_back({{"id", a.ids[i]}, {"T_world_a", poseJson(data.T_world_frame[i][0])},
                              {"T_world_b", poseJson(data.T_world_frame[i][1])}});
    j["bodies"] = Json::array();
    for (int k = 0; k < tree.numBodies(); ++k) {
      const LinkBody& b = tree.bodies[k];
      Json frames = Json::array();
      for (const FrameRef& f : b.frames) frames.push_back(tree.frameName(f));
      const Eigen::Vector3d c = data.p_world_com[k];
      j["bodies"].push_back({{"frames", frames}, {"mass", b.mass}, {"com", {c.x(), c.y(), c.z()}}});
    }
    j["collision"] = col.collision;
    Json pairs = Json::array();
    for (const CollisionPair& p : col.pairs)
      pairs.push_back({tree.frameName(p.frame_a) + "." + a.spec->frames[p.frame_a.frame].boxes[p.box_a].name,
                       tree.frameName(p.frame_b) + "." + a.spec->frames[p.frame_b.frame].boxes[p.box_b].name});
    j["collision_pairs"] = pairs;
    if (!a.isTree()) {
      Json loops = Json::array();
      const auto errs = loopClosureErrors(tree, data);
      for (size_t l = 0; l < errs.size(); ++l)
        loops.push_back({{"dock", a.describe(a.connections[tree.loops[l].connection])},
                         {"position_error", errs[l].first},
                         {"rotation_error", errs[l].second}});
      j["loops"] = loops;
    }
    j["support"] = *support;
    if (floor) {
      auto vec = [](const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); };
      j["stable"] = rest.stable;
      j["status"] = toString(rest.status);
      j["margin"] = rest.margin;
      j["reason"] = rest.reason;
      j["com"] = vec(rest.p_world_com);
      Json contacts = Json::array();
      for (const FloorContact& c : rest.contacts) contacts.push_back(floorContactJson(tree, c));  // as m2r check's
      j["contacts"] = contacts;
      j["support_polygon"] = rest.hull;
      j["tipping_edge"] = rest.edge;
    }
    printJson(j);
    exit_code = 0;
  });
}

}  // namespace m2r::cli
