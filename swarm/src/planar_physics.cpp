// The planar physics (planar_physics.hpp; docs/swarm.md, "Planar physics"): Box2D 2.4 bodies on the floor
// seen from above, one per connected component of the world (a free module or a docked assembly).
//
// Units. Box2D is tuned for moving objects of 0.1 to 10 of its length units and has fixed tolerances in those
// units (linear slop 0.005, polygon skin 0.01, broad-phase margin 0.1). A 0.1 m module in metres would rest
// 1.5 cm away from what it touches; so Box2D works here in units of 1 / kScale m (5 cm): the skin becomes
// 0.5 mm, the slop 0.25 mm. Mass stays kg and time s, so a force of F N is F * kScale in Box2D and a torque
// of T N m is T * kScale^2. Everything outside this file is SI.
#include "m2r/swarm/planar_physics.hpp"

#include <box2d/box2d.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <string>

#include "m2r/dynamics/contact_statics.hpp"
#include "m2r/dynamics/model.hpp"
#include "m2r/planner/floor_docking.hpp"
#include "m2r/topology/docking.hpp"
#include "m2r/topology/kinematic_tree.hpp"
#include "m2r/topology/errors.hpp"
#include "m2r/topology/se3.hpp"
#include "module_frames.hpp"

namespace m2r::swarm {
namespace {

using planner::Obstacle;
using planner::WorldModule;

constexpr double kScale = 20.0;      // Box2D length units per metre
constexpr double kGravity = 9.81;    // m/s^2, along -z (docs/conventions.md)
constexpr double kWallThickness = 0.2;  // m: the static boxes just outside the floor's edges
// Box2D holds positions in floats. Within 2^15 of its units of the origin (kMaxCoordinate = 1638.4 m) a float
// rounds to within 2^-9 units = 0.1 mm, well under the 0.25 mm slop; a floor, obstacle or pose farther out is
// refused (docs/swarm.md, "Planar physics").
constexpr double kMaxCoordinate = 32768.0 / kScale;  // m
// The sensor grid's cells: kCell, grown so that a grid has at most a bounded number of cells.
constexpr double kCell = 0.25;  // m

// What a fixture belongs to, in its user data: (index << 2) | kind.
enum FixtureKind : std::uintptr_t { kModule = 1, kObstacle = 2, kWall = 3 };
std::uintptr_t fixtureTag(FixtureKind kind, int index) {
  return (static_cast<std::uintptr_t>(index) << 2) | static_cast<std::uintptr_t>(kind);
}
FixtureKind tagKind(std::uintptr_t tag) { return static_cast<FixtureKind>(tag & 3u); }
int tagIndex(std::uintptr_t tag) { return static_cast<int>(tag >> 2); }

b2Vec2 toB2(const Eigen::Vector2d& p) {
  return b2Vec2(static_cast<float>(p.x() * kScale), static_cast<float>(p.y() * kScale));
}
Eigen::Vector2d fromB2(const b2Vec2& p) { return Eigen::Vector2d(p.x / kScale, p.y / kScale); }

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// The planar frame (x, y, yaw) as a 3-D pose on the floor plane.
Eigen::Isometry3d planarPose(double x, double y, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, 0.0);
  return T;
}

// planner::uprightPose with the rest height computed once (that function rests a module on each call); the
// same arithmetic, so the same bits (tested).
Eigen::Isometry3d uprightPoseAt(double z_upright, double x, double y, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, z_upright);
  return T;
}

// Convex hull (Andrew's monotone chain), counter-clockwise, collinear points dropped.
std::vector<Eigen::Vector2d> convexHull(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (p.size() < 3) return p;
  std::vector<Eigen::Vector2d> h(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross2(h[k - 1] - h[k - 2], p[i] - h[k - 2]) <= 1e-14) --k;
    h[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross2(h[k - 1] - h[k - 2], p[i] - h[k - 2]) <= 1e-14) --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);
  return h;
}

double polygonArea(const std::vector<Eigen::Vector2d>& h) {
  double a = 0;
  for (size_t i = 0; i < h.size(); ++i) a += cross2(h[i], h[(i + 1) % h.size()]);
  return 0.5 * a;
}

bool insideConvex(const std::vector<Eigen::Vector2d>& h, const Eigen::Vector2d& q) {
  for (size_t i = 0; i < h.size(); ++i)
    if (cross2(h[(i + 1) % h.size()] - h[i], q - h[i]) < 0) return false;
  return true;
}

// Box2D welds vertices closer than 0.5 * b2_linearSlop and needs a hull of 3..8 vertices with some area.
bool usablePolygon(const std::vector<Eigen::Vector2d>& h) {
  return h.size() >= 3 && h.size() <= static_cast<size_t>(b2_maxPolygonVertices) &&
         polygonArea(h) * kScale * kScale > 4.0 * b2_linearSlop * b2_linearSlop;
}

// The eight corners of a box, projected on the floor, in the frame T_x_frame maps into.
void projectBox(const Box& box, const Eigen::Isometry3d& T_x_frame, std::vector<Eigen::Vector2d>& out) {
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d s((c & 1) ? 0.5 : -0.5, (c & 2) ? 0.5 : -0.5, (c & 4) ? 0.5 : -0.5);
    out.push_back((T_x_frame * (box.center + s.cwiseProduct(box.size))).head<2>());
  }
}

struct RayClosest : b2RayCastCallback {
  int ignore = -1;
  bool hit = false;
  float fraction = 1.0f;
  std::uintptr_t tag = 0;
  float ReportFixture(b2Fixture* fixture, const b2Vec2&, const b2Vec2&, float f) override {
    const std::uintptr_t t = fixture->GetUserData().pointer;
    if (tagKind(t) == kModule && tagIndex(t) == ignore) return -1.0f;
    // Equal fractions: keep the smaller tag, so that the answer does not depend on the tree's order.
    if (!hit || f < fraction || (f == fraction && t < tag)) {
      hit = true;
      fraction = f;
      tag = t;
    }
    return f;
  }
};

struct ModulesInBox : b2QueryCallback {
  std::vector<int>* out = nullptr;
  bool ReportFixture(b2Fixture* fixture) override {
    const std::uintptr_t t = fixture->GetUserData().pointer;
    if (tagKind(t) == kModule) out->push_back(tagIndex(t));
    return true;
  }
};

// The sensor queries' spatial index: every fixture's polygon in world coordinates (m), binned on a uniform
// grid over the floor and its walls, rebuilt on the first query after the world changed. A ray walks the
// cells it crosses in order (Amanatides and Woo) and stops at the first cell that ends beyond its nearest
// hit, so a 2 m ray in a crowd tests a handful of polygons; Box2D's own b2World::RayCast descends its
// dynamic tree of fattened boxes and was the cost of a step (docs/performance.md, "Swarm: planar physics").
// The polygons are the fixtures' own vertices under the bodies' own transforms: the same shapes Box2D
// collides (b2World::RayCast stays as the reference, PlanarPhysicsOptions::query_grid = false; tested equal).
struct QueryGrid {
  struct Item {
    std::uintptr_t tag = 0;
    int first = 0, count = 0;  // into verts / normals
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // bounding circle, for a quick miss
    double radius = 0;
  };
  double x0 = 0, y0 = 0, cell = kCell;
  int nx = 1, ny = 1;
  std::vector<Item> items;
  std::vector<Eigen::Vector2d> verts, normals;
  // A cell's entry: the item's bounding circle and tag copied in, so that a ray walking the cells reads one
  // contiguous array and touches an item's vertices only when it passes through the circle.
  struct Entry {
    double cx = 0, cy = 0, radius = 0;
    std::uintptr_t tag = 0;
    int item = 0;
  };
  std::vector<int> start;    // cell -> entries (CSR)
  std::vector<Entry> list;
  std::vector<Eigen::Vector2d> origin;         // module frame origins on the floor
  std::vector<int> origin_start, origin_list;  // cell -> modules by origin (CSR)

  // The cell column / row of a coordinate, clamped to the grid (in double: a far coordinate or an infinite
  // one is no int).
  int cx(double x) const { return static_cast<int>(std::clamp(std::floor((x - x0) / cell), 0.0, nx - 1.0)); }
  int cy(double y) const { return static_cast<int>(std::clamp(std::floor((y - y0) / cell), 0.0, ny - 1.0)); }

