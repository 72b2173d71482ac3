// Large valid inputs through the CLI (docs/performance.md, "Large inputs"): a 100 000-module snake and a
// comb of 99 999 modules load and validate without overflowing the stack, and errors in such files still
// name the line; `m2r bench` runs on a 1 000-module chain. Timing claims live in benchmarks/large_inputs.sh;
// here the CTest timeout (label slow) bounds the run.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"

namespace m2r {
namespace {

using test::runM2r;

/// An n-module snake: m(i) docks its C0 on m(i-1)'s C2 with orientation 1 (as examples/assemblies/snake.yaml).
/// `last_id` renames the last module in the modules list only (to make a duplicate or an unknown id).
std::string snake(int n, const std::string& last_id = "") {
  std::string s = "name: big-snake\nmodules: [";
  for (int i = 1; i <= n; ++i) {
    s += i > 1 ? ", " : "";
    s += i == n && !last_id.empty() ? last_id : "m" + std::to_string(i);
  }
  s += "]\nbase: m1\nconnections:\n";
  for (int i = 2; i <= n; ++i)
    s += "  - {active: m" + std::to_string(i) + ", passive: m" + std::to_string(i - 1) + ", face: C2, orientation: 1}\n";
  return s;
}

/// A comb of 3k modules: a straight spine s1..sk (C0 on C2, orientation 0) with l(i) on C1 and r(i) on C3 of s(i).
std::string comb(int k) {
  std::string s = "name: big-comb\nmodules: [";
  for (int i = 1; i <= k; ++i) {
    const std::string n = std::to_string(i);
    s += (i > 1 ? ", s" : "s") + n + ", l" + n + ", r" + n;
  }
  s += "]\nbase: s1\nconnections:\n";
  for (int i = 1; i <= k; ++i) {
    const std::string n = std::to_string(i), p = std::to_string(i - 1);
    if (i > 1) s += "  - {active: s" + n + ", passive: s" + p + ", face: C2, orientation: 0}\n";
    s += "  - {active: l" + n + ", passive: s" + n + ", face: C1, orientation: 0}\n";
    s += "  - {active: r" + n + ", passive: s" + n + ", face: C3, orientation: 0}\n";
  }
  return s;
}

std::string write(const std::filesystem::path& dir, const std::string& name, const std::string& text) {
  const std::string path = (dir / name).string();
  std::ofstream(path) << text;
  return path;
}

TEST(CliLargeInput, HundredThousandModuleSnakeAndCombValidate) {
  const auto dir = test::tempDir("large");
  for (const auto& [file, n] : {std::pair{write(dir, "snake.yaml", snake(100000)), 100000},
                                std::pair{write(dir, "comb.yaml", comb(33333)), 99999}}) {
    const auto r = runM2r("validate --json '" + file + "'");
    ASSERT_EQ(r.exit_code, 0) << file << ": " << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["modules"], n);
    EXPECT_EQ(j["joints"], n);           // one joint per module
    EXPECT_EQ(j["link_bodies"], n + 1);  // a tree: the joints cut it into n + 1 rigid bodies
    EXPECT_EQ(j["structure"], "tree");
  }
  std::filesystem::remove_all(dir);
}

TEST(CliLargeInput, ErrorsInAHundredThousandModuleFileNameTheLine) {
  const auto dir = test::tempDir("large_bad");
  // The last id repeats the first: reported on line 2 (the modules list).
  const std::string dup = write(dir, "dup.yaml", snake(100000, "m1"));
  const auto d = runM2r("validate '" + dup + "'");
  EXPECT_EQ(d.exit_code, 2) << d.err;
  EXPECT_NE(d.err.find(dup + ":2:"), std::string::npos) << d.err;
  EXPECT_NE(d.err.find("duplicate module id 'm1'"), std::string::npos) << d.err;
  // The last module is renamed in the list only: the last dock (line 3 + 100 000: m(i) docks on line 3 + i)
  // names an unknown id.
  const std::string unknown = write(dir, "unknown.yaml", snake(100000, "x"));
  const auto u = runM2r("validate '" + unknown + "'");
  EXPECT_EQ(u.exit_code, 2) << u.err;
  EXPECT_NE(u.err.find(unknown + ":" + std::to_string(3 + 100000) + ":"), std::string::npos) << u.err;
  EXPECT_NE(u.err.find("unknown module id 'm100000'"), std::string::npos) << u.err;
  std::filesystem::remove_all(dir);
}

TEST(CliLargeInput, BenchRunsOnAThousandModuleChain) {
  const auto dir = test::tempDir("large_bench");
  const std::string file = write(dir, "chain.yaml", snake(1000));
  // The default --iterations (20000): each algorithm stops at its time budget instead (apps/m2r/cmd_bench.cpp).
  const auto r = runM2r("bench --json '" + file + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"rnea_ns", "crba_ns", "coriolis_ns", "aba_ns", "gravity_ns"}) {
    ASSERT_TRUE(j.contains(key)) << key << " missing in " << r.out;
    const double ns = j[key].get<double>();
    EXPECT_TRUE(std::isfinite(ns) && ns > 0) << key << " = " << ns;
  }
  // The O(n^3) dense global form is timed only up to 200 joints: absent here, and the text output says so.
  EXPECT_FALSE(j.contains("global_form_ns")) << r.out;
  const auto t = runM2r("bench --iterations 5 '" + file + "'");
  ASSERT_EQ(t.exit_code, 0) << t.err;
  EXPECT_NE(t.out.find("global_form_ns  not timed (1000 joints > 200)"), std::string::npos) << t.out;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace m2r
