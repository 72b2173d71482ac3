// m2r world, m2r validate on worlds and m2r replay --recording as a user runs them (apps/m2r/cmd_world.cpp,
// cmd_validate.cpp, cmd_replay.cpp; docs/world-format.md, docs/recording-format.md): exit codes 0 / 1 / 2,
// the messages, determinism of the written world, and seeded byte mutations of a world file that must give
// exit 0 or 2, never a crash.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <random>

#include "cli_run.hpp"
#include "m2r/planner/world_state.hpp"
#include "m2r/swarm/recording.hpp"

namespace m2r::test {
namespace {

namespace fs = std::filesystem;

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

TEST(CliWorld, RandomWorldIsWrittenValidAndDeterministic) {
  const fs::path dir = tempDir("cli_world");
  const auto r = runM2r("world --random 20 --seed 4 --group 5 --behaviour wander -o " + q(dir / "w.yaml"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("20 free modules"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("4 caterpillars of 5 modules"), std::string::npos) << r.out;
  auto v = runM2r("validate --json " + q(dir / "w.yaml"));
  ASSERT_EQ(v.exit_code, 0) << v.err;
  const auto j = nlohmann::json::parse(v.out);
  EXPECT_EQ(j["kind"], "world");
  EXPECT_EQ(j["modules"], 20);
  EXPECT_EQ(j["simulation"]["seed"], 4);
  EXPECT_EQ(j["simulation"]["behaviour"], "wander");
  EXPECT_EQ(j["goal"]["kind"], "copies");
  EXPECT_EQ(j["goal"]["count"], 4);
  v = runM2r("validate " + q(dir / "w.yaml"));
  EXPECT_EQ(v.exit_code, 0) << v.err;
  EXPECT_NE(v.out.find("valid world"), std::string::npos) << v.out;
  EXPECT_NE(v.out.find("goal:        4 copies of 'caterpillar5'"), std::string::npos) << v.out;
  // The same flags write the same bytes; another seed another world.
  ASSERT_EQ(runM2r("world --random 20 --seed 4 --group 5 --behaviour wander -o " + q(dir / "again.yaml")).exit_code, 0);
  EXPECT_EQ(readText((dir / "w.yaml").string()), readText((dir / "again.yaml").string()));
  ASSERT_EQ(runM2r("world --random 20 --seed 5 --group 5 --behaviour wander -o " + q(dir / "other.yaml")).exit_code, 0);
  EXPECT_NE(readText((dir / "w.yaml").string()), readText((dir / "other.yaml").string()));
  fs::remove_all(dir);
}

TEST(CliWorld, BadFlagsExitTwo) {
  const fs::path dir = tempDir("cli_world_flags");
  const std::string o = " -o " + q(dir / "w.yaml");
  for (const std::string& flags :
       {"--random 0" + o, "--random -3" + o, "--random abc" + o, "--random 10 --density 0" + o,
        "--random 10 --density nan" + o, "--random 10 --density 1000" + o, "--random 10 --group -1" + o,
        "--random 10 --group 11" + o, "--random 10 --behaviour fly" + o, "--random 10 --seed -1" + o,
        std::string("--random 10"), std::string("--random 10 -o ''"), "--random 10 -o " + q(dir), o}) {
    const auto r = runM2r("world " + flags);
    EXPECT_EQ(r.exit_code, 2) << flags << "\n" << r.out << r.err;
    EXPECT_FALSE(r.err.empty()) << flags;
  }
  EXPECT_FALSE(fs::exists(dir / "w.yaml"));
  fs::remove_all(dir);
}

TEST(CliWorld, ValidateShippedAndHostileWorlds) {
  for (const char* w : {"examples/worlds/six-free.yaml", "examples/worlds/faults.yaml"}) {
    const auto r = runM2r(std::string("validate ") + w);
    EXPECT_EQ(r.exit_code, 0) << w << r.err;
    EXPECT_NE(r.out.find("valid world"), std::string::npos) << r.out;
  }
  const fs::path dir = tempDir("cli_world_bad");
  std::ofstream(dir / "bad.yaml") << "assemblies:\n  - {assembly: {modules: [a]}}\nfaults:\n  deaths:\n"
                                     "    - {module: ghost, time: 3}\n";
  const auto r = runM2r("validate " + q(dir / "bad.yaml"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find((dir / "bad.yaml").string() + ":5: faults.deaths[0].module: unknown module id 'ghost'"),
            std::string::npos)
      << r.err;
  // Seeded byte mutations of a shipped world (copied beside the goal it names): exit 0 or 2, never a crash.
  const std::string text = readText(std::string(M2R_SOURCE_DIR) + "/examples/worlds/faults.yaml");
  const std::uint64_t seed = 31;
  std::mt19937_64 rng(seed);
  const std::string alphabet = "{}[]:,-#'\" \n0123456789.w";
  int zero = 0, two = 0;
  for (int trial = 0; trial < 40; ++trial) {
    std::string t = text;
    for (int e = 0; e < 1 + trial % 3; ++e) {
      const size_t pos = std::uniform_int_distribution<size_t>(0, t.size() - 1)(rng);
      t[pos] = alphabet[std::uniform_int_distribution<size_t>(0, alphabet.size() - 1)(rng)];
    }
    std::ofstream(dir / "mutated.yaml") << t;
    const auto m = runM2r("validate " + q(dir / "mutated.yaml"));
    EXPECT_TRUE(m.exit_code == 0 || m.exit_code == 2) << "seed " << seed << " trial " << trial << ": exit "
                                                      << m.exit_code << "\n" << m.err << "\n" << t;
    (m.exit_code == 0 ? zero : two)++;
  }
  EXPECT_GT(two, 5);
  fs::remove_all(dir);
}

// A recording of two free modules: b stands still, a drives 0.15 m up to b's C2 and docks; `forge` adds a frame
// that moves b onto a.
std::string writeRecording(const fs::path& dir, const std::string& name, bool forge) {
  const planner::Scene scene = planner::parseScene(
      "assemblies:\n  - {assembly: {modules: [b]}}\n  - {assembly: {modules: [a]}, pose: {x: 0, y: -0.25}}\n",
      (dir / "scene.yaml").string());
  const planner::WorldState world = planner::worldFromScene(scene);
  swarm::RecordingHeader h;
  h.physics = "planar";
  h.seed = 1;
  h.time_step = 0.01;
  h.record_period = 0.1;
  h.modules = {"b", "a"};
  h.scene = scene;
  const std::string path = (dir / name).string();
  swarm::RecordingWriter w(path, h);
  std::vector<Eigen::Isometry3d> T = {world.modules[0].T_world_module, world.modules[1].T_world_module};
  const std::vector<double> alpha(2, 0.0);
  for (int k = 0; k <= 15; ++k) {
    T[1].translation().y() = -0.25 + 0.01 * k;
    w.frame(k / 10.0, T, alpha);
  }
  if (forge) {
    T[0].translation().y() = -0.1;
    w.frame(1.6, T, alpha);
  }
  swarm::RecordedEvent e;
  e.t = 1.6;
  e.type = "dock";
  e.active = "a";
  e.passive = "b";
  e.face = "C2";
  w.event(e);
  w.finish(1.6, R"({"completed":true,"modules":2})");
  return path;
}

TEST(CliWorld, ReplayRecording) {
  const fs::path dir = tempDir("cli_replay_recording");
  const std::string good = writeRecording(dir, "good.jsonl", false);
  auto r = runM2r("replay --recording " + q(good));
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("the recording holds: 16 frames and 1 event of 2 modules"), std::string::npos) << r.out;
  r = runM2r("replay --recording " + q(good) + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["ok"], true);
  EXPECT_EQ(j["frames"], 16);
  EXPECT_EQ(j["events"], 1);
  EXPECT_TRUE(j["line"].is_null());

  const std::string forged = writeRecording(dir, "forged.jsonl", true);
  r = runM2r("replay --recording " + q(forged));
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find(forged + ":18: violation at t = 1.6 s: modules b and a overlap"), std::string::npos) << r.out;
  r = runM2r("replay --json --recording " + q(forged));
  EXPECT_EQ(r.exit_code, 1);
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["ok"], false);
  EXPECT_EQ(j["line"], 18);
  EXPECT_DOUBLE_EQ(j["t"].get<double>(), 1.6);

  // Truncated, missing, not a recording, and a recording with a plan's arguments: exit 2.
  const std::string text = readText(good);
  std::ofstream(dir / "cut.jsonl") << text.substr(0, text.size() / 2);
  r = runM2r("replay --recording " + q(dir / "cut.jsonl"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("truncated"), std::string::npos) << r.err;
  r = runM2r("replay --recording " + q(dir / "nowhere.jsonl"));
  EXPECT_EQ(r.exit_code, 2);
  r = runM2r("replay --recording examples/worlds/six-free.yaml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("not an m2r recording"), std::string::npos) << r.err;
  r = runM2r("replay examples/scenes/six-free.yaml --recording " + q(good));
  EXPECT_EQ(r.exit_code, 2);
  r = runM2r("replay --recording " + q(good) + " --drive-resolution 0.01");
  EXPECT_EQ(r.exit_code, 2);
  r = runM2r("replay --recording ''");
  EXPECT_EQ(r.exit_code, 2);
  r = runM2r("replay");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--recording"), std::string::npos) << r.err;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace m2r::test