  // The grid over the rectangle lo..hi: cells of kCell, or larger so that there are at most max_cells.
  void frame(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double max_cells) {
    const double w = std::max(hi.x() - lo.x(), kCell), h = std::max(hi.y() - lo.y(), kCell);
    cell = std::max(kCell, std::sqrt(w * h / max_cells));
    for (;;) {
      const double fx = std::ceil(w / cell), fy = std::ceil(h / cell);
      if (fx * fy <= max_cells) {
        nx = std::max(1, static_cast<int>(fx));
        ny = std::max(1, static_cast<int>(fy));
        break;
      }
      cell *= 1.25;
    }
    x0 = lo.x();
    y0 = lo.y();
  }
  // The items binned by their vertices' bounding boxes, in item order within each cell.
  void bin() {
    const size_t cells = static_cast<size_t>(nx) * static_cast<size_t>(ny);
    std::vector<Eigen::Vector4i> span(items.size());  // cell range of each item: x0, x1, y0, y1
    for (size_t k = 0; k < items.size(); ++k) {
      const Item& it = items[k];
      Eigen::Vector2d lo = verts[static_cast<size_t>(it.first)], hi = lo;
      for (int i = 1; i < it.count; ++i) {
        lo = lo.cwiseMin(verts[static_cast<size_t>(it.first + i)]);
        hi = hi.cwiseMax(verts[static_cast<size_t>(it.first + i)]);
      }
      span[k] = Eigen::Vector4i(cx(lo.x()), cx(hi.x()), cy(lo.y()), cy(hi.y()));
    }
    start.assign(cells + 1, 0);
    for (const auto& sp : span)
      for (int y = sp[2]; y <= sp[3]; ++y)
        for (int x = sp[0]; x <= sp[1]; ++x) ++start[static_cast<size_t>(y) * static_cast<size_t>(nx) + static_cast<size_t>(x) + 1];
    for (size_t c = 0; c < cells; ++c) start[c + 1] += start[c];
    list.assign(static_cast<size_t>(start[cells]), Entry{});
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (size_t k = 0; k < span.size(); ++k) {
      const Item& it = items[k];
      const Entry e{it.centre.x(), it.centre.y(), it.radius, it.tag, static_cast<int>(k)};
      for (int y = span[k][2]; y <= span[k][3]; ++y)
        for (int x = span[k][0]; x <= span[k][1]; ++x)
          list[static_cast<size_t>(fill[static_cast<size_t>(y) * static_cast<size_t>(nx) + static_cast<size_t>(x)]++)] = e;
    }
  }
  // Adds a fixture's polygon (Box2D units under xf) as an item; returns its bounding box (m).
  std::pair<Eigen::Vector2d, Eigen::Vector2d> add(b2Fixture* f, const b2Transform& xf) {
    const auto* poly = static_cast<const b2PolygonShape*>(f->GetShape());
    Item it;
    it.tag = f->GetUserData().pointer;
    it.first = static_cast<int>(verts.size());
    it.count = poly->m_count;
    Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
    for (int i = 0; i < poly->m_count; ++i) {
      const Eigen::Vector2d v = fromB2(b2Mul(xf, poly->m_vertices[i]));
      const b2Vec2 n = b2Mul(xf.q, poly->m_normals[i]);
      verts.push_back(v);
      normals.emplace_back(n.x, n.y);
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    it.centre = 0.5 * (lo + hi);
    it.radius = 0.5 * (hi - lo).norm() + 1e-9;
    items.push_back(it);
    return {lo, hi};
  }
  void clear() {
    items.clear();
    verts.clear();
    normals.clear();
  }
  // The nearest item the ray p + t u, 0 <= t <= max_range, enters (ties: the smaller tag) if nearer than
  // `best` (or as near with a smaller tag): updates best and best_tag.
  void walk(const Eigen::Vector2d& p, const Eigen::Vector2d& u, double max_range, int ignore, double& best,
            std::uintptr_t& best_tag) const;

  // Cyrus-Beck: the entry distance of the ray into the convex polygon within [0, t_max], or -1 (also when
  // the origin is inside, as Box2D's polygon ray cast).
  static bool nearCircle(const Entry& e, const Eigen::Vector2d& p, const Eigen::Vector2d& u, double t_max) {
    const double wx = e.cx - p.x(), wy = e.cy - p.y();
    const double along = wx * u.x() + wy * u.y(), across = u.x() * wy - u.y() * wx;
    return std::abs(across) <= e.radius && along >= -e.radius && along <= t_max + e.radius;
  }
  double cast(const Item& it, const Eigen::Vector2d& p, const Eigen::Vector2d& u, double t_max) const {
    double lo = 0, hi = t_max;
    bool entered = false;
    for (int i = 0; i < it.count; ++i) {
      const Eigen::Vector2d& n = normals[static_cast<size_t>(it.first + i)];
      const double num = n.dot(verts[static_cast<size_t>(it.first + i)] - p), den = n.dot(u);
      if (den == 0) {
        if (num < 0) return -1;
      } else if (den < 0 && num < lo * den) {
        lo = num / den;
        entered = true;
      } else if (den > 0 && num < hi * den) {
        hi = num / den;
      }
      if (hi < lo) return -1;
    }
    return entered ? lo : -1;
  }
};

class PlanarPhysics final : public Physics {
 public:
  PlanarPhysics(const planner::WorldState& world, const PlanarPhysicsOptions& options);
  ~PlanarPhysics() override = default;

  const char* name() const override { return "planar"; }
  int moduleCount() const override { return world_.size(); }

  void setWheels(int module, const WheelCommand& command) override {
    if (!std::isfinite(command.left) || !std::isfinite(command.right))
      throw std::invalid_argument("planar physics: wheel command of module " + std::to_string(module) +
                                  " is not finite");
    state(module).command = command;
  }
  void setJointTarget(int module, double alpha) override;
  void lock(const Connection& connection) override;
  void release(int active) override;
  void kill(int module) override;
  void step(double dt) override;
  double time() const override { return time_; }

  Eigen::Isometry3d T_world_module(int module) const override;
  double alpha(int module) const override { return world_.modules[checked(module)].alpha; }
  MotorState motorState(int module) const override { return modules_[checked(module)].motor; }
  double speed(int module) const override;
  std::vector<Connection> connections() const override { return world_.connections; }
  planner::WorldState worldState() const override;

  RayHit rayCast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double max_range,
                 int ignore) const override;
  std::vector<int> modulesNear(const Eigen::Vector2d& xy, double radius) const override;
  bool activeFaceContact(int module, double travel) const override;

 private:
  struct ModuleState {
    int group = -1;
    Eigen::Isometry3d T_body_module = Eigen::Isometry3d::Identity();  ///< in its group's body frame
    double target = 0;        ///< motor angle target, rad
    MotorState motor = MotorState::Idle;
    WheelCommand command;
    double rim_left = 0, rim_right = 0;  ///< m/s, the wheel motors' rim speeds
    bool dead = false;
  };
  // A body group: a connected component of the world, one Box2D body.
  struct Group {
    std::vector<int> modules;     ///< ascending global indices
    b2Body* body = nullptr;
    /// To the ground: a b2MotorJoint (the wheels) for a driven group, a b2FrictionJoint (the frames) otherwise.
    b2Joint* joint = nullptr;
    bool driven = false;          ///< a free module standing on its wheels: the differential drive
    double mass = 0;              ///< kg
    double inertia = 0;           ///< kg m^2 about the vertical axis through the COM
    Eigen::Vector2d com = Eigen::Vector2d::Zero();  ///< m, body frame
    std::unique_ptr<dynamics::Model> model;  ///< the component's model for the floor statics (built on use)
    std::unique_ptr<dynamics::ContactStaticsData> statics;
  };

