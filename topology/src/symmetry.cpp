#include "m2r/topology/symmetry.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "m2r/topology/docking.hpp"
#include "m2r/topology/errors.hpp"

namespace m2r {

namespace {

std::array<Eigen::Matrix3i, 24> makeRotations() {
  std::vector<Eigen::Matrix3i> all;
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (const auto& p : perms)
    for (int s = 0; s < 8; ++s) {
      Eigen::Matrix3i R = Eigen::Matrix3i::Zero();
      for (int r = 0; r < 3; ++r) R(r, p[r]) = (s >> r) & 1 ? -1 : 1;
      if (R.cast<double>().determinant() > 0) all.push_back(R);
    }
  auto key = [](const Eigen::Matrix3i& R) {
    std::array<int, 9> k{};
    for (int i = 0; i < 9; ++i) k[static_cast<size_t>(i)] = R(i / 3, i % 3);
    return k;
  };
  std::sort(all.begin(), all.end(), [&](const Eigen::Matrix3i& a, const Eigen::Matrix3i& b) {
    const bool ia = a == Eigen::Matrix3i::Identity(), ib = b == Eigen::Matrix3i::Identity();
    if (ia != ib) return ia;
    return key(a) < key(b);
  });
  std::array<Eigen::Matrix3i, 24> out;
  for (size_t i = 0; i < 24; ++i) out[i] = all.at(i);
  return out;
}

struct RotationTables {
  std::array<Eigen::Matrix3i, 24> R = makeRotations();
  std::array<std::array<int, 24>, 24> product{};
  std::array<int, 24> inverse{};
  RotationTables() {
    for (int a = 0; a < 24; ++a) {
      for (int b = 0; b < 24; ++b) {
        const Eigen::Matrix3i P = R[a] * R[b];
        for (int c = 0; c < 24; ++c)
          if (R[c] == P) product[a][b] = c;
      }
      for (int c = 0; c < 24; ++c)
        if (R[c] == R[a].transpose()) inverse[a] = c;
    }
  }
};

const RotationTables& tables() {
  static const RotationTables t;
  return t;
}

std::string str(const Eigen::Vector3d& v) {
  std::ostringstream os;
  os << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]";
  return os.str();
}

bool near(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double tol) { return (a - b).cwiseAbs().maxCoeff() <= tol; }

bool nearPose(const Eigen::Isometry3d& A, const Eigen::Isometry3d& B, double ptol) {
  return (A.linear() - B.linear()).cwiseAbs().maxCoeff() <= 1e-9 &&
         (A.translation() - B.translation()).cwiseAbs().maxCoeff() <= ptol;
}

// The passive dock matching T (pose of the passive module in the active module's frame), or {-1, 0}.
DockLabel findDock(const ModuleSpec& spec, const Eigen::Isometry3d& T, double ptol) {
  for (size_t f = 0; f < spec.faces.size(); ++f) {
    if (spec.faces[f].role != FaceRole::Passive) continue;
    std::vector<int> orients = spec.faces[f].orientations;
    std::sort(orients.begin(), orients.end());
    for (int n : orients)
      if (nearPose(T_active_passive(spec, static_cast<int>(f), n), T, ptol)) return {static_cast<int>(f), n};
  }
  return {-1, 0};
}

// Why rotation G is not a symmetry of spec, or "" when it is (then fills `sym`).
std::string checkCandidate(const ModuleSpec& spec, int rot, ModuleSymmetry& sym) {
  const Eigen::Matrix3d G = tables().R[rot].cast<double>();
  const Eigen::Matrix3d Gi = G.transpose();
  const double ptol = 1e-9 * spec.edge;
  // Joint: G maps the axis line onto itself.
  const Eigen::Vector3d a = spec.joint.axis, p = spec.joint.point;
  if (near(Gi * a, a, 1e-9)) {
    sym.axis_sign = +1;
  } else if (near(Gi * a, -a, 1e-9)) {
    sym.axis_sign = -1;
  } else {
    return "maps the joint axis " + str(a) + " to " + str(Gi * a);
  }
  const Eigen::Vector3d dp = Gi * p - p;
  if ((dp - dp.dot(a) * a).norm() > ptol) return "moves the joint axis line off itself";
  // Mass distribution and geometry of each frame.
  for (int f = 0; f < 2; ++f) {
    const FrameSpec& fs = spec.frames[static_cast<size_t>(f)];
    if (!near(Gi * fs.com, fs.com, ptol))
      return "moves the centre of mass of frame '" + fs.name + "' from " + str(fs.com) + " to " + str(Gi * fs.com);
    const Eigen::Matrix3d J = Gi * fs.inertia * G;
    if ((J - fs.inertia).cwiseAbs().maxCoeff() > 1e-9 * fs.inertia.norm())
      return "changes the inertia of frame '" + fs.name + "'";
    for (const Box& b : fs.boxes) {
      const Eigen::Vector3d c = Gi * b.center;
      const Eigen::Vector3d s = (Gi.cwiseAbs() * b.size);
      const bool found = std::any_of(fs.boxes.begin(), fs.boxes.end(), [&](const Box& o) {
        return near(o.center, c, ptol) && near(o.size, s, ptol);
      });
      if (!found) return "maps box '" + b.name + "' of frame '" + fs.name + "' onto no box of that frame";
    }
  }
  // Faces: position, normal, frame and role.
  sym.face_map.assign(spec.faces.size(), -1);
  for (size_t f = 0; f < spec.faces.size(); ++f) {
    const FaceSpec& F = spec.faces[f];
    const Eigen::Vector3d o = Gi * F.T_frame_face.translation();
    const Eigen::Vector3d nrm = Gi * F.T_frame_face.linear().col(2);
    for (size_t g = 0; g < spec.faces.size(); ++g) {
      const FaceSpec& H = spec.faces[g];
      if (near(H.T_frame_face.translation(), o, ptol) && near(H.T_frame_face.linear().col(2), nrm, 1e-9))
        sym.face_map[f] = static_cast<int>(g);
    }
    if (sym.face_map[f] < 0) return "maps face " + F.name + " onto no face";
    const FaceSpec& H = spec.face(sym.face_map[f]);
    if (H.frame != F.frame) return "maps face " + F.name + " (frame '" + spec.frames[F.frame].name + "') onto face " + H.name + " of the other frame";
    if (H.role != F.role) return "maps face " + F.name + " onto face " + H.name + " of the other role";
  }
  return "";
}

}  // namespace

