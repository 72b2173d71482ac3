#pragma once
// Shared oracles for the topology tests: Table 1 typed as the paper prints it, an independent
// separating-axis overlap test for oriented boxes, and small helpers for poses and error messages.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <functional>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "m2r/topology/errors.hpp"

namespace m2r::test {

inline std::string sourcePath(const std::string& relative) { return std::string(M2R_SOURCE_DIR) + "/" + relative; }
inline std::string dataPath(const std::string& relative) { return sourcePath("tests/data/" + relative); }

/// A seven-module tree whose name and ids have XML's special characters, "--", a YAML comment sign and
/// non-ASCII UTF-8: what every exporter must escape.
inline std::string awkwardNamesAssembly() {
  return
      "name: \"<robot> & 'x' \\\"y\\\" -- \u00fc\"\n"
      "modules: [\"<m1>\", \"a&b\", \"--\", \"'q'\", \"\\\"d\\\"\", \"m\u00fc\u2192\U0001F916\", \"c: #1\"]\n"
      "connections:\n"
      "  - {active: \"a&b\", passive: \"<m1>\", face: C2, orientation: 0}\n"
      "  - {active: \"--\", passive: \"a&b\", face: C2, orientation: 0}\n"
      "  - {active: \"'q'\", passive: \"--\", face: C1, orientation: 0}\n"
      "  - {active: \"\\\"d\\\"\", passive: \"'q'\", face: C3, orientation: 0}\n"
      "  - {active: \"m\u00fc\u2192\U0001F916\", passive: \"\\\"d\\\"\", face: C2, orientation: 1}\n"
      "  - {active: \"c: #1\", passive: \"<m1>\", face: C3, orientation: 2}\n";
}

inline Eigen::Matrix4d homogeneous(const Eigen::Matrix3d& R) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = R;
  return T;
}

/// Table 1 of the paper (Section 2, Eq. 2), typed from the printed matrices, for k = 1..3 and N = 0..3:
/// T = Transy(l) * I_k * O_k^N, as 4x4 homogeneous matrices.
inline Eigen::Matrix4d table1(int k, int N, double l) {
  Eigen::Matrix3d I, O;
  switch (k) {
    case 1:
      I << 0, -1, 0,  //
          1, 0, 0,    //
          0, 0, 1;
      O << 1, 0, 0,  //
          0, 0, -1,  //
          0, 1, 0;
      break;
    case 2:
      I << 1, 0, 0,  //
          0, 1, 0,   //
          0, 0, 1;
      O << 0, 0, 1,  //
          0, 1, 0,   //
          -1, 0, 0;
      break;
    case 3:
      I << 0, 1, 0,  //
          -1, 0, 0,  //
          0, 0, 1;
      O << 1, 0, 0,  //
          0, 0, 1,   //
          0, -1, 0;
      break;
    default:
      ADD_FAILURE() << "table1: k must be 1..3, got " << k;
      return Eigen::Matrix4d::Identity();
  }
  Eigen::Matrix4d transy = Eigen::Matrix4d::Identity();
  transy(1, 3) = l;
  Eigen::Matrix4d Ok_N = Eigen::Matrix4d::Identity();
  for (int i = 0; i < N; ++i) Ok_N = Ok_N * homogeneous(O);
  return transy * homogeneous(I) * Ok_N;
}

inline std::string str(const Eigen::MatrixXd& m) {
  std::ostringstream os;
  os.precision(17);
  os << m;
  return os.str();
}

/// Max absolute entry difference of two poses (rotation and translation together).
inline double poseDiff(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff();
}

/// An oriented box in the world: centre, axes (columns of R) and half extents.
struct Obb {
  Eigen::Vector3d c;
  Eigen::Matrix3d R;
  Eigen::Vector3d h;
};

/// Separating-axis test for two oriented boxes (Gottschalk et al. 1996, 15 axes). Returns the smallest
/// penetration over all candidate axes: > 0 the interiors overlap by that much along the best separating
/// direction, <= 0 they are separated (or touch). Independent of FCL.
inline double obbPenetration(const Obb& A, const Obb& B) {
  std::vector<Eigen::Vector3d> axes;
  for (int i = 0; i < 3; ++i) axes.push_back(A.R.col(i));
  for (int i = 0; i < 3; ++i) axes.push_back(B.R.col(i));
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d n = A.R.col(i).cross(B.R.col(j));
      if (n.norm() > 1e-9) axes.push_back(n.normalized());
    }
  const Eigen::Vector3d d = B.c - A.c;
  double best = 1e300;
  for (const Eigen::Vector3d& n : axes) {
    double ra = 0, rb = 0;
    for (int i = 0; i < 3; ++i) {
      ra += A.h(i) * std::abs(A.R.col(i).dot(n));
      rb += B.h(i) * std::abs(B.R.col(i).dot(n));
    }
    best = std::min(best, ra + rb - std::abs(d.dot(n)));
  }
  return best;
}

/// Runs `f`, expects an InputError whose file() is `file`, whose line() is `line` (-1: don't check) and
/// whose what() matches every regex in `patterns` (ECMAScript, searched, not anchored).
inline void expectInputError(const std::function<void()>& f, const std::string& file, int line,
                             const std::vector<std::string>& patterns) {
  try {
    f();
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.file(), file) << what;
    if (line >= 0) {
      EXPECT_EQ(e.line(), line) << what;
    }
    // what() leads with "FILE:LINE:" so a user sees where.
    std::string head = file.empty() ? std::string() : file + ":";
    if (line > 0) head += std::to_string(line) + ":";
    EXPECT_EQ(what.rfind(head, 0), 0u) << "message does not start with '" << head << "': " << what;
    for (const std::string& p : patterns)
      EXPECT_TRUE(std::regex_search(what, std::regex(p))) << "message '" << what << "' does not match /" << p << "/";
    return;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected m2r::InputError, got another exception: " << e.what();
    return;
  }
  ADD_FAILURE() << "expected m2r::InputError for " << file << ", nothing was thrown";
}

}  // namespace m2r::test
