#include "m2r/topology/collision.hpp"

#include <algorithm>
#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>

namespace m2r {

namespace {
struct BoxTag {
  FrameRef frame;
  int box;
  Eigen::Isometry3d T_frame_box;
};
}  // namespace

struct CollisionChecker::Impl {
  const KinematicTree* tree;
  std::vector<BoxTag> tags;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;
  fcl::DynamicAABBTreeCollisionManagerd manager;
  bool registered = false;
};

CollisionChecker::CollisionChecker(const KinematicTree& tree) : impl_(std::make_unique<Impl>()) {
  impl_->tree = &tree;
  const ModuleSpec& spec = tree.spec();
  const double margin = spec.collision_margin;
  for (int m = 0; m < tree.numJoints(); ++m) {
    for (int f = 0; f < 2; ++f) {
      const auto& boxes = spec.frames[f].boxes;
      for (size_t b = 0; b < boxes.size(); ++b) {
        const Eigen::Vector3d size = (boxes[b].size.array() - 2 * margin).max(1e-9).matrix();
        auto geom = std::make_shared<fcl::Boxd>(size.x(), size.y(), size.z());
        Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
        T.translation() = boxes[b].center;
        impl_->tags.push_back({FrameRef{m, f}, static_cast<int>(b), T});
        impl_->objects.push_back(std::make_unique<fcl::CollisionObjectd>(geom));
      }
    }
  }
  for (size_t i = 0; i < impl_->objects.size(); ++i) impl_->objects[i]->setUserData(&impl_->tags[i]);
}

CollisionChecker::~CollisionChecker() = default;

namespace {
struct CallbackData {
  CollisionResult* result;
  bool first_only;
  bool done = false;
};

bool collideCallback(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* cdata) {
  auto* d = static_cast<CallbackData*>(cdata);
  if (d->done) return true;
  const auto* t1 = static_cast<const BoxTag*>(o1->getUserData());
  const auto* t2 = static_cast<const BoxTag*>(o2->getUserData());
  if (t1->frame.module == t2->frame.module) return false;
  fcl::CollisionRequestd req;
  fcl::CollisionResultd res;
  fcl::collide(o1, o2, req, res);
  if (!res.isCollision()) return false;
  const bool swap = std::tie(t1->frame.module, t1->frame.frame, t1->box) > std::tie(t2->frame.module, t2->frame.frame, t2->box);
  const BoxTag* a = swap ? t2 : t1;
  const BoxTag* b = swap ? t1 : t2;
  d->result->collision = true;
  d->result->pairs.push_back({a->frame, b->frame, a->box, b->box});
  if (d->first_only) d->done = true;
  return d->done;
}
}  // namespace

CollisionResult CollisionChecker::check(const KinematicsData& data, const CollisionRequest& request) {
  Impl& s = *impl_;
  for (size_t i = 0; i < s.objects.size(); ++i) {
    const BoxTag& t = s.tags[i];
    const Eigen::Isometry3d T = data.T_world_frame[t.frame.module][t.frame.frame] * t.T_frame_box;
    s.objects[i]->setTransform(T.linear(), T.translation());
    s.objects[i]->computeAABB();
  }
  if (!s.registered) {
    std::vector<fcl::CollisionObjectd*> raw;
    for (auto& o : s.objects) raw.push_back(o.get());
    s.manager.registerObjects(raw);
    s.registered = true;
  }
  s.manager.setup();
  s.manager.update();
  CollisionResult result;
  CallbackData cd{&result, request.first_only};
  s.manager.collide(&cd, collideCallback);
  std::sort(result.pairs.begin(), result.pairs.end(), [](const CollisionPair& x, const CollisionPair& y) {
    return std::tie(x.frame_a.module, x.frame_a.frame, x.box_a, x.frame_b.module, x.frame_b.frame, x.box_b) <
           std::tie(y.frame_a.module, y.frame_a.frame, y.box_a, y.frame_b.module, y.frame_b.frame, y.box_b);
  });
  return result;
}

CollisionResult checkSelfCollision(const KinematicTree& tree, const Eigen::VectorXd& alpha,
                                   const CollisionRequest& request) {
  KinematicsData data(tree);
  forwardKinematics(tree, data, alpha);
  CollisionChecker checker(tree);
  return checker.check(data, request);
}

}  // namespace m2r
