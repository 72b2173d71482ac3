// Recordings (swarm/include/m2r/swarm/recording.hpp, docs/recording-format.md): the writer and the reader on a
// synthetic run (poses, events, end), only changed modules written, byte-identical output, the .part file,
// truncation at seeded random offsets, hostile lines with their line numbers, and checkRecording catching
// forged overlaps and illegal docks at the right line (and passing the legal run), against a brute-force
// oracle on a larger world.
#include <gtest/gtest.h>

#include "../support/mutate_text.hpp"

#include <chrono>
#include <clocale>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "m2r/planner/floor_docking.hpp"
#include "m2r/planner/world_collision.hpp"
#include "m2r/planner/world_state.hpp"
#include "m2r/swarm/recording.hpp"
#include "m2r/swarm/world.hpp"
#include "m2r/topology/docking.hpp"

namespace m2r::swarm {
namespace {

namespace fs = std::filesystem;

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void writeFile(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }
std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}
std::string joinLines(const std::vector<std::string>& ls) {
  std::string s;
  for (const auto& l : ls) s += l + "\n";
  return s;
}

Eigen::Isometry3d trans(double x, double y, double z) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}
Eigen::Isometry3d rotZ(double a) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

class RecordingFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("m2r_recording_test_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    // b stands at the origin facing +y; a docks its C0 onto b's C2 (at b's -y) with N = 0 from 0.15 m behind;
    // c stands aside and never moves; an obstacle stands at y = 0.6.
    const std::string scene_text =
        "name: synthetic\nfloor: {size: [2, 2]}\nobstacles:\n  - {name: crate, center: [0.5, 0.6, 0.1], size: [0.2, 0.2, 0.2]}\n"
        "assemblies:\n  - {assembly: {modules: [b]}, pose: {x: 0, y: 0}}\n  - {assembly: {modules: [a]}, pose: {x: 0, y: -0.25}}\n"
        "  - {assembly: {modules: [c]}, pose: {x: 0.5, y: 0}}\n";
    scene_ = planner::parseScene(scene_text, (dir_ / "scene.yaml").string());
    world_ = planner::worldFromScene(scene_);
    spec_ = scene_.spec.get();
    c2_ = spec_->faceIndex("C2");
    docked_a_ = world_.modules[0].T_world_module * T_active_passive(*spec_, c2_, 0).inverse();
    header_.physics = "planar";
    header_.seed = 3;
    header_.time_step = 0.01;
    header_.record_period = 0.1;
    for (const auto& m : world_.modules) header_.modules.push_back(m.id);
    header_.scene = scene_;
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::vector<Eigen::Isometry3d> poses() const {
    std::vector<Eigen::Isometry3d> T;
    for (const auto& m : world_.modules) T.push_back(m.T_world_module);
    return T;
  }

  // The synthetic run: a drives 0.15 m onto b's C2 (frames every 0.1 s), docks, the pair stands, a undocks and
  // backs off. Poses as written (the truth) are kept per frame call.
  struct Truth {
    std::vector<double> t;
    std::vector<std::vector<Eigen::Isometry3d>> T;
    std::vector<std::vector<double>> alpha;
  };
  Truth writeRun(const std::string& path, double approach_error = 0.0) {
    Truth truth;
    RecordingWriter w(path, header_);
    std::vector<Eigen::Isometry3d> T = poses();
    std::vector<double> alpha(3, 0.0);
    auto frame = [&](double t) {
      w.frame(t, T, alpha);
      truth.t.push_back(t);
      truth.T.push_back(T);
      truth.alpha.push_back(alpha);
    };
    for (int k = 0; k <= 15; ++k) {
      T[1] = docked_a_ * trans(approach_error, -0.15 * (15 - k) / 15.0, 0);
      frame(k / 10.0);
    }
    RecordedEvent dock;
    dock.t = 1.5;
    dock.type = "dock";
    dock.active = "a";
    dock.passive = "b";
    dock.face = "C2";
    w.event(dock);
    for (int k = 16; k <= 20; ++k) {
      alpha[2] = 0.01 * (k - 15);  // c turns its motor (it is free: U_b turns above U_a)
      frame(k / 10.0);
    }
    RecordedEvent undock;
    undock.t = 2.0;
    undock.type = "undock";
    undock.active = "a";
    w.event(undock);
    RecordedEvent ir;
    ir.t = 2.05;
    ir.type = "ir";
    ir.module = "c";
    ir.detail = "bearing 0.1 rad from b.C1";
    w.event(ir);
    for (int k = 21; k <= 25; ++k) {
      T[1] = docked_a_ * trans(0, -0.03 * (k - 20), 0);
      frame(k / 10.0);
    }
    w.finish(2.5, R"({"completed":true,"modules":3,"docks":1,"undocks":1})");
    return truth;
  }

  fs::path dir_;
  planner::Scene scene_;
  planner::WorldState world_;
  const ModuleSpec* spec_ = nullptr;
  int c2_ = -1;
  Eigen::Isometry3d docked_a_;
  RecordingHeader header_;
};

double rotationError(const Eigen::Isometry3d& A, const Eigen::Isometry3d& B) {
  return Eigen::AngleAxisd(A.linear().transpose() * B.linear()).angle();
}