  size_t checked(int module) const {
    if (module < 0 || module >= world_.size())
      throw std::invalid_argument("planar physics: module index " + std::to_string(module) + " outside 0.." +
                                  std::to_string(world_.size() - 1));
    return static_cast<size_t>(module);
  }
  ModuleState& state(int module) { return modules_[checked(module)]; }
  Eigen::Isometry3d T_world_body(const Group& g) const {
    const b2Vec2& p = g.body->GetPosition();
    return planarPose(p.x / kScale, p.y / kScale, static_cast<double>(g.body->GetAngle()));
  }
  Eigen::Isometry3d T_module_frame(const WorldModule& m, int frame) const {
    return frame == 0 ? Eigen::Isometry3d::Identity()
                      : expRevolute(spec_->joint.axis, spec_->joint.point, m.alpha);
  }
  bool onWheels(const Eigen::Isometry3d& T) const {
    return planner::isUpright(T, 1e-6) && std::abs(T.translation().z() - z_upright_) <= 1e-6;
  }

  void syncPoses(const Group& g);  // world_'s T_world_module of the group's modules from the body
  std::unique_ptr<Group> makeGroup(std::vector<int> modules, const Eigen::Vector2d& v, double w);
  void buildFixtures(Group& g);
  void destroyGroup(Group& g);
  void renumber();
  void stepJoints(Group& g, double dt);
  void driveWheels(Group& g, double dt);
  void changed() { grid_valid_.store(false, std::memory_order_release); }
  const QueryGrid& grid() const;
  void buildGrid() const;
  RayHit rayCastBox2d(const Eigen::Vector2d& o, const Eigen::Vector2d& u, double max_range, int ignore) const;

  std::shared_ptr<const ModuleSpec> spec_;
  PlanarPhysicsOptions options_;
  planner::WorldState world_;  ///< ids, alphas, docks; module poses as of the last syncPoses()
  std::vector<ModuleState> modules_;
  std::vector<std::unique_ptr<Group>> groups_;  ///< in order of their smallest module
  std::unique_ptr<b2World> b2_;
  b2Body* ground_ = nullptr;
  double time_ = 0;
  double z_upright_ = 0;          ///< m: frame-0 height of a module on its wheels
  int left_wheel_ = -1, right_wheel_ = -1;  ///< driven contacts (wheels.contacts), -1: the module cannot drive
  double track_ = 0;              ///< m: between the driven contacts
  Eigen::Vector2d axle_ = Eigen::Vector2d::Zero();  ///< m: their midpoint on the floor, module frame
  double reach_ = 0;              ///< m: farthest box corner from a module's origin
  double face_half_width_ = 0;    ///< m: C0's half-width along its x axis
  mutable std::mutex grid_mutex_;
  mutable std::atomic<bool> grid_valid_{false};
  mutable QueryGrid grid_;         ///< the modules' fixtures and origins
  mutable QueryGrid ground_grid_;  ///< the walls and obstacles, built on the first query
  /// m: a rectangle no wall or obstacle reaches into (the floor without obstacles; else empty)
  Eigen::Vector2d free_lo_ = Eigen::Vector2d::Zero(), free_hi_ = Eigen::Vector2d::Zero();
};

PlanarPhysics::PlanarPhysics(const planner::WorldState& world, const PlanarPhysicsOptions& options)
    : spec_(world.spec), options_(options), world_(world) {
  if (!spec_) throw std::invalid_argument("makePlanarPhysics: the world has no module spec");
  if (options.velocity_iterations < 1 || options.position_iterations < 0)
    throw std::invalid_argument("makePlanarPhysics: solver iterations must be positive");
  const ModuleSpec& spec = *spec_;
  z_upright_ = planner::uprightPose(spec, Pose2::Zero()).translation().z();
  // The two driven wheels, left (smaller x: the module faces +y) then right.
  std::vector<int> driven;
  for (size_t k = 0; k < spec.wheels.contacts.size(); ++k)
    if (spec.wheels.contacts[k].driven) driven.push_back(static_cast<int>(k));
  if (driven.size() == 2 && spec.wheels.frame == 0) {
    const bool swap = spec.wheels.contacts[driven[0]].point.x() > spec.wheels.contacts[driven[1]].point.x();
    left_wheel_ = driven[swap ? 1 : 0];
    right_wheel_ = driven[swap ? 0 : 1];
    const Eigen::Vector3d& pl = spec.wheels.contacts[static_cast<size_t>(left_wheel_)].point;
    const Eigen::Vector3d& pr = spec.wheels.contacts[static_cast<size_t>(right_wheel_)].point;
    track_ = spec.wheels.track;  // the kinematic track of the module file (= the driven contacts' spacing)
    axle_ = 0.5 * (pl + pr).head<2>();
    if (!(track_ > 0)) left_wheel_ = right_wheel_ = -1;
  }
  for (const FrameSpec& f : spec.frames)
    for (const Box& b : f.boxes) reach_ = std::max(reach_, b.center.norm() + 0.5 * b.size.norm());
  // C0's width: the extent along the face's x axis of the box of its frame whose surface holds the face centre.
  const FaceSpec& c0 = spec.face(spec.activeFace());
  face_half_width_ = 0.4 * spec.edge;
  for (const Box& b : spec.frames[static_cast<size_t>(c0.frame)].boxes) {
    const Eigen::Vector3d d = (c0.T_frame_face.translation() - b.center).cwiseAbs() - 0.5 * b.size;
    if (d.maxCoeff() > 1e-6 || d.maxCoeff() < -1e-6) continue;
    face_half_width_ = 0.5 * c0.T_frame_face.linear().col(0).cwiseAbs().dot(b.size);
  }

  // Box2D's float positions: a floor, obstacle or module beyond kMaxCoordinate from the origin is refused.
  auto far = [](double extent) { return !(extent <= kMaxCoordinate); };  // NaN too
  const auto fmt = [](double v) {
    std::ostringstream os;
    os << v;
    return os.str();
  };
  const std::string limit = " (Box2D holds positions in floats, to within 0.1 mm up to " + fmt(kMaxCoordinate) +
                            " m from the origin)";
  if (far(0.5 * world.floor.size_x + kWallThickness) || far(0.5 * world.floor.size_y + kWallThickness))
    throw InputError("planar physics: a floor of " + fmt(world.floor.size_x) + " x " + fmt(world.floor.size_y) +
                     " m reaches beyond " + fmt(kMaxCoordinate) + " m" + limit);
  for (size_t k = 0; k < world.obstacles.size(); ++k) {
    const Obstacle& o = world.obstacles[k];
    if (far(o.center.head<2>().cwiseAbs().maxCoeff() + 0.5 * o.size.head<2>().norm()))
      throw InputError("planar physics: obstacle " + std::to_string(k) + " at (" + fmt(o.center.x()) + ", " +
                       fmt(o.center.y()) + ") m reaches beyond " + fmt(kMaxCoordinate) + " m" + limit);
  }
  for (const WorldModule& m : world.modules) {
    const Eigen::Vector3d& t = m.T_world_module.translation();
    if (far(t.head<2>().cwiseAbs().maxCoeff() + reach_))
      throw InputError("planar physics: module '" + m.id + "' at (" + fmt(t.x()) + ", " + fmt(t.y()) +
                       ") m reaches beyond " + fmt(kMaxCoordinate) + " m" + limit);
  }

  b2_ = std::make_unique<b2World>(b2Vec2(0.0f, 0.0f));
  b2_->SetContinuousPhysics(false);  // 1.5 mm per 10 ms step at full speed: far from tunnelling a 0.1 m module
  b2_->SetAllowSleeping(true);
  b2_->SetAutoClearForces(false);  // no forces are applied (the wheels and frames are joints)
  b2BodyDef ground_def;
  // Kinematic (and never moved) rather than static: Box2D does not grow islands across static bodies, so with
  // a static ground every module would be an island of its own, and Box2D's per-island overhead (three
  // gettimeofday timers among it) was a quarter of a step; through a kinematic ground every body that has
  // a drive or friction joint shares one island. The cost: bodies sleep only when all of them are at rest.
  ground_def.type = b2_kinematicBody;
  ground_ = b2_->CreateBody(&ground_def);
  const double sx = world.floor.size_x, sy = world.floor.size_y, t = kWallThickness;
  const Eigen::Vector4d walls[4] = {{-0.5 * sx - 0.5 * t, 0, 0.5 * t, 0.5 * sy + t},
                                    {0.5 * sx + 0.5 * t, 0, 0.5 * t, 0.5 * sy + t},
                                    {0, -0.5 * sy - 0.5 * t, 0.5 * sx + t, 0.5 * t},
                                    {0, 0.5 * sy + 0.5 * t, 0.5 * sx + t, 0.5 * t}};
  for (int k = 0; k < 4; ++k) {
    b2PolygonShape box;
    box.SetAsBox(static_cast<float>(walls[k][2] * kScale), static_cast<float>(walls[k][3] * kScale),
                 toB2(walls[k].head<2>()), 0.0f);
    b2FixtureDef fd;
    fd.shape = &box;
    fd.friction = static_cast<float>(spec.frame_friction);
    fd.userData.pointer = fixtureTag(kWall, k);
    ground_->CreateFixture(&fd);
  }
  if (world.obstacles.empty()) {  // 1 mm in from the walls' faces, beyond their fixtures' float rounding
    free_hi_ = Eigen::Vector2d(0.5 * sx - 1e-3, 0.5 * sy - 1e-3);
    free_lo_ = -free_hi_;
  }
  for (size_t k = 0; k < world.obstacles.size(); ++k) {
    const Obstacle& o = world.obstacles[k];
    b2PolygonShape box;
    box.SetAsBox(static_cast<float>(0.5 * o.size.x() * kScale), static_cast<float>(0.5 * o.size.y() * kScale),
                 toB2(o.center.head<2>()), static_cast<float>(o.yaw));
    b2FixtureDef fd;
    fd.shape = &box;
    fd.friction = static_cast<float>(spec.frame_friction);
    fd.userData.pointer = fixtureTag(kObstacle, static_cast<int>(k));
    ground_->CreateFixture(&fd);
  }

  modules_.resize(world_.modules.size());
  for (size_t i = 0; i < modules_.size(); ++i) {
    const double a = world_.modules[i].alpha;
    modules_[i].target = std::clamp(a, spec.joint.lower, spec.joint.upper);
  }
  for (std::vector<int>& comp : planner::components(world_))
    groups_.push_back(makeGroup(std::move(comp), Eigen::Vector2d::Zero(), 0.0));
  renumber();
}

