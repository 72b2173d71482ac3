#include "floor_cli.hpp"

#include <cmath>

#include "m2r/topology/errors.hpp"
#include "m2r/topology/forward_kinematics.hpp"
#include "m2r/topology/text.hpp"

namespace m2r::cli {

CLI::Option* addSupportArg(CLI::App* sub, std::string& support, const std::string& description) {
  return sub->add_option("--support", support, description)->check(CLI::IsMember({"base", "floor"}));
}

AssemblySupport resolveSupport(const std::string& flag, const Assembly& a) {
  if (flag == "floor") return AssemblySupport::Floor;
  if (flag == "base") return AssemblySupport::Base;
  return a.support;
}

dynamics::Model buildFloorModel(const Assembly& a) { return dynamics::buildModel(buildKinematicTree(a)); }

void requireClosedLoops(const dynamics::Model& model, const Eigen::VectorXd& q, const std::string& flag,
                        const std::string& at) {
  if (model.loops.empty()) return;
  const KinematicTree& tree = *model.tree;
  KinematicsData data(tree);
  forwardKinematics(tree, data, q);
  const auto errs = loopClosureErrors(tree, data);
  // The lattice and loop checks of the assembly file work to 1e-9 m; a joint vector read from text with 17
  // digits keeps a closed loop closed far better than 1e-6 m (or 1e-6 in rotation).
  constexpr double kTolerance = 1e-6;
  const Assembly& a = *tree.assembly;
  for (size_t l = 0; l < errs.size(); ++l)
    if (!(errs[l].first <= kTolerance && errs[l].second <= kTolerance))
      throw InputError(flag + ": " + (at.empty() ? "" : at + ": ") + "the loop closed by docking " +
                       a.describe(a.connections[static_cast<size_t>(model.loops[l].connection)]) +
                       " does not meet at these joint angles (position error " + formatNumber(errs[l].first, 9) +
                       " m, rotation error " + formatNumber(errs[l].second, 9) +
                       "; expected both <= 1e-6): a loop's joints are coupled, only joint vectors that keep it "
                       "closed (such as all zeros) are states of '" + messageValue(a.name) + "'");
}

Json vec3Json(const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }

Json finiteOrNull(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

Json floorContactJson(const KinematicTree& tree, const FloorContact& c) {
  const ModuleSpec& spec = tree.spec();
  const auto& boxes = spec.frames[static_cast<size_t>(c.frame)].boxes;
  const std::string what = c.feature == FloorFeature::Wheel
                               ? "wheel " + spec.wheels.contacts[static_cast<size_t>(c.index)].name
                               : "box " + boxes[static_cast<size_t>(c.index / 8)].name + " corner " +
                                     std::to_string(c.index % 8);
  return Json{{"body", c.body},
              {"frame", tree.frameName({c.module, c.frame})},
              {"feature", what},
              {"point", vec3Json(c.p_world)},
              {"mu", c.mu}};
}

}  // namespace m2r::cli
