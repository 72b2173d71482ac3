// Orthographic projection of an assembly's collision boxes, with back-face culling.
#include <cmath>
#include <stdexcept>

#include "m2r/report/assembly_scene.hpp"
#include "m2r/topology/text.hpp"

namespace m2r::report {

OrthoCamera::OrthoCamera(const Eigen::Vector3d& d) {
  if (!d.allFinite() || d.norm() < 1e-12)
    throw std::invalid_argument("OrthoCamera: expected a non-zero view direction (scene to viewer), got [" +
                                formatNumber(d.x()) + ", " + formatNumber(d.y()) + ", " + formatNumber(d.z()) +
                                "]");
  toward_viewer = d.normalized();
  const Eigen::Vector3d forward = -toward_viewer;
  Eigen::Vector3d r = forward.cross(Eigen::Vector3d::UnitZ());
  if (r.norm() < 1e-9) {
    // Looking straight down or up: keep world +x to the right.
    r = Eigen::Vector3d::UnitX() - toward_viewer.x() * toward_viewer;
  }
  right = r.normalized();
  up = toward_viewer.cross(right);  // so that right x up = toward_viewer
}

double SceneFace::depthAt(const OrthoCamera& camera, const Eigen::Vector2d& s) const {
  // Point on the line of sight: s.x right + s.y up + t toward_viewer; on the plane n.(p - p0) = 0.
  const Eigen::Vector3d base = s.x() * camera.right + s.y() * camera.up;
  const double nd = n_world.dot(camera.toward_viewer);
  return n_world.dot(p_world[0] - base) / nd;
}

bool SceneFace::covers(const Eigen::Vector2d& s, double inset) const {
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d a = p_view[i], b = p_view[(i + 1) % 4];
    const Eigen::Vector2d e = b - a;
    const double len = e.norm();
    if (len < 1e-15) continue;
    const double cross = e.x() * (s.y() - a.y()) - e.y() * (s.x() - a.x());
    if (cross / len < inset) return false;  // right of (or too near) a counter-clockwise edge
  }
  return true;
}

bool AssemblyScene::occluded(const Eigen::Vector3d& p, double tolerance) const {
  const Eigen::Vector2d s = camera.project(p);
  const double t = camera.depth(p);
  for (const SceneFace& f : faces)
    if (f.covers(s, 1e-9) && f.depthAt(camera, s) > t + tolerance) return true;
  return false;
}

AssemblyScene buildAssemblyScene(const KinematicTree& tree, const KinematicsData& data, const OrthoCamera& camera) {
  AssemblyScene scene{camera, {}, 0};
  const ModuleSpec& spec = tree.spec();
  std::vector<SceneFace> faces;
  for (int m = 0; m < tree.numJoints(); ++m) {
    for (int fr = 0; fr < 2; ++fr) {
      const Eigen::Isometry3d& T = data.T_world_frame[static_cast<size_t>(m)][static_cast<size_t>(fr)];
      const auto& boxes = spec.frames[static_cast<size_t>(fr)].boxes;
      for (int bi = 0; bi < static_cast<int>(boxes.size()); ++bi) {
        const Box& box = boxes[static_cast<size_t>(bi)];
        const Eigen::Vector3d h = box.size / 2;
        for (int side = 0; side < 6; ++side) {
          const int a = side / 2;
          const double sigma = (side % 2 == 0) ? -1.0 : 1.0;
          const int b = (a + 1) % 3, c = (a + 2) % 3;
          // (-,-), (+,-), (+,+), (-,+) in (b, c) is counter-clockwise seen from +a, since e_b x e_c = e_a.
          static const double sb[4] = {-1, 1, 1, -1}, sc[4] = {-1, -1, 1, 1};
          SceneFace f;
          f.module = m;
          f.frame = fr;
          f.box = bi;
          f.side = side;
          for (int k = 0; k < 4; ++k) {
            const int kk = sigma > 0 ? k : 3 - k;  // reverse for the -a side
            Eigen::Vector3d p_frame = box.center;
            p_frame[a] += sigma * h[a];
            p_frame[b] += sb[kk] * h[b];
            p_frame[c] += sc[kk] * h[c];
            f.p_world[static_cast<size_t>(k)] = T * p_frame;
          }
          Eigen::Vector3d n_frame = Eigen::Vector3d::Zero();
          n_frame[a] = sigma;
          f.n_world = T.linear() * n_frame;
          f.facing = f.n_world.dot(camera.toward_viewer);
          if (f.facing <= 1e-9 || h[b] <= 0 || h[c] <= 0) {
            ++scene.culled;
            continue;
          }
          for (int k = 0; k < 4; ++k) f.p_view[static_cast<size_t>(k)] = camera.project(f.p_world[static_cast<size_t>(k)]);
          faces.push_back(f);
        }
      }
    }
  }
  const std::vector<int> order = painterOrder(faces, camera);
  scene.faces.reserve(faces.size());
  for (int i : order) scene.faces.push_back(faces[static_cast<size_t>(i)]);
  return scene;
}

}  // namespace m2r::report
