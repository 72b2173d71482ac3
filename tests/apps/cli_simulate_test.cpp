// m2r simulate as a user runs it (apps/m2r/cmd_simulate.cpp): a plan from m2r plan executed to the goal's
// configuration, the JSON line's keys, --record read back by m2r replay --recording, --final read by
// m2r validate, the same seed giving the same recording for 1 and 2 threads, and bad input (exit 2 naming
// the file or flag).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli_run.hpp"

namespace m2r::test {
namespace {

using json = nlohmann::json;

// examples/worlds/six-free.yaml: six free modules whose goal is the caterpillar.
const std::string kWorld = "examples/worlds/six-free.yaml";

TEST(CliSimulate, ExecutesAPlanFromMrPlan) {
  const auto dir = tempDir("cli_simulate");
  const std::string plan = (dir / "plan.json").string(), rec = (dir / "rec.jsonl").string(),
                    final_scene = (dir / "final.yaml").string();
  const CliResult planned =
      runM2r("plan examples/scenes/six-free.yaml examples/scenes/caterpillar.yaml --time-limit 5 -o '" + plan + "'");
  ASSERT_EQ(planned.exit_code, 0) << planned.err;
  const CliResult r = runM2r("simulate " + kWorld + " --plan '" + plan + "' --record '" + rec + "' --final '" +
                             final_scene + "' --threads 2 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  for (const char* key : {"completed", "status", "reason", "sim_seconds", "wall_seconds", "modules", "docks", "undocks",
                          "dock_failures", "replans", "distance_m", "final_matches_goal", "physics", "seed"})
    EXPECT_TRUE(j.contains(key)) << key << " in " << r.out;
  EXPECT_TRUE(j["completed"].get<bool>()) << r.out;
  EXPECT_TRUE(j["final_matches_goal"].get<bool>()) << r.out;
  EXPECT_EQ(j["modules"], 6);
  EXPECT_EQ(j["docks"], 5);
  EXPECT_EQ(j["physics"], "planar");
  EXPECT_EQ(j["seed"], 7);  // the world's simulation.seed
  const CliResult replayed = runM2r("replay --recording '" + rec + "'");
  EXPECT_EQ(replayed.exit_code, 0) << replayed.out << replayed.err;
  const CliResult valid = runM2r("validate '" + final_scene + "'");
  EXPECT_EQ(valid.exit_code, 0) << valid.out << valid.err;
  // The text summary says the same.
  const CliResult text = runM2r("simulate " + kWorld + " --plan '" + plan + "'");
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("completed"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("final configuration matches the goal"), std::string::npos) << text.out;
  std::filesystem::remove_all(dir);
}

TEST(CliSimulate, SameSeedSameRecordingWhateverTheThreads) {
  const auto dir = tempDir("cli_simulate_det");
  std::string first;
  for (int threads : {1, 2}) {
    const std::string rec = (dir / ("rec" + std::to_string(threads) + ".jsonl")).string();
    const CliResult r = runM2r("simulate " + kWorld + " --seed 3 --duration 40 --threads " + std::to_string(threads) +
                               " --record '" + rec + "' --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string text = readText(rec);
    ASSERT_FALSE(text.empty());
    if (first.empty()) {
      first = text;
    } else {
      EXPECT_TRUE(text == first) << "recordings differ between 1 and 2 threads";
    }
  }
  std::filesystem::remove_all(dir);
}

TEST(CliSimulate, SigintStopsTheRunCleanly) {
  // 300 wandering modules for 1000 s, interrupted after 2 s: exit 0, status "stopped", and the recording
  // finished (its end line there, m2r replay --recording reads it).
  const auto dir = tempDir("cli_simulate_sigint");
  const std::string world = (dir / "wander.yaml").string(), rec = (dir / "rec.jsonl").string(),
                    out = (dir / "out.json").string();
  ASSERT_EQ(runM2r("world --random 300 --seed 4 --group 0 --behaviour wander -o '" + world + "'").exit_code, 0);
  const std::string cmd = std::string("cd '") + M2R_SOURCE_DIR + "' && timeout --preserve-status -s INT 2 '" +
                          M2R_BINARY_DIR + "/bin/m2r' simulate '" + world + "' --duration 1000 --record '" + rec +
                          "' --json > '" + out + "' 2>/dev/null < /dev/null";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  const json j = json::parse(readText(out));
  EXPECT_EQ(j["status"], "stopped") << j.dump();
  EXPECT_FALSE(j["completed"].get<bool>());
  EXPECT_GT(j["sim_seconds"].get<double>(), 0);
  EXPECT_LT(j["sim_seconds"].get<double>(), 1000);
  EXPECT_EQ(j["modules"], 300);
  const CliResult replayed = runM2r("replay --recording '" + rec + "'");
  EXPECT_EQ(replayed.exit_code, 0) << replayed.out << replayed.err;
  std::filesystem::remove_all(dir);
}

TEST(CliSimulate, BadInputIsExitTwo) {
  const auto dir = tempDir("cli_simulate_bad");
  // A plan for other modules than the world's (0.12 s in Release, about 3.5 s under the sanitizers: the
  // time limit leaves room for a loaded machine).
  const std::string plan = (dir / "plan.json").string();
  ASSERT_EQ(runM2r("plan examples/scenes/caterpillar.yaml examples/assemblies/quadruped.yaml --time-limit 30 -o '" +
                   plan + "'")
                .exit_code,
            0);
  ASSERT_TRUE(std::filesystem::exists(plan)) << "m2r plan found no plan within its time limit";
  CliResult r = runM2r("simulate " + kWorld + " --plan '" + plan + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("not the world's"), std::string::npos) << r.err;
  r = runM2r("simulate " + kWorld + " --physics box2d");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--physics"), std::string::npos) << r.err;
  r = runM2r("simulate " + kWorld + " --seed -4");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  r = runM2r("simulate " + kWorld + " --duration 0");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  // Longer than a world file may ask for (swarm::kMaxSimDuration): with no goal it would never end.
  r = runM2r("simulate " + kWorld + " --duration 1e300");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--duration"), std::string::npos) << r.err;
  r = runM2r("simulate no-such-world.yaml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no-such-world.yaml"), std::string::npos) << r.err;
  r = runM2r("simulate " + kWorld + " --plan '" + plan + "' --goal examples/assemblies/quadruped.yaml");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace m2r::test