TEST_F(RecordingFiles, WriterReaderRoundTrip) {
  const std::string path = (dir_ / "run.jsonl").string();
  const Truth truth = writeRun(path);
  EXPECT_TRUE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".part"));
  const Recording rec = readRecording(path);
  EXPECT_EQ(rec.header.physics, "planar");
  EXPECT_EQ(rec.header.seed, 3u);
  EXPECT_EQ(rec.header.time_step, 0.01);
  EXPECT_EQ(rec.header.record_period, 0.1);
  EXPECT_EQ(rec.header.modules, header_.modules);
  EXPECT_EQ(planner::sceneToYaml(rec.header.scene), planner::sceneToYaml(scene_));
  ASSERT_EQ(rec.events.size(), 3u);
  EXPECT_EQ(rec.events[0].type, "dock");
  EXPECT_EQ(rec.events[0].active, "a");
  EXPECT_EQ(rec.events[0].passive, "b");
  EXPECT_EQ(rec.events[0].face, "C2");
  EXPECT_EQ(rec.events[0].orientation, 0);
  EXPECT_EQ(rec.events[1].type, "undock");
  EXPECT_EQ(rec.events[2].module, "c");
  EXPECT_EQ(rec.events[2].detail, "bearing 0.1 rad from b.C1");
  EXPECT_DOUBLE_EQ(rec.events[2].t, 2.05);
  EXPECT_TRUE(rec.end.completed);
  EXPECT_EQ(rec.end.modules, 3);
  EXPECT_EQ(rec.end.json, R"({"completed":true,"modules":3,"docks":1,"undocks":1})");
  ASSERT_EQ(rec.frames.size(), truth.t.size());  // every frame had a change
  // The cursor's state at each frame is the truth within the quantisation.
  RecordingCursor cursor(rec);
  for (size_t k = 0; k < rec.frames.size(); ++k) {
    EXPECT_DOUBLE_EQ(rec.frames[k].t, truth.t[k]);
    cursor.advanceTo(k);
    for (size_t m = 0; m < 3; ++m) {
      EXPECT_LE((cursor.T_world_module[m].translation() - truth.T[k][m].translation()).cwiseAbs().maxCoeff(), 5.1e-7)
          << "frame " << k << " module " << m;
      EXPECT_LE(rotationError(cursor.T_world_module[m], truth.T[k][m]), 1e-6) << "frame " << k << " module " << m;
      EXPECT_LE(std::abs(cursor.alpha[m] - truth.alpha[k][m]), 5.1e-7);
    }
  }
  const RecordingCheck check = checkRecording(rec);
  EXPECT_TRUE(check.ok) << check.line << ": " << check.violation;
  EXPECT_EQ(check.frames, static_cast<int>(rec.frames.size()));
  EXPECT_EQ(check.events, 3);
}

TEST_F(RecordingFiles, OnlyChangedModulesAreWritten) {
  const std::string path = (dir_ / "run.jsonl").string();
  writeRun(path);
  const Recording rec = readRecording(path);
  EXPECT_EQ(rec.frames[0].samples.size(), 3u);  // the first frame lists every module
  for (size_t k = 1; k < rec.frames.size(); ++k)
    for (const ModuleSample& s : rec.frames[k].samples) {
      EXPECT_NE(s.module, 0) << "b never moves, frame " << k;
      if (k <= 15) {
        EXPECT_EQ(s.module, 1) << "only a moves, frame " << k;
      }
    }
  // Below the threshold nothing is written (no line at all); drift accumulates until it passes.
  const std::string small = (dir_ / "small.jsonl").string();
  {
    RecordingWriter w(small, header_);
    std::vector<Eigen::Isometry3d> T = poses();
    std::vector<double> alpha(3, 0.0);
    w.frame(0, T, alpha);
    const std::uint64_t after_first = w.bytesWritten();
    T[2] = T[2] * trans(4e-6, 0, 0);
    w.frame(0.1, T, alpha);
    EXPECT_EQ(w.bytesWritten(), after_first);
    T[2] = T[2] * trans(4e-6, 0, 0);
    alpha[1] = 9e-6;
    w.frame(0.2, T, alpha);
    EXPECT_EQ(w.bytesWritten(), after_first);
    T[2] = T[2] * trans(4e-6, 0, 0);  // 12e-6 m from what was written
    w.frame(0.3, T, alpha);
    EXPECT_GT(w.bytesWritten(), after_first);
    w.finish(0.3, R"({"completed":false,"modules":3})");
  }
  const Recording r = readRecording(small);
  ASSERT_EQ(r.frames.size(), 2u);
  ASSERT_EQ(r.frames[1].samples.size(), 1u);
  EXPECT_EQ(r.frames[1].samples[0].module, 2);
  EXPECT_DOUBLE_EQ(r.frames[1].t, 0.3);
  EXPECT_FALSE(r.end.completed);
}

