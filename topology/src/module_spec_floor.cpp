#include "module_spec_floor.hpp"

#include <algorithm>
#include <set>

#include "m2r/topology/text.hpp"

namespace m2r::detail {

namespace {

std::string fmt(double v) { return formatNumber(v); }

std::string fmt(const Eigen::Vector3d& v) { return "[" + fmt(v.x()) + ", " + fmt(v.y()) + ", " + fmt(v.z()) + "]"; }

// Lowest z of the frame's boxes in the frame, and -edge/2 (the cube's bottom) if that is lower or there is
// no box: the wheels must reach below both to be what an upright module stands on.
double bottomOf(const ModuleSpec& spec, int frame) {
  double z = -spec.edge / 2;
  for (const Box& b : spec.frames[static_cast<size_t>(frame)].boxes) z = std::min(z, b.center.z() - b.size.z() / 2);
  return z;
}

// "Under the frame": inside the footprint of the module's cube (|x|, |y| <= edge/2), strictly below the
// frame's boxes and the cube's bottom, and not more than half an edge below the cube (farther is a typo).
void checkUnder(const YamlReader& r, const YAML::Node& n, const std::string& what, const Eigen::Vector3d& p,
                const ModuleSpec& spec) {
  const double h = spec.edge / 2, bottom = bottomOf(spec, spec.wheels.frame);
  const std::string frame = spec.frames[static_cast<size_t>(spec.wheels.frame)].name;
  if (std::abs(p.x()) > h * (1 + 1e-12) || std::abs(p.y()) > h * (1 + 1e-12))
    r.fail(n, what + ": expected a point under the module's cube, |x| and |y| <= edge/2 = " + fmt(h) + ", got " +
                  fmt(p));
  if (!(p.z() < bottom))
    r.fail(n, what + ": expected a point below frame '" + frame + "' (z < " + fmt(bottom) +
                  ", the lowest point of its boxes and of the cube), got " + fmt(p));
  if (p.z() < -spec.edge)
    r.fail(n, what + ": expected a point at most edge/2 below the cube (z >= " + fmt(-spec.edge) + "), got " + fmt(p));
}

}  // namespace

void readFloorContact(const YamlReader& r, const YAML::Node& root, ModuleSpec& spec) {
  const YAML::Node w = root["wheels"];
  if (const YAML::Node f = w["friction"]; f.IsDefined()) spec.wheels.friction = r.nonNegative(f, "wheels.friction");
  if (const YAML::Node f = root["frame_friction"]; f.IsDefined()) spec.frame_friction = r.nonNegative(f, "frame_friction");

  spec.wheels.contacts.clear();
  const YAML::Node c = w["contacts"];
  if (!c.IsDefined()) {
    // The default layout: the driven pair across the track at +edge/4, the casters at -edge/4, edge/50 below
    // the frame's bottom (the shipped file lists the same points explicitly).
    const double x = spec.wheels.track / 2, y = spec.edge / 4, z = bottomOf(spec, spec.wheels.frame) - spec.edge / 50;
    spec.wheels.contacts = {{"driven_left", true, {-x, y, z}},
                            {"driven_right", true, {x, y, z}},
                            {"caster_left", false, {-x, -y, z}},
                            {"caster_right", false, {x, -y, z}}};
    for (const WheelContact& wc : spec.wheels.contacts)
      checkUnder(r, w["track"], "wheels.track (the default wheel contact '" + wc.name + "')", wc.point, spec);
    return;
  }
  if (!c.IsSequence()) r.fail(c, "wheels.contacts: expected a list, got " + YamlReader::describe(c));
  std::set<std::string> names;
  for (size_t i = 0; i < c.size(); ++i) {
    const std::string what = "wheels.contacts[" + std::to_string(i) + "]";
    r.checkKeys(c[i], what, {"name", "kind", "point"});
    WheelContact wc;
    wc.name = r.toString(r.require(c[i], "name", what), what + ".name");
    if (!names.insert(wc.name).second) r.fail(c[i]["name"], what + ".name: duplicate wheel contact '" + wc.name + "'");
    const std::string kind = r.toString(r.require(c[i], "kind", what), what + ".kind");
    if (kind == "driven")
      wc.driven = true;
    else if (kind != "passive")
      r.fail(c[i]["kind"], what + ".kind: expected 'driven' or 'passive', got '" + kind + "'");
    wc.point = r.toVec3(r.require(c[i], "point", what), what + ".point");
    checkUnder(r, c[i]["point"], what + ".point", wc.point, spec);
    spec.wheels.contacts.push_back(wc);
  }
}

}  // namespace m2r::detail
