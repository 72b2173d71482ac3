// Random valid tree assemblies: reproducible, valid, and varied enough to be worth testing against.
#include "m2r/topology/random_assembly.hpp"

#include <gtest/gtest.h>

#include <set>
#include <stdexcept>

#include "topology_test_util.hpp"

namespace m2r {
namespace {

TEST(RandomAssembly, SameRequestSameAssembly) {
  for (std::uint64_t seed : {1ull, 2ull, 99ull, 123456789ull}) {
    RandomAssemblyRequest req;
    req.modules = 9;
    req.seed = seed;
    req.random_base_pose = true;
    EXPECT_EQ(assemblyToYaml(randomTreeAssembly(req)), assemblyToYaml(randomTreeAssembly(req))) << "seed " << seed;
  }
  RandomAssemblyRequest a, b;
  a.modules = b.modules = 9;
  a.seed = 1;
  b.seed = 2;
  EXPECT_NE(assemblyToYaml(randomTreeAssembly(a)), assemblyToYaml(randomTreeAssembly(b)));
}

// Valid trees of the requested size: ids m1..mN, n - 1 docks, every module docked, each active face used
// at most once, and the file round trip re-validates them.
TEST(RandomAssembly, ValidTreesOfTheRequestedSize) {
  std::set<int> bases;
  int reverse = 0, forward = 0;
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    RandomAssemblyRequest req;
    req.modules = 1 + static_cast<int>(seed % 16);
    req.seed = seed;
    const Assembly a = randomTreeAssembly(req);
    SCOPED_TRACE("seed " + std::to_string(seed) + "\n" + assemblyToYaml(a));
    ASSERT_EQ(a.size(), req.modules);
    for (int i = 0; i < a.size(); ++i) EXPECT_EQ(a.ids[i], "m" + std::to_string(i + 1));
    EXPECT_EQ(static_cast<int>(a.connections.size()), a.size() - 1);
    EXPECT_TRUE(a.isTree());
    EXPECT_EQ(a.tree_connections.size(), a.connections.size());
    EXPECT_NO_THROW(parseAssembly(assemblyToYaml(a), "roundtrip"));
    bases.insert(a.base);
    // "reverse" docks: the module added later is the passive one (higher index passive).
    for (const Connection& c : a.connections) (c.passive > c.active ? reverse : forward)++;
  }
  EXPECT_GT(bases.size(), 8u) << "random_base should pick many different bases";
  EXPECT_GT(reverse, 100);
  EXPECT_GT(forward, 300);
}

TEST(RandomAssembly, Options) {
  RandomAssemblyRequest req;
  req.modules = 12;
  req.seed = 7;
  req.random_base = false;
  req.chain = true;
  const Assembly chain = randomTreeAssembly(req);
  EXPECT_EQ(chain.base, 0);
  // A chain: every module docks to the one before it.
  std::set<std::pair<int, int>> links;
  for (const Connection& c : chain.connections) links.insert({std::min(c.active, c.passive), std::max(c.active, c.passive)});
  for (int i = 0; i + 1 < chain.size(); ++i) EXPECT_EQ(links.count({i, i + 1}), 1u) << i;
  // Default base pose: upright on the floor; random pose: something else, still valid.
  EXPECT_NEAR(chain.T_world_base.translation().z(), 0.05, 1e-15);
  EXPECT_LT((chain.T_world_base.linear() - Eigen::Matrix3d::Identity()).norm(), 1e-15);
  req.random_base_pose = true;
  const Assembly posed = randomTreeAssembly(req);
  EXPECT_GT((posed.T_world_base.linear() - Eigen::Matrix3d::Identity()).norm(), 1e-3);
  // Only forward docks when the reverse probability is zero.
  req.reverse_dock_probability = 0;
  req.chain = false;
  for (const Connection& c : randomTreeAssembly(req).connections) EXPECT_GT(c.active, c.passive);
  req.modules = 0;
  EXPECT_THROW(randomTreeAssembly(req), std::invalid_argument);
}

// Another module type is honoured (edge and all).
TEST(RandomAssembly, UsesTheGivenModuleType) {
  auto big = std::make_shared<ModuleSpec>(defaultModuleSpec());
  big->edge = 0.2;
  for (FaceSpec& f : big->faces) f.T_frame_face.translation() *= 2;
  RandomAssemblyRequest req;
  req.modules = 10;
  req.seed = 3;
  req.spec = big;
  const Assembly a = randomTreeAssembly(req);
  EXPECT_EQ(a.spec.get(), big.get());
  for (int m = 0; m < a.size(); ++m) {
    const Eigen::Vector3d p = a.T_base_module0[m].translation();
    EXPECT_LT((p - 0.2 * a.cells[m].cast<double>()).norm(), 1e-12);
  }
}

}  // namespace
}  // namespace m2r
