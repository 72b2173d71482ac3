// The MJCF exporter against MuJoCo itself: the model loads, has one hinge per module named after it with
// the module's range, the total mass of the assembly, and MuJoCo's kinematics put every body where ours
// puts the link body, at zero and at random joint vectors. A loop assembly (the ring) exports its spanning
// tree and one weld per closing dock (its accelerations: tests/dynamics/mujoco_loop_test.cpp).
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "m2r/topology/export_mjcf.hpp"
#include "m2r/topology/export_urdf.hpp"
#include "m2r/topology/forward_kinematics.hpp"
#include "m2r/topology/random_assembly.hpp"

namespace m2r {
namespace {

void checkAgainstMujoco(const Assembly& a, std::mt19937_64& rng, int samples) {
  const KinematicTree tree = buildKinematicTree(a);
  SCOPED_TRACE("assembly:\n" + assemblyToYaml(a));
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("m2r_mjcf_test_" + std::to_string(::getpid()) + ".xml")).string();
  {
    std::ofstream out(path);
    out << exportMjcf(tree);
  }
  char error[1000] = "";
  mjModel* model = mj_loadXML(path.c_str(), nullptr, error, sizeof error);
  std::filesystem::remove(path);
  ASSERT_NE(model, nullptr) << "MuJoCo rejected the MJCF: " << error;
  mjData* d = mj_makeData(model);

  EXPECT_EQ(model->njnt, a.size());
  EXPECT_EQ(model->nbody, tree.numBodies() + 1);  // + world
  EXPECT_NEAR(mj_getTotalmass(model), a.size() * a.spec->mass(), 1e-9);
  EXPECT_EQ(model->nu, a.size());
  // One weld per loop-closing dock, between the link bodies that hold its two frames.
  ASSERT_EQ(model->neq, static_cast<int>(tree.loops.size()));
  for (int e = 0; e < model->neq; ++e) {
    const LoopClosure& l = tree.loops[e];
    EXPECT_EQ(model->eq_type[e], mjEQ_WELD);
    EXPECT_EQ(model->eq_obj1id[e], mj_name2id(model, mjOBJ_BODY, linkName(tree, tree.body_of_frame[l.active.module][l.active.frame]).c_str()));
    EXPECT_EQ(model->eq_obj2id[e], mj_name2id(model, mjOBJ_BODY, linkName(tree, tree.body_of_frame[l.passive.module][l.passive.frame]).c_str()));
  }
  std::vector<int> qadr(a.size());
  for (int m = 0; m < a.size(); ++m) {
    const int j = mj_name2id(model, mjOBJ_JOINT, a.ids[m].c_str());
    ASSERT_GE(j, 0) << "no joint named " << a.ids[m];
    EXPECT_EQ(model->jnt_type[j], mjJNT_HINGE);
    EXPECT_DOUBLE_EQ(model->jnt_range[2 * j], a.spec->joint.lower);
    EXPECT_DOUBLE_EQ(model->jnt_range[2 * j + 1], a.spec->joint.upper);
    qadr[m] = model->jnt_qposadr[j];
  }
  std::uniform_real_distribution<double> angle(a.spec->joint.lower, a.spec->joint.upper);
  KinematicsData data(tree);
  for (int s = 0; s < samples; ++s) {
    Eigen::VectorXd alpha = Eigen::VectorXd::Zero(a.size());
    if (s > 0)
      for (int m = 0; m < a.size(); ++m) alpha[m] = angle(rng);
    forwardKinematics(tree, data, alpha);
    for (int m = 0; m < a.size(); ++m) d->qpos[qadr[m]] = alpha[m];
    mj_kinematics(model, d);
    for (int k = 0; k < tree.numBodies(); ++k) {
      const int b = mj_name2id(model, mjOBJ_BODY, linkName(tree, k).c_str());
      ASSERT_GE(b, 0);
      const Eigen::Vector3d p(d->xpos[3 * b], d->xpos[3 * b + 1], d->xpos[3 * b + 2]);
      Eigen::Matrix3d R;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) R(r, c) = d->xmat[9 * b + 3 * r + c];
      // MuJoCo stores poses in float-free double but normalises quaternions: 1e-9 is far below any error.
      EXPECT_LT((p - data.T_world_body[k].translation()).norm(), 1e-9) << "body " << linkName(tree, k) << " alpha " << alpha.transpose();
      EXPECT_LT((R - data.T_world_body[k].linear()).norm(), 1e-9) << "body " << linkName(tree, k) << " alpha " << alpha.transpose();
      // Body mass from the model's inertials.
      EXPECT_NEAR(model->body_mass[b], tree.bodies[k].mass, 1e-12);
    }
  }
  mj_deleteData(d);
  mj_deleteModel(model);
}

// Ids with XML's special characters, "--" and non-ASCII UTF-8: MuJoCo loads the file and finds every joint
// and body under its name.
TEST(ExportMjcf, AwkwardNamesAreEscaped) {
  const std::string text =
      "name: \"<robot> & 'x' \\\"y\\\" -- \u00fc\"\n"
      "modules: [\"<m1>\", \"a&b\", \"--\", \"'q'\", \"\\\"d\\\"\", \"m\u00fc\u2192\U0001F916\", \"c: #1\"]\n"
      "connections:\n"
      "  - {active: \"a&b\", passive: \"<m1>\", face: C2, orientation: 0}\n"
      "  - {active: \"--\", passive: \"a&b\", face: C2, orientation: 0}\n"
      "  - {active: \"'q'\", passive: \"--\", face: C1, orientation: 0}\n"
      "  - {active: \"\\\"d\\\"\", passive: \"'q'\", face: C3, orientation: 0}\n"
      "  - {active: \"m\u00fc\u2192\U0001F916\", passive: \"\\\"d\\\"\", face: C2, orientation: 1}\n"
      "  - {active: \"c: #1\", passive: \"<m1>\", face: C3, orientation: 2}\n";
  std::mt19937_64 rng(98);
  checkAgainstMujoco(parseAssembly(text, "/tmp/a--b/<x>--.yaml"), rng, 3);
}

TEST(ExportMjcf, ExamplesLoadInMujocoWithTheSameKinematics) {
  std::mt19937_64 rng(424242);
  for (const char* name : {"two-branch", "quadruped", "snake", "ring"}) {
    SCOPED_TRACE(name);
    checkAgainstMujoco(loadAssembly(std::string(M2R_SOURCE_DIR) + "/examples/assemblies/" + name + ".yaml"), rng, 8);
  }
}

TEST(ExportMjcf, RandomTreesAgreeWithMujoco) {
  const std::uint64_t seed = 9100;
  std::mt19937_64 rng(seed);
  for (int i = 0; i < 40; ++i) {
    RandomAssemblyRequest req;
    req.modules = 1 + i % 16;
    req.seed = seed + i;
    req.random_base_pose = i % 3 == 0;
    SCOPED_TRACE("seed " + std::to_string(req.seed));
    checkAgainstMujoco(randomTreeAssembly(req), rng, 4);
    if (HasFatalFailure()) return;
  }
}

}  // namespace
}  // namespace m2r