void PlanarPhysics::renumber() {
  for (size_t g = 0; g < groups_.size(); ++g)
    for (int m : groups_[g]->modules) modules_[static_cast<size_t>(m)].group = static_cast<int>(g);
}

void PlanarPhysics::syncPoses(const Group& g) {
  for (int m : g.modules) world_.modules[static_cast<size_t>(m)].T_world_module = T_world_module(m);
}

// A group's body from world_'s module poses: the body frame is the floor pose of its first module, the
// velocity (m/s, rad/s) that of its COM.
std::unique_ptr<PlanarPhysics::Group> PlanarPhysics::makeGroup(std::vector<int> modules, const Eigen::Vector2d& v,
                                                               double w) {
  auto g = std::make_unique<Group>();
  g->modules = std::move(modules);
  const int first = g->modules.front();
  const Eigen::Isometry3d& T_first = world_.modules[static_cast<size_t>(first)].T_world_module;
  const Pose2 p = planner::floorPose(T_first);
  g->driven = g->modules.size() == 1 && left_wheel_ >= 0 && onWheels(T_first);
  b2BodyDef def;
  def.type = b2_dynamicBody;
  def.position = toB2(p.head<2>());
  def.angle = static_cast<float>(p.z());
  def.allowSleep = true;
  g->body = b2_->CreateBody(&def);
  // The body frame as Box2D holds it (floats), so that T_world_body * T_body_module gives back the pose.
  const Eigen::Isometry3d T_body_world = T_world_body(*g).inverse();
  for (int m : g->modules) {
    ModuleState& s = modules_[static_cast<size_t>(m)];
    if (!g->driven) s.rim_left = s.rim_right = 0;  // its wheels do not drive in an assembly
    s.T_body_module = g->driven ? uprightPoseAt(z_upright_, 0, 0, 0)
                                : T_body_world * world_.modules[static_cast<size_t>(m)].T_world_module;
  }
  buildFixtures(*g);
  g->body->SetLinearVelocity(b2Vec2(static_cast<float>(v.x() * kScale), static_cast<float>(v.y() * kScale)));
  g->body->SetAngularVelocity(static_cast<float>(w));
  return g;
}

// Fixtures, mass and (for a group that does not drive) the friction joint to the ground, from the modules'
// T_body_module and angles.
void PlanarPhysics::buildFixtures(Group& g) {
  const ModuleSpec& spec = *spec_;
  if (g.joint) {
    b2_->DestroyJoint(g.joint);
    g.joint = nullptr;
  }
  for (b2Fixture* f = g.body->GetFixtureList(); f;) {
    b2Fixture* next = f->GetNext();
    g.body->DestroyFixture(f);
    f = next;
  }
  double mass = 0;
  Eigen::Vector2d mc = Eigen::Vector2d::Zero();
  double izz = 0;
  std::vector<std::vector<Eigen::Vector2d>> polygons;
  std::vector<Eigen::Vector2d> points;
  for (int m : g.modules) {
    const WorldModule& wm = world_.modules[static_cast<size_t>(m)];
    const Eigen::Isometry3d& T_body_module = modules_[static_cast<size_t>(m)].T_body_module;
    // One fixture per module: the convex hull of its boxes' floor projections; one per box if that hull has
    // more vertices than Box2D takes.
    points.clear();
    std::vector<std::vector<Eigen::Vector2d>> per_box;
    for (int fr = 0; fr < 2; ++fr) {
      const FrameSpec& frame = spec.frames[static_cast<size_t>(fr)];
      const Eigen::Isometry3d T_body_frame = T_body_module * T_module_frame(wm, fr);
      for (const Box& b : frame.boxes) {
        std::vector<Eigen::Vector2d> bp;
        projectBox(b, T_body_frame, bp);
        points.insert(points.end(), bp.begin(), bp.end());
        per_box.push_back(convexHull(std::move(bp)));
      }
      const Eigen::Vector3d c = T_body_frame * frame.com;
      mass += frame.mass;
      mc += frame.mass * c.head<2>();
      izz += (T_body_frame.linear() * frame.inertia * T_body_frame.linear().transpose())(2, 2) +
             frame.mass * c.head<2>().squaredNorm();  // about the body origin for now
    }
    std::vector<Eigen::Vector2d> hull = convexHull(points);
    const size_t first_polygon = polygons.size();
    if (usablePolygon(hull)) {
      polygons.push_back(std::move(hull));
    } else {
      for (auto& h : per_box)
        if (usablePolygon(h)) polygons.push_back(std::move(h));
    }
    for (size_t k = first_polygon; k < polygons.size(); ++k) {
      b2Vec2 v[b2_maxPolygonVertices];
      for (size_t i = 0; i < polygons[k].size(); ++i) v[i] = toB2(polygons[k][i]);
      b2PolygonShape shape;
      shape.Set(v, static_cast<int32>(polygons[k].size()));
      b2FixtureDef fd;
      fd.shape = &shape;
      fd.density = 0.0f;  // the mass is set below from the module file
      fd.friction = static_cast<float>(spec.frame_friction);
      fd.restitution = 0.0f;
      fd.userData.pointer = fixtureTag(kModule, m);
      g.body->CreateFixture(&fd);
    }
  }
  g.mass = mass;
  g.com = mc / mass;
  g.inertia = izz - mass * g.com.squaredNorm();
  b2MassData md;
  md.mass = static_cast<float>(mass);
  md.center = toB2(g.com);
  md.I = static_cast<float>(izz * kScale * kScale);
  g.body->SetMassData(&md);
  if (!g.driven) {
    // Coulomb friction of the frames on the floor: at most frame_friction * m g against sliding, and
    // frame_friction * m g * r against turning, r the mean distance of the footprint from the COM (uniform
    // pressure), sampled on a grid over each polygon.
    double sum = 0;
    int count = 0;
    for (const auto& h : polygons) {
      Eigen::Vector2d lo = h[0], hi = h[0];
      for (const auto& q : h) {
        lo = lo.cwiseMin(q);
        hi = hi.cwiseMax(q);
      }
      constexpr int kGrid = 6;
      for (int i = 0; i < kGrid; ++i)
        for (int j = 0; j < kGrid; ++j) {
          const Eigen::Vector2d q = lo + Eigen::Vector2d((i + 0.5) / kGrid, (j + 0.5) / kGrid).cwiseProduct(hi - lo);
          if (!insideConvex(h, q)) continue;
          sum += (q - g.com).norm();
          ++count;
        }
    }
    const double r = count > 0 ? sum / count : 0.25 * spec.edge;
    const double max_force = spec.frame_friction * mass * kGravity;
    b2FrictionJointDef jd;
    jd.Initialize(ground_, g.body, g.body->GetWorldCenter());
    jd.maxForce = static_cast<float>(max_force * kScale);
    jd.maxTorque = static_cast<float>(max_force * r * kScale * kScale);
    jd.collideConnected = true;  // the ground carries the walls and obstacles
    g.joint = b2_->CreateJoint(&jd);
  } else {
    const double n = static_cast<double>(spec.wheels.contacts.size());
    const double max_force = spec.wheels.friction * mass * kGravity * 2.0 / n;
    b2MotorJointDef jd;
    jd.Initialize(ground_, g.body);  // target: the pose it stands in
    jd.maxForce = static_cast<float>(max_force * kScale);
    jd.maxTorque = static_cast<float>(spec.wheels.friction * mass * kGravity / n * track_ * kScale * kScale);
    jd.correctionFactor = 1.0f;
    jd.collideConnected = true;
    g.joint = b2_->CreateJoint(&jd);
  }
}

