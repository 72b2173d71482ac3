#pragma once
// Independent implementations of the same dynamics, built from OUR exported URDF: Orocos KDL's tree RNEA
// and DART's articulated-body dynamics. Test and benchmark only. Joint vectors are converted between the
// peers' joint order and module order by joint name (the URDF names each revolute joint after its module).
#include <kdl/jntarray.hpp>
#include <kdl/tree.hpp>
#include <kdl/treeidsolver_recursive_newton_euler.hpp>
#include <kdl_parser/kdl_parser.hpp>

#include <dart/dynamics/DegreeOfFreedom.hpp>
#include <dart/dynamics/Joint.hpp>
#include <dart/dynamics/Skeleton.hpp>
#include <dart/utils/urdf/DartLoader.hpp>

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "m2r/topology/export_urdf.hpp"
#include "m2r/topology/kinematic_tree.hpp"

namespace m2r::peers {

/// KDL tree RNEA on the exported URDF.
class KdlModel {
 public:
  explicit KdlModel(const KinematicTree& tree) : n_(tree.numJoints()) {
    if (!kdl_parser::treeFromString(exportUrdf(tree), tree_)) throw std::runtime_error("kdl_parser rejected the URDF");
    index_.assign(n_, -1);
    for (const auto& [name, element] : tree_.getSegments()) {
      const KDL::Joint& j = GetTreeElementSegment(element).getJoint();
      if (j.getType() == KDL::Joint::None) continue;
      const int m = tree.assembly->indexOf(j.getName());
      if (m < 0) throw std::runtime_error("KDL joint '" + j.getName() + "' is not a module id");
      index_[m] = static_cast<int>(GetTreeElementQNr(element));
    }
    if (static_cast<int>(tree_.getNrOfJoints()) != n_) throw std::runtime_error("KDL tree has the wrong joint count");
    q_.resize(n_);
    qd_.resize(n_);
    qdd_.resize(n_);
    tau_.resize(n_);
    for (int b = 0; b < tree.numBodies(); ++b) link_names_.push_back(linkName(tree, b));
  }

  /// τ (module order) under gravity g (world frame); f_ext per body (root first), body frames, or empty.
  Eigen::VectorXd inverseDynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd,
                                  const Eigen::Vector3d& g, const std::vector<Eigen::Matrix<double, 6, 1>>& f_ext = {}) {
    KDL::TreeIdSolver_RNE solver(tree_, KDL::Vector(g.x(), g.y(), g.z()));
    KDL::WrenchMap wrenches;
    for (size_t b = 0; b < f_ext.size(); ++b)
      wrenches[link_names_[b]] = KDL::Wrench(KDL::Vector(f_ext[b][0], f_ext[b][1], f_ext[b][2]),
                                             KDL::Vector(f_ext[b][3], f_ext[b][4], f_ext[b][5]));
    return run(solver, q, qd, qdd, wrenches);
  }

  /// Runs an existing solver (benchmarks build it once); module order in and out.
  Eigen::VectorXd run(KDL::TreeIdSolver_RNE& solver, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                      const Eigen::VectorXd& qdd, const KDL::WrenchMap& wrenches = {}) {
    for (int m = 0; m < n_; ++m) {
      q_(index_[m]) = q[m];
      qd_(index_[m]) = qd[m];
      qdd_(index_[m]) = qdd[m];
    }
    if (solver.CartToJnt(q_, qd_, qdd_, wrenches, tau_) < 0) throw std::runtime_error("KDL TreeIdSolver_RNE failed");
    Eigen::VectorXd tau(n_);
    for (int m = 0; m < n_; ++m) tau[m] = tau_(index_[m]);
    return tau;
  }

  const KDL::Tree& tree() const { return tree_; }
  const std::vector<int>& index() const { return index_; }

 private:
  int n_;
  KDL::Tree tree_;
  std::vector<int> index_;  ///< KDL q index of module m
  std::vector<std::string> link_names_;
  KDL::JntArray q_, qd_, qdd_, tau_;
};

/// DART skeleton from the exported URDF.
class DartModel {
 public:
  explicit DartModel(const KinematicTree& tree) : n_(tree.numJoints()) {
    dart::utils::DartLoader loader;
    skel_ = loader.parseSkeletonString(exportUrdf(tree), "file:///m2r/");
    if (!skel_) throw std::runtime_error("DART rejected the URDF");
    if (static_cast<int>(skel_->getNumDofs()) != n_)
      throw std::runtime_error("DART skeleton has " + std::to_string(skel_->getNumDofs()) + " dofs, expected " +
                               std::to_string(n_));
    index_.assign(n_, -1);
    for (int m = 0; m < n_; ++m) {
      auto* j = skel_->getJoint(tree.assembly->ids[m]);
      if (!j) throw std::runtime_error("DART has no joint named " + tree.assembly->ids[m]);
      index_[m] = static_cast<int>(j->getDof(0)->getIndexInSkeleton());
    }
    P_ = Eigen::MatrixXd::Zero(n_, n_);  // x_dart = P x_module
    for (int m = 0; m < n_; ++m) P_(index_[m], m) = 1.0;
  }

  void setState(const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const Eigen::Vector3d& g) {
    skel_->setGravity(g);
    skel_->setPositions(P_ * q);
    skel_->setVelocities(P_ * qd);
  }
  Eigen::VectorXd inverseDynamics(const Eigen::VectorXd& qdd) {
    skel_->setAccelerations(P_ * qdd);
    skel_->computeInverseDynamics(false, false, false);
    // Per DOF: getForces() returns a vector allocated inside libdart, and under AddressSanitizer Eigen
    // frees with its own aligned allocator (EIGEN_MALLOC_ALREADY_ALIGNED is off there) -> a bad free.
    Eigen::VectorXd f(n_);
    for (int i = 0; i < n_; ++i) f[i] = skel_->getForce(static_cast<std::size_t>(i));
    return P_.transpose() * f;
  }
  Eigen::MatrixXd massMatrix() { return P_.transpose() * skel_->getMassMatrix() * P_; }
  Eigen::VectorXd coriolisForces() { return P_.transpose() * skel_->getCoriolisForces(); }
  Eigen::VectorXd gravityForces() { return P_.transpose() * skel_->getGravityForces(); }

  dart::dynamics::SkeletonPtr skeleton() const { return skel_; }
  const Eigen::MatrixXd& permutation() const { return P_; }

 private:
  int n_;
  dart::dynamics::SkeletonPtr skel_;
  std::vector<int> index_;
  Eigen::MatrixXd P_;
};

}  // namespace m2r::peers
