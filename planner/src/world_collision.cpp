#include "m2r/planner/world_collision.hpp"

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "m2r/topology/floor_contact.hpp"

namespace m2r::planner {

namespace {

// What an FCL object stands for: a box of a module (module >= 0: global index; kProbe: the module of
// checkModuleAt) or an obstacle (module = kObstacle, box = obstacle index).
constexpr int kProbe = -1;
constexpr int kObstacle = -2;
struct Tag {
  int module = 0;
  int frame = 0;
  int box = 0;
};

// One collision box of a module type: its frame, index there, pose in the frame and shrunk FCL geometry.
struct BoxGeometry {
  int frame = 0;
  int box = 0;
  Eigen::Isometry3d T_frame_box = Eigen::Isometry3d::Identity();
  std::shared_ptr<fcl::Boxd> shape;
};

// A box as placed in the world: FCL geometry, pose and axis-aligned bounds (FCL's computeAABB), and what it is.
struct PlacedBox {
  const fcl::CollisionGeometryd* shape = nullptr;
  fcl::Transform3d T_world_box = fcl::Transform3d::Identity();
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();
  Tag tag;
};

PlacedBox placedBox(const fcl::CollisionObjectd& object, const Tag& tag) {
  PlacedBox o;
  o.shape = object.collisionGeometry().get();
  o.T_world_box = object.getTransform();
  o.lo = object.getAABB().min_;
  o.hi = object.getAABB().max_;
  o.tag = tag;
  return o;
}

// The box of half sizes `half` (FCL's, shrunk) moved to T_world_box, with its exact axis-aligned bounds.
void placeAt(PlacedBox& p, const Eigen::Isometry3d& T_world_box, const Eigen::Vector3d& half) {
  const Eigen::Vector3d extent = T_world_box.linear().cwiseAbs() * half;
  p.lo = T_world_box.translation() - extent;
  p.hi = T_world_box.translation() + extent;
  p.T_world_box = fcl::Transform3d(T_world_box.matrix());
}

bool overlap(const Eigen::Vector3d& lo1, const Eigen::Vector3d& hi1, const Eigen::Vector3d& lo2, const Eigen::Vector3d& hi2) {
  return (lo1.array() <= hi2.array()).all() && (lo2.array() <= hi1.array()).all();
}

// Two placed boxes collide: their bounds meet (a conservative filter) and FCL's narrow phase says so.
bool collide(const PlacedBox& a, const PlacedBox& b) {
  if (!overlap(a.lo, a.hi, b.lo, b.hi)) return false;
  fcl::CollisionRequestd req;
  fcl::CollisionResultd res;
  fcl::collide(a.shape, a.T_world_box, b.shape, b.T_world_box, req, res);
  return res.isCollision();
}

std::string millimetres(double metres) {
  std::ostringstream os;
  os.precision(1);
  os << std::fixed << metres * 1e3 << " mm";
  return os.str();
}

}  // namespace

struct WorldCollisionChecker::Impl {
  ModuleSpec spec;
  FloorSpec floor;
  std::vector<Obstacle> obstacles;
  std::vector<BoxGeometry> boxes;  ///< per module, frame a's boxes then frame b's
  /// Floor-test points of each frame in its own coordinates: full-size box vertices and wheel points, with
  /// a label each ("a body", "wheel driven_left").
  std::array<std::vector<std::pair<Eigen::Vector3d, std::string>>, 2> floor_points;
  std::array<std::vector<bool>, 2> is_box_vertex;

  // The world's modules as last synchronised: FCL objects (module-major, `boxes` order) in a broadphase tree.
  std::vector<Tag> tags;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;
  fcl::DynamicAABBTreeCollisionManagerd manager;
  std::vector<Eigen::Isometry3d> synced_T;
  std::vector<double> synced_alpha;

  std::vector<Tag> obstacle_tags;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> obstacle_objects;
  fcl::DynamicAABBTreeCollisionManagerd obstacle_manager;

  std::vector<Tag> probe_tags;  ///< a probe's boxes (module kProbe), `boxes` order

  std::array<Eigen::Isometry3d, 2> framePoses(const Eigen::Isometry3d& T_world_module, double alpha) const {
    return {T_world_module, T_world_module * expRevolute(spec.joint.axis, spec.joint.point, alpha)};
  }

