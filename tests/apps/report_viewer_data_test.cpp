// The viewer's track encoding (apps/report/src/viewer_data.cpp, docs/viewer.md "tracks"): base64 of
// little-endian float32 against hand-computed bytes and a seeded round trip; TrackBuilder's frames played
// back by trackPosesAt equal the poses fed in at every frame, frames list only changed bodies, and the
// key-frame rule (entries since the last key >= 4 x bodies) holds.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "m2r/topology/errors.hpp"

#include "m2r/report/viewer_data.hpp"

namespace m2r::report {
namespace {

TEST(ViewerData, Float32Base64IsLittleEndianRfc4648) {
  // 1.0f = 0x3f800000: bytes 00 00 80 3f; -2.0f = 0xc0000000: bytes 00 00 00 c0.
  EXPECT_EQ(encodeFloat32({1.0f}), "AACAPw==");
  EXPECT_EQ(encodeFloat32({1.0f, -2.0f}), "AACAPwAAAMA=");
  EXPECT_EQ(encodeFloat32({}), "");
  const std::uint32_t seed = 11;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1e6f, 1e6f);
  for (int n = 0; n < 40; ++n) {
    std::vector<float> v(static_cast<size_t>(n));
    for (float& x : v) x = u(rng);
    EXPECT_EQ(decodeFloat32(encodeFloat32(v)), v) << "n = " << n << " (seed " << seed << ")";
  }
  EXPECT_THROW(decodeFloat32("AAC"), std::invalid_argument);
  EXPECT_THROW(decodeFloat32("AA*A"), std::invalid_argument);
}

TEST(ViewerData, TrackPlaysBackWhatWasFedAndKeysFollowTheRule) {
  const std::uint32_t seed = 5;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  const int bodies = 3;
  TrackBuilder track(bodies);
  std::vector<Eigen::Isometry3d> T(bodies, Eigen::Isometry3d::Identity());
  std::vector<std::vector<Eigen::Isometry3d>> fed;
  for (int k = 0; k < 40; ++k) {
    // body 0 moves every frame, body 1 every third, body 2 never
    T[0].translation() = Eigen::Vector3d(u(rng), u(rng), u(rng));
    if (k % 3 == 0) T[1].linear() = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
    track.add(0.1 * k, T);
    fed.push_back(T);
  }
  const ViewerJson j = track.json();
  const auto keys = j["keys"].get<std::vector<int>>();
  const auto offsets = j["offsets"].get<std::vector<long long>>();
  ASSERT_EQ(offsets.size(), 40u);
  ASSERT_EQ(keys.front(), 0);
  long long since = 0;
  for (int k = 0; k < 40; ++k) {
    const bool key = std::find(keys.begin(), keys.end(), k) != keys.end();
    const long long end = k + 1 < 40 ? offsets[static_cast<size_t>(k) + 1]
                                     : static_cast<long long>(decodeFloat32(j["data"].get<std::string>()).size());
    const long long entries = (end - offsets[static_cast<size_t>(k)]) / 8;
    if (k > 0) {
      EXPECT_EQ(key, since >= 4 * bodies) << "frame " << k << " (seed " << seed << ")";
    }
    if (key) {
      EXPECT_EQ(entries, bodies) << "frame " << k;
      since = 0;
    } else {
      // body 0 and, every third frame, body 1 (at float32 precision a random change is a change)
      EXPECT_EQ(entries, k % 3 == 0 ? 2 : 1) << "frame " << k;
      since += entries;
    }
    const std::vector<float> p = trackPosesAt(j, bodies, k);
    for (int b = 0; b < bodies; ++b) {
      const Eigen::Isometry3d& X = fed[static_cast<size_t>(k)][static_cast<size_t>(b)];
      const Eigen::Quaterniond q(X.rotation());
      const double want[7] = {X.translation().x(), X.translation().y(), X.translation().z(), q.x(), q.y(), q.z(), q.w()};
      for (int c = 0; c < 7; ++c) EXPECT_NEAR(p[static_cast<size_t>(7 * b + c)], want[c], 1e-6) << "frame " << k << " body " << b;
    }
  }
  EXPECT_GE(keys.size(), 2u);
}

// A snake of n modules, each C0 on the previous one's C2 (examples/assemblies/snake.yaml, longer).
Assembly snake(int n) {
  std::string text = "name: snake\nmodules: [";
  for (int i = 1; i <= n; ++i) text += (i > 1 ? ", s" : "s") + std::to_string(i);
  text += "]\nbase: s1\nconnections:\n";
  for (int i = 1; i < n; ++i)
    text += "  - {active: s" + std::to_string(i + 1) + ", passive: s" + std::to_string(i) + ", face: C2, orientation: 1}\n";
  return parseAssembly(text, "snake" + std::to_string(n) + ".yaml");
}

// The slider table's byte budget: with the default budget a 12-module snake keeps 37 samples per joint
// (every 5 degrees over +-90); with a budget a quarter of its table, every joint's samples are cut alike,
// evenly spaced, the limits and the value kept, and the table fits the budget; with a budget below the
// coarsest slider (5 steps over the joint range, at most 8 states) the assembly is refused naming its module count and the budget.
TEST(ViewerData, AssemblyTableIsCutToItsByteBudgetOrRefused) {
  ViewerAssembly va;
  va.assembly = snake(12);
  const ViewerJson full = assemblyViewerData({va}, "snake12.yaml");
  const auto tableBytes = [](const ViewerJson& j) { return j["assemblies"][0]["table"].dump().size(); };
  const std::size_t full_bytes = tableBytes(full);
  for (const ViewerJson& jj : full["assemblies"][0]["joints"]) EXPECT_EQ(jj["samples"].size(), 37u);

  ViewerOptions opt;
  opt.max_table_bytes = full_bytes / 4;
  const ViewerJson cut = assemblyViewerData({va}, "snake12.yaml", opt);
  EXPECT_LE(tableBytes(cut), opt.max_table_bytes * 1.05) << "the estimate is the rest state's size";
  const std::size_t count = cut["assemblies"][0]["joints"][0]["samples"].size();
  EXPECT_GE(count, 5u);
  EXPECT_LT(count, 37u / 4 + 4);
  const double lower = va.assembly.spec->joint.lower, upper = va.assembly.spec->joint.upper;
  for (const ViewerJson& jj : cut["assemblies"][0]["joints"]) {
    const auto v = jj["samples"].get<std::vector<double>>();
    ASSERT_EQ(v.size(), count) << jj["module"];
    EXPECT_EQ(v.front(), lower);
    EXPECT_EQ(v.back(), upper);
    EXPECT_NE(std::find(v.begin(), v.end(), 0.0), v.end());
    // multiples of one step, at most count - 3 of them (and the limits and the value)
    double max_gap = 0;
    for (size_t k = 1; k < v.size(); ++k) max_gap = std::max(max_gap, v[k] - v[k - 1]);
    EXPECT_LE(max_gap, (upper - lower) / static_cast<double>(count - 3) + 1e-9) << jj["module"];
  }
  for (size_t i = 0; i < cut["assemblies"][0]["table"].size(); ++i)
    EXPECT_EQ(cut["assemblies"][0]["table"][i].size(), count);

  opt.max_table_bytes = full_bytes / 37 * 7;  // 7 states per joint, 4 steps
  try {
    assemblyViewerData({va}, "snake12.yaml", opt);
    ADD_FAILURE() << "a table over the budget at the coarsest slider was not refused";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("snake12.yaml"), std::string::npos) << m;
    EXPECT_NE(m.find("12 modules"), std::string::npos) << m;
    EXPECT_NE(m.find("budget"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace m2r::report