void PlanarPhysics::destroyGroup(Group& g) {
  if (g.joint) b2_->DestroyJoint(g.joint);
  b2_->DestroyBody(g.body);
  g.joint = nullptr;
  g.body = nullptr;
}

Eigen::Isometry3d PlanarPhysics::T_world_module(int module) const {
  const ModuleState& s = modules_[checked(module)];
  const Group& g = *groups_[static_cast<size_t>(s.group)];
  if (g.driven) {
    const b2Vec2& p = g.body->GetPosition();
    return uprightPoseAt(z_upright_, p.x / kScale, p.y / kScale, static_cast<double>(g.body->GetAngle()));
  }
  return T_world_body(g) * s.T_body_module;
}

double PlanarPhysics::speed(int module) const {
  const ModuleState& s = modules_[checked(module)];
  const Group& g = *groups_[static_cast<size_t>(s.group)];
  const Eigen::Vector2d origin = T_world_module(module).translation().head<2>();
  return fromB2(g.body->GetLinearVelocityFromWorldPoint(toB2(origin))).norm();
}

planner::WorldState PlanarPhysics::worldState() const {
  planner::WorldState w = world_;
  for (int i = 0; i < w.size(); ++i) w.modules[static_cast<size_t>(i)].T_world_module = T_world_module(i);
  return w;
}

void PlanarPhysics::setJointTarget(int module, double alpha) {
  ModuleState& s = state(module);
  if (s.dead) return;
  if (!std::isfinite(alpha))
    throw std::invalid_argument("planar physics: joint target of module " + std::to_string(module) +
                                " is not finite");
  s.target = std::clamp(alpha, spec_->joint.lower, spec_->joint.upper);
}

void PlanarPhysics::kill(int module) {
  ModuleState& s = state(module);
  s.dead = true;
  s.target = world_.modules[static_cast<size_t>(module)].alpha;
  s.motor = MotorState::Idle;
  s.rim_left = s.rim_right = 0;
}

void PlanarPhysics::lock(const Connection& c) {
  const ModuleSpec& spec = *spec_;
  changed();
  checked(c.active);
  checked(c.passive);
  if (c.active == c.passive) throw std::invalid_argument("planar physics: lock of module " + std::to_string(c.active) + " onto itself");
  if (c.face < 0 || c.face >= static_cast<int>(spec.faces.size()) || spec.face(c.face).role != FaceRole::Passive)
    throw std::invalid_argument("planar physics: lock onto face " + std::to_string(c.face) + ", not a passive face");
  for (const Connection& d : world_.connections) {
    if (d.active == c.active)
      throw std::invalid_argument("planar physics: lock: the active face of module " + std::to_string(c.active) +
                                  " is already docked");
    if (d.passive == c.passive && d.face == c.face)
      throw std::invalid_argument("planar physics: lock: face " + spec.face(c.face).name + " of module " +
                                  std::to_string(c.passive) + " is already docked");
  }
  const int ga = modules_[static_cast<size_t>(c.active)].group, gp = modules_[static_cast<size_t>(c.passive)].group;
  Group& A = *groups_[static_cast<size_t>(ga)];
  Group& P = *groups_[static_cast<size_t>(gp)];
  syncPoses(A);
  syncPoses(P);
  Connection added = c;
  added.line = 0;
  if (ga == gp) {  // closes a loop: nothing moves, the component's model changes
    world_.connections.push_back(added);
    const Eigen::Vector2d v = fromB2(A.body->GetLinearVelocity());
    const double w = A.body->GetAngularVelocity();
    std::vector<int> mods = A.modules;
    destroyGroup(A);
    groups_[static_cast<size_t>(ga)] = makeGroup(std::move(mods), v, w);
    return;
  }
  // The active group moves rigidly so that the active module sits exactly in the docked pose (the latch's
  // shafts pull it in): the pose floor_docking.cpp gives for the face and N.
  const WorldModule& wp = world_.modules[static_cast<size_t>(c.passive)];
  const FaceSpec& af = spec.face(spec.activeFace());
  const Eigen::Isometry3d T_world_face = detail::T_world_face(spec, wp.T_world_module, wp.alpha, c.face);
  const Eigen::Isometry3d T_world_activeFrame =
      T_world_face * T_activeFace_passiveFace(spec, c.orientation).inverse() * af.T_frame_face.inverse();
  const WorldModule& wa = world_.modules[static_cast<size_t>(c.active)];
  const Eigen::Isometry3d T_world_active = T_world_activeFrame * T_module_frame(wa, af.frame).inverse();
  const Eigen::Isometry3d correction = T_world_active * wa.T_world_module.inverse();
  for (int m : A.modules) {
    WorldModule& wm = world_.modules[static_cast<size_t>(m)];
    wm.T_world_module = m == c.active ? T_world_active : correction * wm.T_world_module;
  }
  world_.connections.push_back(added);
  // Momentum of the two bodies kept (docking is slow; this only keeps a moving assembly moving).
  const double m1 = A.mass, m2 = P.mass;
  const Eigen::Vector2d v1 = fromB2(A.body->GetLinearVelocity()), v2 = fromB2(P.body->GetLinearVelocity());
  const Eigen::Vector2d c1 = fromB2(A.body->GetWorldCenter()), c2 = fromB2(P.body->GetWorldCenter());
  const double w1 = A.body->GetAngularVelocity(), w2 = P.body->GetAngularVelocity();
  const Eigen::Vector2d v = (m1 * v1 + m2 * v2) / (m1 + m2);
  const double L = A.inertia * w1 + m1 * cross2(c1, v1) + P.inertia * w2 + m2 * cross2(c2, v2);
  std::vector<int> mods = A.modules;
  mods.insert(mods.end(), P.modules.begin(), P.modules.end());
  std::sort(mods.begin(), mods.end());
  destroyGroup(A);
  destroyGroup(P);
  std::unique_ptr<Group> merged = makeGroup(std::move(mods), v, 0.0);
  const Eigen::Vector2d C = fromB2(merged->body->GetWorldCenter());
  const double w = merged->inertia > 0 ? (L - (m1 + m2) * cross2(C, v)) / merged->inertia : 0.0;
  merged->body->SetAngularVelocity(static_cast<float>(w));
  groups_[static_cast<size_t>(std::min(ga, gp))] = std::move(merged);
  groups_.erase(groups_.begin() + std::max(ga, gp));
  std::sort(groups_.begin(), groups_.end(),
            [](const auto& a, const auto& b) { return a->modules.front() < b->modules.front(); });
  renumber();
}

