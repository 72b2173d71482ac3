#include "m2r/topology/random_assembly.hpp"

#include <random>
#include <set>
#include <stdexcept>
#include <tuple>

#include "m2r/topology/docking.hpp"

namespace m2r {

Assembly randomTreeAssembly(const RandomAssemblyRequest& req) {
  if (req.modules < 1) throw std::invalid_argument("randomTreeAssembly: need at least one module");
  std::mt19937_64 rng(req.seed);
  auto uniform = [&](int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng); };
  std::uniform_real_distribution<double> unit(0.0, 1.0);

  Assembly a;
  a.spec = req.spec ? req.spec : std::shared_ptr<const ModuleSpec>(&defaultModuleSpec(), [](const ModuleSpec*) {});
  const ModuleSpec& spec = *a.spec;
  a.name = "random-" + std::to_string(req.modules) + "-seed" + std::to_string(req.seed);
  std::vector<int> passive_faces;
  for (size_t f = 0; f < spec.faces.size(); ++f)
    if (spec.faces[f].role == FaceRole::Passive) passive_faces.push_back(static_cast<int>(f));

  // Placement in the first module's frame, at alpha = 0.
  std::vector<Eigen::Isometry3d> T_0_m{Eigen::Isometry3d::Identity()};
  std::set<std::tuple<long, long, long>> cells{{0, 0, 0}};
  std::vector<bool> active_free{true};
  std::vector<std::set<int>> passive_used(1);
  auto cellOf = [&](const Eigen::Isometry3d& T) {
    const Eigen::Vector3d p = T.translation() / spec.edge;
    return std::make_tuple(std::lround(p.x()), std::lround(p.y()), std::lround(p.z()));
  };

  a.ids.push_back("m1");
  for (int i = 1; i < req.modules; ++i) {
    bool placed = false;
    for (int attempt = 0; attempt < 1000 && !placed; ++attempt) {
      const int host = req.chain ? i - 1 : uniform(i);
      const int face = passive_faces[uniform(static_cast<int>(passive_faces.size()))];
      const auto& orients = spec.face(face).orientations;
      const int N = orients[uniform(static_cast<int>(orients.size()))];
      const Eigen::Isometry3d T_ap = T_active_passive(spec, face, N);
      Connection c;
      c.face = face;
      c.orientation = N;
      Eigen::Isometry3d T_new;
      if (unit(rng) < req.reverse_dock_probability) {
        // host's active face onto the new module's passive face
        if (!active_free[host]) continue;
        T_new = T_0_m[host] * T_ap;
        c.active = host;
        c.passive = i;
      } else {
        if (passive_used[host].count(face)) continue;
        T_new = T_0_m[host] * T_ap.inverse();
        c.active = i;
        c.passive = host;
      }
      if (cells.count(cellOf(T_new))) continue;
      cells.insert(cellOf(T_new));
      T_0_m.push_back(T_new);
      active_free.push_back(true);
      passive_used.emplace_back();
      if (c.active == host) {
        active_free[host] = false;
        passive_used[i].insert(face);
      } else {
        active_free[i] = false;
        passive_used[host].insert(face);
      }
      a.connections.push_back(c);
      a.ids.push_back("m" + std::to_string(i + 1));
      placed = true;
    }
    if (!placed) throw std::runtime_error("randomTreeAssembly: could not place module " + std::to_string(i + 1));
  }
  // Shuffle the file order of the connections so that traversal order is exercised too.
  std::shuffle(a.connections.begin(), a.connections.end(), rng);
  a.base = req.random_base ? uniform(req.modules) : 0;
  if (req.random_base_pose) {
    std::uniform_real_distribution<double> ang(-M_PI, M_PI);
    a.T_world_base = poseFromXyzRpy(Eigen::Vector3d(unit(rng), unit(rng), unit(rng)),
                                    Eigen::Vector3d(ang(rng), ang(rng) / 2, ang(rng)));
  } else {
    a.T_world_base = poseFromXyzRpy(Eigen::Vector3d(0, 0, spec.edge / 2), Eigen::Vector3d::Zero());
  }
  finalizeAssembly(a);
  return a;
}

}  // namespace m2r
