// The re-check of a recording (recording.hpp, checkRecording; docs/recording-format.md, "Checking").
//
// Written apart from the simulator on purpose, as planner/src/replay.cpp is apart from the planner: it keeps
// its own module poses (from the recorded frames), its own dock list (the header scene's docks plus the dock
// and undock events) and its own FCL geometry, and computes the docking misalignment itself from the docking
// transform (topology/docking.hpp), so that a bug in the simulator, the physics or swarm/src/latch.cpp is
// caught here rather than repeated.
//
// Collision follows the planner's replay: every collision box of a module shrinks by the module file's
// collision_margin on every side (faces that touch, docked or not, are no collision), the two frames of one
// module never count against each other, obstacles keep their full size. Two modules docked to each other
// are not checked against each other; instead their dock must hold (faces back to back within the latch's
// tolerances) at every frame.
#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>

#include <algorithm>
#include <array>
#include <optional>
#include <cmath>
#include <map>
#include <tuple>
#include <unordered_map>

#include "m2r/planner/world_state.hpp"
#include "m2r/swarm/recording.hpp"
#include "m2r/topology/docking.hpp"
#include "m2r/topology/se3.hpp"
#include "m2r/topology/text.hpp"

namespace m2r::swarm {

namespace {

constexpr int kObstacle = -1;

struct Tag {
  int module = 0;  ///< kObstacle for an obstacle
  int box = 0;     ///< index into the per-module boxes, or the obstacle's index
};

struct BoxGeometry {
  int frame = 0;
  std::string name;
  Eigen::Vector3d center;
  std::shared_ptr<fcl::Boxd> shape;  // shrunk by the collision margin
};

std::uint64_t pairKey(int a, int b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
}

struct Hit {
  int a = 0, box_a = 0, b = 0, box_b = 0;  // b = kObstacle: box_b is the obstacle
  bool operator<(const Hit& o) const {
    // Modules pairs before obstacles, then by index.
    const auto key = [](const Hit& h) { return std::make_tuple(h.b == kObstacle, h.a, h.b, h.box_a, h.box_b); };
    return key(*this) < key(o);
  }
};

class Checker {
 public:
  explicit Checker(const Recording& rec) : rec_(rec), spec_(*rec.header.scene.spec) {
    n_ = static_cast<int>(rec.header.modules.size());
    for (int i = 0; i < n_; ++i) index_[rec.header.modules[static_cast<size_t>(i)]] = i;
    const planner::WorldState world = planner::worldFromScene(rec.header.scene);
    T_.resize(static_cast<size_t>(n_));
    alpha_.resize(static_cast<size_t>(n_));
    for (int i = 0; i < n_; ++i) {
      T_[static_cast<size_t>(i)] = world.modules[static_cast<size_t>(i)].T_world_module;
      alpha_[static_cast<size_t>(i)] = world.modules[static_cast<size_t>(i)].alpha;
    }
    active_dock_.assign(static_cast<size_t>(n_), -1);
    for (const Connection& c : world.connections) addDock(c);
    for (int f = 0; f < 2; ++f)
      for (const Box& b : spec_.frames[static_cast<size_t>(f)].boxes) {
        BoxGeometry g;
        g.frame = f;
        g.name = b.name;
        g.center = b.center;
        const Eigen::Vector3d s = (b.size.array() - 2 * spec_.collision_margin).max(1e-9).matrix();
        g.shape = std::make_shared<fcl::Boxd>(s.x(), s.y(), s.z());
        boxes_.push_back(std::move(g));
      }
    per_ = static_cast<int>(boxes_.size());
    tags_.reserve(static_cast<size_t>(n_ * per_));
    objects_.reserve(static_cast<size_t>(n_ * per_));
    for (int m = 0; m < n_; ++m)
      for (int b = 0; b < per_; ++b) {
        tags_.push_back({m, b});
        objects_.push_back(std::make_unique<fcl::CollisionObjectd>(boxes_[static_cast<size_t>(b)].shape));
      }
    std::vector<fcl::CollisionObjectd*> raw;
    for (size_t i = 0; i < objects_.size(); ++i) {
      objects_[i]->setUserData(&tags_[i]);
      raw.push_back(objects_[i].get());
    }
    for (int m = 0; m < n_; ++m) place(m);
    manager_.registerObjects(raw);
    manager_.setup();
    const auto& obstacles = rec.header.scene.obstacles;
    obstacle_tags_.reserve(obstacles.size());
    for (size_t k = 0; k < obstacles.size(); ++k) {
      const planner::Obstacle& o = obstacles[k];
      obstacle_tags_.push_back({kObstacle, static_cast<int>(k)});
      auto obj = std::make_unique<fcl::CollisionObjectd>(std::make_shared<fcl::Boxd>(o.size.x(), o.size.y(), o.size.z()));
      obj->setTransform(Eigen::AngleAxisd(o.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix(), o.center);
      obj->computeAABB();
      obstacle_objects_.push_back(std::move(obj));
    }
    std::vector<fcl::CollisionObjectd*> oraw;
    for (size_t k = 0; k < obstacle_objects_.size(); ++k) {
      obstacle_objects_[k]->setUserData(&obstacle_tags_[k]);
      oraw.push_back(obstacle_objects_[k].get());
    }
    obstacle_manager_.registerObjects(oraw);
    obstacle_manager_.setup();
  }

  RecordingCheck run() {
    RecordingCheck out;
    const auto& frames = rec_.frames;
    const auto& events = rec_.events;
    size_t fi = 0, ei = 0;
    bool first = true;
    std::vector<char> to_check(static_cast<size_t>(n_), 0);
    while (fi < frames.size() || ei < events.size()) {
      const bool take_frame = ei >= events.size() || (fi < frames.size() && frames[fi].line < events[ei].line);
      if (take_frame) {
        const RecordedFrame& f = frames[fi++];
        ++out.frames;
        std::vector<fcl::CollisionObjectd*> moved;
        for (const ModuleSample& s : f.samples) {
          T_[static_cast<size_t>(s.module)] = s.T_world_module;
          alpha_[static_cast<size_t>(s.module)] = s.alpha;
          to_check[static_cast<size_t>(s.module)] = 1;
          place(s.module);
          for (int b = 0; b < per_; ++b) moved.push_back(objects_[static_cast<size_t>(s.module * per_ + b)].get());
        }
        if (!moved.empty()) manager_.update(moved);
        std::vector<int> check;
        for (int m = 0; m < n_; ++m)
          if (first || to_check[static_cast<size_t>(m)]) check.push_back(m);
        first = false;
        std::fill(to_check.begin(), to_check.end(), 0);
        if (auto what = collisions(check)) return violation(out, f.t, f.line, *what);
        if (auto what = docksHold(check)) return violation(out, f.t, f.line, *what);
      } else {
        const RecordedEvent& e = events[ei++];
        ++out.events;
        if (auto what = applyEvent(e, fi, to_check)) return violation(out, e.t, e.line, *what);
      }
    }
    const int lines_end = std::max(frames.empty() ? 0 : frames.back().line, events.empty() ? 0 : events.back().line) + 1;
    const double t_end = std::max(frames.empty() ? 0.0 : frames.back().t, events.empty() ? 0.0 : events.back().t);
    if (rec_.end.modules != n_)
      return violation(out, t_end, lines_end,
                       "count in != count out: the end has " + std::to_string(rec_.end.modules) +
                           " modules, the start " + std::to_string(n_));
    out.ok = true;
    return out;
  }

 private:
  static RecordingCheck violation(RecordingCheck out, double t, int line, const std::string& what) {
    out.ok = false;
    out.t = t;
    out.line = line;
    out.violation = what;
    return out;
  }

  Eigen::Isometry3d framePose(int m, int f) const {
    const Eigen::Isometry3d& T = T_[static_cast<size_t>(m)];
    return f == 0 ? T : T * expRevolute(spec_.joint.axis, spec_.joint.point, alpha_[static_cast<size_t>(m)]);
  }

  void place(int m) {
    const std::array<Eigen::Isometry3d, 2> T = {framePose(m, 0), framePose(m, 1)};
    for (int b = 0; b < per_; ++b) {
      const BoxGeometry& g = boxes_[static_cast<size_t>(b)];
      Eigen::Isometry3d P = T[static_cast<size_t>(g.frame)];
      P.translation() = P * g.center;
      fcl::CollisionObjectd& o = *objects_[static_cast<size_t>(m * per_ + b)];
      o.setTransform(P.linear(), P.translation());
      o.computeAABB();
    }
  }

  void addDock(const Connection& c) {
    docks_.push_back(c);
    active_dock_[static_cast<size_t>(c.active)] = static_cast<int>(docks_.size()) - 1;
    face_taken_[{c.passive, c.face}] = c.active;
    ++docked_pairs_[pairKey(c.active, c.passive)];
  }

  const std::string& id(int m) const { return rec_.header.modules[static_cast<size_t>(m)]; }
  std::string boxName(int m, int b) const {
    const BoxGeometry& g = boxes_[static_cast<size_t>(b)];
    return id(m) + "." + spec_.frames[static_cast<size_t>(g.frame)].name + " " + g.name;
  }

  struct CallbackData {
    const Checker* self;
    std::vector<Hit>* hits;
  };

  static bool callback(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* cdata) {
    auto* d = static_cast<CallbackData*>(cdata);
    const Tag* t1 = static_cast<const Tag*>(o1->getUserData());
    const Tag* t2 = static_cast<const Tag*>(o2->getUserData());
    if (t1->module == kObstacle && t2->module == kObstacle) return false;
    if (t1->module == t2->module) return false;
    if (t1->module == kObstacle) std::swap(t1, t2), std::swap(o1, o2);
    if (t2->module != kObstacle && d->self->docked_pairs_.count(pairKey(t1->module, t2->module))) return false;
    fcl::CollisionRequestd req;
    fcl::CollisionResultd res;
    fcl::collide(o1, o2, req, res);
    if (!res.isCollision()) return false;
    Hit h{t1->module, t1->box, t2->module, t2->box};
    if (h.b != kObstacle && h.a > h.b) h = {h.b, h.box_b, h.a, h.box_a};
    d->hits->push_back(h);
    return d->hits->size() >= kMaxHits;  // enough to name one: FCL's traversal order is deterministic
  }

  /// Overlaps collected in one frame before the search stops (a recording of 30 000 modules piled on one spot
  /// must not collect 10^9 pairs); the violation names the least of them.
  static constexpr size_t kMaxHits = 64;

  std::optional<std::string> collisions(const std::vector<int>& modules) {
    std::vector<Hit> hits;
    CallbackData cd{this, &hits};
    if (static_cast<int>(modules.size()) == n_) {
      manager_.collide(&cd, callback);
    } else {
      for (int m : modules)
        for (int b = 0; b < per_ && hits.size() < kMaxHits; ++b)
          manager_.collide(objects_[static_cast<size_t>(m * per_ + b)].get(), &cd, callback);
    }
    if (!obstacle_objects_.empty())
      for (int m : modules)
        for (int b = 0; b < per_ && hits.size() < kMaxHits; ++b)
          obstacle_manager_.collide(objects_[static_cast<size_t>(m * per_ + b)].get(), &cd, callback);
    if (hits.empty()) return std::nullopt;
    const Hit& h = *std::min_element(hits.begin(), hits.end());
    if (h.b == kObstacle)
      return "module " + id(h.a) + " overlaps obstacle '" + rec_.header.scene.obstacles[static_cast<size_t>(h.box_b)].name +
             "': " + boxName(h.a, h.box_a) + " and obstacle " +
             rec_.header.scene.obstacles[static_cast<size_t>(h.box_b)].name;
    return "modules " + id(h.a) + " and " + id(h.b) + " overlap (not docked to each other): " + boxName(h.a, h.box_a) +
           " and " + boxName(h.b, h.box_b);
  }

  // The pose and angle of module m at the event's instant: its last sample before the event, or one at the
  // same time in the frames written right after it (the recorder may write the frame of that step after the
  // event).
  std::pair<Eigen::Isometry3d, double> stateAt(int m, double t, size_t next_frame) const {
    std::pair<Eigen::Isometry3d, double> s{T_[static_cast<size_t>(m)], alpha_[static_cast<size_t>(m)]};
    for (size_t k = next_frame; k < rec_.frames.size() && rec_.frames[k].t <= t; ++k)
      for (const ModuleSample& x : rec_.frames[k].samples)
        if (x.module == m) s = {x.T_world_module, x.alpha};
    return s;
  }

  std::optional<std::string> applyEvent(const RecordedEvent& e, size_t next_frame, std::vector<char>& to_check) {
    if (e.type == "undock") {
      const int a = index_.at(e.active);
      const int k = active_dock_[static_cast<size_t>(a)];
      if (k < 0) return "undock of " + e.active + ", whose C0 is not docked";
      const Connection c = docks_[static_cast<size_t>(k)];
      if (!e.passive.empty() && index_.at(e.passive) != c.passive)
        return "undock of " + e.active + " from " + e.passive + ", but its C0 is docked onto " + id(c.passive);
      if (!e.face.empty() && spec_.faceIndex(e.face) != c.face)
        return "undock of " + e.active + " from face " + e.face + ", but its C0 is docked onto face " +
               spec_.face(c.face).name + " of " + id(c.passive);
      active_dock_[static_cast<size_t>(a)] = -1;
      face_taken_.erase({c.passive, c.face});
      if (--docked_pairs_[pairKey(c.active, c.passive)] == 0) docked_pairs_.erase(pairKey(c.active, c.passive));
      to_check[static_cast<size_t>(c.active)] = to_check[static_cast<size_t>(c.passive)] = 1;
      return std::nullopt;
    }
    if (e.type != "dock") return std::nullopt;
    const int a = index_.at(e.active), p = index_.at(e.passive);
    const int face = spec_.faceIndex(e.face);
    const std::string what = "dock of " + e.active + " onto face " + e.face + " of " + e.passive + " (N=" +
                             std::to_string(e.orientation) + ")";
    if (a == p) return what + ": a module cannot dock onto itself";
    const auto& allowed = spec_.face(face).orientations;
    if (std::find(allowed.begin(), allowed.end(), e.orientation) == allowed.end())
      return what + ": orientation " + std::to_string(e.orientation) + " is not allowed on face " + e.face;
    if (const int k = active_dock_[static_cast<size_t>(a)]; k >= 0) {
      const Connection& c = docks_[static_cast<size_t>(k)];
      return what + ": the C0 of " + e.active + " is already docked onto face " + spec_.face(c.face).name + " of " +
             id(c.passive);
    }
    if (const auto it = face_taken_.find({p, face}); it != face_taken_.end())
      return what + ": the face is already taken by " + id(it->second);
    // Misalignment of the active face with the ideal docked pose on the passive face (docking.hpp:
    // T_activeFace_passiveFace is P in A when docked, so the ideal A is P * inverse).
    const auto [Ta, alpha_a] = stateAt(a, e.t, next_frame);
    const auto [Tp, alpha_p] = stateAt(p, e.t, next_frame);
    if (auto why = misaligned(Ta, alpha_a, Tp, alpha_p, face, e.orientation))
      return what + ": the faces are not back to back within the latch tolerances: " + *why;
    addDock({a, p, face, e.orientation, e.line});
    return std::nullopt;
  }

  // How far C0 of a module at (Ta, alpha_a) is from its ideal docked frame on face `face` of a module at
  // (Tp, alpha_p) with orientation N, when beyond the latch's tolerances; nothing when within.
  std::optional<std::string> misaligned(const Eigen::Isometry3d& Ta, double alpha_a, const Eigen::Isometry3d& Tp,
                                        double alpha_p, int face, int orientation) const {
    auto facePose = [&](const Eigen::Isometry3d& T, double alpha, int f) {
      const FaceSpec& fs = spec_.face(f);
      const Eigen::Isometry3d Tf = fs.frame == 0 ? T : T * expRevolute(spec_.joint.axis, spec_.joint.point, alpha);
      return Tf * fs.T_frame_face;
    };
    const Eigen::Isometry3d T_world_A = facePose(Ta, alpha_a, spec_.activeFace());
    const Eigen::Isometry3d T_world_P = facePose(Tp, alpha_p, face);
    const Eigen::Isometry3d T_world_ideal = T_world_P * T_activeFace_passiveFace(spec_, orientation).inverse();
    const Eigen::Isometry3d D = T_world_ideal.inverse() * T_world_A;
    const double lateral = D.translation().head<2>().norm();
    const double gap = -D.translation().z();  // C0's normal points into the partner: positive is apart
    const double angular = Eigen::AngleAxisd(D.linear()).angle();
    const LatchSpec& latch = spec_.latch;
    const double gap_limit = spec_.sensors.micro_switch.travel + latch.lateral_tolerance;
    if (lateral <= latch.lateral_tolerance && angular <= latch.angular_tolerance && std::abs(gap) <= gap_limit)
      return std::nullopt;
    return "lateral " + formatNumber(lateral * 1e3, 3) + " mm (at most " + formatNumber(latch.lateral_tolerance * 1e3, 3) +
           "), angular " + formatNumber(angular, 4) + " rad (at most " + formatNumber(latch.angular_tolerance, 4) +
           "), gap " + formatNumber(gap * 1e3, 3) + " mm (at most " + formatNumber(gap_limit * 1e3, 3) + ")";
  }

  // A locked dock holds (the latch self-locks): its faces stay back to back within the latch's tolerances at
  // every frame that moves one of its modules.
  std::optional<std::string> docksHold(const std::vector<int>& modules) const {
    for (int m : modules) {
      std::vector<const Connection*> mine;
      if (const int k = active_dock_[static_cast<size_t>(m)]; k >= 0) mine.push_back(&docks_[static_cast<size_t>(k)]);
      for (auto it = face_taken_.lower_bound({m, -1}); it != face_taken_.end() && it->first.first == m; ++it)
        mine.push_back(&docks_[static_cast<size_t>(active_dock_[static_cast<size_t>(it->second)])]);
      for (const Connection* c : mine)
        if (auto why = misaligned(T_[static_cast<size_t>(c->active)], alpha_[static_cast<size_t>(c->active)],
                                  T_[static_cast<size_t>(c->passive)], alpha_[static_cast<size_t>(c->passive)], c->face,
                                  c->orientation))
          return "the dock of " + id(c->active) + " onto face " + spec_.face(c->face).name + " of " + id(c->passive) +
                 " no longer holds: " + *why;
    }
    return std::nullopt;
  }

  const Recording& rec_;
  const ModuleSpec& spec_;
  int n_ = 0;
  int per_ = 0;
  std::map<std::string, int> index_;
  std::vector<Eigen::Isometry3d> T_;
  std::vector<double> alpha_;
  std::vector<Connection> docks_;          ///< every dock ever made (active_dock_ points into it)
  std::vector<int> active_dock_;           ///< per module: its C0's dock, -1 when free
  std::map<std::pair<int, int>, int> face_taken_;  ///< (passive, face) -> active
  std::unordered_map<std::uint64_t, int> docked_pairs_;
  std::vector<BoxGeometry> boxes_;
  std::vector<Tag> tags_;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects_;
  fcl::DynamicAABBTreeCollisionManagerd manager_;
  std::vector<Tag> obstacle_tags_;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> obstacle_objects_;
  fcl::DynamicAABBTreeCollisionManagerd obstacle_manager_;
};

}  // namespace

RecordingCheck checkRecording(const Recording& recording) {
  if (!recording.header.scene.spec) throw std::invalid_argument("checkRecording: the header scene has no module type");
  Checker checker(recording);
  return checker.run();
}

}  // namespace m2r::swarm