TEST_F(RecordingFiles, OutputIsByteIdenticalForTheSameInput) {
  const std::string p1 = (dir_ / "one.jsonl").string(), p2 = (dir_ / "two.jsonl").string();
  writeRun(p1);
  // A locale with a decimal comma must change nothing (std::to_chars ignores the locale).
  const char* old = std::setlocale(LC_NUMERIC, nullptr);
  const std::string saved = old ? old : "C";
  const bool comma = std::setlocale(LC_NUMERIC, "de_DE.UTF-8") != nullptr;
  writeRun(p2);
  std::setlocale(LC_NUMERIC, saved.c_str());
  std::printf("second run under de_DE.UTF-8: %s\n", comma ? "yes" : "locale not installed");
  const std::string a = readFile(p1), b = readFile(p2);
  EXPECT_EQ(a, b);
  EXPECT_GT(a.size(), 500u);
  // The documented quantisation: positions with at most 6 decimals, quaternion components with at most 7.
  const auto ls = lines(a);
  EXPECT_NE(ls[1].find("\"m\":[[0,0,0,0.052,1,0,0,0,0]"), std::string::npos) << ls[1];
}

TEST_F(RecordingFiles, UnfinishedWriterLeavesATruncatedPartFile) {
  const std::string path = (dir_ / "cut.jsonl").string();
  {
    RecordingWriter w(path, header_);
    w.frame(0, poses(), std::vector<double>(3, 0.0));
    EXPECT_TRUE(fs::exists(path + ".part"));
    EXPECT_FALSE(fs::exists(path));
  }
  EXPECT_FALSE(fs::exists(path));
  try {
    readRecording(path + ".part");
    ADD_FAILURE() << "an unfinished recording was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
    EXPECT_EQ(e.line(), 2) << e.what();
  }
}

TEST_F(RecordingFiles, TruncatedAtRandomOffsetsIsRefused) {
  const std::string path = (dir_ / "run.jsonl").string();
  writeRun(path);
  const std::string full = readFile(path);
  const std::uint64_t seed = 2024;
  std::mt19937_64 rng(seed);
  const std::string cut = (dir_ / "cut.jsonl").string();
  std::vector<size_t> offsets = {0, 1, full.find('\n'), full.find('\n') + 1, full.size() - 2};
  for (int i = 0; i < 150; ++i) offsets.push_back(std::uniform_int_distribution<size_t>(0, full.size() - 2)(rng));
  for (size_t offset : offsets) {
    writeFile(cut, full.substr(0, offset));
    try {
      readRecording(cut);
      ADD_FAILURE() << "seed " << seed << ": cut at byte " << offset << " of " << full.size() << " was read";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos)
          << "seed " << seed << " offset " << offset << ": " << e.what();
    }
  }
  // Without its final newline the file is complete.
  writeFile(cut, full.substr(0, full.size() - 1));
  EXPECT_NO_THROW(readRecording(cut));
}

TEST_F(RecordingFiles, MutatedRecordingsAreReadOrRefusedAndCheckedWithoutThrowing) {
  // Seeded byte mutations of the synthetic run: readRecording gives a recording or an InputError naming the
  // file; a recording that reads is checked without any exception (a violation or not).
  const std::string path = (dir_ / "run.jsonl").string();
  writeRun(path);
  const std::string full = readFile(path);
  const size_t body = full.find('\n') + 1;
  const std::uint64_t seed = 515;
  std::mt19937_64 rng(seed);
  const std::string alphabet = "{}[],:\"0123456789.-eE amt";
  const std::string bad = (dir_ / "mutated.jsonl").string();
  int read = 0, refused = 0, violations = 0;
  for (int trial = 0; trial < 600; ++trial) {
    std::string t = full;
    // Odd trials mutate the header (the scene) too; the final newline stays.
    test::mutateText(t, 1 + trial % 3, alphabet, rng, trial % 2 ? 0 : body, 1);
    writeFile(bad, t);
    try {
      const Recording rec = readRecording(bad);
      ++read;
      const RecordingCheck c = checkRecording(rec);
      if (!c.ok) ++violations;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), bad) << "seed " << seed << " trial " << trial << ": " << e.what();
      ++refused;
    } catch (const std::exception& e) {
      ADD_FAILURE() << "seed " << seed << " trial " << trial << ": " << e.what() << "\n" << t;
    }
  }
  std::printf("600 mutations: %d read (%d with a violation), %d refused\n", read, violations, refused);
  EXPECT_GT(read, 5);
  EXPECT_GT(refused, 100);
}

struct BadLine {
  std::string name;
  int replace;       ///< line (1-based) replaced by `text`; 0: `text` inserted before the end line
  std::string text;
  std::string fragment;
};

