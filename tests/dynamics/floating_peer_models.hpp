#pragma once
// The floating-base peers, built from OUR exports with the root set free: DART's skeleton from the URDF
// with the world weld replaced by a FreeJoint, and MuJoCo's model from the MJCF with a <freejoint/> in the
// root body. Each converts between its own base coordinates and floating_base.hpp's (test only):
//
//   DART FreeJoint (transforms from parent and child set to identity): positions [log R; p]
//     (convertToPositions), velocities [ω; v] = the root's twist in the ROOT frame, angular first; its
//     relative Jacobian is then the identity, so accelerations are [ω̇; v̇] and forces [n; f]. A pure
//     permutation of ours ([v; ω; α]).
//   MuJoCo free joint: qpos [p; (w, x, y, z)], qvel [ṗ in the WORLD frame; ω in the root frame],
//     qacc its derivative [p̈; ω̇], qfrc [f in the world frame; n in the root frame]. With
//     T = blockdiag(R_world_root, 1, 1): qvel = T v, p̈ = R (v̇ + ω × v), qfrc = T⁻ᵀ τ = T τ, M_ours = Tᵀ M T.
#include <mujoco/mujoco.h>
#include <unistd.h>

#include <dart/dynamics/FreeJoint.hpp>
#include <filesystem>
#include <fstream>

#include "m2r/topology/export_mjcf.hpp"
#include "peer_models.hpp"

namespace m2r::peers {

class DartFloatingModel {
 public:
  explicit DartFloatingModel(const KinematicTree& tree) : n_(tree.numJoints()) {
    dart::utils::DartLoader loader;
    skel_ = loader.parseSkeletonString(exportUrdf(tree), "file:///m2r/");
    if (!skel_) throw std::runtime_error("DART rejected the URDF");
    dart::dynamics::BodyNode* root = skel_->getRootBodyNode();
    if (root->getName() != linkName(tree, 0))
      throw std::runtime_error("DART's root body is " + root->getName() + ", expected " + linkName(tree, 0));
    free_ = root->changeParentJointType<dart::dynamics::FreeJoint>();
    free_->setTransformFromParentBodyNode(Eigen::Isometry3d::Identity());
    free_->setTransformFromChildBodyNode(Eigen::Isometry3d::Identity());
    if (static_cast<int>(skel_->getNumDofs()) != 6 + n_)
      throw std::runtime_error("DART skeleton has " + std::to_string(skel_->getNumDofs()) + " dofs, expected " +
                               std::to_string(6 + n_));
    P_ = Eigen::MatrixXd::Zero(6 + n_, 6 + n_);  // x_dart = P x_ours
    for (int i = 0; i < 3; ++i) {
      P_(free_->getIndexInSkeleton(i), 3 + i) = 1.0;  // ω
      P_(free_->getIndexInSkeleton(3 + i), i) = 1.0;  // v
    }
    for (int m = 0; m < n_; ++m) {
      auto* j = skel_->getJoint(tree.assembly->ids[m]);
      if (!j) throw std::runtime_error("DART has no joint named " + tree.assembly->ids[m]);
      P_(j->getDof(0)->getIndexInSkeleton(), 6 + m) = 1.0;
    }
  }