const std::array<Eigen::Matrix3i, 24>& latticeRotations() { return tables().R; }

int latticeRotationIndex(const Eigen::Matrix3d& R, double tol) {
  for (int i = 0; i < 24; ++i)
    if ((tables().R[i].cast<double>() - R).cwiseAbs().maxCoeff() <= tol) return i;
  return -1;
}

int latticeRotationProduct(int a, int b) { return tables().product.at(a).at(b); }
int latticeRotationInverse(int a) { return tables().inverse.at(a); }

void requireLatticeModule(const ModuleSpec& spec) {
  for (size_t f = 0; f < spec.faces.size(); ++f) {
    if (spec.faces[f].role != FaceRole::Passive) continue;
    for (int n : spec.faces[f].orientations) {
      const Eigen::Isometry3d T = T_active_passive(spec, static_cast<int>(f), n);
      const Eigen::Vector3d c = T.translation() / spec.edge;
      const bool on_lattice = (c - c.array().round().matrix()).cwiseAbs().maxCoeff() <= 1e-9;
      if (latticeRotationIndex(T.linear()) < 0 || !on_lattice) {
        std::ostringstream os;
        os << "the dock onto face " << spec.faces[f].name << " with orientation " << n
           << " does not keep modules on the cubic lattice of pitch " << spec.edge << " m (the passive module lands at "
           << str(T.translation()) << " with rotation [" << T.linear().row(0) << "; " << T.linear().row(1) << "; "
           << T.linear().row(2) << "]); enumeration needs a lattice module";
        throw InputError(spec.source, 0, os.str());
      }
    }
  }
}

ModuleSymmetryGroup deriveModuleSymmetry(const ModuleSpec& spec) {
  requireLatticeModule(spec);
  ModuleSymmetryGroup group;
  group.num_faces = static_cast<int>(spec.faces.size());
  for (const FaceSpec& f : spec.faces)
    for (int n : f.orientations) group.max_orientation = std::max(group.max_orientation, n + 1);
  const double ptol = 1e-9 * spec.edge;
  for (int rot = 0; rot < 24; ++rot) {
    ModuleSymmetry sym;
    sym.rotation = rot;
    std::string why = checkCandidate(spec, rot, sym);
    if (why.empty()) {
      // Every allowed dock must stay an allowed dock when either side is re-described.
      const Eigen::Isometry3d G(Eigen::Matrix3d(tables().R[rot].cast<double>()));
      for (size_t f = 0; f < spec.faces.size() && why.empty(); ++f) {
        if (spec.faces[f].role != FaceRole::Passive) continue;
        for (int n : spec.faces[f].orientations) {
          const Eigen::Isometry3d T = T_active_passive(spec, static_cast<int>(f), n);
          const DockLabel as_passive = findDock(spec, T * G, ptol);
          const DockLabel as_active = findDock(spec, G.inverse() * T, ptol);
          if (as_passive.face < 0 || as_active.face < 0) {
            why = "turns the dock onto " + spec.faces[f].name + " with orientation " + std::to_string(n) +
                  " into one the module file does not allow";
            break;
          }
        }
      }
    }
    if (why.empty()) {
      group.elements.push_back(sym);
    } else {
      group.rejected.emplace_back(rot, why);
    }
  }
  if (group.elements.empty() || group.elements[0].rotation != 0)
    throw std::logic_error("deriveModuleSymmetry: the identity failed its own test");
  const int h = group.order();
  group.table_.assign(static_cast<size_t>(h * h * group.num_faces * group.max_orientation), DockLabel{});
  for (int ga = 0; ga < h; ++ga) {
    const Eigen::Isometry3d Ga(Eigen::Matrix3d(tables().R[group.elements[ga].rotation].cast<double>()));
    for (int gp = 0; gp < h; ++gp) {
      const Eigen::Isometry3d Gp(Eigen::Matrix3d(tables().R[group.elements[gp].rotation].cast<double>()));
      for (int f = 0; f < group.num_faces; ++f) {
        if (spec.face(f).role != FaceRole::Passive) continue;
        for (int n : spec.face(f).orientations) {
          const DockLabel d = findDock(spec, Ga.inverse() * T_active_passive(spec, f, n) * Gp, ptol);
          if (d.face < 0) throw std::logic_error("deriveModuleSymmetry: a composed symmetry broke a dock");
          group.table_[group.index(ga, gp, f, n)] = d;
        }
      }
    }
  }
  return group;
}

}  // namespace m2r
