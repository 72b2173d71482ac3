#include "m2r/planner/world_collision.hpp"

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>

#include <algorithm>
#include <cmath>
#include <limits>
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

  std::vector<Tag> probe_tags;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> probe_objects;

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
    const std::vector<int>* ignore = nullptr;
    const std::vector<char>* ignored = nullptr;  ///< per world module: skip it (checkModuleAt)
    WorldCollisionResult* result = nullptr;
  };
  static bool collideCallback(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* cdata);
  bool floorCheck(const WorldState& world, const std::vector<int>& ignore, int module,
                  const std::array<Eigen::Isometry3d, 2>& T_frames, double tolerance, WorldCollisionResult& out) const;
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
                                             WorldCollisionResult& out) const {
  const double hx = 0.5 * floor.size_x + tolerance, hy = 0.5 * floor.size_y + tolerance;
  for (int f = 0; f < 2; ++f) {
    for (size_t i = 0; i < floor_points[f].size(); ++i) {
      const Eigen::Vector3d p = T_frames[f] * floor_points[f][i].first;
      const std::string& label = floor_points[f][i].second;
      if (p.z() < -tolerance) {
        out.collision = true;
        out.contact = WorldContact::BelowFloor;
        out.module = module >= 0 ? module : -1;
        out.what = moduleName(world, ignore, module) + (is_box_vertex[f][i] ? "." : " ") + label + " " +
                   millimetres(-p.z()) + " below the floor";
        return true;
      }
      if (is_box_vertex[f][i] && (std::abs(p.x()) > hx || std::abs(p.y()) > hy)) {
        out.collision = true;
        out.contact = WorldContact::OutsideFloor;
        out.module = module >= 0 ? module : -1;
        out.what = moduleName(world, ignore, module) + "." + label + " outside the floor";
        return true;
      }
    }
  }
  return false;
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
  s.probe_tags.reserve(s.boxes.size());
  for (const BoxGeometry& g : s.boxes) {
    s.probe_tags.push_back({kProbe, g.frame, g.box});
    s.probe_objects.push_back(std::make_unique<fcl::CollisionObjectd>(g.shape));
  }
  for (size_t i = 0; i < s.probe_objects.size(); ++i) s.probe_objects[i]->setUserData(&s.probe_tags[i]);
}

WorldCollisionChecker::~WorldCollisionChecker() = default;

// Narrow phase for one broadphase candidate pair; true stops the broadphase (a collision was found).
bool WorldCollisionChecker::Impl::collideCallback(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* cdata) {
  auto* d = static_cast<CallbackData*>(cdata);
  if (d->result->collision) return true;
  const Tag* t1 = static_cast<const Tag*>(o1->getUserData());
  const Tag* t2 = static_cast<const Tag*>(o2->getUserData());
  if (t1->module == t2->module && t1->module != kObstacle) return false;  // the two frames of one module
  for (const Tag* t : {t1, t2})
    if (t->module >= 0 && d->ignored && (*d->ignored)[t->module]) return false;
  fcl::CollisionRequestd req;
  fcl::CollisionResultd res;
  fcl::collide(o1, o2, req, res);
  if (!res.isCollision()) return false;
  // Name the world's module with the lower index first, then the probe, then an obstacle.
  auto rank = [](const Tag* t) {
    return t->module >= 0 ? t->module : t->module == kProbe ? std::numeric_limits<int>::max() - 1
                                                            : std::numeric_limits<int>::max();
  };
  const bool swap = rank(t1) > rank(t2);
  const Tag* a = swap ? t2 : t1;
  const Tag* b = swap ? t1 : t2;
  d->result->collision = true;
  if (b->module == kObstacle) {
    d->result->contact = WorldContact::Obstacle;
    d->result->module = std::max(a->module, -1);
    d->result->other = b->box;
  } else {
    d->result->contact = WorldContact::Modules;
    d->result->module = std::max(a->module, -1);
    d->result->other = std::max(b->module, -1);
  }
  d->result->what =
      d->impl->boxName(*d->world, *d->ignore, *a) + " and " + d->impl->boxName(*d->world, *d->ignore, *b);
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
  Impl::CallbackData cd{&s, &world, &kNone, nullptr, &result};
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
  Impl& s = *impl_;
  std::vector<char> ignored(world.modules.size(), 0);
  for (int m : ignore) {
    if (m < 0 || m >= world.size())
      throw std::invalid_argument("WorldCollisionChecker::checkModuleAt: ignored module " + std::to_string(m) +
                                  " out of range (the world has " + std::to_string(world.size()) + " modules)");
    ignored[m] = 1;
  }
  s.sync(world);
  WorldCollisionResult result;
  const auto T = s.framePoses(T_world_module, alpha);
  if (s.floorCheck(world, ignore, kProbe, T, WorldCollisionRequest{}.floor_tolerance, result)) return result;
  for (size_t b = 0; b < s.boxes.size(); ++b) s.place(*s.probe_objects[b], s.boxes[b], T);
  Impl::CallbackData cd{&s, &world, &ignore, &ignored, &result};
  for (size_t b = 0; b < s.probe_objects.size() && !result.collision; ++b)
    s.obstacle_manager.collide(s.probe_objects[b].get(), &cd, Impl::collideCallback);
  for (size_t b = 0; b < s.probe_objects.size() && !result.collision; ++b)
    s.manager.collide(s.probe_objects[b].get(), &cd, Impl::collideCallback);
  return result;
}

}  // namespace m2r::planner