TEST_F(RecordingFiles, HostileLinesNameTheirLine) {
  const std::string path = (dir_ / "run.jsonl").string();
  writeRun(path);
  const std::vector<std::string> good = lines(readFile(path));
  const int end_line = static_cast<int>(good.size());
  const std::vector<BadLine> cases = {
      {"not a recording", 1, R"({"format":"something-else","version":1})", "not an m2r recording"},
      {"not JSON at all", 1, "hello", "not an m2r recording"},
      {"unknown version", 1, R"({"format":"m2r-recording","version":2})", "unknown recording version 2"},
      {"malformed line", 3, R"({"t":0.2,"m":[[1,0,0)", "malformed line"},
      {"index out of range", 3, R"({"t":0.2,"m":[[7,0,0,0.052,1,0,0,0,0]]})", "module index 7 out of range"},
      {"negative index", 3, R"({"t":0.2,"m":[[-1,0,0,0.052,1,0,0,0,0]]})", "module index -1 out of range"},
      {"short sample", 3, R"({"t":0.2,"m":[[1,0,0,0.052]]})", "expected samples"},
      {"not a unit quaternion", 3, R"({"t":0.2,"m":[[1,0,0,0.052,2,0,0,0,0]]})", "has norm 2"},
      {"a number as text", 3, R"({"t":0.2,"m":[[1,0,"x",0.052,1,0,0,0,0]]})", "expected a number"},
      {"time goes backwards", 4, R"({"t":0.05,"m":[[1,0,-0.2,0.052,1,0,0,0,0]]})", "time goes backwards"},
      {"no t", 4, R"({"m":[[1,0,-0.2,0.052,1,0,0,0,0]]})", "missing key 't'"},
      {"first frame incomplete", 2, R"({"t":0,"m":[[1,0,-0.25,0.052,1,0,0,0,0]]})", "the first frame lists 1 of the 3"},
      {"unknown event", 0, R"({"t":2.5,"event":"explode","module":"a"})", "unknown event 'explode'"},
      {"event of an unknown module", 0, R"({"t":2.5,"event":"death","module":"zz"})", "unknown module 'zz'"},
      {"dock without a face", 0, R"({"t":2.5,"event":"dock","active":"a","passive":"b","orientation":0})",
       "missing key 'face'"},
      {"dock onto an active face", 0, R"({"t":2.5,"event":"dock","active":"a","passive":"b","face":"C0","orientation":0})",
       "not a passive face"},
      {"neither frame nor event", 0, R"({"t":2.5,"colour":"red"})", "neither a frame"},
      {"end without modules", end_line, R"({"t":2.5,"end":{"completed":true}})", "end: missing key 'modules'"},
      // Values beyond int are refused, not truncated (2^32 + 3 would read as 3, the module count).
      {"end.modules beyond int", end_line, R"({"t":2.5,"end":{"completed":true,"modules":4294967299}})",
       "end.modules: expected an integer in 0..2147483647, got 4294967299"},
      {"negative end.modules", end_line, R"({"t":2.5,"end":{"completed":true,"modules":-3}})",
       "end.modules: expected an integer in 0..2147483647, got -3"},
      {"orientation beyond int", 0,
       R"({"t":2.5,"event":"dock","active":"a","passive":"b","face":"C2","orientation":4294967296})",
       "dock.orientation: expected an integer in 0..2147483647, got 4294967296"},
      {"negative orientation", 0,
       R"({"t":2.5,"event":"dock_failed","active":"a","passive":"b","face":"C2","orientation":-1})",
       "dock_failed.orientation: expected an integer in 0..2147483647, got -1"},
      {"index beyond long long", 3, R"({"t":0.2,"m":[[18446744073709551615,0,0,0.052,1,0,0,0,0]]})",
       "expected an integer below 2^63, got 18446744073709551615"},
  };
  for (const BadLine& c : cases) {
    std::vector<std::string> ls = good;
    int line = c.replace;
    if (c.replace == 0) {
      ls.insert(ls.end() - 1, c.text);
      line = end_line;
    } else {
      ls[static_cast<size_t>(c.replace - 1)] = c.text;
    }
    const std::string bad = (dir_ / "bad.jsonl").string();
    writeFile(bad, joinLines(ls));
    try {
      readRecording(bad);
      ADD_FAILURE() << c.name << ": read";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), bad) << c.name;
      EXPECT_EQ(e.line(), line) << c.name << ": " << e.what();
      EXPECT_NE(std::string(e.what()).find(c.fragment), std::string::npos) << c.name << ": " << e.what();
    }
  }
  // A line after the end.
  std::vector<std::string> ls = good;
  ls.push_back(R"({"t":3,"event":"replan"})");
  writeFile((dir_ / "after.jsonl").string(), joinLines(ls));
  try {
    readRecording((dir_ / "after.jsonl").string());
    ADD_FAILURE() << "a line after the end was read";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), end_line + 1) << e.what();
  }
}

// Writes the synthetic run with one extra line inserted before line `before` (1-based), and checks it.
RecordingCheck checkWithLine(const fs::path& dir, const std::string& run, int before, const std::string& text) {
  std::vector<std::string> ls = lines(run);
  ls.insert(ls.begin() + (before - 1), text);
  const std::string p = (dir / "forged.jsonl").string();
  writeFile(p, joinLines(ls));
  return checkRecording(readRecording(p));
}

int lineOf(const std::string& run, const std::string& fragment) {
  const auto ls = lines(run);
  for (size_t i = 0; i < ls.size(); ++i)
    if (ls[i].find(fragment) != std::string::npos) return static_cast<int>(i) + 1;
  return -1;
}

std::string sample(int i, const Eigen::Isometry3d& T, double alpha = 0) {
  const Eigen::Quaterniond q(T.linear());
  char buf[256];
  std::snprintf(buf, sizeof buf, "[%d,%.6f,%.6f,%.6f,%.7f,%.7f,%.7f,%.7f,%.6f]", i, T.translation().x(),
                T.translation().y(), T.translation().z(), q.w(), q.x(), q.y(), q.z(), alpha);
  return buf;
}