  /// q, v in floating_base.hpp's coordinates.
  void setState(const Eigen::VectorXd& q, const Eigen::VectorXd& v, const Eigen::Vector3d& g) {
    skel_->setGravity(g);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    const Eigen::Vector4d c = q.segment<4>(3);
    T.linear() = Eigen::Quaterniond(c[3], c[0], c[1], c[2]).normalized().toRotationMatrix();
    T.translation() = q.head<3>();
    Eigen::VectorXd pos(6 + n_);
    pos.setZero();
    Eigen::VectorXd x = Eigen::VectorXd::Zero(6 + n_);
    x.tail(n_) = q.tail(n_);
    pos = P_ * x;  // the joint angles at their DART indices
    const Eigen::Vector6d root = dart::dynamics::FreeJoint::convertToPositions(T);
    for (int i = 0; i < 6; ++i) pos[free_->getIndexInSkeleton(i)] = root[i];
    skel_->setPositions(pos);
    skel_->setVelocities(P_ * v);
  }
  Eigen::VectorXd inverseDynamics(const Eigen::VectorXd& a) {
    skel_->setAccelerations(P_ * a);
    skel_->computeInverseDynamics(false, false, false);
    Eigen::VectorXd f(6 + n_);
    for (int i = 0; i < 6 + n_; ++i) f[i] = skel_->getForce(static_cast<std::size_t>(i));
    return P_.transpose() * f;
  }
  Eigen::VectorXd forwardDynamics(const Eigen::VectorXd& tau) {
    skel_->setForces(P_ * tau);
    skel_->computeForwardDynamics();
    Eigen::VectorXd a(6 + n_);
    for (int i = 0; i < 6 + n_; ++i) a[i] = skel_->getAcceleration(static_cast<std::size_t>(i));
    return P_.transpose() * a;
  }
  Eigen::MatrixXd massMatrix() { return P_.transpose() * skel_->getMassMatrix() * P_; }
  /// The root's twist as DART sees it, in the root frame, ours order [v; ω].
  Eigen::Matrix<double, 6, 1> rootTwist() {
    const Eigen::Vector6d V = skel_->getRootBodyNode()->getSpatialVelocity();
    Eigen::Matrix<double, 6, 1> out;
    out << V.tail<3>(), V.head<3>();
    return out;
  }

  dart::dynamics::SkeletonPtr skeleton() const { return skel_; }
  const Eigen::MatrixXd& permutation() const { return P_; }

 private:
  int n_;
  dart::dynamics::SkeletonPtr skel_;
  dart::dynamics::FreeJoint* free_ = nullptr;
  Eigen::MatrixXd P_;
};

class MujocoFloatingModel {
 public:
  explicit MujocoFloatingModel(const KinematicTree& tree) : n_(tree.numJoints()) {
    std::string xml = exportMjcf(tree);
    const size_t at = xml.find("<body ");  // the first body of the worldbody is the root (export_mjcf.hpp)
    if (at == std::string::npos) throw std::runtime_error("no body in the MJCF");
    const size_t eol = xml.find('\n', at);
    xml.insert(eol + 1, "      <freejoint name=\"m2r_root\"/>\n");
    static int counter = 0;
    const std::string path = (std::filesystem::temp_directory_path() /
                              ("m2r_floating_peer_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) +
                               ".xml")).string();
    {
      std::ofstream out(path);
      out << xml;
    }
    char error[1000] = "";
    m_ = mj_loadXML(path.c_str(), nullptr, error, sizeof error);
    std::filesystem::remove(path);
    if (!m_) throw std::runtime_error(std::string("MuJoCo rejected the MJCF: ") + error);
    m_->opt.disableflags |= mjDSBL_CONSTRAINT;  // joint limits and contacts are not part of the comparison
    d_ = mj_makeData(m_);
    if (m_->nv != 6 + n_) throw std::runtime_error("MuJoCo has " + std::to_string(m_->nv) + " dofs");
    const int free = mj_name2id(m_, mjOBJ_JOINT, "m2r_root");
    if (free < 0 || m_->jnt_type[free] != mjJNT_FREE) throw std::runtime_error("no free joint");
    free_q_ = m_->jnt_qposadr[free];
    free_v_ = m_->jnt_dofadr[free];
    for (int m = 0; m < n_; ++m) {
      const int j = mj_name2id(m_, mjOBJ_JOINT, tree.assembly->ids[m].c_str());
      if (j < 0) throw std::runtime_error("MuJoCo has no joint named " + tree.assembly->ids[m]);
      qadr_.push_back(m_->jnt_qposadr[j]);
      vadr_.push_back(m_->jnt_dofadr[j]);
    }
  }
  MujocoFloatingModel(const MujocoFloatingModel&) = delete;
  MujocoFloatingModel& operator=(const MujocoFloatingModel&) = delete;
  ~MujocoFloatingModel() {
    mj_deleteData(d_);
    mj_deleteModel(m_);
  }

