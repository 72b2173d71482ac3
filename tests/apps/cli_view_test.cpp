// m2r view (apps/m2r/cmd_view.cpp, docs/viewer.md): the data a page holds, read back from the page and
// checked against independent computations. Assemblies: the rest state is forward kinematics rested on the
// floor (restOnFloor) or at the base pose, the slider table at the file's value is the rest state, and on
// the floor the contact forces balance the weight. Plans: the track, decoded here with its own base64 and
// float32 reader, holds at the end of every action the world that applyActionForView gives. Recordings:
// the decoded poses of every kept frame are the RecordingCursor's state there; key frames list every body.
// Bad inputs exit 2 naming the file or flag.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "../support/free_module.hpp"
#include "cli_run.hpp"
#include "m2r/planner/floor_docking.hpp"
#include "m2r/planner/joint_planner.hpp"
#include "m2r/planner/plan.hpp"
#include "m2r/planner/world_state.hpp"
#include "m2r/report/plan_report.hpp"
#include "m2r/swarm/recording.hpp"
#include "m2r/topology/floor_contact.hpp"
#include "m2r/topology/forward_kinematics.hpp"
#include "m2r/topology/input_file.hpp"
#include "m2r/topology/module_spec.hpp"
#include "m2r/topology/se3.hpp"

