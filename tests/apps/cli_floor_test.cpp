// m2r kinematics --support floor: the rested poses and the contact set, equal to the library's restOnFloor.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "m2r/topology/floor_contact.hpp"

namespace m2r {
namespace {

using test::runM2r;
const std::string kExamples = "examples/assemblies/";

TEST(CliKinematicsFloor, RestedPosesAndContactsAreTheLibrarys) {
  const std::string qs = "0.3,-0.2,0.1,0,-0.4,0.25";
  const Eigen::VectorXd q = (Eigen::VectorXd(6) << 0.3, -0.2, 0.1, 0, -0.4, 0.25).finished();
  for (const char* name : {"two-branch", "quadruped", "snake"}) {
    SCOPED_TRACE(name);
    const Assembly a = loadAssembly(kExamples + name + ".yaml");
    const KinematicTree tree = buildKinematicTree(a);
    KinematicsData data(tree);
    const RestOnFloorResult rest = restOnFloor(tree, data, q);
    const auto r = runM2r("kinematics " + kExamples + name + ".yaml --q " + qs + " --support floor --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["support"], "floor");
    EXPECT_EQ(j["stable"].get<bool>(), rest.stable);
    EXPECT_EQ(j["status"], toString(rest.status));
    EXPECT_DOUBLE_EQ(j["margin"].get<double>(), rest.margin);
    for (int m = 0; m < a.size(); ++m)
      for (int r4 = 0; r4 < 4; ++r4)
        for (int c = 0; c < 4; ++c)
          EXPECT_DOUBLE_EQ(j["modules"][m]["T_world_a"][r4][c].get<double>(), data.T_world_frame[m][0].matrix()(r4, c));
    ASSERT_EQ(j["contacts"].size(), rest.contacts.size());
    ASSERT_FALSE(rest.contacts.empty());
    for (size_t i = 0; i < rest.contacts.size(); ++i) {
      const auto& c = j["contacts"][i];
      EXPECT_EQ(c["body"].get<int>(), rest.contacts[i].body);
      EXPECT_LT(c["body"].get<size_t>(), j["bodies"].size());
      EXPECT_DOUBLE_EQ(c["mu"].get<double>(), rest.contacts[i].mu);
      for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(c["point"][k].get<double>(), rest.contacts[i].p_world[k]);
      EXPECT_LE(std::abs(c["point"][2].get<double>()), 1e-6);
    }
    EXPECT_EQ(j["support_polygon"].get<std::vector<int>>(), rest.hull);
  }
}

TEST(CliKinematicsFloor, DefaultIsBaseAndBadSupportIsTwo) {
  const auto base = runM2r("kinematics " + kExamples + "snake.yaml --json");
  ASSERT_EQ(base.exit_code, 0) << base.err;
  const auto j = nlohmann::json::parse(base.out);
  EXPECT_EQ(j["support"], "base");
  EXPECT_FALSE(j.contains("contacts"));
  const auto bad = runM2r("kinematics " + kExamples + "snake.yaml --support ceiling");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--support"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("ceiling"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace m2r