  void place(fcl::CollisionObjectd& o, const BoxGeometry& g, const std::array<Eigen::Isometry3d, 2>& T_frames) const {
    const Eigen::Isometry3d T = T_frames[g.frame] * g.T_frame_box;
    o.setTransform(T.linear(), T.translation());
    o.computeAABB();
  }

  void sync(const WorldState& world);
  std::string moduleName(const WorldState& world, const std::vector<int>& ignore, int module) const {
    if (module >= 0) return world.modules[module].id;
    return ignore.empty() ? std::string("module") : world.modules[ignore[0]].id;
  }
  std::string boxName(const WorldState& world, const std::vector<int>& ignore, const Tag& t) const {
    if (t.module == kObstacle) return "obstacle " + obstacles[t.box].name;
    const FrameSpec& f = spec.frames[t.frame];
    return moduleName(world, ignore, t.module) + "." + f.name + " " + f.boxes[t.box].name;
  }
  struct CallbackData {
    const Impl* impl = nullptr;
    const WorldState* world = nullptr;
    WorldCollisionResult* result = nullptr;
  };
  /// The boxes that stand still for a probe: the obstacles, then the boxes of the modules not skipped
  /// (index order), as last synchronised.
  std::vector<PlacedBox> stillBoxes(const std::vector<char>& skip) const;
  static bool collideCallback(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* cdata);
  /// Points below z = -tolerance (`below`), then box vertices outside the floor rectangle (`outside`).
  bool floorCheck(const WorldState& world, const std::vector<int>& ignore, int module,
                  const std::array<Eigen::Isometry3d, 2>& T_frames, double tolerance, WorldCollisionResult& out,
                  bool below = true, bool outside = true) const;
  /// Fills `out` for a collision of boxes t1 and t2 (the world's module with the lower index named first,
  /// then the probe, then an obstacle).
  void record(const WorldState& world, const std::vector<int>& ignore, const Tag* t1, const Tag* t2,
              WorldCollisionResult& out) const;
};

void WorldCollisionChecker::Impl::sync(const WorldState& world) {
  const size_t n = world.modules.size();
  const size_t per = boxes.size();
  if (objects.size() != n * per) {
    manager.clear();
    objects.clear();
    tags.clear();
    objects.reserve(n * per);
    tags.reserve(n * per);
    for (size_t m = 0; m < n; ++m) {
      const auto T = framePoses(world.modules[m].T_world_module, world.modules[m].alpha);
      for (const BoxGeometry& g : boxes) {
        tags.push_back({static_cast<int>(m), g.frame, g.box});
        objects.push_back(std::make_unique<fcl::CollisionObjectd>(g.shape));
        place(*objects.back(), g, T);
      }
    }
    std::vector<fcl::CollisionObjectd*> raw;
    raw.reserve(objects.size());
    for (size_t i = 0; i < objects.size(); ++i) {
      objects[i]->setUserData(&tags[i]);
      raw.push_back(objects[i].get());
    }
    manager.registerObjects(raw);
    manager.setup();
    synced_T.resize(n);
    synced_alpha.resize(n);
    for (size_t m = 0; m < n; ++m) {
      synced_T[m] = world.modules[m].T_world_module;
      synced_alpha[m] = world.modules[m].alpha;
    }
    return;
  }
  std::vector<fcl::CollisionObjectd*> moved;
  for (size_t m = 0; m < n; ++m) {
    const WorldModule& wm = world.modules[m];
    if (wm.alpha == synced_alpha[m] && wm.T_world_module.matrix() == synced_T[m].matrix()) continue;
    synced_T[m] = wm.T_world_module;
    synced_alpha[m] = wm.alpha;
    const auto T = framePoses(wm.T_world_module, wm.alpha);
    for (size_t b = 0; b < per; ++b) {
      place(*objects[m * per + b], boxes[b], T);
      moved.push_back(objects[m * per + b].get());
    }
  }
  if (!moved.empty()) manager.update(moved);
}

bool WorldCollisionChecker::Impl::floorCheck(const WorldState& world, const std::vector<int>& ignore, int module,
                                             const std::array<Eigen::Isometry3d, 2>& T_frames, double tolerance,
                                             WorldCollisionResult& out, bool below, bool outside) const {
  const double hx = 0.5 * floor.size_x + tolerance, hy = 0.5 * floor.size_y + tolerance;
  for (int f = 0; f < 2 && below; ++f) {
    for (size_t i = 0; i < floor_points[f].size(); ++i) {
      const double z = T_frames[f].matrix().row(2).head<3>().dot(floor_points[f][i].first) + T_frames[f].translation().z();
      if (z < -tolerance) {
        out.collision = true;
        out.contact = WorldContact::BelowFloor;
        out.module = module >= 0 ? module : -1;
        out.what = moduleName(world, ignore, module) + (is_box_vertex[f][i] ? "." : " ") + floor_points[f][i].second +
                   " " + millimetres(-z) + " below the floor";
        return true;
      }
    }
  }
  for (int f = 0; f < 2 && outside; ++f) {
    for (size_t i = 0; i < floor_points[f].size(); ++i) {
      if (!is_box_vertex[f][i]) continue;
      const Eigen::Vector3d p = T_frames[f] * floor_points[f][i].first;
      if (std::abs(p.x()) > hx || std::abs(p.y()) > hy) {
        out.collision = true;
        out.contact = WorldContact::OutsideFloor;
        out.module = module >= 0 ? module : -1;
        out.what = moduleName(world, ignore, module) + "." + floor_points[f][i].second + " outside the floor";
        return true;
      }
    }
  }
  return false;
}

void WorldCollisionChecker::Impl::record(const WorldState& world, const std::vector<int>& ignore, const Tag* t1,
                                         const Tag* t2, WorldCollisionResult& out) const {
  auto rank = [](const Tag* t) {
    return t->module >= 0 ? t->module : t->module == kProbe ? std::numeric_limits<int>::max() - 1
                                                            : std::numeric_limits<int>::max();
  };
  const bool swap = rank(t1) > rank(t2);
  const Tag* a = swap ? t2 : t1;
  const Tag* b = swap ? t1 : t2;
  out.collision = true;
  if (b->module == kObstacle) {
    out.contact = WorldContact::Obstacle;
    out.module = std::max(a->module, -1);
    out.other = b->box;
  } else {
    out.contact = WorldContact::Modules;
    out.module = std::max(a->module, -1);
    out.other = std::max(b->module, -1);
  }
  out.what = boxName(world, ignore, *a) + " and " + boxName(world, ignore, *b);
}

std::vector<PlacedBox> WorldCollisionChecker::Impl::stillBoxes(const std::vector<char>& skip) const {
  std::vector<PlacedBox> still;
  for (size_t k = 0; k < obstacle_objects.size(); ++k) still.push_back(placedBox(*obstacle_objects[k], obstacle_tags[k]));
  for (size_t k = 0; k < objects.size(); ++k)
    if (!skip[static_cast<size_t>(tags[k].module)]) still.push_back(placedBox(*objects[k], tags[k]));
  return still;
}

WorldCollisionChecker::WorldCollisionChecker(const ModuleSpec& spec, const FloorSpec& floor,
                                             const std::vector<Obstacle>& obstacles)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.spec = spec;
  s.floor = floor;
  s.obstacles = obstacles;
  const double margin = spec.collision_margin;
  for (int f = 0; f < 2; ++f) {
    const auto& fboxes = spec.frames[f].boxes;
    for (size_t b = 0; b < fboxes.size(); ++b) {
      BoxGeometry g;
      g.frame = f;
      g.box = static_cast<int>(b);
      g.T_frame_box.translation() = fboxes[b].center;
      const Eigen::Vector3d size = (fboxes[b].size.array() - 2 * margin).max(1e-9).matrix();
      g.shape = std::make_shared<fcl::Boxd>(size.x(), size.y(), size.z());
      s.boxes.push_back(g);
    }
    for (const FloorContact& c : frameFloorFeatures(spec, f)) {
      const bool vertex = c.feature == FloorFeature::BoxCorner;
      const std::string label = vertex ? spec.frames[f].name + " " + fboxes[c.index / 8].name
                                       : "wheel " + spec.wheels.contacts[c.index].name;
      s.floor_points[f].emplace_back(c.p_world, label);
      s.is_box_vertex[f].push_back(vertex);
    }
  }
  for (size_t k = 0; k < obstacles.size(); ++k) {
    const Obstacle& o = obstacles[k];
    auto shape = std::make_shared<fcl::Boxd>(o.size.x(), o.size.y(), o.size.z());
    s.obstacle_tags.push_back({kObstacle, 0, static_cast<int>(k)});
    s.obstacle_objects.push_back(std::make_unique<fcl::CollisionObjectd>(shape));
    s.obstacle_objects.back()->setTransform(
        Eigen::AngleAxisd(o.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix(), o.center);
    s.obstacle_objects.back()->computeAABB();
  }
  std::vector<fcl::CollisionObjectd*> raw;
  for (size_t k = 0; k < s.obstacle_objects.size(); ++k) {
    s.obstacle_objects[k]->setUserData(&s.obstacle_tags[k]);
    raw.push_back(s.obstacle_objects[k].get());
  }
  s.obstacle_manager.registerObjects(raw);
  s.obstacle_manager.setup();
  for (const BoxGeometry& g : s.boxes) s.probe_tags.push_back({kProbe, g.frame, g.box});
}

WorldCollisionChecker::~WorldCollisionChecker() = default;

// Narrow phase for one broadphase candidate pair; true stops the broadphase (a collision was found).
bool WorldCollisionChecker::Impl::collideCallback(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* cdata) {
  auto* d = static_cast<CallbackData*>(cdata);
  if (d->result->collision) return true;
  const Tag* t1 = static_cast<const Tag*>(o1->getUserData());
  const Tag* t2 = static_cast<const Tag*>(o2->getUserData());
  if (t1->module == t2->module && t1->module != kObstacle) return false;  // the two frames of one module
  fcl::CollisionRequestd req;
  fcl::CollisionResultd res;
  fcl::collide(o1, o2, req, res);
  if (!res.isCollision()) return false;
  static const std::vector<int> kNone;
  d->impl->record(*d->world, kNone, t1, t2, *d->result);
  return true;
}

WorldCollisionResult WorldCollisionChecker::check(const WorldState& world, const WorldCollisionRequest& request) {
  Impl& s = *impl_;
  if (!(request.floor_tolerance >= 0 && std::isfinite(request.floor_tolerance)))
    throw std::invalid_argument("WorldCollisionChecker::check: floor_tolerance must be finite and >= 0");
  for (int m : request.moving)
    if (m < 0 || m >= world.size())
      throw std::invalid_argument("WorldCollisionChecker::check: moving module " + std::to_string(m) +
                                  " out of range (the world has " + std::to_string(world.size()) + " modules)");
  s.sync(world);
  WorldCollisionResult result;
  static const std::vector<int> kNone;
  std::vector<int> all;
  const std::vector<int>* which = &request.moving;
  if (request.moving.empty()) {
    all.resize(world.modules.size());
    for (size_t m = 0; m < all.size(); ++m) all[m] = static_cast<int>(m);
    which = &all;
  }
  for (int m : *which)
    if (s.floorCheck(world, kNone, m, s.framePoses(world.modules[m].T_world_module, world.modules[m].alpha),
                     request.floor_tolerance, result))
      return result;
  Impl::CallbackData cd{&s, &world, &result};
  const size_t per = s.boxes.size();
  if (!s.obstacle_objects.empty()) {
    for (int m : *which)
      for (size_t b = 0; b < per && !result.collision; ++b)
        s.obstacle_manager.collide(s.objects[m * per + b].get(), &cd, Impl::collideCallback);
    if (result.collision) return result;
  }
  if (request.moving.empty()) {
    s.manager.collide(&cd, Impl::collideCallback);
  } else {
    for (int m : request.moving)
      for (size_t b = 0; b < per && !result.collision; ++b)
        s.manager.collide(s.objects[m * per + b].get(), &cd, Impl::collideCallback);
  }
  return result;
}

WorldCollisionResult WorldCollisionChecker::checkModuleAt(const WorldState& world,
                                                          const Eigen::Isometry3d& T_world_module, double alpha,
                                                          const std::vector<int>& ignore) {
  return probeModule(world, alpha, ignore).check(T_world_module);
}

struct WorldCollisionChecker::ModuleProbe::Data {
  const Impl* impl = nullptr;
  const WorldState* world = nullptr;
  std::vector<int> ignore;
  Eigen::Isometry3d T_a_b = Eigen::Isometry3d::Identity();  ///< frame b in frame a at the probe's alpha
  /// The module's boxes in its own frame (frame a), with their half sizes as FCL has them (shrunk).
  struct Own {
    Eigen::Isometry3d T_module_box = Eigen::Isometry3d::Identity();
    Eigen::Vector3d half = Eigen::Vector3d::Zero();
  };
  std::vector<Own> own;
  mutable std::vector<PlacedBox> placed;  ///< the same boxes at the pose checked last (placed where needed)
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  ///< of two spheres, in the module frame:
  double radius = 0;        ///< round every box as FCL has it (shrunk): the narrow phase's pre-filter
  double vertex_radius = 0;  ///< round every full-size box vertex the floor test checks against the rectangle
  /// Every box the module can touch: the obstacles, then the modules not ignored (index order), each with
  /// its world pose and axis-aligned bounds.
  std::vector<PlacedBox> others;
  // The floor test below z = 0 of the last pose: it depends on the z row of T_world_module only (row 2 of
  // the matrix: a point's height), the joint's transform being fixed.
  mutable bool below_known = false;
  mutable Eigen::Matrix<double, 1, 4> below_row;
  mutable WorldCollisionResult below;
};

WorldCollisionChecker::ModuleProbe::ModuleProbe(std::unique_ptr<Data> data) : data_(std::move(data)) {}
WorldCollisionChecker::ModuleProbe::ModuleProbe(ModuleProbe&&) noexcept = default;
WorldCollisionChecker::ModuleProbe& WorldCollisionChecker::ModuleProbe::operator=(ModuleProbe&&) noexcept = default;
WorldCollisionChecker::ModuleProbe::~ModuleProbe() = default;

WorldCollisionChecker::ModuleProbe WorldCollisionChecker::probeModule(const WorldState& world, double alpha,
                                                                      const std::vector<int>& ignore) {
  Impl& s = *impl_;
  std::vector<char> ignored(world.modules.size(), 0);
  for (int m : ignore) {
    if (m < 0 || m >= world.size())
      throw std::invalid_argument("WorldCollisionChecker::probeModule: ignored module " + std::to_string(m) +
                                  " out of range (the world has " + std::to_string(world.size()) + " modules)");
    ignored[m] = 1;
  }
  s.sync(world);
  auto d = std::make_unique<ModuleProbe::Data>();
  d->impl = &s;
  d->world = &world;
  d->ignore = ignore;
  d->T_a_b = expRevolute(s.spec.joint.axis, s.spec.joint.point, alpha);
  for (size_t b = 0; b < s.boxes.size(); ++b) {
    const BoxGeometry& g = s.boxes[b];
    ModuleProbe::Data::Own o;
    o.T_module_box = (g.frame == 0 ? Eigen::Isometry3d::Identity() : d->T_a_b) * g.T_frame_box;
    o.half = 0.5 * Eigen::Vector3d(g.shape->side);
    d->centre += o.T_module_box.translation();
    d->own.push_back(o);
    PlacedBox p;
    p.shape = g.shape.get();
    p.tag = s.probe_tags[b];
    d->placed.push_back(p);
  }
  if (!d->own.empty()) d->centre /= static_cast<double>(d->own.size());
  for (const auto& o : d->own)
    d->radius = std::max(d->radius, (o.T_module_box.translation() - d->centre).norm() + o.half.norm());
  for (int f = 0; f < 2; ++f)
    for (size_t i = 0; i < s.floor_points[f].size(); ++i)
      if (s.is_box_vertex[f][i])
        d->vertex_radius = std::max(
            d->vertex_radius,
            ((f == 0 ? Eigen::Isometry3d::Identity() : d->T_a_b) * s.floor_points[f][i].first - d->centre).norm());
  d->others = s.stillBoxes(ignored);
  return ModuleProbe(std::move(d));
}

WorldCollisionResult WorldCollisionChecker::ModuleProbe::check(const Eigen::Isometry3d& T_world_module) const {
  const Data& d = *data_;
  const Impl& s = *d.impl;
  const double tolerance = WorldCollisionRequest{}.floor_tolerance;
  const std::array<Eigen::Isometry3d, 2> T_frames{T_world_module, T_world_module * d.T_a_b};
  if (!d.below_known || T_world_module.matrix().row(2) != d.below_row) {
    d.below = WorldCollisionResult{};
    s.floorCheck(*d.world, d.ignore, kProbe, T_frames, tolerance, d.below, true, false);
    d.below_row = T_world_module.matrix().row(2);
    d.below_known = true;
  }
  if (d.below.collision) return d.below;
  WorldCollisionResult result;
  const Eigen::Vector3d c = T_world_module * d.centre;
  // Every box vertex the floor test checks lies within vertex_radius: a sphere inside the rectangle has none
  // outside it.
  if (std::abs(c.x()) + d.vertex_radius > 0.5 * s.floor.size_x || std::abs(c.y()) + d.vertex_radius > 0.5 * s.floor.size_y)
    if (s.floorCheck(*d.world, d.ignore, kProbe, T_frames, tolerance, result, false, true)) return result;
  const Eigen::Vector3d sphere_lo = c.array() - d.radius, sphere_hi = c.array() + d.radius;
  bool placed = false;
  for (const PlacedBox& o : d.others) {
    if (!overlap(sphere_lo, sphere_hi, o.lo, o.hi)) continue;
    if (!placed) {
      for (size_t b = 0; b < d.own.size(); ++b) placeAt(d.placed[b], T_world_module * d.own[b].T_module_box, d.own[b].half);
      placed = true;
    }
    for (const PlacedBox& p : d.placed) {
      if (!collide(p, o)) continue;
      s.record(*d.world, d.ignore, &p.tag, &o.tag, result);
      return result;
    }
  }
  return result;
}

double WorldCollisionChecker::ModuleProbe::clearance(const Eigen::Isometry3d& T_world_module) const {
  const Data& d = *data_;
  const Impl& s = *d.impl;
  const Eigen::Vector3d c = T_world_module * d.centre;
  // The floor rectangle as the vertex test sees it (its tolerance included); vertices lie within vertex_radius.
  const double tolerance = WorldCollisionRequest{}.floor_tolerance;
  double gap = std::min(0.5 * s.floor.size_x + tolerance - std::abs(c.x()), 0.5 * s.floor.size_y + tolerance - std::abs(c.y())) -
               d.vertex_radius;
  // Every box of the module (as FCL has it) lies within `radius` of c: it meets no box whose bounds are
  // farther from c than that.
  for (const PlacedBox& o : d.others) {
    if (gap <= 0) break;
    const Eigen::Vector3d outside = (o.lo - c).cwiseMax(c - o.hi).cwiseMax(0.0);
    gap = std::min(gap, outside.norm() - d.radius);
  }
  // Less a nanometre for the rounding of the poses it is applied to.
  return std::max(0.0, gap - 1e-9);
}

double WorldCollisionChecker::ModuleProbe::reach() const {
  const Data& d = *data_;
  // The boxes and vertices move with the spheres' centre: only its motion counts, and a turn about any axis
  // through the frame's origin moves it by at most its distance from the origin times the angle.
  return d.centre.norm();
}

struct WorldCollisionChecker::GroupProbe::Data {
  const Impl* impl = nullptr;
  std::vector<int> group;
  /// The group's boxes, module-major in `group` order and `boxes` order; placed anew at each check.
  std::vector<Tag> tags;
  mutable std::vector<PlacedBox> placed;
  /// Pairs of the group's boxes (indices into `tags`) of two modules whose frames are not held rigidly
  /// together by docks: only these move relative to each other.
  std::vector<std::pair<int, int>> moving_pairs;
  /// The boxes that stand still: obstacles, then the modules outside the group.
  std::vector<PlacedBox> still;
  /// A pair held rigidly together that collides: then it does at every state (found when the probe is made).
  std::optional<std::pair<Tag, Tag>> rigid_collision;
};

WorldCollisionChecker::GroupProbe::GroupProbe(std::unique_ptr<Data> data) : data_(std::move(data)) {}
WorldCollisionChecker::GroupProbe::GroupProbe(GroupProbe&&) noexcept = default;
WorldCollisionChecker::GroupProbe& WorldCollisionChecker::GroupProbe::operator=(GroupProbe&&) noexcept = default;
WorldCollisionChecker::GroupProbe::~GroupProbe() = default;

WorldCollisionChecker::GroupProbe WorldCollisionChecker::probeGroup(const WorldState& world,
                                                                    const std::vector<int>& group) {
  Impl& s = *impl_;
  std::vector<int> slot(world.modules.size(), -1);  // module -> place in `group`
  for (size_t k = 0; k < group.size(); ++k) {
    const int m = group[k];
    if (m < 0 || m >= world.size() || slot[static_cast<size_t>(m)] >= 0)
      throw std::invalid_argument("WorldCollisionChecker::probeGroup: module " + std::to_string(m) +
                                  (m < 0 || m >= world.size() ? " out of range (the world has " + std::to_string(world.size()) + " modules)"
                                                              : " given twice"));
    slot[static_cast<size_t>(m)] = static_cast<int>(k);
  }
  s.sync(world);
  auto d = std::make_unique<GroupProbe::Data>();
  d->impl = &s;
  d->group = group;
  const size_t per = s.boxes.size();
  // Frames held rigidly together: a dock joins the active module's C0 frame to the passive face's frame.
  std::vector<int> rigid(2 * group.size());
  for (size_t i = 0; i < rigid.size(); ++i) rigid[i] = static_cast<int>(i);
  const auto root = [&rigid](int i) {
    while (rigid[static_cast<size_t>(i)] != i) i = rigid[static_cast<size_t>(i)] = rigid[static_cast<size_t>(rigid[static_cast<size_t>(i)])];
    return i;
  };
  const int active_frame = s.spec.face(s.spec.activeFace()).frame;
  for (const Connection& c : world.connections) {
    const int ka = slot[static_cast<size_t>(c.active)], kp = slot[static_cast<size_t>(c.passive)];
    if (ka < 0 || kp < 0) continue;
    rigid[static_cast<size_t>(root(2 * ka + active_frame))] = root(2 * kp + s.spec.face(c.face).frame);
  }
  for (size_t k = 0; k < group.size(); ++k)
    for (size_t b = 0; b < per; ++b) d->tags.push_back(s.tags[static_cast<size_t>(group[k]) * per + b]);
  d->placed.resize(d->tags.size());
  for (size_t i = 0; i < d->tags.size(); ++i)
    d->placed[i] = placedBox(*s.objects[static_cast<size_t>(group[i / per]) * per + i % per], d->tags[i]);
  for (size_t i = 0; i < d->tags.size(); ++i)
    for (size_t j = i + 1; j < d->tags.size(); ++j) {
      const size_t ki = i / per, kj = j / per;
      if (ki == kj) continue;  // the two frames of one module
      const int fi = 2 * static_cast<int>(ki) + d->tags[i].frame, fj = 2 * static_cast<int>(kj) + d->tags[j].frame;
      if (root(fi) != root(fj)) {
        d->moving_pairs.emplace_back(static_cast<int>(i), static_cast<int>(j));
        continue;
      }
      if (!d->rigid_collision && collide(d->placed[i], d->placed[j]))
        d->rigid_collision = std::make_pair(d->placed[i].tag, d->placed[j].tag);
    }
  std::vector<char> in_group(world.modules.size(), 0);
  for (int m : group) in_group[static_cast<size_t>(m)] = 1;
  d->still = s.stillBoxes(in_group);
  return GroupProbe(std::move(d));
}

WorldCollisionResult WorldCollisionChecker::GroupProbe::check(const WorldState& world) const {
  const Data& d = *data_;
  const Impl& s = *d.impl;
  static const std::vector<int> kNone;
  WorldCollisionResult result;
  const double tolerance = WorldCollisionRequest{}.floor_tolerance;
  const size_t per = s.boxes.size();
  // As check(world, {.moving = group}): the floor, then the obstacles, then other modules' boxes.
  for (size_t k = 0; k < d.group.size(); ++k) {
    const WorldModule& wm = world.modules[static_cast<size_t>(d.group[k])];
    const auto T = s.framePoses(wm.T_world_module, wm.alpha);
    if (s.floorCheck(world, kNone, d.group[k], T, tolerance, result)) return result;
    for (size_t b = 0; b < per; ++b)
      placeAt(d.placed[k * per + b], T[static_cast<size_t>(s.boxes[b].frame)] * s.boxes[b].T_frame_box,
              0.5 * Eigen::Vector3d(s.boxes[b].shape->side));
  }
  for (const PlacedBox& q : d.still)  // obstacles first
    for (const PlacedBox& p : d.placed) {
      if (!collide(p, q)) continue;
      s.record(world, kNone, &p.tag, &q.tag, result);
      return result;
    }
  if (d.rigid_collision) {
    s.record(world, kNone, &d.rigid_collision->first, &d.rigid_collision->second, result);
    return result;
  }
  for (const auto& [i, j] : d.moving_pairs) {
    if (!collide(d.placed[static_cast<size_t>(i)], d.placed[static_cast<size_t>(j)])) continue;
    s.record(world, kNone, &d.placed[static_cast<size_t>(i)].tag, &d.placed[static_cast<size_t>(j)].tag, result);
    return result;
  }
  return result;
}

}  // namespace m2r::planner