TEST_F(RecordingFiles, ForgedOverlapsAreCaughtAtTheirLine) {
  const std::string path = (dir_ / "run.jsonl").string();
  writeRun(path);
  const std::string run = readFile(path);
  const int dock_line = lineOf(run, "\"event\":\"dock\"");
  ASSERT_GT(dock_line, 0);
  // c moved onto b (3 cm apart) at t = 0.55, between the frames of 0.5 and 0.6.
  const int before = lineOf(run, "{\"t\":0.6,");
  const Eigen::Isometry3d T_b = world_.modules[0].T_world_module;
  RecordingCheck r = checkWithLine(dir_, run, before, "{\"t\":0.55,\"m\":[" + sample(2, T_b * trans(0.03, 0, 0)) + "]}");
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.line, before);
  EXPECT_DOUBLE_EQ(r.t, 0.55);
  EXPECT_NE(r.violation.find("modules b and c overlap"), std::string::npos) << r.violation;
  // c in the crate.
  r = checkWithLine(dir_, run, before, "{\"t\":0.55,\"m\":[" + sample(2, trans(0.5, 0.55, 0.052)) + "]}");
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.line, before);
  EXPECT_NE(r.violation.find("obstacle 'crate'"), std::string::npos) << r.violation;
  // c exactly touching b side by side (0.1 m apart: the faces meet, the shrunk boxes do not) is no overlap.
  r = checkWithLine(dir_, run, before, "{\"t\":0.55,\"m\":[" + sample(2, T_b * trans(0.1, 0, 0)) + "]}");
  EXPECT_TRUE(r.ok) << r.violation;
  // Docked to each other, a may press 3 mm into b (more than the 2 x 0.5 mm margin); the same frame before the dock is an overlap.
  const Eigen::Isometry3d pressed = docked_a_ * trans(0, 0.003, 0);
  const int after_dock = dock_line + 1;
  r = checkWithLine(dir_, run, after_dock, "{\"t\":1.5,\"m\":[" + sample(1, pressed) + "]}");
  EXPECT_TRUE(r.ok) << r.line << ": " << r.violation;
  r = checkWithLine(dir_, run, dock_line, "{\"t\":1.5,\"m\":[" + sample(1, pressed) + "]}");
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.line, dock_line);
  EXPECT_NE(r.violation.find("modules b and a overlap"), std::string::npos) << r.violation;
  // A locked dock holds: a backing 2 cm away from b while docked breaks it.
  const int after = lineOf(run, "{\"t\":1.6,");
  r = checkWithLine(dir_, run, after, "{\"t\":1.55,\"m\":[" + sample(1, docked_a_ * trans(0, -0.02, 0)) + "]}");
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.line, after);
  EXPECT_NE(r.violation.find("the dock of a onto face C2 of b no longer holds"), std::string::npos) << r.violation;
  EXPECT_NE(r.violation.find("gap 20 mm"), std::string::npos) << r.violation;
}

TEST_F(RecordingFiles, IllegalDocksAreCaughtAtTheirLine) {
  const std::string path = (dir_ / "run.jsonl").string();
  writeRun(path);
  const std::string run = readFile(path);
  const int dock_line = lineOf(run, "\"event\":\"dock\"");
  const int undock_line = lineOf(run, "\"event\":\"undock\"");
  // The C0 of a already docked (onto b): a second dock of a onto c.
  RecordingCheck r = checkWithLine(dir_, run, dock_line + 1,
                                   R"({"t":1.5,"event":"dock","active":"a","passive":"c","face":"C1","orientation":0})");
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.line, dock_line + 1);
  EXPECT_NE(r.violation.find("already docked onto face C2 of b"), std::string::npos) << r.violation;
  // b's C2 taken by a: c docks onto it.
  r = checkWithLine(dir_, run, dock_line + 1, R"({"t":1.5,"event":"dock","active":"c","passive":"b","face":"C2","orientation":0})");
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.violation.find("already taken by a"), std::string::npos) << r.violation;
  // An undock of a C0 that is not docked.
  r = checkWithLine(dir_, run, undock_line + 1, R"({"t":2,"event":"undock","active":"a"})");
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.line, undock_line + 1);
  EXPECT_NE(r.violation.find("not docked"), std::string::npos) << r.violation;
  // A dock while a is still 15 cm away (at t = 0).
  r = checkWithLine(dir_, run, 3, R"({"t":0,"event":"dock","active":"a","passive":"b","face":"C2","orientation":0})");
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.line, 3);
  EXPECT_NE(r.violation.find("not back to back"), std::string::npos) << r.violation;
  // An orientation the poses do not give: N = 1 asks for a quarter turn about the face normal.
  {
    std::vector<std::string> ls = lines(run);
    std::string& d = ls[static_cast<size_t>(dock_line - 1)];
    d.replace(d.find("\"orientation\":0"), 15, "\"orientation\":1");
    const std::string p = (dir_ / "turned.jsonl").string();
    writeFile(p, joinLines(ls));
    r = checkRecording(readRecording(p));
    EXPECT_FALSE(r.ok);
    EXPECT_EQ(r.line, dock_line);
    EXPECT_NE(r.violation.find("angular 1.5708 rad"), std::string::npos) << r.violation;
  }
  // Lateral misalignment just inside and just outside the latch's tolerance (spec: lateral_tolerance).
  const double tol = spec_->latch.lateral_tolerance;
  for (const double offset : {0.5 * tol, 1.5 * tol}) {
    const std::string p = (dir_ / "lateral.jsonl").string();
    writeRun(p, offset);
    const RecordingCheck c = checkRecording(readRecording(p));
    if (offset < tol) {
      EXPECT_TRUE(c.ok) << "offset " << offset << ": " << c.violation;
    } else {
      EXPECT_FALSE(c.ok) << "offset " << offset;
      EXPECT_EQ(c.line, dock_line) << c.violation;
      EXPECT_NE(c.violation.find("lateral"), std::string::npos) << c.violation;
    }
  }
}