namespace m2r::test {
namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;

// The page's data object: the text of <script type="application/json" id="m2r-data"> (the page writes "</"
// as "<\/" there, which JSON reads as "</").
json pageData(const std::string& path) {
  const std::string html = readText(path);
  const std::string open = "<script type=\"application/json\" id=\"m2r-data\">";
  const size_t a = html.find(open);
  if (a == std::string::npos) {
    ADD_FAILURE() << path << ": no m2r-data element";
    return json::object();
  }
  const size_t b = html.find("</script>", a);
  return json::parse(html.substr(a + open.size(), b - a - open.size()));
}

// A track's data, decoded here independently of viewer_data.cpp: base64, then little-endian float32.
std::vector<float> decodeData(const std::string& text) {
  static const std::string alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::vector<unsigned char> bytes;
  unsigned bits = 0;
  int nbits = 0;
  for (const char c : text) {
    if (c == '=') break;
    const size_t v = alphabet.find(c);
    EXPECT_NE(v, std::string::npos) << "not base64: " << c;
    bits = (bits << 6) | static_cast<unsigned>(v);
    nbits += 6;
    if (nbits >= 8) {
      nbits -= 8;
      bytes.push_back(static_cast<unsigned char>((bits >> nbits) & 0xff));
    }
  }
  EXPECT_EQ(bytes.size() % 4, 0u);
  std::vector<float> out(bytes.size() / 4);
  for (size_t i = 0; i < out.size(); ++i) {
    const std::uint32_t u = std::uint32_t{bytes[4 * i]} | std::uint32_t{bytes[4 * i + 1]} << 8 |
                            std::uint32_t{bytes[4 * i + 2]} << 16 | std::uint32_t{bytes[4 * i + 3]} << 24;
    std::memcpy(&out[i], &u, 4);
  }
  return out;
}

// Plays a track as docs/viewer.md says: every frame's entries applied in order; poses[k] is the state after
// frame k (7 numbers per body). Also checks that each key frame lists every body once.
struct Played {
  std::vector<std::vector<float>> poses;
  std::vector<double> t;
};
Played play(const json& track, int bodies) {
  const std::vector<float> data = decodeData(track["data"].get<std::string>());
  const auto offsets = track["offsets"].get<std::vector<long long>>();
  const auto keys = track["keys"].get<std::vector<int>>();
  Played p;
  p.t = track["t"].get<std::vector<double>>();
  EXPECT_EQ(p.t.size(), offsets.size());
  EXPECT_FALSE(keys.empty());
  if (!keys.empty()) {
    EXPECT_EQ(keys.front(), 0);
  }
  EXPECT_EQ(data.size() % 8, 0u);
  std::vector<float> state(static_cast<size_t>(7 * bodies), std::nanf(""));
  for (size_t k = 0; k < offsets.size(); ++k) {
    const long long from = offsets[k], to = k + 1 < offsets.size() ? offsets[k + 1] : static_cast<long long>(data.size());
    EXPECT_LE(from, to);
    EXPECT_EQ((to - from) % 8, 0);
    const bool key = std::find(keys.begin(), keys.end(), static_cast<int>(k)) != keys.end();
    std::vector<int> seen(static_cast<size_t>(bodies), 0);
    for (long long e = from; e + 8 <= to; e += 8) {
      const int b = static_cast<int>(data[static_cast<size_t>(e)]);
      EXPECT_GE(b, 0);
      EXPECT_LT(b, bodies);
      if (b < 0 || b >= bodies) continue;
      ++seen[static_cast<size_t>(b)];
      for (int i = 0; i < 7; ++i) state[static_cast<size_t>(7 * b + i)] = data[static_cast<size_t>(e + 1 + i)];
    }
    if (key) {
      for (int b = 0; b < bodies; ++b) EXPECT_EQ(seen[static_cast<size_t>(b)], 1) << "key frame " << k << " body " << b;
    }
    if (k > 0) {
      EXPECT_GE(p.t[k], p.t[k - 1]) << "frame " << k;
    }
    p.poses.push_back(state);
  }
  return p;
}

// |position error| (m) and rotation angle (rad) between a pose [x,y,z,qx,qy,qz,qw] and T.
template <class Seq>
std::pair<double, double> poseError(const Seq& p, size_t at, const Eigen::Isometry3d& T) {
  const Eigen::Vector3d x(p[at], p[at + 1], p[at + 2]);
  const Eigen::Quaterniond q(p[at + 6], p[at + 3], p[at + 4], p[at + 5]);
  const Eigen::Quaterniond r(T.rotation());
  const double dot = std::min(1.0, std::abs(q.normalized().dot(r)));
  return {(x - T.translation()).norm(), 2 * std::acos(dot)};
}

// Every body pose of `poses` (7 per body) against the frames of `T` (U_a, U_b per module).
template <class Seq>
void expectPoses(const Seq& poses, const std::vector<Eigen::Isometry3d>& T, double tol_m, double tol_rad,
                 const std::string& what) {
  ASSERT_EQ(poses.size(), 7 * T.size()) << what;
  for (size_t b = 0; b < T.size(); ++b) {
    const auto [dp, dr] = poseError(poses, 7 * b, T[b]);
    EXPECT_LE(dp, tol_m) << what << ": body " << b;
    EXPECT_LE(dr, tol_rad) << what << ": body " << b;
  }
}

std::vector<Eigen::Isometry3d> bodiesOf(const KinematicsData& d) {
  std::vector<Eigen::Isometry3d> T;
  for (const auto& f : d.T_world_frame) T.insert(T.end(), f.begin(), f.end());
  return T;
}

std::vector<Eigen::Isometry3d> bodiesOf(const planner::WorldState& w) {
  std::vector<Eigen::Isometry3d> T;
  for (const planner::WorldModule& m : w.modules) {
    T.push_back(m.T_world_module);
    T.push_back(m.T_world_module * expRevolute(w.spec->joint.axis, w.spec->joint.point, m.alpha));
  }
  return T;
}

CliResult view(const std::string& args) { return runM2r("view " + args); }

// `m2r view ARGS` run as runM2r does, also giving the peak resident memory of that process (wait4).
struct MeasuredRun {
  CliResult r;
  long max_rss_kb = -1;
};
// A run that does not end within `timeout_s` is killed (exit code 124).
MeasuredRun measuredView(const std::string& args, const fs::path& dir, int timeout_s = 60) {
  const std::string out = (dir / "run.out").string(), err = (dir / "run.err").string();
  const std::string cmd = std::string("cd '") + M2R_SOURCE_DIR + "' && exec timeout " + std::to_string(timeout_s) + " '" +
                          M2R_BINARY_DIR + "/bin/m2r' view " + args + " > '" + out + "' 2> '" + err + "' < /dev/null";
  MeasuredRun m;
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  int status = 0;
  struct rusage ru {};
  if (pid > 0 && ::wait4(pid, &status, 0, &ru) == pid) {
    m.r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    m.max_rss_kb = ru.ru_maxrss;
  }
  m.r.out = readText(out);
  m.r.err = readText(err);
  return m;
}

// ---- Assemblies ---------------------------------------------------------------------------------------

TEST(CliView, AssemblyStatesAreRestedForwardKinematicsWithBalancedContacts) {
  const std::uint32_t seed = 20261224;
  std::mt19937 rng(seed);
  const fs::path dir = tempDir("cli_view");
  int files = 0;
  for (const auto& entry : fs::directory_iterator("examples/assemblies")) {
    if (entry.path().extension() != ".yaml") continue;
    ++files;
    const std::string file = entry.path().string(), out = (dir / (entry.path().stem().string() + ".html")).string();
    const CliResult r = view("'" + file + "' -o '" + out + "' --json");
    ASSERT_EQ(r.exit_code, 0) << file << ": " << r.err;
    const json summary = json::parse(r.out);
    EXPECT_EQ(summary["kind"], "assembly");
    EXPECT_EQ(summary["bytes"].get<size_t>(), fs::file_size(out));
    const json d = pageData(out);
    EXPECT_EQ(d["format"], "m2r-view");
    EXPECT_EQ(d["version"], 1);
    EXPECT_EQ(d["kind"], "assembly");
    ASSERT_EQ(d["assemblies"].size(), 1u);
    const json& a = d["assemblies"][0];
    const Assembly asm_ = loadAssembly(file);
    const int n = asm_.size();
    EXPECT_EQ(summary["modules"], n);
    ASSERT_EQ(d["modules"].size(), static_cast<size_t>(n));
    EXPECT_EQ(a["support"], asm_.support == AssemblySupport::Floor ? "floor" : "base") << file;
    const KinematicTree tree = buildKinematicTree(asm_);
    KinematicsData data(tree);
    const JointSpec& joint = asm_.spec->joint;
    double mass = 0;
    for (const FrameSpec& f : asm_.spec->frames) mass += f.mass;
    mass *= n;

    const auto oracle = [&](const Eigen::VectorXd& q) {
      if (asm_.support == AssemblySupport::Floor) restOnFloor(tree, data, q);
      else forwardKinematics(tree, data, q);
      return bodiesOf(data);
    };
    const auto checkState = [&](const json& s, const Eigen::VectorXd& q, const std::string& what) {
      expectPoses(s["poses"].get<std::vector<double>>(), oracle(q), 1e-6, 1e-6, what);
      if (asm_.support != AssemblySupport::Floor) {
        EXPECT_TRUE(s["contacts"].empty()) << what;
        return;
      }
      if (s["contacts"].empty()) {
        EXPECT_TRUE(s["load_ratio"].is_null()) << what << ": contacts only without an equilibrium";
        return;
      }
      Eigen::Vector3d F = Eigen::Vector3d::Zero();
      for (const json& c : s["contacts"]) {
        EXPECT_NEAR(c["point"][2].get<double>(), 0.0, 1e-6) << what << ": a contact off the floor";
        F += Eigen::Vector3d(c["force"][0], c["force"][1], c["force"][2]);
      }
      EXPECT_NEAR(F.z(), mass * 9.81, 1e-5 * mass * 9.81) << what << ": the floor carries the weight";
      EXPECT_NEAR(F.head<2>().norm(), 0.0, 1e-5 * mass * 9.81) << what << ": no net horizontal force";
      EXPECT_TRUE(s["load_ratio"].is_number()) << what;
    };

    const Eigen::VectorXd q0 = Eigen::VectorXd::Zero(n);
    checkState(a["rest"], q0, file + " rest");
    ASSERT_EQ(a["joints"].size(), static_cast<size_t>(n));
    ASSERT_EQ(a["table"].size(), static_cast<size_t>(n));
    for (int j = 0; j < n; ++j) {
      const json& jj = a["joints"][j];
      EXPECT_EQ(jj["module"], asm_.ids[static_cast<size_t>(j)]);
      const auto samples = jj["samples"].get<std::vector<double>>();
      ASSERT_EQ(a["table"][j].size(), samples.size());
      const auto at = std::find(samples.begin(), samples.end(), jj["value"].get<double>());
      ASSERT_NE(at, samples.end()) << file << " joint " << j << ": the file's value is a sample";
      EXPECT_EQ(a["table"][j][at - samples.begin()], a["rest"]) << file << " joint " << j;
      for (size_t k = 1; k < samples.size(); ++k) {
        EXPECT_GT(samples[k], samples[k - 1]);
        EXPECT_LE(samples[k] - samples[k - 1], 5 * M_PI / 180 + 1e-9) << file << " joint " << j;
      }
      EXPECT_GE(samples.front(), joint.lower);
      EXPECT_LE(samples.back(), joint.upper);
      if (asm_.isTree()) {
        EXPECT_EQ(samples.front(), joint.lower);
        EXPECT_EQ(samples.back(), joint.upper);
      } else {
        EXPECT_EQ(samples.size(), 1u) << "a loop's joints are coupled: no slider travel";
      }
      // Seeded spot checks of table entries against the oracle; every entry's forces balance.
      for (size_t k = 0; k < samples.size(); ++k) {
        Eigen::VectorXd q = q0;
        q[j] = samples[k];
        const std::string what = file + " table[" + std::to_string(j) + "][" + std::to_string(k) + "] (seed " +
                                 std::to_string(seed) + ")";
        if (rng() % 6 == 0) checkState(a["table"][j][k], q, what);
      }
    }
  }
  EXPECT_GE(files, 4);
}

TEST(CliView, AssemblyOnItsBaseHasNoFloorAndNoContacts) {
  const fs::path dir = tempDir("cli_view");
  const std::string out = (dir / "v.html").string();
  const CliResult r = view("examples/assemblies/two-branch.yaml --support base -o '" + out + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json d = pageData(out);
  EXPECT_TRUE(d["floor"].is_null());
  const Assembly a = loadAssembly("examples/assemblies/two-branch.yaml");
  const KinematicTree tree = buildKinematicTree(a);
  KinematicsData data(tree);
  const json& s = d["assemblies"][0]["rest"];
  Eigen::VectorXd q = Eigen::VectorXd::Zero(a.size());
  forwardKinematics(tree, data, q);
  expectPoses(s["poses"].get<std::vector<double>>(), bodiesOf(data), 1e-6, 1e-6, "base rest");
  EXPECT_TRUE(s["contacts"].empty());
  // joint 0 at its upper limit: the last sample of its row
  const json& row = d["assemblies"][0]["table"][0];
  q[0] = a.spec->joint.upper;
  forwardKinematics(tree, data, q);
  expectPoses(row.back()["poses"].get<std::vector<double>>(), bodiesOf(data), 1e-6, 1e-6, "base, joint 0 at upper");
}

// A file name that is not UTF-8 (any byte string is a Linux file name) still gives a page: the name is
// written with U+FFFD in the data.
TEST(CliView, AFileNameThatIsNotUtf8IsShown) {
  const fs::path dir = tempDir("cli_view");
  const std::string file = (dir / "two-branch-\xff.yaml").string(), out = (dir / "v.html").string();
  fs::copy_file("examples/assemblies/two-branch.yaml", file);
  const CliResult r = view("'" + file + "' -o '" + out + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(pageData(out)["source"].get<std::string>().find("two-branch-\xEF\xBF\xBD.yaml"), std::string::npos);
}

// Joint limits of +-1e20 rad (a module file's, --module): the slider step is coarsened to (upper - lower) /
// 72, so every joint has at most 73 multiples plus its limits and value (before, k += 1 stopped changing k
// near 1e20 / 0.087 and the sampling never ended).
TEST(CliView, WideJointLimitsGiveABoundedSlider) {
  const fs::path dir = tempDir("cli_view");
  std::string module = readText("modules/m2rbot.yaml");
  for (const std::string key : {"lower: ", "upper: "}) {
    const size_t at = module.find("  " + key);
    ASSERT_NE(at, std::string::npos);
    const size_t end = module.find('\n', at);
    module.replace(at, end - at, "  " + key + (key == "lower: " ? "-1e20" : "1e20"));
  }
  const std::string wide = (dir / "wide.yaml").string(), out = (dir / "v.html").string();
  std::ofstream(wide) << module;
  const MeasuredRun m = measuredView("examples/assemblies/two-branch.yaml --module '" + wide + "' -o '" + out + "' --json", dir, 20);
  ASSERT_EQ(m.r.exit_code, 0) << m.r.err;
  const json d = pageData(out);
  const json& joints = d["assemblies"][0]["joints"];
  ASSERT_FALSE(joints.empty());
  for (const json& j : joints) {
    EXPECT_EQ(j["lower"], -1e20);
    EXPECT_EQ(j["upper"], 1e20);
    const auto samples = j["samples"].get<std::vector<double>>();
    EXPECT_LE(samples.size(), 76u) << j["module"];
    EXPECT_GE(samples.size(), 73u) << j["module"];
    EXPECT_EQ(samples.front(), -1e20);
    EXPECT_EQ(samples.back(), 1e20);
    EXPECT_NE(std::find(samples.begin(), samples.end(), j["value"].get<double>()), samples.end());
    for (size_t k = 1; k < samples.size(); ++k) {
      EXPECT_GT(samples[k], samples[k - 1]);
      EXPECT_LE(samples[k] - samples[k - 1], 2e20 / 72 * (1 + 1e-9));
    }
  }
}

// A 300-module snake: its slider table (300 rows of states of 300 modules) would not fit the budget even at
// the coarsest slider, so it is refused at once naming the module count and the budget (before, 200
// modules wrote a 199 MB page in 43 s). The cutting itself: report_viewer_data_test.
TEST(CliView, ALongSnakeOverTheTableBudgetIsRefused) {
  const fs::path dir = tempDir("cli_view");
  const int n = 300;
  std::string text = "name: long snake\nmodules: [";
  for (int i = 1; i <= n; ++i) text += (i > 1 ? ", s" : "s") + std::to_string(i);
  text += "]\nbase: s1\nconnections:\n";
  for (int i = 1; i < n; ++i)
    text += "  - {active: s" + std::to_string(i + 1) + ", passive: s" + std::to_string(i) + ", face: C2, orientation: 1}\n";
  const std::string file = (dir / "snake300.yaml").string(), out = (dir / "v.html").string();
  std::ofstream(file) << text;
  const MeasuredRun m = measuredView("'" + file + "' -o '" + out + "'", dir, 20);
  EXPECT_EQ(m.r.exit_code, 2) << m.r.err;
  EXPECT_NE(m.r.err.find(file), std::string::npos) << m.r.err;
  EXPECT_NE(m.r.err.find("300 modules"), std::string::npos) << m.r.err;
  EXPECT_NE(m.r.err.find("budget of 50 MB"), std::string::npos) << m.r.err;
  EXPECT_FALSE(fs::exists(out));
}

// ---- Plans --------------------------------------------------------------------------------------------

double turnTime(double a, double b) { return std::abs(planner::angleDiff(a, b)) / planner::DriveLimits{}.turnRate(); }

// Every action type (as tests/apps/report_plan_test.cpp's hand plan): m1 turns its joint there and back, m2
// drives to the pre-dock pose of m1's first floor dock and docks, the pair turns its joints, m2 undocks.
planner::Plan handPlan() {
  planner::Plan p;
  const planner::Scene s = test::twoFreeModules();
  p.start = s;
  p.goal = s;
  const planner::WorldState w0 = planner::worldFromScene(p.start);
  planner::FloorDock dock;
  for (const auto& d : planner::floorDocks(w0))
    if (w0.modules[static_cast<size_t>(d.passive)].id == "m1") {
      dock = d;
      break;
    }
  EXPECT_GE(dock.passive, 0);
  const double v = defaultModuleSpec().joint.velocity;
  double t = 0;
  auto push = [&](planner::Action a) {
    a.t_start = t;
    t += a.duration;
    p.actions.push_back(a);
  };
  planner::Action j1;
  j1.type = planner::ActionType::SetJoints;
  j1.assembly = {"m1"};
  j1.joint_path = {Eigen::VectorXd::Constant(1, 0.0), Eigen::VectorXd::Constant(1, 0.6), Eigen::VectorXd::Constant(1, 0.0)};
  j1.duration = planner::jointPathDuration(j1.joint_path, Eigen::VectorXd::Constant(1, v));
  push(j1);
  const planner::Pose2 from(0.4, 0.3, 0.5), to = dock.pre_dock;
  const double heading = std::atan2(to.y() - from.y(), to.x() - from.x());
  planner::Action drive;
  drive.type = planner::ActionType::Drive;
  drive.module = "m2";
  drive.drive_path = {from, planner::Pose2(from.x(), from.y(), heading), planner::Pose2(to.x(), to.y(), heading), to};
  drive.duration = turnTime(from.z(), heading) + (to - from).head<2>().norm() / planner::DriveLimits{}.max_speed +
                   turnTime(heading, to.z());
  push(drive);
  planner::Action dk;
  dk.type = planner::ActionType::Dock;
  dk.active = "m2";
  dk.passive = "m1";
  dk.face = defaultModuleSpec().face(dock.face).name;
  dk.orientation = dock.orientation;
  dk.approach = {dock.pre_dock, dock.docked};
  dk.duration = 0.05 / planner::DriveLimits{}.max_speed + 1.0;
  push(dk);
  planner::Action j2;
  j2.type = planner::ActionType::SetJoints;
  j2.assembly = {"m2", "m1"};
  Eigen::VectorXd a0 = Eigen::VectorXd::Zero(2), a1(2);
  a1 << 0.2, -0.3;
  j2.joint_path = {a0, a1};
  j2.duration = planner::jointPathDuration(j2.joint_path, Eigen::VectorXd::Constant(2, v));
  push(j2);
  planner::Action undock;
  undock.type = planner::ActionType::Undock;
  undock.active = "m2";
  undock.duration = 1.0;
  push(undock);
  p.mapping = {{"m1", "m1"}, {"m2", "m2"}};
  p.docks = 1;
  p.undocks = 1;
  return p;
}

// The plan's page against applyActionForView at the end of every action; events, actions and torque.
void checkPlanPage(const std::string& plan_file, const std::string& out) {
  const CliResult r = view("'" + plan_file + "' -o '" + out + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json summary = json::parse(r.out);
  EXPECT_EQ(summary["kind"], "plan");
  const json d = pageData(out);
  EXPECT_EQ(d["kind"], "plan");
  const planner::Plan plan = planner::loadPlan(plan_file);
  planner::WorldState w = planner::worldFromScene(plan.start);
  const int bodies = 2 * w.size();
  ASSERT_EQ(d["modules"].size(), static_cast<size_t>(w.size()));
  const Played played = play(d["track"], bodies);
  EXPECT_EQ(summary["frames"].get<size_t>(), played.t.size());
  ASSERT_FALSE(played.t.empty());
  expectPoses(played.poses.front(), bodiesOf(w), 2e-6, 2e-6, "frame 0 = the start");
  const json& actions = d["plan"]["actions"];
  ASSERT_EQ(actions.size(), plan.actions.size());
  int docks = 0, undocks = 0, set_joints = 0;
  for (size_t k = 0; k < plan.actions.size(); ++k) {
    const planner::Action& a = plan.actions[k];
    EXPECT_EQ(actions[k]["type"], planner::toString(a.type));
    EXPECT_EQ(actions[k]["text"], report::describeAction(a));
    EXPECT_DOUBLE_EQ(actions[k]["t_start"].get<double>(), a.t_start);
    if (a.type == planner::ActionType::Undock) {
      // the released face, before the action
      const int i = w.indexOf(a.active);
      for (const Connection& c : w.connections)
        if (c.active == i) {
          const json& e = d["events"][docks + undocks];
          EXPECT_EQ(e["type"], "undock");
          EXPECT_EQ(e["passive"], c.passive);
          const planner::WorldModule& m = w.modules[static_cast<size_t>(c.passive)];
          const Eigen::Isometry3d T = m.T_world_module * expRevolute(w.spec->joint.axis, w.spec->joint.point, m.alpha) *
                                      w.spec->faces[static_cast<size_t>(c.face)].T_frame_face;
          // U_b or U_a: the face's frame
          const Eigen::Isometry3d Tf = (w.spec->faces[static_cast<size_t>(c.face)].frame == 0
                                            ? m.T_world_module * w.spec->faces[static_cast<size_t>(c.face)].T_frame_face
                                            : T);
          EXPECT_LT((Eigen::Vector3d(e["at"][0], e["at"][1], e["at"][2]) - Tf.translation()).norm(), 1e-6);
          ++undocks;
        }
    }
    report::applyActionForView(w, a);
    if (a.type == planner::ActionType::SetJoints) ++set_joints;
    if (a.type == planner::ActionType::Dock) {
      const json& e = d["events"][docks + undocks];
      EXPECT_EQ(e["type"], "dock");
      EXPECT_EQ(e["active"], w.indexOf(a.active));
      EXPECT_EQ(e["passive"], w.indexOf(a.passive));
      EXPECT_EQ(e["face"], a.face);
      EXPECT_NEAR(e["t"].get<double>(), a.t_start + a.duration, 1e-12);
      const int p = w.indexOf(a.passive), face = w.spec->faceIndex(a.face);
      const planner::WorldModule& m = w.modules[static_cast<size_t>(p)];
      const Eigen::Isometry3d Tframe = w.spec->faces[static_cast<size_t>(face)].frame == 0
                                           ? m.T_world_module
                                           : m.T_world_module * expRevolute(w.spec->joint.axis, w.spec->joint.point, m.alpha);
      const Eigen::Vector3d at = (Tframe * w.spec->faces[static_cast<size_t>(face)].T_frame_face).translation();
      EXPECT_LT((Eigen::Vector3d(e["at"][0], e["at"][1], e["at"][2]) - at).norm(), 1e-6);
      ++docks;
    }
    // The last frame at the action's end time.
    const double t_end = a.t_start + a.duration;
    int frame = -1;
    for (size_t f = 0; f < played.t.size(); ++f)
      if (std::abs(played.t[f] - t_end) <= 1e-9) frame = static_cast<int>(f);
    ASSERT_GE(frame, 0) << "no frame at the end of action " << k << " (t = " << t_end << ")";
    expectPoses(played.poses[static_cast<size_t>(frame)], bodiesOf(w), 2e-6, 2e-6,
                plan_file + ": end of action " + std::to_string(k) + " (" + planner::toString(a.type) + ")");
  }
  EXPECT_EQ(d["events"].size(), static_cast<size_t>(docks + undocks));
  expectPoses(played.poses.back(), bodiesOf(w), 2e-6, 2e-6, "the last frame is the plan's final state");
  EXPECT_NEAR(played.t.back(), plan.duration(), 1e-9);
  ASSERT_EQ(d["plan"]["torque"].size(), static_cast<size_t>(set_joints));
  for (const json& tq : d["plan"]["torque"]) {
    ASSERT_FALSE(tq["t"].empty());
    ASSERT_EQ(tq["load"].size(), tq["joints"].size());
    for (const json& row : tq["load"]) EXPECT_EQ(row.size(), tq["t"].size());
  }
}

TEST(CliView, PlanTrackHoldsTheViewersWorldAtEveryActionsEnd) {
  const fs::path dir = tempDir("cli_view");
  const std::string hand = (dir / "hand.plan.json").string();
  std::ofstream(hand) << planner::planToJson(handPlan());
  checkPlanPage(hand, (dir / "hand.html").string());
  // and the drive paths of a real plan of m2r plan: six free modules build the caterpillar
  const std::string plan = (dir / "six.plan.json").string();
  const CliResult planned = runM2r("plan examples/scenes/six-free.yaml examples/scenes/caterpillar.yaml --time-limit 5 -o '" +
                                   plan + "'");
  ASSERT_EQ(planned.exit_code, 0) << planned.err;
  checkPlanPage(plan, (dir / "six.html").string());
  const json d = pageData((dir / "six.html").string());
  EXPECT_FALSE(d["plan"]["paths"].empty());
}

// Actions that overlap (one starts before the previous one's end) or end at no finite time would make the
// track's time go back or be null, which the page refuses: m2r view refuses them naming the action.
TEST(CliView, APlanWhoseActionsOverlapOrEndAtNoFiniteTimeIsRefused) {
  const fs::path dir = tempDir("cli_view");
  const std::string out = (dir / "v.html").string();
  planner::Plan overlap = handPlan();
  ASSERT_GT(overlap.actions[0].duration, 0.5);
  overlap.actions[1].t_start -= 0.5;  // still after action 0's start
  const std::string file = (dir / "overlap.plan.json").string();
  std::ofstream(file) << planner::planToJson(overlap);
  CliResult r = view("'" + file + "' -o '" + out + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(file + ": plan.actions[1]: starts at"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("before the previous action's end"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));

  planner::Plan endless = handPlan();
  endless.actions.back().t_start = 1e308;
  endless.actions.back().duration = 1e308;  // each finite, their sum not
  const std::string file2 = (dir / "endless.plan.json").string();
  std::ofstream(file2) << planner::planToJson(endless);
  r = view("'" + file2 + "' -o '" + out + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  const std::string last = "plan.actions[" + std::to_string(endless.actions.size() - 1) + "]";
  EXPECT_NE(r.err.find(last + ": t + duration is not a finite time"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(file2 + ":"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

// A drive of 2 km and an approach of 1e12 m: the samples are coarsened to at most 1000 per action (before,
// the drive made 200 000 frames at 1 cm and the approach's step count overflowed an int), the track still
// ends each action at the viewer's world there (checkPlanPage) and its times do not go back.
TEST(CliView, LongDrivesAndApproachesAreSampledAtMostAThousandTimes) {
  const fs::path dir = tempDir("cli_view");
  planner::Plan p = handPlan();
  // action 1 drives m2 out 2 km along x and back to where it drove before; action 2's approach starts 1e12 m away
  planner::Action& drive = p.actions[1];
  const planner::Pose2 from = drive.drive_path.front(), to = drive.drive_path.back();
  drive.drive_path = {from, planner::Pose2(from.x(), from.y(), 0), planner::Pose2(2000, from.y(), 0),
                      planner::Pose2(2000, from.y(), M_PI), planner::Pose2(to.x(), to.y(), M_PI), to};
  drive.duration = 4000 / planner::DriveLimits{}.max_speed + 10;
  planner::Action& dock = p.actions[2];
  dock.t_start = drive.t_start + drive.duration;
  dock.approach.front() = planner::Pose2(1e12, dock.approach.back().y(), dock.approach.back().z());
  for (size_t k = 3; k < p.actions.size(); ++k) p.actions[k].t_start = p.actions[k - 1].t_start + p.actions[k - 1].duration;
  const std::string file = (dir / "far.plan.json").string(), out = (dir / "far.html").string();
  std::ofstream(file) << planner::planToJson(p);
  checkPlanPage(file, out);
  const json d = pageData(out);
  const std::vector<double> t = d["track"]["t"].get<std::vector<double>>();
  const auto framesIn = [&](double a, double b) {
    return std::count_if(t.begin(), t.end(), [&](double x) { return x > a && x <= b; });
  };
  const double drive_end = drive.t_start + drive.duration, dock_end = dock.t_start + dock.duration;
  EXPECT_LE(framesIn(drive.t_start, drive_end), 1000 + 6) << "the drive's frames";
  EXPECT_GE(framesIn(drive.t_start, drive_end), 900) << "the drive's frames";
  // the approach: the cap of 1000 steps (each 1e9 m) over the whole action (it cannot end its approach
  // within the duration), the last step being the action's end frame
  EXPECT_EQ(framesIn(dock.t_start, dock_end), 1000) << "the approach's frames";
}

// ---- Recordings ---------------------------------------------------------------------------------------

TEST(CliView, RecordingTrackIsTheCursorsStateAtEveryKeptFrame) {
  const fs::path dir = tempDir("cli_view");
  const std::string plan = (dir / "plan.json").string(), rec = (dir / "rec.jsonl").string();
  ASSERT_EQ(runM2r("plan examples/scenes/six-free.yaml examples/scenes/caterpillar.yaml --time-limit 5 -o '" + plan + "'").exit_code, 0);
  const CliResult sim = runM2r("simulate examples/worlds/six-free.yaml --plan '" + plan + "' --record '" + rec + "' --threads 2");
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  const swarm::Recording recording = swarm::readRecording(rec);
  const int n = static_cast<int>(recording.header.modules.size());
  const ModuleSpec& ms = *recording.header.scene.spec;
  for (const double rate : {0.0, 2.0}) {
    const std::string out = (dir / ("rec" + std::to_string(static_cast<int>(rate)) + ".html")).string();
    const CliResult r = view("'" + rec + "' -o '" + out + "' --json" + (rate > 0 ? " --rate 2" : ""));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json d = pageData(out);
    EXPECT_EQ(d["kind"], "recording");
    ASSERT_EQ(d["modules"].size(), static_cast<size_t>(n));
    const Played played = play(d["track"], 2 * n);
    ASSERT_GE(played.t.size(), 2u);
    EXPECT_EQ(json::parse(r.out)["frames"].get<size_t>(), played.t.size());
    // the recording's frames are kept at times t_0 < t_1 < ...: find each kept frame by its time
    swarm::RecordingCursor cursor(recording);
    size_t k = 0;
    for (size_t f = 0; f < played.t.size(); ++f) {
      while (k < recording.frames.size() && recording.frames[k].t < played.t[f]) ++k;
      ASSERT_LT(k, recording.frames.size());
      ASSERT_EQ(recording.frames[k].t, played.t[f]) << "kept frame " << f << " is no frame of the recording";
      cursor.advanceTo(k);
      std::vector<Eigen::Isometry3d> T;
      for (int i = 0; i < n; ++i) {
        T.push_back(cursor.T_world_module[static_cast<size_t>(i)]);
        T.push_back(cursor.T_world_module[static_cast<size_t>(i)] *
                    expRevolute(ms.joint.axis, ms.joint.point, cursor.alpha[static_cast<size_t>(i)]));
      }
      expectPoses(played.poses[f], T, 2e-6, 2e-6, "kept frame " + std::to_string(f) + " (t = " + std::to_string(played.t[f]) + ")");
      if (rate > 0 && f > 0 && f + 1 < played.t.size()) {
        EXPECT_GE(played.t[f] - played.t[f - 1], 1 / rate - 1e-9);
      }
    }
    EXPECT_EQ(played.t.front(), recording.frames.front().t);
    EXPECT_EQ(played.t.back(), recording.frames.back().t);
    int docks = 0;
    for (const swarm::RecordedEvent& e : recording.events) docks += e.type == "dock";
    int dock_events = 0;
    for (const json& e : d["events"]) dock_events += e["type"] == "dock";
    EXPECT_EQ(dock_events, docks);
    EXPECT_EQ(d["recording"]["end"], json::parse(recording.end.json));
    EXPECT_EQ(d["recording"]["seed"], recording.header.seed);
  }
}

// ---- Detecting the kind --------------------------------------------------------------------------------

// A YAML file one byte over the reader's limit is refused before YAML holds it: yaml-cpp would take about
// 150 bytes per byte of this flow list (2.6 GB here, and bad_alloc for larger files).
TEST(CliView, AYamlFileOverTheLimitIsRefusedBeforeItIsParsed) {
  const fs::path dir = tempDir("cli_view");
  const std::string file = (dir / "big.yaml").string(), out = (dir / "v.html").string();
  {
    std::ofstream f(file);
    f << "modules: [";
    std::size_t written = 10;
    while (written + 3 <= kMaxYamlFileBytes) {
      f << "m, ";
      written += 3;
    }
    f << "m, m]\n";
  }
  ASSERT_GT(fs::file_size(file), kMaxYamlFileBytes);
  ASSERT_LT(fs::file_size(file), kMaxYamlFileBytes + 16);
  const MeasuredRun m = measuredView("'" + file + "' -o '" + out + "'", dir);
  EXPECT_EQ(m.r.exit_code, 2) << m.r.err;
  EXPECT_NE(m.r.err.find(file), std::string::npos) << m.r.err;
  EXPECT_NE(m.r.err.find("16 MiB"), std::string::npos) << m.r.err;
  EXPECT_LT(m.max_rss_kb, 400'000) << "peak memory " << m.max_rss_kb << " kB: the file was parsed before the size check";
  EXPECT_FALSE(fs::exists(out));
}

// Only a file whose first line is one JSON object of format "m2r-recording" is a recording: a plan whose
// scene has that name, and an assembly with it in a comment, are shown as what they are.
TEST(CliView, TheWordM2rRecordingInAPlanOrAnAssemblyDoesNotMakeItARecording) {
  const fs::path dir = tempDir("cli_view");
  planner::Plan p = handPlan();
  p.start.name = "m2r-recording";
  p.goal.name = "m2r-recording";
  const std::string plan = (dir / "named.plan.json").string();
  std::ofstream(plan) << planner::planToJson(p);
  ASSERT_NE(readText(plan).substr(0, 4096).find("\"m2r-recording\""), std::string::npos) << "the case is not made";
  CliResult r = view("'" + plan + "' -o '" + (dir / "p.html").string() + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(json::parse(r.out)["kind"], "plan");

  const std::string assembly = (dir / "commented.yaml").string();
  std::ofstream(assembly) << "# not \"m2r-recording\" output\n" << readText("examples/assemblies/two-branch.yaml");
  r = view("'" + assembly + "' -o '" + (dir / "a.html").string() + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(json::parse(r.out)["kind"], "assembly");

  // a one-line JSON object with the word as a nested format is not a recording either (it is refused as
  // what it is), and a header cut short is still read as a recording (truncated, with its line)
  const std::string nested = (dir / "nested.json").string();
  std::ofstream(nested) << "{\"modules\": [\"m1\"], \"x\": {\"format\": \"m2r-recording\"}}\n";
  r = view("'" + nested + "' -o '" + (dir / "n.html").string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.err.find("recording:"), std::string::npos) << r.err;
  const std::string cut = (dir / "cut.jsonl").string();
  std::ofstream(cut) << "{\"format\":\"m2r-recording\",\"version\":1,\"phys";
  r = view("'" + cut + "' -o '" + (dir / "c.html").string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(cut + ":1:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("truncated"), std::string::npos) << r.err;
}

// ---- Bad input ----------------------------------------------------------------------------------------

TEST(CliView, BadInputExitsTwoNamingWhatItGot) {
  const fs::path dir = tempDir("cli_view");
  const std::string out = (dir / "v.html").string();
  struct Case {
    std::string args, expect;
  };
  // a truncated recording and a truncated plan
  const std::string plan = (dir / "plan.json").string(), rec = (dir / "rec.jsonl").string();
  ASSERT_EQ(runM2r("plan examples/scenes/six-free.yaml examples/scenes/caterpillar.yaml --time-limit 5 -o '" + plan + "'").exit_code, 0);
  ASSERT_EQ(runM2r("simulate examples/worlds/six-free.yaml --plan '" + plan + "' --record '" + rec + "'").exit_code, 0);
  {
    std::string text = readText(rec);
    text.erase(text.rfind('\n', text.size() - 2) + 1);  // no end line
    std::ofstream(dir / "truncated.jsonl") << text;
    const std::string p = readText(plan);
    std::ofstream(dir / "truncated.plan.json") << p.substr(0, p.size() / 2);
    std::ofstream(dir / "file") << "x";
    // the header and the end line, no frame
    const std::string header = text.substr(0, text.find('\n') + 1), full = readText(rec);
    std::ofstream(dir / "no-frame.jsonl") << header << full.substr(full.rfind('\n', full.size() - 2) + 1);
  }
  const std::string trec = (dir / "truncated.jsonl").string(), tplan = (dir / "truncated.plan.json").string();
  const std::vector<Case> cases = {
      {"examples/scenes/six-free.yaml -o '" + out + "'", "a scene file"},
      {"examples/worlds/six-free.yaml -o '" + out + "'", "a world file"},
      {"modules/m2rbot.yaml -o '" + out + "'", "a module file"},
      {"'" + trec + "' -o '" + out + "'", "truncated"},
      {"'" + tplan + "' -o '" + out + "'", tplan},
      {"'" + (dir / "no-frame.jsonl").string() + "' -o '" + out + "'", (dir / "no-frame.jsonl").string() + ":2: the recording has no frame"},
      {"'" + (dir / "missing.yaml").string() + "' -o '" + out + "'", "no such file"},
      {"examples/assemblies/two-branch.yaml -o ''", "-o"},
      {"examples/assemblies/two-branch.yaml -o '" + (dir / "file" / "v.html").string() + "'", "not a folder"},
      {"examples/assemblies/two-branch.yaml -o '" + (dir / "nowhere" / "v.html").string() + "'", "does not exist"},
      {"examples/assemblies/two-branch.yaml -o '" + dir.string() + "'", "not a regular file"},
      {"'" + rec + "' -o '" + out + "' --rate 0", "--rate"},
      {"'" + rec + "' -o '" + out + "' --rate nan", "--rate"},
      {"'" + rec + "' -o '" + out + "' --rate=-2", "--rate"},
      {"examples/assemblies/two-branch.yaml -o '" + out + "' --rate 5", "--rate"},
      {"'" + plan + "' -o '" + out + "' --support floor", "--support"},
      {"'" + rec + "' -o '" + out + "' --module modules/m2rbot.yaml", "--module"},
      {"examples/assemblies/two-branch.yaml -o '" + out + "' --title \"$(printf 'bad\\377')\"", "--title: expected printable UTF-8"},
      {"examples/assemblies/two-branch.yaml -o '" + out + "' --title \"$(printf 'tab\\there')\"", "--title: expected printable UTF-8"},
  };
  for (const Case& c : cases) {
    const CliResult r = view(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.out << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.args << ": expected '" << c.expect << "' in: " << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.args << ": wrote the page anyway";
  }
  // --help names every key --json prints
  const CliResult help = view("--help");
  EXPECT_NE(help.out.find("{kind, modules, frames, bytes, output}"), std::string::npos) << help.out;
  // the truncated files name their line: the recording its last line (no end line after it), the plan the
  // line where its JSON stops
  const std::string rec_text = readText(trec);
  const long lines = std::count(rec_text.begin(), rec_text.end(), '\n');
  CliResult r = view("'" + trec + "' -o '" + out + "'");
  EXPECT_NE(r.err.find(trec + ":" + std::to_string(lines) + ": truncated"), std::string::npos) << r.err;
  r = view("'" + tplan + "' -o '" + out + "'");
  const size_t at = r.err.find(tplan + ":");
  ASSERT_NE(at, std::string::npos) << r.err;
  const std::string rest = r.err.substr(at + tplan.size() + 1);
  const size_t digits = rest.find_first_not_of("0123456789");
  EXPECT_GT(digits, 0u) << r.err;
  EXPECT_EQ(rest.substr(digits, 1), ":") << r.err;
  EXPECT_GE(std::atol(rest.c_str()), 1) << r.err;
}

// -o naming the input itself (by another spelling or a link) is refused: the page would replace the file.
TEST(CliView, OutputOverTheInputIsRefused) {
  const fs::path dir = tempDir("cli_view");
  const std::string file = (dir / "a.yaml").string(), link = (dir / "link.yaml").string();
  fs::copy_file("examples/assemblies/two-branch.yaml", file);
  fs::create_symlink(file, link);
  const std::string text = readText(file);
  for (const std::string& o : {file, (dir / "." / "a.yaml").string(), link}) {
    const CliResult r = view("'" + file + "' -o '" + o + "'");
    EXPECT_EQ(r.exit_code, 2) << o << ": " << r.err;
    EXPECT_NE(r.err.find("-o"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("is the input"), std::string::npos) << r.err;
    EXPECT_EQ(readText(file), text) << o;
  }
}

}  // namespace
}  // namespace m2r::test