void PlanarPhysics::release(int active) {
  checked(active);
  auto it = std::find_if(world_.connections.begin(), world_.connections.end(),
                         [active](const Connection& c) { return c.active == active; });
  if (it == world_.connections.end()) return;
  changed();
  const int gi = modules_[static_cast<size_t>(active)].group;
  Group& G = *groups_[static_cast<size_t>(gi)];
  syncPoses(G);
  world_.connections.erase(it);
  // Components of the group's modules under the remaining docks (union-find, smallest index as root).
  std::vector<int> root(G.modules.size());
  std::iota(root.begin(), root.end(), 0);
  auto local = [&G](int m) {
    return static_cast<int>(std::lower_bound(G.modules.begin(), G.modules.end(), m) - G.modules.begin());
  };
  auto find = [&root](int i) {
    while (root[static_cast<size_t>(i)] != i) i = root[static_cast<size_t>(i)] = root[static_cast<size_t>(root[static_cast<size_t>(i)])];
    return i;
  };
  for (const Connection& c : world_.connections) {
    if (modules_[static_cast<size_t>(c.active)].group != gi) continue;
    const int a = find(local(c.active)), b = find(local(c.passive));
    if (a != b) root[static_cast<size_t>(std::max(a, b))] = std::min(a, b);
  }
  std::vector<std::vector<int>> parts;
  std::vector<int> slot(G.modules.size(), -1);
  for (size_t k = 0; k < G.modules.size(); ++k) {
    const int r = find(static_cast<int>(k));
    if (slot[static_cast<size_t>(r)] < 0) {
      slot[static_cast<size_t>(r)] = static_cast<int>(parts.size());
      parts.emplace_back();
    }
    parts[static_cast<size_t>(slot[static_cast<size_t>(r)])].push_back(G.modules[k]);
  }
  // Each part keeps its pose and the group's velocity field: its angular velocity, and at its centre of mass
  // the velocity the group had there (so that the momentum and the angular momentum are kept).
  const double w = G.body->GetAngularVelocity();
  std::vector<std::unique_ptr<Group>> made;
  for (auto& part : parts) {
    made.push_back(makeGroup(std::move(part), Eigen::Vector2d::Zero(), w));
    b2Body* body = made.back()->body;
    body->SetLinearVelocity(G.body->GetLinearVelocityFromWorldPoint(body->GetWorldCenter()));
  }
  destroyGroup(G);
  groups_.erase(groups_.begin() + gi);
  for (auto& g : made) groups_.push_back(std::move(g));
  std::sort(groups_.begin(), groups_.end(),
            [](const auto& a, const auto& b) { return a->modules.front() < b->modules.front(); });
  renumber();
}

// The joints of a group move towards their targets at up to joint.velocity; the step is taken only if the
// group then still stands (one module: the rest is stable) and, for an assembly, the floor statics the
// planner uses (dynamics::contactStatics, as planner/src/sequence.cpp's Search::statics) are feasible:
// stable and load ratio <= 1. Otherwise every motor of the group that was to move stalls.
void PlanarPhysics::stepJoints(Group& g, double dt) {
  const ModuleSpec& spec = *spec_;
  const double max_step = spec.joint.velocity * dt;
  bool moving = false;
  Eigen::VectorXd alpha(static_cast<Eigen::Index>(g.modules.size()));
  for (size_t k = 0; k < g.modules.size(); ++k) {
    const int m = g.modules[k];
    ModuleState& s = modules_[static_cast<size_t>(m)];
    const double a = world_.modules[static_cast<size_t>(m)].alpha;
    alpha[static_cast<Eigen::Index>(k)] = a;
    if (s.dead || s.target == a) {
      s.motor = MotorState::Idle;
      continue;
    }
    alpha[static_cast<Eigen::Index>(k)] = a + std::clamp(s.target - a, -max_step, max_step);
    moving = true;
  }
  if (!moving) return;
  bool ok = false;
  syncPoses(g);
  if (g.modules.size() > 1) {
    try {
      if (!g.model) {
        g.model = std::make_unique<dynamics::Model>(
            dynamics::buildModel(buildKinematicTree(planner::componentAssembly(world_, g.modules))));
        g.statics = std::make_unique<dynamics::ContactStaticsData>(*g.model);
      }
      dynamics::ContactStaticsRequest request;
      request.verdict_only = true;  // only the verdict is used (docs/statics.md, "A certificate before the LP")
      ok = dynamics::contactStatics(*g.model, *g.statics, alpha, request).feasible;
    } catch (const std::exception&) {
      ok = false;  // a model the dynamics refuses (e.g. a loop these angles do not close)
    }
  }
  std::vector<planner::WorldModule> saved;
  for (int m : g.modules) saved.push_back(world_.modules[static_cast<size_t>(m)]);
  if (g.modules.size() == 1 || ok) {
    try {
      const RestOnFloorResult rest = planner::setComponentJoints(world_, g.modules, alpha);
      ok = rest.stable;
    } catch (const std::exception&) {
      ok = false;
    }
  }
  if (!ok) {
    for (size_t k = 0; k < g.modules.size(); ++k) world_.modules[static_cast<size_t>(g.modules[k])] = saved[k];
    for (int m : g.modules) {
      ModuleState& s = modules_[static_cast<size_t>(m)];
      if (!s.dead && s.target != world_.modules[static_cast<size_t>(m)].alpha) s.motor = MotorState::Stalled;
    }
    return;
  }
  for (size_t k = 0; k < g.modules.size(); ++k) {
    ModuleState& s = modules_[static_cast<size_t>(g.modules[k])];
    if (!s.dead && saved[k].alpha != world_.modules[static_cast<size_t>(g.modules[k])].alpha) s.motor = MotorState::Moving;
  }
  // The body frame stays; the modules' poses in it follow the rest. A free module that no longer stands on
  // its wheels stops driving (and one back on them drives again).
  const Eigen::Isometry3d T_body_world = T_world_body(g).inverse();
  const bool driven = g.modules.size() == 1 && left_wheel_ >= 0 &&
                      onWheels(world_.modules[static_cast<size_t>(g.modules[0])].T_world_module);
  g.driven = driven;
  for (int m : g.modules) {
    ModuleState& s = modules_[static_cast<size_t>(m)];
    if (!driven) s.rim_left = s.rim_right = 0;
    s.T_body_module = driven ? uprightPoseAt(z_upright_, 0, 0, 0)
                             : T_body_world * world_.modules[static_cast<size_t>(m)].T_world_module;
  }
  buildFixtures(g);
  g.body->SetAwake(true);
}