TEST_F(RecordingFiles, DocksOfTheHeaderSceneAndTheModuleCount) {
  // A header scene with a docked pair: its undock is legal at once; the end must count every module.
  planner::Scene s = planner::parseScene(
      "assemblies:\n  - assembly: {modules: [p, q], connections: [{active: q, passive: p, face: C2, orientation: 0}]}\n"
      "  - {assembly: {modules: [r]}, pose: {x: 0.5}}\n",
      (dir_ / "pair.yaml").string());
  RecordingHeader h = header_;
  h.scene = s;
  h.modules.clear();
  for (const auto& m : planner::worldFromScene(s).modules) h.modules.push_back(m.id);
  std::vector<Eigen::Isometry3d> T;
  for (const auto& m : planner::worldFromScene(s).modules) T.push_back(m.T_world_module);
  for (const int end_modules : {3, 2}) {
    const std::string p = (dir_ / "pair.jsonl").string();
    {
      RecordingWriter w(p, h);
      w.frame(0, T, std::vector<double>(3, 0.0));
      RecordedEvent e;
      e.t = 0.5;
      e.type = "undock";
      e.active = "q";
      e.passive = "p";
      e.face = "C2";
      w.event(e);
      w.finish(1, "{\"completed\":true,\"modules\":" + std::to_string(end_modules) + "}");
    }
    const RecordingCheck c = checkRecording(readRecording(p));
    if (end_modules == 3) {
      EXPECT_TRUE(c.ok) << c.violation;
    } else {
      EXPECT_FALSE(c.ok);
      EXPECT_EQ(c.line, 4);
      EXPECT_NE(c.violation.find("count in != count out"), std::string::npos) << c.violation;
    }
  }
}

TEST_F(RecordingFiles, AHeaderSceneOrientationBeyondIntIsRefused) {
  // 2^32 in a header scene's connection would read as orientation 0 (allowed) if it were cast to int.
  planner::Scene s = planner::parseScene(
      "assemblies:\n  - assembly: {modules: [p, q], connections: [{active: q, passive: p, face: C2, orientation: 0}]}\n",
      (dir_ / "pair.yaml").string());
  RecordingHeader h = header_;
  h.scene = s;
  h.modules = {"p", "q"};
  std::vector<Eigen::Isometry3d> T;
  for (const auto& m : planner::worldFromScene(s).modules) T.push_back(m.T_world_module);
  const std::string p = (dir_ / "pair.jsonl").string();
  {
    RecordingWriter w(p, h);
    w.frame(0, T, std::vector<double>(2, 0.0));
    w.finish(1, R"({"completed":true,"modules":2})");
  }
  ASSERT_NO_THROW(readRecording(p));
  std::vector<std::string> ls = lines(readFile(p));
  const std::string from = "\"orientation\":0";
  const size_t at = ls[0].find(from);
  ASSERT_NE(at, std::string::npos) << ls[0];
  for (const std::string value : {"4294967296", "-4294967296"}) {
    std::vector<std::string> bad = ls;
    bad[0].replace(at, from.size(), "\"orientation\":" + value);
    const std::string q = (dir_ / "forged.jsonl").string();
    writeFile(q, joinLines(bad));
    try {
      readRecording(q);
      ADD_FAILURE() << "orientation " << value << " was read";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), q) << e.what();
      EXPECT_EQ(e.line(), 1) << e.what();
      EXPECT_NE(std::string(e.what()).find(value), std::string::npos) << e.what();
    }
  }
}

