// m2r draw FILE [--q a1,..] [--module-frames] [--joint-axes] [--labels] [--view x,y,z ...] -o OUT.svg
// m2r draw --module-only [--module FILE] [--q alpha] -o OUT.svg
// m2r draw FILE --support floor [--q a1,..] -o OUT.svg: rested on the floor, with the contact forces
// An isometric SVG picture of an assembly (or of the single module with its frames, faces and joint axis).
#include <cmath>
#include <iostream>

#include "cli_common.hpp"
#include "floor_cli.hpp"
#include "m2r/planner/builtin_spec.hpp"
#include "m2r/dynamics/contact_statics.hpp"
#include "m2r/report/svg_assembly.hpp"
#include "m2r/topology/collision.hpp"
#include "m2r/topology/errors.hpp"
#include "m2r/topology/text.hpp"

namespace m2r::cli {

namespace {

struct DrawArgs {
  AssemblyArgs assembly;
  std::string q_text;
  std::string output;
  std::vector<std::string> views;
  std::string title;
  std::string support = "base";
  double scale = 0;
  bool module_only = false;
  bool module_frames = false;
  bool joint_axes = false;
  bool labels = false;
  bool no_grid = false;
  bool no_shadows = false;
  bool no_legend = false;
  bool no_ids = false;
};

void checkLimits(const Eigen::VectorXd& q, const JointSpec& joint, const std::vector<std::string>& ids) {
  for (Eigen::Index i = 0; i < q.size(); ++i)
    if (q[i] < joint.lower - 1e-12 || q[i] > joint.upper + 1e-12)
      throw InputError("--q: angle " + formatNumber(q[i]) + " of module '" + ids[static_cast<size_t>(i)] +
                       "' is outside the joint limits [" + formatNumber(joint.lower) + ", " +
                       formatNumber(joint.upper) + "] rad");
}

std::vector<report::AssemblyView> parseViews(const std::vector<std::string>& texts) {
  std::vector<report::AssemblyView> views;
  for (const std::string& t : texts) {
    const Eigen::VectorXd v = parseVector(t, "--view", 3);
    // Only the direction counts: scale by the largest component first, so that neither 1e308 (whose
    // norm overflows) nor 1e-200 (whose norm underflows) loses it.
    const double largest = v.cwiseAbs().maxCoeff();
    if (!(largest > 0)) throw InputError("--view: expected a non-zero direction x,y,z (scene to viewer), got '" + messageValue(t) + "'");
    report::AssemblyView view;
    view.toward_viewer = (v / largest).head<3>();
    if (texts.size() > 1) view.caption = "view from (" + t + ")";
    views.push_back(view);
  }
  return views;
}

// The single module, upright on the floor, for the module drawing.
Assembly singleModule(const AssemblyArgs& args) {
  Assembly a;
  if (!args.module_file.empty()) {
    a.spec = std::make_shared<const ModuleSpec>(loadModuleSpec(args.module_file));
  } else {
    a.spec = planner::builtinSpecPtr();
  }
  a.name = a.spec->name + " module";
  a.ids = {a.spec->name};
  a.base = 0;
  a.T_world_base = Eigen::Isometry3d::Identity();
  a.T_world_base.translation() = Eigen::Vector3d(0, 0, a.spec->edge / 2);
  finalizeAssembly(a);
  return a;
}

std::string drawModule(const DrawArgs& d) {
  const Assembly a = singleModule(d.assembly);
  const KinematicTree tree = buildKinematicTree(a);
  const JointSpec& joint = a.spec->joint;
  double alpha = std::clamp(M_PI / 4, joint.lower, joint.upper);
  if (!d.q_text.empty()) {
    const Eigen::VectorXd q = parseVector(d.q_text, "--q", 1);
    checkLimits(q, joint, a.ids);
    alpha = q[0];
  }
  report::AssemblyDrawOptions opt;
  opt.pixels_per_metre = d.scale > 0 ? d.scale : 1500;
  opt.module_labels = false;
  opt.frame_labels = true;
  opt.face_labels = true;
  opt.frame_axes = true;
  opt.axis_labels = true;
  opt.joint_axes = true;
  opt.floor_grid = !d.no_grid;
  opt.shadows = !d.no_shadows;
  opt.legend = false;
  opt.title = d.title.empty() ? a.spec->name + " module: frames " + a.spec->frames[0].name + " (U_" +
                                    a.spec->frames[0].name + ", light) and " + a.spec->frames[1].name + " (U_" +
                                    a.spec->frames[1].name + ", dark), faces, joint axis"
                              : d.title;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(1);
  Eigen::VectorXd turned(1);
  turned << alpha;
  char deg[32];
  std::snprintf(deg, sizeof deg, "%.0f", alpha * 180 / M_PI);
  std::vector<report::AssemblyPanel> panels;
  if (d.views.empty()) {
    panels.push_back({zero, {Eigen::Vector3d(1, 1, 1), "α = 0, seen from +x +y +z"}});
    panels.push_back({zero, {Eigen::Vector3d(-1, -1, 1), "α = 0, seen from −x −y +z"}});
    panels.push_back({turned, {Eigen::Vector3d(1, 1, 1), std::string("α = ") + deg + "°: U_b turned about the joint axis"}});
  } else {
    for (const report::AssemblyView& v : parseViews(d.views)) panels.push_back({turned, v});
  }
  return report::drawAssemblyPanelsSvg(tree, panels, opt);
}

std::string drawAssemblyFile(const DrawArgs& d) {
  const Assembly a = loadAssemblyArg(d.assembly);
  const KinematicTree tree = buildKinematicTree(a);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(a.size());
  if (!d.q_text.empty()) q = parseVector(d.q_text, "--q", a.size());
  checkLimits(q, a.spec->joint, a.ids);
  KinematicsData data(tree);
  forwardKinematics(tree, data, q);
  for (int i = 0; i < a.size(); ++i)
    for (int f = 0; f < 2; ++f)
      if (!data.T_world_frame[i][f].matrix().allFinite())
        throw InputError(a.source, 0, "the pose of module '" + a.ids[i] + "' overflowed (base_pose, --q)");
  const bool floor = d.support == "floor";
  std::vector<report::ForceArrow> arrows;
  std::vector<std::string> notes;
  if (floor) {
    // The rested poses for the picture, the contact forces from the statics LP (which rests it the same way).
    const RestOnFloorResult rest = restOnFloor(tree, data, q);
    const dynamics::Model model = buildFloorModel(a);
    requireClosedLoops(model, q, "--q", "");
    dynamics::ContactStaticsData statics(model);
    const dynamics::ContactStaticsResult r = dynamics::contactStatics(model, statics, q);
    const bool eq = hasEquilibrium(r, model.nq);
    if (eq)
      for (const dynamics::ContactForce& f : r.forces) arrows.push_back({f.contact.p_world, f.force_world});
    std::string stability = std::string(rest.stable ? "stands" : "does not stand") + " (" + toString(rest.status) +
                            ", margin " + formatNumber(rest.margin * 1000, 1) + " mm): " + rest.reason;
    notes.push_back(stability);
    notes.push_back(eq ? "load ratio s* = " + formatNumber(r.load_ratio, 3) + " (binding joint " +
                             (r.binding_joint >= 0 ? model.joint_names[r.binding_joint] : std::string("none")) +
                             "), " + std::to_string(rest.contacts.size()) + " contacts: " + dynamics::toString(r.status)
                       : "no equilibrium: no admissible contact forces balance it (" +
                             std::to_string(rest.contacts.size()) + " contacts, no arrows)");
  }
  CollisionChecker checker(tree);
  if (checker.check(data, {.first_only = true}).collision)
    std::cerr << "m2r draw: note: the assembly collides with itself at this joint vector (drawn anyway)\n";
  report::AssemblyDrawOptions opt;
  if (d.scale > 0) opt.pixels_per_metre = d.scale;
  opt.module_labels = !d.no_ids;
  opt.face_labels = d.labels;
  opt.frame_axes = d.module_frames;
  opt.axis_labels = d.module_frames && a.size() == 1;
  opt.joint_axes = d.joint_axes;
  opt.floor_grid = !d.no_grid;
  opt.shadows = !d.no_shadows;
  opt.legend = !d.no_legend;
  opt.title = d.title.empty() ? a.name + " (" + std::to_string(a.size()) + " modules" +
                                    (a.isTree() ? "" : ", loop") + (q.isZero() ? "" : ", joints set") +
                                    (floor ? ", on the floor" : "") + ")"
                              : d.title;
  opt.forces = arrows;
  opt.notes = notes;
  opt.floor_line = floor;
  if (!d.views.empty()) opt.views = parseViews(d.views);
  return report::drawAssemblySvg(tree, data, opt);
}

}  // namespace

void addDrawCommand(CLI::App& app, int& exit_code) {
  auto* sub = app.add_subcommand("draw", "Isometric SVG picture of an assembly, or of the module with its frames");
  auto d = std::make_shared<DrawArgs>();
  addAssemblyArgs(sub, d->assembly);
  sub->get_option("FILE")->required(false)->description("Assembly file (YAML or JSON); omit with --module-only");
  sub->add_option("-o,--output", d->output, "SVG file to write")->required();
  sub->add_option("--q", d->q_text,
                  "Motor angles alpha [rad], one per module in file order (default: zeros); with --module-only "
                  "the angle of the turned panel (default: pi/4)");
  sub->add_flag("--module-only", d->module_only,
                "Draw the single module (--module or the built-in M2rBot): frames, faces, joint axis, three panels");
  sub->add_flag("--module-frames", d->module_frames, "Draw the x/y/z axes of every module frame (x red, y green, z blue)");
  sub->add_flag("--joint-axes", d->joint_axes, "Draw every module's joint axis with its +alpha direction");
  sub->add_flag("--labels", d->labels, "Label the visible connection faces (C0..C3)");
  sub->add_option("--view", d->views,
                  "View direction x,y,z from the scene to the viewer (default 1,1,1, isometric); repeat for more "
                  "panels; write negative values as --view=-1,-1,1")
      ->expected(1)
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  sub->add_option("--scale", d->scale, "Drawing scale [px per m] (default 1000; 1500 with --module-only)")
      ->check(positiveFiniteNumber());
  sub->add_option("--title", d->title, "Title printed above the picture (default: the assembly's name)");
  sub->add_flag("--no-grid", d->no_grid, "No floor grid");
  sub->add_flag("--no-shadows", d->no_shadows, "No shadows on the floor");
  sub->add_flag("--no-legend", d->no_legend, "No colour legend");
  sub->add_flag("--no-ids", d->no_ids, "No module ids on the cubes");
  CLI::Option* support = addSupportArg(
      sub, d->support,
      "base: at the file's pose (default); floor: rested on the floor z = 0 with the floor line, the contact "
      "forces as arrows (scale in the legend) and whether it stands (docs/statics.md)");
  sub->callback([d, &exit_code, support] {
    checkOutputPath(d->output, "-o");
    if (d->module_only && support->count() > 0)
      throw InputError("--support: draws an assembly FILE; --module-only draws the module type alone, expected "
                       "no --support with it");
    if (d->module_only && !d->assembly.file.empty())
      throw InputError("draw: --module-only draws the module type alone; expected no assembly FILE, got '" +
                       messageValue(d->assembly.file) + "'");
    if (!d->module_only && d->assembly.file.empty())
      throw InputError("draw: expected an assembly FILE (or --module-only for the module alone)");
    const std::string svg = d->module_only ? drawModule(*d) : drawAssemblyFile(*d);
    writeFileAtomic(d->output, svg);
    std::cout << "m2r draw: wrote " << d->output << " (" << svg.size() << " bytes)" << std::endl;
    exit_code = 0;
  });
}

}  // namespace m2r::cli