// The differential drive of a free module on its wheels. The rim speeds follow the command within the
// acceleration and speed limits. The wheels hold the module to the motion the rims give, (v, w) = ((l + r) / 2,
// (r - l) / track) at the axle midpoint with no sideways slip, within the floor's friction: a b2MotorJoint to
// the ground whose target is the pose that motion reaches at the end of the step (the exact arc, so that
// turning and circling do not spiral out as an explicit Euler step would), with correction factor 1 (the
// velocity it asks for is that displacement over dt) and force limits of Coulomb friction: the driven
// contacts carry m g * (driven / contacts) of the weight, so the traction and the resistance to sideways
// slip are at most friction * that; the torque at most friction * (m g / contacts) * track (the two wheels
// pushing opposite ways). The casters carry no force. Box2D solves this joint together with the contacts, so a
// module pushing another keeps its speed as long as the friction holds.
void PlanarPhysics::driveWheels(Group& g, double dt) {
  const ModuleSpec& spec = *spec_;
  ModuleState& s = modules_[static_cast<size_t>(g.modules[0])];
  const double vmax = spec.wheels.max_speed, dv = spec.wheels.max_acceleration * dt;
  if (s.dead) {
    s.rim_left = s.rim_right = 0;  // a dead module's wheels are stopped: they brake
  } else {
    s.rim_left += std::clamp(std::clamp(s.command.left, -vmax, vmax) - s.rim_left, -dv, dv);
    s.rim_right += std::clamp(std::clamp(s.command.right, -vmax, vmax) - s.rim_right, -dv, dv);
  }
  const bool commanded = s.rim_left != 0 || s.rim_right != 0;
  if (!commanded && !g.body->IsAwake()) return;  // at rest, braked: let it sleep
  auto* drive = static_cast<b2MotorJoint*>(g.joint);
  const double theta0 = g.body->GetAngle();
  const Eigen::Vector2d o0 = fromB2(g.body->GetPosition());
  if (!commanded) {
    // Braked: hold the pose it is in. The target is refreshed only when the module was moved (so that a push
    // is resisted, not sprung back), which lets a module at rest fall asleep.
    const Eigen::Vector2d off = fromB2(drive->GetLinearOffset());
    if ((off - o0).norm() * kScale > 1e-5 || std::abs(drive->GetAngularOffset() - theta0) > 1e-5) {
      drive->SetLinearOffset(toB2(o0));
      drive->SetAngularOffset(static_cast<float>(theta0));
    }
    return;
  }
  const double v = 0.5 * (s.rim_left + s.rim_right), w = (s.rim_right - s.rim_left) / track_;
  const double theta1 = theta0 + w * dt;
  const double c0s = std::cos(theta0), s0 = std::sin(theta0), c1s = std::cos(theta1), s1 = std::sin(theta1);
  auto rot0 = [&](const Eigen::Vector2d& p) { return Eigen::Vector2d(c0s * p.x() - s0 * p.y(), s0 * p.x() + c0s * p.y()); };
  auto rot1 = [&](const Eigen::Vector2d& p) { return Eigen::Vector2d(c1s * p.x() - s1 * p.y(), s1 * p.x() + c1s * p.y()); };
  // The axle midpoint's arc: the integral of v * (-sin, cos)(theta0 + w t) over the step.
  Eigen::Vector2d d;
  if (std::abs(w * dt) > 1e-9)
    d = v / w * Eigen::Vector2d(c1s - c0s, s1 - s0);
  else
    d = v * dt * Eigen::Vector2d(-s0, c0s);
  const Eigen::Vector2d o1 = o0 + rot0(axle_) + d - rot1(axle_);
  // The joint asks the body ORIGIN for (target - origin) / dt; Box2D then moves the COM by dt times the
  // COM's velocity, which differs from the origin's by w x (c - o) at the start of the step. Aim the origin
  // so that the COM lands where the rigid motion puts it.
  const Eigen::Vector2d rc = rot0(g.com);
  const Eigen::Vector2d v_origin = (o1 + rot1(g.com) - o0 - rc) / dt - w * Eigen::Vector2d(-rc.y(), rc.x());
  drive->SetLinearOffset(toB2(o0 + dt * v_origin));
  drive->SetAngularOffset(static_cast<float>(theta1));
}

void PlanarPhysics::step(double dt) {
  if (!(dt > 0) || !std::isfinite(dt))
    throw std::invalid_argument("planar physics: step of " + std::to_string(dt) + " s (expected > 0)");
  for (auto& g : groups_) {
    // Box2D keeps the angle unbounded in a float: keep it within a turn of zero so that it stays precise.
    const float a = g->body->GetAngle();
    if (std::abs(a) > 4.0f) g->body->SetTransform(g->body->GetPosition(), std::remainder(a, 2.0f * b2_pi));
  }
  for (auto& g : groups_) stepJoints(*g, dt);
  for (auto& g : groups_)
    if (g->driven) driveWheels(*g, dt);
  b2_->Step(static_cast<float>(dt), options_.velocity_iterations, options_.position_iterations);
  time_ += dt;
  changed();
}

const QueryGrid& PlanarPhysics::grid() const {
  if (!grid_valid_.load(std::memory_order_acquire)) {
    std::lock_guard<std::mutex> lock(grid_mutex_);
    if (!grid_valid_.load(std::memory_order_relaxed)) {
      buildGrid();
      grid_valid_.store(true, std::memory_order_release);
    }
  }
  return grid_;
}

// Two grids: the ground's walls and obstacles, binned once over the floor and its walls; the modules'
// fixtures and origins, rebuilt after each change over their bounding box. Each has at most a bounded number
// of cells (larger cells on a large floor or a spread-out swarm), so that the cost of a rebuild follows the
// number of modules, not the floor's area. Items in fixture order within each cell: deterministic, and the
// same whatever thread builds it.
void PlanarPhysics::buildGrid() const {
  if (ground_grid_.items.empty()) {
    QueryGrid& q = ground_grid_;
    Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
    for (b2Fixture* f = ground_->GetFixtureList(); f; f = f->GetNext()) {
      const auto box = q.add(f, ground_->GetTransform());
      lo = lo.cwiseMin(box.first);
      hi = hi.cwiseMax(box.second);
    }
    // Coarse cells: a ray crosses few of them, and most hold nothing (the walls lie in the border ones).
    q.frame(lo, hi, std::clamp(16.0 * static_cast<double>(q.items.size()), 64.0, 262144.0));
    q.bin();
  }
  QueryGrid& q = grid_;
  q.clear();
  const int n = world_.size();
  q.origin.resize(static_cast<size_t>(n));
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  for (int m = 0; m < n; ++m) {
    const Group& g = *groups_[static_cast<size_t>(modules_[static_cast<size_t>(m)].group)];
    q.origin[static_cast<size_t>(m)] =
        g.driven ? fromB2(g.body->GetPosition()) : T_world_module(m).translation().head<2>().eval();
    lo = lo.cwiseMin(q.origin[static_cast<size_t>(m)]);
    hi = hi.cwiseMax(q.origin[static_cast<size_t>(m)]);
  }
  for (const auto& g : groups_)
    for (b2Fixture* f = g->body->GetFixtureList(); f; f = f->GetNext()) {
      const auto box = q.add(f, g->body->GetTransform());
      lo = lo.cwiseMin(box.first);
      hi = hi.cwiseMax(box.second);
    }
  if (!(lo.x() <= hi.x())) lo = hi = Eigen::Vector2d::Zero();  // no modules
  q.frame(lo, hi, std::clamp(16.0 * static_cast<double>(q.items.size() + static_cast<size_t>(n)), 1024.0, 1048576.0));
  q.bin();
  // Module origins.
  const size_t cells = static_cast<size_t>(q.nx) * static_cast<size_t>(q.ny);
  q.origin_start.assign(cells + 1, 0);
  std::vector<int> cell_of(static_cast<size_t>(n));
  for (int m = 0; m < n; ++m) {
    const int c = q.cy(q.origin[static_cast<size_t>(m)].y()) * q.nx + q.cx(q.origin[static_cast<size_t>(m)].x());
    cell_of[static_cast<size_t>(m)] = c;
    ++q.origin_start[static_cast<size_t>(c) + 1];
  }
  for (size_t c = 0; c < cells; ++c) q.origin_start[c + 1] += q.origin_start[c];
  q.origin_list.assign(static_cast<size_t>(n), 0);
  std::vector<int> ofill(q.origin_start.begin(), q.origin_start.end() - 1);
  for (int m = 0; m < n; ++m) q.origin_list[static_cast<size_t>(ofill[static_cast<size_t>(cell_of[static_cast<size_t>(m)])]++)] = m;
}