  void setState(const Eigen::VectorXd& q, const Eigen::VectorXd& v, const Eigen::Vector3d& g) {
    for (int i = 0; i < 3; ++i) m_->opt.gravity[i] = g[i];
    const Eigen::Vector4d c = q.segment<4>(3);
    const Eigen::Quaterniond quat = Eigen::Quaterniond(c[3], c[0], c[1], c[2]).normalized();
    R_ = quat.toRotationMatrix();
    w_ = v.segment<3>(3);
    v_ = v.head<3>();
    for (int i = 0; i < 3; ++i) d_->qpos[free_q_ + i] = q[i];
    d_->qpos[free_q_ + 3] = quat.w();
    d_->qpos[free_q_ + 4] = quat.x();
    d_->qpos[free_q_ + 5] = quat.y();
    d_->qpos[free_q_ + 6] = quat.z();
    const Eigen::Vector3d pdot = R_ * v_;
    for (int i = 0; i < 3; ++i) {
      d_->qvel[free_v_ + i] = pdot[i];
      d_->qvel[free_v_ + 3 + i] = w_[i];
    }
    for (int m = 0; m < n_; ++m) {
      d_->qpos[qadr_[m]] = q[7 + m];
      d_->qvel[vadr_[m]] = v[6 + m];
    }
  }
  Eigen::VectorXd inverseDynamics(const Eigen::VectorXd& a) {
    const Eigen::Vector3d pddot = R_ * (a.head<3>() + w_.cross(v_));
    for (int i = 0; i < 3; ++i) {
      d_->qacc[free_v_ + i] = pddot[i];
      d_->qacc[free_v_ + 3 + i] = a[3 + i];
    }
    for (int m = 0; m < n_; ++m) d_->qacc[vadr_[m]] = a[6 + m];
    mj_inverse(m_, d_);
    Eigen::VectorXd tau(6 + n_);
    Eigen::Vector3d f;
    for (int i = 0; i < 3; ++i) {
      f[i] = d_->qfrc_inverse[free_v_ + i];
      tau[3 + i] = d_->qfrc_inverse[free_v_ + 3 + i];
    }
    tau.head<3>() = R_.transpose() * f;
    for (int m = 0; m < n_; ++m) tau[6 + m] = d_->qfrc_inverse[vadr_[m]];
    return tau;
  }
  Eigen::VectorXd forwardDynamics(const Eigen::VectorXd& tau) {
    mju_zero(d_->ctrl, m_->nu);
    const Eigen::Vector3d f = R_ * tau.head<3>();
    for (int i = 0; i < 3; ++i) {
      d_->qfrc_applied[free_v_ + i] = f[i];
      d_->qfrc_applied[free_v_ + 3 + i] = tau[3 + i];
    }
    for (int m = 0; m < n_; ++m) d_->qfrc_applied[vadr_[m]] = tau[6 + m];
    mj_forward(m_, d_);
    Eigen::VectorXd a(6 + n_);
    Eigen::Vector3d pddot;
    for (int i = 0; i < 3; ++i) {
      pddot[i] = d_->qacc[free_v_ + i];
      a[3 + i] = d_->qacc[free_v_ + 3 + i];
    }
    a.head<3>() = R_.transpose() * pddot - w_.cross(v_);
    for (int m = 0; m < n_; ++m) a[6 + m] = d_->qacc[vadr_[m]];
    return a;
  }
  /// Ours: M = Tᵀ M_mujoco T, T = blockdiag(R, 1, 1), in our dof order. After setState.
  Eigen::MatrixXd massMatrix() {
    mj_forward(m_, d_);
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> full(m_->nv, m_->nv);
    mj_fullM(m_, full.data(), d_->qM);
    Eigen::MatrixXd T = Eigen::MatrixXd::Zero(m_->nv, 6 + n_);  // mujoco dof <- ours
    T.block(free_v_, 0, 3, 3) = R_;
    for (int i = 0; i < 3; ++i) T(free_v_ + 3 + i, 3 + i) = 1.0;
    for (int m = 0; m < n_; ++m) T(vadr_[m], 6 + m) = 1.0;
    return T.transpose() * Eigen::MatrixXd(full) * T;
  }

 private:
  int n_;
  mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
  int free_q_ = 0, free_v_ = 0;
  std::vector<int> qadr_, vadr_;
  Eigen::Matrix3d R_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d v_ = Eigen::Vector3d::Zero(), w_ = Eigen::Vector3d::Zero();
};

}  // namespace m2r::peers