TEST_F(RecordingFiles, HeaderScenesReadBackAsTheSceneReaderReadsThem) {
  // The reader builds the header's scene from its JSON without the scene reader's YAML pass; the oracle is
  // parseScene of the same JSON: the same scene text and the same module poses, bit for bit. A header scene
  // of another shape (joints as a mapping, no name) goes through parseScene itself.
  for (const char* f : {"six-free", "caterpillar", "obstacles"}) {
    RecordingHeader h = header_;
    h.scene = planner::loadScene(std::string(M2R_SOURCE_DIR) + "/examples/scenes/" + f + ".yaml");
    const planner::WorldState world = planner::worldFromScene(h.scene);
    h.modules.clear();
    std::vector<Eigen::Isometry3d> T;
    for (const auto& m : world.modules) {
      h.modules.push_back(m.id);
      T.push_back(m.T_world_module);
    }
    const std::string p = (dir_ / (std::string(f) + ".jsonl")).string();
    {
      RecordingWriter w(p, h);
      w.frame(0, T, std::vector<double>(T.size(), 0.0));
      w.finish(0, "{\"modules\":" + std::to_string(T.size()) + "}");
    }
    const Recording rec = readRecording(p);
    const planner::Scene oracle = planner::parseScene(planner::sceneToJson(h.scene), p);
    EXPECT_EQ(planner::sceneToYaml(rec.header.scene), planner::sceneToYaml(oracle)) << f;
    const planner::WorldState a = planner::worldFromScene(rec.header.scene), b = planner::worldFromScene(oracle);
    ASSERT_EQ(a.size(), b.size());
    for (int i = 0; i < a.size(); ++i)
      EXPECT_TRUE(a.modules[static_cast<size_t>(i)].T_world_module.matrix() == b.modules[static_cast<size_t>(i)].T_world_module.matrix())
          << f << " module " << i;
    EXPECT_EQ(a.connections.size(), b.connections.size()) << f;
  }
  const std::string path = (dir_ / "run.jsonl").string();
  writeRun(path);
  std::vector<std::string> ls = lines(readFile(path));
  const std::string from = "\"joints\":[0.0]}", to = "\"joints\":{\"a\":0.0}}";
  const size_t at = ls[0].find(from, ls[0].find("\"modules\":[\"a\"]"));
  ASSERT_NE(at, std::string::npos) << ls[0];
  ls[0].replace(at, from.size(), to);
  ls[0].replace(ls[0].find("\"name\":\"synthetic\","), 19, "");
  writeFile((dir_ / "other-shape.jsonl").string(), joinLines(ls));
  const Recording rec = readRecording((dir_ / "other-shape.jsonl").string());
  EXPECT_EQ(rec.header.scene.name, "other-shape");
  EXPECT_TRUE(checkRecording(rec).ok);
}

TEST_F(RecordingFiles, ANonBuiltinModuleTypeTravelsInTheHeader) {
  const std::string module_path = (dir_ / "my-module.yaml").string();
  writeFile(module_path, defaultModuleYaml());
  planner::SceneLoadOptions opt;
  opt.default_spec = std::make_shared<const ModuleSpec>(loadModuleSpec(module_path));
  RecordingHeader h = header_;
  h.scene = planner::parseScene("assemblies:\n  - {assembly: {modules: [a]}}\n", (dir_ / "s.yaml").string(), opt);
  h.modules = {"a"};
  const std::string p = (dir_ / "mod.jsonl").string();
  auto write = [&](const std::string& path, const RecordingHeader& header) {
    RecordingWriter w(path, header);
    w.frame(0, {planner::worldFromScene(header.scene).modules[0].T_world_module}, {0.0});
    w.finish(0, R"({"modules":1})");
  };
  // The writer reads no file: without the text it refuses the header, whatever is on disk.
  EXPECT_THROW(write(p, h), std::invalid_argument);
  h.module_yaml = defaultModuleYaml();
  // The file changes after the run read it: the recording carries the text the run used.
  writeFile(module_path, "not: the module the run used\n");
  write(p, h);
  fs::remove(module_path);  // the reader needs only the recording
  const Recording rec = readRecording(p);
  EXPECT_NE(rec.header.scene.spec->source.find("header.module"), std::string::npos) << rec.header.scene.spec->source;
  EXPECT_EQ(rec.header.scene.spec->name, defaultModuleSpec().name);
  EXPECT_EQ(rec.header.module_yaml, defaultModuleYaml());
  EXPECT_TRUE(checkRecording(rec).ok);
  // A recording's header is written again as it was read (its spec comes from no file): the same header line.
  const std::string again = (dir_ / "again.jsonl").string();
  write(again, rec.header);
  EXPECT_EQ(lines(readFile(again))[0], lines(readFile(p))[0]);
  EXPECT_EQ(readRecording(again).header.module_yaml, defaultModuleYaml());
}

TEST_F(RecordingFiles, BroadphaseAgreesWithBruteForceOnALargerWorld) {
  // 400 random modules; in each of 30 frames three modules jump by up to 5 cm and turn. The check must fail
  // exactly at the first frame where the planner's own collision checker (planner/world_collision.hpp, code
  // apart from the check's, over every module after each frame) finds two modules overlapping.
  RandomWorldOptions o;
  o.modules = 400;
  o.seed = 8;
  o.density = 20;
  const World world = randomWorld(o);
  RecordingHeader h = header_;
  h.scene = world.scene;
  planner::WorldState state = planner::worldFromScene(world.scene);
  h.modules.clear();
  for (const auto& m : state.modules) h.modules.push_back(m.id);
  const std::uint64_t seed = 77;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  const std::string p = (dir_ / "big.jsonl").string();
  planner::WorldCollisionChecker brute(*state.spec, state.floor, {});
  int expected_line = 0;
  double expected_t = 0;
  {
    RecordingWriter w(p, h);
    std::vector<Eigen::Isometry3d> T;
    for (const auto& m : state.modules) T.push_back(m.T_world_module);
    const std::vector<double> alpha(T.size(), 0.0);
    w.frame(0, T, alpha);
    int line = 2;
    for (int k = 1; k <= 30; ++k) {
      for (int j = 0; j < 3; ++j) {
        const size_t m = std::uniform_int_distribution<size_t>(0, T.size() - 1)(rng);
        T[m] = T[m] * trans(0.1 * u(rng), 0.1 * u(rng), 0) * rotZ(u(rng));
        state.modules[m].T_world_module = T[m];
      }
      w.frame(k / 10.0, T, alpha);
      ++line;
      if (expected_line == 0) {
        planner::WorldCollisionRequest req;
        req.floor_tolerance = 1.0;  // only modules against modules
        const auto r = brute.check(state, req);
        if (r.collision && r.contact == planner::WorldContact::Modules) {
          expected_line = line;
          expected_t = k / 10.0;
        }
      }
    }
    w.finish(3, R"({"modules":400})");
  }
  const auto t0 = std::chrono::steady_clock::now();
  const RecordingCheck c = checkRecording(readRecording(p));
  std::printf("400 modules, 31 frames: read and checked in %.3f s; first overlap by brute force at line %d\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), expected_line);
  if (expected_line == 0) {
    EXPECT_TRUE(c.ok) << "seed " << seed << ": " << c.violation;
  } else {
    EXPECT_FALSE(c.ok) << "seed " << seed;
    EXPECT_EQ(c.line, expected_line) << "seed " << seed << ": " << c.violation;
    EXPECT_DOUBLE_EQ(c.t, expected_t);
  }
}

}  // namespace
}  // namespace m2r::swarm