void QueryGrid::walk(const Eigen::Vector2d& p, const Eigen::Vector2d& u, double max_range, int ignore, double& best,
                     std::uintptr_t& best_tag) const {
  // The part of the ray inside the grid's rectangle.
  double t0 = 0, t1 = max_range;
  const double lo[2] = {x0, y0}, hi[2] = {x0 + nx * cell, y0 + ny * cell};
  for (int a = 0; a < 2; ++a) {
    if (u[a] == 0) {
      if (p[a] < lo[a] || p[a] > hi[a]) return;
      continue;
    }
    double ta = (lo[a] - p[a]) / u[a], tb = (hi[a] - p[a]) / u[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (t0 > t1) return;
  const Eigen::Vector2d e = p + t0 * u;
  int ix = cx(e.x()), iy = cy(e.y());
  const int sx = u.x() > 0 ? 1 : -1, sy = u.y() > 0 ? 1 : -1;
  const double inf = std::numeric_limits<double>::infinity();
  double tx = u.x() != 0 ? (x0 + (ix + (sx > 0 ? 1 : 0)) * cell - p.x()) / u.x() : inf;
  double ty = u.y() != 0 ? (y0 + (iy + (sy > 0 ? 1 : 0)) * cell - p.y()) / u.y() : inf;
  const double dx = u.x() != 0 ? cell / std::abs(u.x()) : inf, dy = u.y() != 0 ? cell / std::abs(u.y()) : inf;
  // An item spans several cells: the last few tested are not tested again (their answer cannot change).
  int recent[4] = {-1, -1, -1, -1};
  int next_recent = 0;
  for (;;) {
    const size_t c = static_cast<size_t>(iy) * static_cast<size_t>(nx) + static_cast<size_t>(ix);
    for (int k = start[c]; k < start[c + 1]; ++k) {
      const QueryGrid::Entry& e = list[static_cast<size_t>(k)];
      const double reach = std::min(max_range, best);
      if (!nearCircle(e, p, u, reach)) continue;
      if (tagKind(e.tag) == kModule && tagIndex(e.tag) == ignore) continue;
      if (e.item == recent[0] || e.item == recent[1] || e.item == recent[2] || e.item == recent[3]) continue;
      recent[next_recent] = e.item;
      next_recent = (next_recent + 1) & 3;
      const double t = cast(items[static_cast<size_t>(e.item)], p, u, reach);
      if (t < 0) continue;
      if (t < best || (t == best && e.tag < best_tag)) {
        best = t;
        best_tag = e.tag;
      }
    }
    const double exit = std::min(tx, ty);
    if (best <= exit || exit > t1) break;
    if (tx < ty) {
      ix += sx;
      tx += dx;
      if (ix < 0 || ix >= nx) break;
    } else {
      iy += sy;
      ty += dy;
      if (iy < 0 || iy >= ny) break;
    }
  }
}

RayHit PlanarPhysics::rayCastBox2d(const Eigen::Vector2d& o, const Eigen::Vector2d& u, double max_range,
                                   int ignore) const {
  RayHit out;
  out.distance = max_range;
  RayClosest cb;
  cb.ignore = ignore;
  // Box2D takes the segment in floats: a ray that starts or reaches beyond where any fixture can be (an
  // infinite max_range) is first clipped to the square of +-2 kMaxCoordinate.
  double t0 = 0, t1 = max_range;
  const double bound = 2 * kMaxCoordinate;
  if (max_range > bound || o.cwiseAbs().maxCoeff() > bound) {
    for (int a = 0; a < 2; ++a) {
      if (u[a] == 0) {
        if (std::abs(o[a]) > bound) return out;
        continue;
      }
      double ta = (-bound - o[a]) / u[a], tb = (bound - o[a]) / u[a];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
    }
    if (!(t0 < t1)) return out;
  }
  b2_->RayCast(&cb, toB2(o + t0 * u), toB2(o + t1 * u));
  if (!cb.hit) return out;
  out.hit = true;
  out.distance = t0 + static_cast<double>(cb.fraction) * (t1 - t0);
  if (tagKind(cb.tag) == kModule) out.module = tagIndex(cb.tag);
  if (tagKind(cb.tag) == kObstacle) out.obstacle = tagIndex(cb.tag);
  return out;
}

RayHit PlanarPhysics::rayCast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double max_range,
                              int ignore) const {
  RayHit out;
  out.distance = max_range;
  const Eigen::Vector2d d = direction.head<2>();
  if (!(max_range > 0) || !(d.norm() >= 1e-12) || !origin.head<2>().allFinite()) return out;
  const Eigen::Vector2d u = d.normalized(), p = origin.head<2>();
  if (!options_.query_grid) return rayCastBox2d(p, u, max_range, ignore);
  double best = std::numeric_limits<double>::infinity();
  std::uintptr_t best_tag = 0;
  const QueryGrid& q = grid();
  q.walk(p, u, max_range, ignore, best, best_tag);
  // The walls and obstacles, unless the ray up to its hit (or its range) stays inside a rectangle that holds
  // none of them (the floor's, when there are no obstacles).
  const Eigen::Vector2d end = p + std::min(max_range, best) * u;
  const bool inside = (p.array() > free_lo_.array()).all() && (p.array() < free_hi_.array()).all() &&
                      (end.array() > free_lo_.array()).all() && (end.array() < free_hi_.array()).all();
  if (!inside) ground_grid_.walk(p, u, max_range, ignore, best, best_tag);
  if (best > max_range) return out;
  out.hit = true;
  out.distance = best;
  if (tagKind(best_tag) == kModule) out.module = tagIndex(best_tag);
  if (tagKind(best_tag) == kObstacle) out.obstacle = tagIndex(best_tag);
  return out;
}

std::vector<int> PlanarPhysics::modulesNear(const Eigen::Vector2d& xy, double radius) const {
  std::vector<int> out;
  if (!(radius >= 0) || !xy.allFinite()) return out;
  if (!options_.query_grid) {
    std::vector<int> found;
    ModulesInBox cb;
    cb.out = &found;
    // Every fixture lies within kMaxCoordinate of the origin: the box is clipped to the square of twice that
    // (Box2D takes it in floats; an infinite radius is that square).
    const double r = radius + reach_, bound = 2 * kMaxCoordinate;
    const Eigen::Vector2d lo = (xy - Eigen::Vector2d(r, r)).cwiseMax(-bound);
    const Eigen::Vector2d hi = (xy + Eigen::Vector2d(r, r)).cwiseMin(bound);
    if (!(lo.x() <= hi.x() && lo.y() <= hi.y())) return out;
    b2AABB box;
    box.lowerBound = toB2(lo);
    box.upperBound = toB2(hi);
    b2_->QueryAABB(&cb, box);
    std::sort(found.begin(), found.end());
    found.erase(std::unique(found.begin(), found.end()), found.end());
    for (int m : found)
      if ((T_world_module(m).translation().head<2>() - xy).norm() <= radius) out.push_back(m);
    return out;
  }
  const QueryGrid& q = grid();
  const int x0 = q.cx(xy.x() - radius), x1 = q.cx(xy.x() + radius);
  const int y0 = q.cy(xy.y() - radius), y1 = q.cy(xy.y() + radius);
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const size_t c = static_cast<size_t>(y) * static_cast<size_t>(q.nx) + static_cast<size_t>(x);
      for (int k = q.origin_start[c]; k < q.origin_start[c + 1]; ++k) {
        const int m = q.origin_list[static_cast<size_t>(k)];
        if ((q.origin[static_cast<size_t>(m)] - xy).norm() <= radius) out.push_back(m);
      }
    }
  std::sort(out.begin(), out.end());
  return out;
}

// The micro-switch: five rays across C0's width, from 1 mm behind its face along its normal: something
// within `travel` of the face plane.
bool PlanarPhysics::activeFaceContact(int module, double travel) const {
  const ModuleSpec& spec = *spec_;
  const WorldModule& wm = world_.modules[checked(module)];
  const Eigen::Isometry3d T_world_face = detail::T_world_face(spec, T_world_module(module), wm.alpha, spec.activeFace());
  const Eigen::Vector2d n = T_world_face.linear().col(2).head<2>();
  const Eigen::Vector2d x = T_world_face.linear().col(0).head<2>();
  if (n.norm() < 0.5) return false;  // C0 faces up or down: nothing ahead on the floor plane
  const Eigen::Vector2d nu = n.normalized(), xu = x.norm() > 1e-9 ? x.normalized() : Eigen::Vector2d(-nu.y(), nu.x());
  const double back = 0.001;
  const double hw = std::max(0.0, face_half_width_ - 0.001);
  for (int k = 0; k < 5; ++k) {
    const double u = -hw + 0.5 * hw * k;
    const Eigen::Vector2d o = T_world_face.translation().head<2>() + u * xu - back * nu;
    const RayHit h = rayCast(Eigen::Vector3d(o.x(), o.y(), 0), Eigen::Vector3d(nu.x(), nu.y(), 0), back + travel, module);
    if (h.hit) return true;
  }
  return false;
}

}  // namespace

std::unique_ptr<Physics> makePlanarPhysics(const planner::WorldState& world, const PlanarPhysicsOptions& options) {
  return std::make_unique<PlanarPhysics>(world, options);
}

}  // namespace m2r::swarm