namespace m2r::swarm {
namespace {

TEST(RecordingScale, ALargeRecordingIsReadAndChecked) {
  // A random world of M2R_RECORDING_SCALE_MODULES modules (default 5000), 20 frames in which a tenth of them
  // drive 0.5 mm along their heading: written, read and checked, with the times printed (docs/performance.md).
  const char* env = std::getenv("M2R_RECORDING_SCALE_MODULES");
  RandomWorldOptions o;
  o.modules = env ? std::atoi(env) : 5000;
  o.seed = 12;
  o.density = 4;
  const World world = randomWorld(o);
  RecordingHeader h;
  h.physics = "planar";
  h.seed = 12;
  h.time_step = 0.01;
  h.record_period = 0.1;
  h.scene = world.scene;
  const planner::WorldState state = planner::worldFromScene(world.scene);
  for (const auto& m : state.modules) h.modules.push_back(m.id);
  const fs::path dir = fs::temp_directory_path() / ("m2r_recording_scale_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string p = (dir / "big.jsonl").string();
  std::vector<Eigen::Isometry3d> T;
  for (const auto& m : state.modules) T.push_back(m.T_world_module);
  const std::vector<double> alpha(T.size(), 0.0);
  auto t0 = std::chrono::steady_clock::now();
  std::uint64_t bytes = 0;
  {
    RecordingWriter w(p, h);
    for (int k = 0; k < 20; ++k) {
      for (size_t m = static_cast<size_t>(k % 10); m < T.size(); m += 10) T[m] = T[m] * trans(0, 5e-4, 0);
      w.frame(k / 10.0, T, alpha);
    }
    w.finish(2, "{\"modules\":" + std::to_string(o.modules) + "}");
    bytes = w.bytesWritten();
  }
  const double write_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  t0 = std::chrono::steady_clock::now();
  const Recording rec = readRecording(p);
  const double read_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  t0 = std::chrono::steady_clock::now();
  const RecordingCheck c = checkRecording(rec);
  const double check_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%d modules, 20 frames, %.1f MB: write %.3f s, read %.3f s, check %.3f s\n", o.modules, bytes / 1e6,
              write_s, read_s, check_s);
  EXPECT_TRUE(c.ok) << c.line << ": " << c.violation;
  EXPECT_EQ(c.frames, 20);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace m2r::swarm

namespace m2r::swarm {
namespace {

TEST(RecordingScale, ModulesPiledOnOneSpotAreReportedQuickly) {
  // 3000 modules all moved onto the origin in one frame: 4.5 million overlapping pairs; the check names one
  // (the least it collected) without collecting them all.
  RandomWorldOptions o;
  o.modules = 3000;
  o.seed = 4;
  const World world = randomWorld(o);
  RecordingHeader h;
  h.physics = "planar";
  h.time_step = 0.01;
  h.record_period = 0.1;
  h.scene = world.scene;
  const planner::WorldState state = planner::worldFromScene(world.scene);
  for (const auto& m : state.modules) h.modules.push_back(m.id);
  const fs::path dir = fs::temp_directory_path() / ("m2r_recording_pile_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string p = (dir / "pile.jsonl").string();
  {
    RecordingWriter w(p, h);
    std::vector<Eigen::Isometry3d> T;
    for (const auto& m : state.modules) T.push_back(m.T_world_module);
    const std::vector<double> alpha(T.size(), 0.0);
    w.frame(0, T, alpha);
    for (auto& t : T) t.translation().head<2>().setZero();
    w.frame(0.1, T, alpha);
    w.finish(0.1, R"({"modules":3000})");
  }
  const Recording rec = readRecording(p);
  const auto t0 = std::chrono::steady_clock::now();
  const RecordingCheck c = checkRecording(rec);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("3000 modules piled up: violation found in %.3f s: %s\n", s, c.violation.c_str());
  EXPECT_FALSE(c.ok);
  EXPECT_EQ(c.line, 3);
  EXPECT_NE(c.violation.find("overlap"), std::string::npos);
  EXPECT_LT(s, 20.0);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace m2r::swarm
