// m2r enumerate as a subprocess: the JSON contract against the library, --list read back by the loader and
// by `m2r validate`, bad input, interruption and resume from a checkpoint (by flag and by SIGINT), thread
// counts, two MPI ranks, and the HTML report opened in headless Chromium.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <functional>
#include <limits>
#include <set>
#include <sstream>

#include "../topology/enumeration_test_util.hpp"
#include "cli_run.hpp"
#include "report_test_xml.hpp"
#include "m2r/dynamics/contact_statics.hpp"
#include "m2r/dynamics/model.hpp"
#include "m2r/topology/enumeration.hpp"

namespace m2r {
namespace {

namespace fs = std::filesystem;
using test::runM2r;
using nlohmann::json;

json parseOut(const test::CliResult& r) {
  try {
    return json::parse(r.out);
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not JSON: " << e.what() << "\nstdout: " << r.out << "\nstderr: " << r.err;
    return json();
  }
}

// The counts without run information (seconds, threads, ranks).
json counts(const json& j) {
  json c;
  for (const char* k : {"modules", "descriptions", "collision_free", "non_isomorphic", "feasible", "rings", "level", "load_case",
                        "shards", "best", "worst"})
    if (j.contains(k)) c[k] = j[k];
  return c;
}

// The library's counts for the built-in module (the CLI's independent oracle: same search, no CLI code;
// descriptions are also checked against the closed form, feasibility against a brute-force torque).
EnumerationCounts libraryCounts(int n, EnumerationLevel level) {
  EnumerationRequest req;
  req.modules = n;
  req.level = level;
  req.static_torques = test::bruteStaticTorques;
  req.gravity = test::kGravity;
  const EnumerationCounts c = enumerate(Enumerator(test::builtinSpec(), req)).counts;
  EXPECT_EQ(c.descriptions, closedFormDescriptions(n)) << "n = " << n;
  return c;
}

// The library's floor counts (contact statics called from the test, as `m2r enumerate` wires it in).
EnumerationCounts libraryFloorCounts(int n) {
  EnumerationRequest req;
  req.modules = n;
  req.level = EnumerationLevel::Feasible;
  req.load_case = LoadCase::Floor;
  req.gravity = test::kGravity;
  req.floor_verdict = [](const KinematicTree& tree, std::shared_ptr<void>&) {
    const dynamics::Model model = dynamics::buildModel(tree);
    dynamics::ContactStaticsData data(model);
    dynamics::ContactStaticsRequest r;
    r.gravity = test::kGravity;
    const auto res = dynamics::contactStatics(model, data, Eigen::VectorXd::Zero(model.nq), r);
    return FloorVerdict{res.stable, res.load_ratio};
  };
  return enumerate(Enumerator(test::builtinSpec(), req)).counts;
}

size_t countOf(const std::string& text, const std::string& what) {
  size_t k = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++k;
  return k;
}

std::vector<std::string> lines(const std::string& path) {
  std::vector<std::string> out;
  std::ifstream in(path);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

TEST(CliEnumerate, JsonContractMatchesTheLibrary) {
  for (int n = 1; n <= 5; ++n) {
    const auto r = runM2r("enumerate --modules " + std::to_string(n) + " --load-case cantilever --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json j = parseOut(r);
    // The contract's keys, in the order of docs/enumeration.md §8.
    std::vector<std::string> keys;
    const nlohmann::ordered_json ordered = nlohmann::ordered_json::parse(r.out);
    for (auto it = ordered.begin(); it != ordered.end(); ++it) keys.push_back(it.key());
    const std::vector<std::string> contract{"modules", "descriptions", "collision_free", "non_isomorphic", "feasible", "rings", "seconds"};
    ASSERT_GE(keys.size(), contract.size());
    EXPECT_EQ(std::vector<std::string>(keys.begin(), keys.begin() + 7), contract);
    EnumerationRequest req;
    req.modules = n;
    req.static_torques = test::bruteStaticTorques;
    req.gravity = test::kGravity;
    Enumerator e(test::builtinSpec(), req);
    const ShardResult t = enumerate(e);
    EXPECT_EQ(j["modules"], n);
    EXPECT_EQ(j["descriptions"], t.counts.descriptions);
    EXPECT_EQ(j["descriptions"], closedFormDescriptions(n));
    EXPECT_EQ(j["collision_free"], t.counts.collision_free);
    EXPECT_EQ(j["non_isomorphic"], t.counts.non_isomorphic);
    EXPECT_EQ(j["feasible"], t.counts.feasible) << "the dynamics model and the brute-force torque disagree at n = " << n;
    EXPECT_EQ(j["rings"], t.counts.rings);
    EXPECT_EQ(j["load_case"], "cantilever");
    EXPECT_TRUE(j["feasible_rings"].is_null());
    EXPECT_EQ(j["screen_mismatches"], 0);
    EXPECT_GE(j["seconds"].get<double>(), 0.0);
    // The default load case is the floor: the library with contact statics gives the same counts.
    const auto f = runM2r("enumerate --modules " + std::to_string(n) + " --json");
    ASSERT_EQ(f.exit_code, 0) << f.err;
    const json jf = parseOut(f);
    const EnumerationCounts lf = libraryFloorCounts(n);
    EXPECT_EQ(jf["load_case"], "floor");
    EXPECT_EQ(jf["non_isomorphic"], t.counts.non_isomorphic);
    EXPECT_EQ(jf["feasible"], lf.feasible) << "n = " << n;
    EXPECT_EQ(jf["feasible_rings"], lf.feasible_rings) << "n = " << n;
    EXPECT_EQ(jf["exact_load_ratios"], false);
    EXPECT_TRUE(jf["best"].is_null());
    EXPECT_EQ(jf["attitudes"].get<std::uint64_t>(), jf["lp_calls"].get<std::uint64_t>() + jf["screened_unstable"].get<std::uint64_t>() +
                                                    jf["screened_exact"].get<std::uint64_t>() + jf["screened_bound"].get<std::uint64_t>());
  }
  // Levels below stop there: the higher ones are null.
  const json d = parseOut(runM2r("enumerate --modules 4 --level descriptions --json"));
  EXPECT_EQ(d["descriptions"], closedFormDescriptions(4));
  EXPECT_TRUE(d["collision_free"].is_null());
  EXPECT_TRUE(d["non_isomorphic"].is_null());
  EXPECT_TRUE(d["feasible"].is_null());
  EXPECT_TRUE(d["rings"].is_null());
  const json c = parseOut(runM2r("enumerate --modules 4 --level non_isomorphic --json"));
  const EnumerationCounts lib4 = libraryCounts(4, EnumerationLevel::NonIsomorphic);
  EXPECT_EQ(c["non_isomorphic"], lib4.non_isomorphic);
  EXPECT_TRUE(c["feasible"].is_null());
  EXPECT_EQ(c["rings"], lib4.rings);
  EXPECT_GT(lib4.rings, 0u) << "the square of four modules is a ring";
}

TEST(CliEnumerate, ListIsReadBackByTheLoaderAndByValidate) {
  const auto dir = test::tempDir("enum_list");
  const std::string list = (dir / "n5.jsonl").string();
  const auto r = runM2r("enumerate --modules 5 --list '" + list + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = parseOut(r);
  const std::vector<std::string> ls = lines(list);
  // The floor load case lists its feasible rings too.
  EXPECT_EQ(ls.size(), j["feasible"].get<size_t>() + j["feasible_rings"].get<size_t>());
  std::set<std::string> names;
  size_t trees = 0;
  for (size_t i = 0; i < ls.size(); ++i) {
    const Assembly a = parseAssembly(ls[i], list + ":" + std::to_string(i + 1));
    EXPECT_EQ(a.size(), 5);
    trees += a.isTree() ? 1 : 0;
    EXPECT_TRUE(names.insert(a.name).second) << a.name;
  }
  EXPECT_EQ(trees, j["feasible"].get<size_t>());
  for (size_t i : {size_t{0}, ls.size() / 2, ls.size() - 1}) {
    const std::string one = (dir / ("one" + std::to_string(i) + ".json")).string();
    std::ofstream(one) << ls[i] << "\n";
    const auto v = runM2r("validate '" + one + "'");
    EXPECT_EQ(v.exit_code, 0) << v.err;
    const bool tree = parseAssembly(ls[i], list).isTree();
    EXPECT_NE(v.out.find(tree ? "structure:   tree" : "structure:   loop"), std::string::npos) << v.out;
  }
  // Rings are listed at level non_isomorphic and validate as loops.
  const std::string rings = (dir / "n6.jsonl").string();
  ASSERT_EQ(runM2r("enumerate --modules 6 --level non_isomorphic --list '" + rings + "'").exit_code, 0);
  int loops = 0;
  for (const std::string& l : lines(rings)) {
    const Assembly a = parseAssembly(l, rings);
    loops += !a.isTree();
  }
  EXPECT_EQ(static_cast<std::uint64_t>(loops), libraryCounts(6, EnumerationLevel::NonIsomorphic).rings);
  EXPECT_GT(loops, 0);
  fs::remove_all(dir);
}

TEST(CliEnumerate, BadInputExitsTwoAndSaysWhy) {
  auto expectTwo = [](const std::string& args, const std::string& says) {
    const auto r = runM2r(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(says), std::string::npos) << args << "\n" << r.err;
  };
  expectTwo("enumerate --modules 0", "--modules");
  expectTwo("enumerate --modules 40", "--modules");
  expectTwo("enumerate --modules 3 --level everything", "everything");
  expectTwo("enumerate --modules 3 --level descriptions --list /tmp/x.jsonl", "--list");
  expectTwo("enumerate --modules 3 --threads -2", "--threads");
  expectTwo("enumerate --modules 3 --threads 100000", "--threads");
  expectTwo("enumerate --modules 3 --threads " + std::to_string(kMaxEnumerationThreads + 1), "--threads");
  EXPECT_EQ(runM2r("enumerate --modules 4 --threads " + std::to_string(kMaxEnumerationThreads)).exit_code, 0);
  expectTwo("enumerate --modules 3 --module /nonexistent/module.yaml", "/nonexistent/module.yaml");
  EXPECT_EQ(runM2r("enumerate").exit_code, 2);
  EXPECT_EQ(runM2r("enumerate --help").exit_code, 0);
  // A checkpoint of another run is refused, never silently reused.
  const auto dir = test::tempDir("enum_badck");
  const std::string ck = (dir / "ck.json").string();
  ASSERT_EQ(runM2r("enumerate --modules 5 --checkpoint '" + ck + "'").exit_code, 0);
  expectTwo("enumerate --modules 6 --checkpoint '" + ck + "'", "another run");
  std::ofstream(ck) << "{not json";
  expectTwo("enumerate --modules 5 --checkpoint '" + ck + "'", ck);
  fs::remove_all(dir);
}

TEST(CliEnumerate, InterruptedRunsResumeWithoutLossOrDoubleCounting) {
  const auto dir = test::tempDir("enum_resume");
  const std::string full_list = (dir / "full.jsonl").string(), list = (dir / "resumed.jsonl").string();
  const std::string ck = (dir / "ck.json").string();
  const auto full = runM2r("enumerate --modules 6 --list '" + full_list + "' --json");
  ASSERT_EQ(full.exit_code, 0) << full.err;
  // Stop after a few shards, twice, then finish.
  for (int round = 0; round < 2; ++round) {
    const auto part = runM2r("enumerate --modules 6 --list '" + list + "' --checkpoint '" + ck + "' --stop-after 30 --json");
    EXPECT_EQ(part.exit_code, 130) << part.err;
    EXPECT_NE(part.err.find("resume"), std::string::npos) << part.err;
    EXPECT_TRUE(part.out.empty()) << part.out;
    const json c = json::parse(test::readText(ck));
    EXPECT_GE(c["done_count"].get<int>(), 30 * (round + 1));
    EXPECT_LT(c["done_count"].get<int>(), c["shards"].get<int>());
  }
  const auto resumed = runM2r("enumerate --modules 6 --list '" + list + "' --checkpoint '" + ck + "' --json");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(counts(parseOut(resumed)), counts(parseOut(full)));
  EXPECT_EQ(test::readText(list), test::readText(full_list));
  EXPECT_FALSE(fs::exists(list + ".parts"));
  fs::remove_all(dir);
}

TEST(CliEnumerate, SigintSavesTheCheckpointAndTheRunResumes) {
  const auto dir = test::tempDir("enum_sigint");
  const std::string ck = (dir / "ck.json").string(), code = (dir / "code").string();
  const std::string m2r = std::string(M2R_BINARY_DIR) + "/bin/m2r";
  // n = 7 at level feasible on one thread runs for seconds: interrupt it once it has started working, which
  // it says on stderr (after planning, with the checkpoint saved, just before the shards run).
  const std::string run = "enumerate --modules 7 --threads 1";
  const std::string err = (dir / "err").string();
  const std::string cmd = std::string("cd '") + M2R_SOURCE_DIR + "' && ( '" + m2r + "' " + run + " --checkpoint '" + ck +
                          "' --json > '" + (dir / "out").string() + "' 2> '" + err +
                          "' & pid=$!; for i in $(seq 6000); do grep -q 'to run; checkpoint' '" + err +
                          "' && break; sleep 0.01; done; kill -INT $pid; wait $pid; echo $? > '" + code + "' )";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  ASSERT_NE(test::readText(err).find("to run; checkpoint"), std::string::npos) << "no start marker: " << test::readText(err);
  const int exit_code = std::stoi(test::readText(code));
  if (exit_code == 0) GTEST_SKIP() << "the run finished before the interrupt (machine too fast for this test)";
  EXPECT_EQ(exit_code, 130) << test::readText((dir / "err").string());
  ASSERT_TRUE(fs::exists(ck));
  const json c = json::parse(test::readText(ck));
  EXPECT_LT(c["done_count"].get<int>(), c["shards"].get<int>());
  const auto resumed = runM2r(run + " --checkpoint '" + ck + "' --json");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  const auto fresh = runM2r(run + " --json");
  EXPECT_EQ(counts(parseOut(resumed)), counts(parseOut(fresh)));
  fs::remove_all(dir);
}

// A finished checkpointed run, run again, does no work and prints the same counts with exit 0 (its to-do
// list is empty, which is not "every shard").
TEST(CliEnumerate, ResumingAFinishedRunPrintsTheSameCounts) {
  const auto dir = test::tempDir("enum_finished");
  const std::string ck = (dir / "ck.json").string(), list = (dir / "l.jsonl").string();
  const std::string run = "enumerate --modules 5 --list '" + list + "' --checkpoint '" + ck + "' --json";
  const auto first = runM2r(run);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const std::string first_list = test::readText(list);
  const int shards = json::parse(test::readText(ck))["shards"].get<int>();
  ASSERT_GT(shards, 1);
  for (int again = 0; again < 2; ++again) {
    const auto r = runM2r(run);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(counts(parseOut(r)), counts(parseOut(first)));
    EXPECT_NE(r.err.find(std::to_string(shards) + " of " + std::to_string(shards) + " shards done before, 0 to run"), std::string::npos)
        << r.err;
    EXPECT_EQ(test::readText(list), first_list);
  }
  // Without the list it stood for (its parts are gone), the shards are run again and the list rewritten.
  fs::remove(list);
  const auto again = runM2r(run);
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(counts(parseOut(again)), counts(parseOut(first)));
  EXPECT_EQ(test::readText(list), first_list);
  fs::remove_all(dir);
}

// The checkpoint knows the module file's content: one made with a module that differs only in `effort` (same
// name, same path) is refused, never mixed into the other module's counts.
TEST(CliEnumerate, ACheckpointOfAnotherModuleContentIsRefused) {
  const auto dir = test::tempDir("enum_effort");
  const std::string ck = (dir / "ck.json").string(), module = (dir / "module.yaml").string();
  std::string text = defaultModuleYaml();
  std::ofstream(module) << text;
  const std::string run = "enumerate --modules 5 --module '" + module + "' --checkpoint '" + ck + "' --json";
  const auto part = runM2r(run + " --stop-after 3");
  ASSERT_EQ(part.exit_code, 130) << part.err;
  const size_t at = text.find("effort: 1.5");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 11, "effort: 1.2");
  std::ofstream(module) << text;
  const auto r = runM2r(run);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("another run"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("module_content"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(ck), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  // Another level or listing is another request.
  std::ofstream(module) << defaultModuleYaml();
  const auto level = runM2r("enumerate --modules 5 --level non_isomorphic --module '" + module + "' --checkpoint '" + ck + "'");
  EXPECT_EQ(level.exit_code, 2) << level.err;
  EXPECT_NE(level.err.find("request"), std::string::npos) << level.err;
  // The original module resumes.
  const auto resumed = runM2r(run);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(counts(parseOut(resumed)), counts(parseOut(runM2r("enumerate --modules 5 --json"))));
  fs::remove_all(dir);
}

// Output paths that cannot be written are exit 2 naming the path, whether found before the run or by a
// worker thread in the middle of it, never a signal or "internal error".
TEST(CliEnumerate, BadOutputPathsExitTwoNamingThePath) {
  const auto dir = test::tempDir("enum_paths");
  const std::string file = (dir / "file").string();
  std::ofstream(file) << "x\n";
  const std::string long_name = (dir / std::string(300, 'n')).string() + ".jsonl";
  auto expectTwo = [](const std::string& args, const std::string& says) {
    const auto r = runM2r(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(says), std::string::npos) << args << "\n" << r.err;
    EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
  };
  expectTwo("enumerate --modules 6 --list '" + file + "/x.jsonl'", file + "/x.jsonl");
  expectTwo("enumerate --modules 6 --checkpoint '" + file + "/ck.json'", file + "/ck.json");
  expectTwo("enumerate --modules 6 --list '" + long_name + "'", std::string(300, 'n'));
  expectTwo("enumerate --modules 6 --checkpoint '" + long_name + "'", std::string(300, 'n'));
  expectTwo("enumerate --modules 6 --checkpoint /proc/m2r-checkpoint.json", "/proc/m2r-checkpoint.json");
  expectTwo("enumerate --modules 6 --checkpoint '" + dir.string() + "'", dir.string());
  expectTwo("enumerate --modules 4 --report '" + file + "/report'", file + "/report");
  // A list part that a worker cannot write (a folder is in its way): the worker's error ends the run.
  const std::string list = (dir / "l.jsonl").string();
  fs::create_directories(list + ".parts/s5.jsonl");
  for (const char* threads : {"1", "2"}) {
    const auto r = runM2r(std::string("enumerate --modules 6 --threads ") + threads + " --list '" + list + "' --report '" +
                          (dir / "report").string() + "'");
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("s5.jsonl"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(list + ".parts")) << "a failed run without a checkpoint leaves its parts folder";
    EXPECT_FALSE(fs::exists(dir / "report")) << "a failed run leaves the report folder it made";
    fs::create_directories(list + ".parts/s5.jsonl");
  }
  fs::remove_all(dir);
}

// A module file whose `edge` disagrees with its faces (they sit on a cube of side 0.1) is refused at load by
// every command, before the enumerator could place modules two cells apart.
TEST(CliEnumerate, AModuleWhoseEdgeDisagreesWithItsFacesExitsTwo) {
  const auto dir = test::tempDir("enum_edge");
  for (const char* edge : {"0.05", "0.2"}) {
    std::string text = defaultModuleYaml();
    text.replace(text.find("edge: 0.1 "), 10, std::string("edge: ") + edge + " ");
    const std::string module = (dir / (std::string("edge") + edge + ".yaml")).string();
    std::ofstream(module) << text;
    for (const std::string& args : {"validate --module '" + module + "' examples/assemblies/snake.yaml",
                                    "enumerate --modules 6 --module '" + module + "'",
                                    "enumerate --modules 4 --level collision_free --module '" + module + "' --json"}) {
      const auto r = runM2r(args);
      EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
      EXPECT_NE(r.err.find(module), std::string::npos) << r.err;
      EXPECT_NE(r.err.find("origin"), std::string::npos) << r.err;
      EXPECT_NE(r.err.find(std::string("edge ") + edge), std::string::npos) << r.err;
      EXPECT_TRUE(r.out.empty()) << r.out;
    }
  }
  fs::remove_all(dir);
}

// The content hash of a checkpoint's shard record (docs/enumeration.md §7): FNV-1a (64 bits) of the record's
// JSON text without its "hash" key, written here independently of the CLI.
std::string recordHash(nlohmann::ordered_json record) {
  record.erase("hash");
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : record.dump()) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "fnv1a64:%016llx", static_cast<unsigned long long>(h));
  return buf;
}

// An edited checkpoint never prints a wrong total: a record whose hash does not match, or (hash recomputed)
// a count that is negative, a float, beyond 64 bits or a string, or counts out of order, is exit 2 naming the
// checkpoint file, the shard and the key, with nothing on stdout; the untouched file resumes to the counts.
TEST(CliEnumerate, TamperedCheckpointRecordsExitTwoNamingFileShardAndKey) {
  const auto dir = test::tempDir("enum_tamper");
  const std::string ck = (dir / "ck.json").string();
  const std::string run = "enumerate --modules 6 --checkpoint '" + ck + "' --json";
  const auto first = runM2r(run);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const std::string original = test::readText(ck);
  const auto cp = nlohmann::ordered_json::parse(original);
  ASSERT_TRUE(cp["done"].contains("1"));
  const auto rec = cp["done"]["1"];
  ASSERT_EQ(rec["hash"], recordHash(rec)) << "the test's hash must be the format's";
  const std::uint64_t non_iso = rec["non_isomorphic"].get<std::uint64_t>();
  struct Case {
    std::string key;
    nlohmann::ordered_json value;
    bool rehash;
    std::string says;
  };
  const std::vector<Case> cases{
      {"descriptions", -5, false, "does not match its content hash"},
      {"descriptions", -5, true, "non-negative integer"},
      {"feasible", 1e30, true, "non-negative integer"},
      {"feasible", 2.0, true, "non-negative integer"},
      {"rings", "3", true, "non-negative integer"},
      {"collision_free", 18446744073709551616.0, true, "non-negative integer"},  // 2^64: read as a float
      {"feasible", non_iso + 1, true, "at most non_isomorphic"},
      {"non_isomorphic", rec["collision_free"].get<std::uint64_t>() + 1, true, "at most collision_free"},
      {"collision_free", rec["descriptions"].get<std::uint64_t>() + 1, true, "at most descriptions"},
      {"rings", rec["collision_free"].get<std::uint64_t>() + 1, true, "at most collision_free"},
      {"hash", nullptr, false, "hash"},
  };
  for (const Case& c : cases) {
    auto t = cp;
    auto& r = t["done"]["1"];
    if (c.key == "hash") {
      r.erase("hash");
    } else {
      r[c.key] = c.value;
    }
    if (c.rehash) r["hash"] = recordHash(r);
    std::ofstream(ck, std::ios::trunc) << t.dump();
    const auto out = runM2r(run);
    const std::string what = c.key + " = " + c.value.dump() + (c.rehash ? " (rehashed)" : "");
    EXPECT_EQ(out.exit_code, 2) << what << "\n" << out.err;
    EXPECT_NE(out.err.find(ck), std::string::npos) << what << "\n" << out.err;
    EXPECT_NE(out.err.find("shard 1"), std::string::npos) << what << "\n" << out.err;
    EXPECT_NE(out.err.find("'" + (c.rehash || c.key == "hash" ? c.key : std::string("hash")) + "'"), std::string::npos)
        << what << "\n" << out.err;
    EXPECT_NE(out.err.find(c.says), std::string::npos) << what << "\n" << out.err;
    EXPECT_TRUE(out.out.empty()) << what << "\n" << out.out;
  }
  // Descriptions raised within the order and rehashed: the records no longer add up to the closed form.
  {
    auto t = cp;
    auto& r = t["done"]["1"];
    r["descriptions"] = r["descriptions"].get<std::uint64_t>() + 1;
    r["hash"] = recordHash(r);
    std::ofstream(ck, std::ios::trunc) << t.dump();
    const auto out = runM2r(run);
    EXPECT_EQ(out.exit_code, 2) << out.err;
    EXPECT_NE(out.err.find(ck), std::string::npos) << out.err;
    EXPECT_NE(out.err.find("add up to " + std::to_string(closedFormDescriptions(6) + 1) + " descriptions"), std::string::npos) << out.err;
    EXPECT_TRUE(out.out.empty()) << out.out;
  }
  std::ofstream(ck, std::ios::trunc) << original;
  const auto resumed = runM2r(run);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(counts(parseOut(resumed)), counts(parseOut(first)));
  fs::remove_all(dir);
}

// --shard-modules is 0 (automatic) or 2..N-2: anything else is exit 2 naming the flag and the range, never a
// run that quietly stops sharding; every accepted cut gives the automatic cut's counts.
TEST(CliEnumerate, ShardModulesOutsideItsRangeExitsTwo) {
  for (const char* k : {"-5", "-1", "1", "3", "4", "100"}) {
    const auto r = runM2r(std::string("enumerate --modules 4 --shard-modules ") + k);
    EXPECT_EQ(r.exit_code, 2) << k << "\n" << r.err;
    EXPECT_NE(r.err.find("--shard-modules"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("0 (automatic) or 2..2"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(std::string("got ") + k), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
  const auto three = runM2r("enumerate --modules 3 --shard-modules 2");
  EXPECT_EQ(three.exit_code, 2) << three.err;
  EXPECT_NE(three.err.find("expected 0 (automatic) for 3 modules"), std::string::npos) << three.err;
  const json automatic = parseOut(runM2r("enumerate --modules 6 --json"));
  for (const char* k : {"0", "2", "3", "4"}) {
    const auto r = runM2r(std::string("enumerate --modules 6 --json --shard-modules ") + k);
    ASSERT_EQ(r.exit_code, 0) << k << "\n" << r.err;
    json c = counts(parseOut(r)), a = counts(automatic);
    EXPECT_GT(c["shards"].get<int>(), 0) << k;
    c.erase("shards");
    a.erase("shards");
    EXPECT_EQ(c, a) << "--shard-modules " << k;
  }
  EXPECT_NE(runM2r("enumerate --help").out.find("2..N-2"), std::string::npos);
}

// Output targets are checked before any work: a directory where --list's file goes is exit 2 at once and
// leaves no parts folder; an empty --list/--checkpoint/--report (and check --plot) is exit 2, never "off".
TEST(CliEnumerate, OutputTargetsAreCheckedBeforeTheRunAndEmptyNamesAreRefused) {
  const auto dir = test::tempDir("enum_targets");
  const std::string sub = (dir / "sub").string(), file = (dir / "file").string();
  fs::create_directories(sub);
  std::ofstream(file) << "x\n";
  for (const std::string& args : {"enumerate --modules 6 --list '" + sub + "'", "enumerate --modules 6 --checkpoint '" + sub + "'",
                                  "enumerate --modules 6 --level non_isomorphic --list '" + sub + "' --checkpoint '" + (dir / "ck.json").string() + "'"}) {
    const auto r = runM2r(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(sub), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("is a directory"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("to run; checkpoint"), std::string::npos) << "the run started: " << r.err;
  }
  const auto report = runM2r("enumerate --modules 4 --report '" + file + "'");
  EXPECT_EQ(report.exit_code, 2) << report.err;
  EXPECT_NE(report.err.find("--report"), std::string::npos) << report.err;
  EXPECT_NE(report.err.find(file), std::string::npos) << report.err;
  EXPECT_EQ(test::readText(file), "x\n");
  // Nothing but the two entries made above is left.
  std::set<std::string> left;
  for (const auto& e : fs::directory_iterator(dir)) left.insert(e.path().filename().string());
  EXPECT_EQ(left, (std::set<std::string>{"sub", "file"}));
  EXPECT_TRUE(fs::is_empty(sub));
  for (const char* flag : {"--list", "--checkpoint", "--report"}) {
    const auto r = runM2r(std::string("enumerate --modules 4 --level non_isomorphic ") + flag + " ''");
    EXPECT_EQ(r.exit_code, 2) << flag << "\n" << r.err;
    EXPECT_NE(r.err.find(std::string(flag) + ": expected an output"), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
  const auto plot = runM2r("check examples/assemblies/two-branch.yaml --plot ''");
  EXPECT_EQ(plot.exit_code, 2) << plot.err;
  EXPECT_NE(plot.err.find("--plot: expected an output folder name"), std::string::npos) << plot.err;
  fs::remove_all(dir);
}

// The checkpoint knows the module by content: the same file under another path name resumes.
TEST(CliEnumerate, TheSameModuleFileUnderAnotherPathResumes) {
  const auto dir = test::tempDir("enum_modpath");
  const std::string ck = (dir / "ck.json").string(), module = (dir / "module.yaml").string();
  std::ofstream(module) << defaultModuleYaml();
  const auto part = runM2r("enumerate --modules 6 --module '" + module + "' --checkpoint '" + ck + "' --stop-after 3");
  ASSERT_EQ(part.exit_code, 130) << part.err;
  const std::string other = (dir / "." / "module.yaml").string();
  const auto resumed = runM2r("enumerate --modules 6 --module '" + other + "' --checkpoint '" + ck + "' --json");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_NE(resumed.err.find("shards done before"), std::string::npos) << resumed.err;
  EXPECT_EQ(resumed.err.find(": 0 of"), std::string::npos) << "did not resume: " << resumed.err;
  EXPECT_EQ(counts(parseOut(resumed)), counts(parseOut(runM2r("enumerate --modules 6 --json"))));
  fs::remove_all(dir);
}

// A module whose masses would overflow the holding torques is refused at load (exit 2 naming the file, the
// key and the value); 10^6 kg per frame is the documented bound.
TEST(CliEnumerate, AnAbsurdlyHeavyModuleExitsTwoNamingTheFile) {
  const auto dir = test::tempDir("enum_heavy");
  for (const char* mass : {"1e308", "1.5e6"}) {
    std::string text = defaultModuleYaml();
    for (size_t at = text.find("mass: 0.5"); at != std::string::npos; at = text.find("mass: 0.5", at + 1))
      text.replace(at, 9, std::string("mass: ") + mass);
    const std::string module = (dir / (std::string("m") + mass + ".yaml")).string();
    std::ofstream(module) << text;
    const auto r = runM2r("enumerate --modules 4 --module '" + module + "'");
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find(module), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("mass"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(mass), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
  }
  std::string text = defaultModuleYaml();
  for (size_t at = text.find("mass: 0.5"); at != std::string::npos; at = text.find("mass: 0.5", at + 1)) text.replace(at, 9, "mass: 1e6");
  const std::string module = (dir / "bound.yaml").string();
  std::ofstream(module) << text;
  const auto r = runM2r("enumerate --modules 4 --module '" + module + "' --json");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  fs::remove_all(dir);
}

// --report computes each smaller n once and reuses N's run: the counts it writes are the library's.
TEST(CliEnumerate, ReportEnumeratesEachSmallerNOnce) {
  const auto dir = test::tempDir("enum_report_once");
  const int N = 5;
  const auto r = runM2r("enumerate --modules " + std::to_string(N) + " --load-case cantilever --report '" + dir.string() + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(countOf(r.err, "m2r enumerate: report: n = "), static_cast<size_t>(N - 1)) << r.err;
  for (int n = 1; n < N; ++n)
    EXPECT_EQ(countOf(r.err, "report: n = " + std::to_string(n) + " "), 1u) << "n = " << n << "\n" << r.err;
  const json c = json::parse(test::readText((dir / "counts.json").string()));
  ASSERT_EQ(c.size(), static_cast<size_t>(N));
  for (int n = 1; n <= N; ++n) {
    const EnumerationCounts lib = libraryCounts(n, EnumerationLevel::Feasible);
    const json& row = c[static_cast<size_t>(n - 1)];
    EXPECT_EQ(row["modules"], n);
    EXPECT_EQ(row["descriptions"], lib.descriptions);
    EXPECT_EQ(row["collision_free"], lib.collision_free);
    EXPECT_EQ(row["non_isomorphic"], lib.non_isomorphic);
    EXPECT_EQ(row["feasible"], lib.feasible);
    EXPECT_EQ(row["rings"], lib.rings);
  }
  EXPECT_EQ(counts(c[static_cast<size_t>(N - 1)]), counts(parseOut(r)));
  for (int n = 1; n <= 3; ++n) {
    const std::vector<std::string> g = lines((dir / ("gallery-n" + std::to_string(n) + ".jsonl")).string());
    EXPECT_EQ(g.size(), libraryCounts(n, EnumerationLevel::Feasible).feasible) << "gallery of n = " << n;
  }
  // N <= 3: the gallery of N comes from N's own run.
  const auto dir3 = test::tempDir("enum_report_three");
  ASSERT_EQ(runM2r("enumerate --modules 3 --load-case cantilever --report '" + dir3.string() + "'").exit_code, 0);
  EXPECT_EQ(lines((dir3 / "gallery-n3.jsonl").string()).size(), libraryCounts(3, EnumerationLevel::Feasible).feasible);
  fs::remove_all(dir);
  fs::remove_all(dir3);
}

// --report writes one viewer page (view.html, docs/viewer.md) of every pictured assembly; picture K links to
// view.html#K, in page order, and the gallery's assemblies there are the gallery files' (docks, module count).
TEST(CliEnumerate, ReportPicturesLinkToTheirAssemblyInOneViewerPage) {
  const auto dir = test::tempDir("enum_report_view");
  ASSERT_EQ(runM2r("enumerate --modules 4 --report '" + dir.string() + "'").exit_code, 0);
  const std::string html = test::readText((dir / "index.html").string());
  std::vector<std::string> hrefs;
  const std::string mark = "class=\"viewer\" href=\"";
  for (size_t at = html.find(mark); at != std::string::npos; at = html.find(mark, at + 1)) {
    const size_t from = at + mark.size();
    hrefs.push_back(html.substr(from, html.find('"', from) - from));
  }
  ASSERT_FALSE(hrefs.empty());
  // every <figure> of a gallery carries its link
  size_t gallery_figures = 0;
  for (size_t at = html.find("<div class=\"gallery\""); at != std::string::npos; at = html.find("<div class=\"gallery\"", at + 1)) {
    const size_t end = html.find("</div>", at);
    for (size_t f = html.find("<figure>", at); f != std::string::npos && f < end; f = html.find("<figure>", f + 1)) ++gallery_figures;
  }
  EXPECT_EQ(hrefs.size(), gallery_figures);
  for (size_t k = 0; k < hrefs.size(); ++k) EXPECT_EQ(hrefs[k], "view.html#" + std::to_string(k));
  ASSERT_TRUE(fs::exists(dir / "view.html"));
  const std::string page = test::readText((dir / "view.html").string());
  const std::string open = "<script type=\"application/json\" id=\"m2r-data\">";
  const size_t a = page.find(open);
  ASSERT_NE(a, std::string::npos);
  const json d = json::parse(page.substr(a + open.size(), page.find("</script>", a) - a - open.size()));
  EXPECT_EQ(d["kind"], "assembly");
  const json& assemblies = d["assemblies"];
  ASSERT_EQ(assemblies.size(), hrefs.size());
  // assemblies of 1 to 4 modules on one page: the top-level modules are the largest one's, each its own
  size_t largest = 0;
  for (const json& e : assemblies) {
    largest = std::max(largest, e["modules"].size());
    EXPECT_EQ(e["rest"]["poses"].size(), 14 * e["modules"].size());
  }
  EXPECT_EQ(d["modules"].size(), largest);
  EXPECT_EQ(largest, 4u);
  // The gallery of n = 3 against gallery-n3.jsonl, in order.
  std::vector<json> n3;
  for (const json& e : assemblies)
    if (e["name"].get<std::string>().rfind("n = 3: ", 0) == 0) n3.push_back(e);
  std::ifstream in(dir / "gallery-n3.jsonl");
  size_t k = 0;
  for (std::string line; std::getline(in, line); ++k) {
    ASSERT_LT(k, n3.size());
    const json g = json::parse(line);
    const auto ids = g["modules"].get<std::vector<std::string>>();
    EXPECT_EQ(n3[k]["modules"].size(), ids.size());
    EXPECT_EQ(n3[k]["rest"]["poses"].size(), 14 * ids.size());
    ASSERT_EQ(n3[k]["docks"].size(), g["connections"].size());
    for (size_t c = 0; c < ids.size() - 1 && c < g["connections"].size(); ++c) {
      const json& gc = g["connections"][c];
      const json& vc = n3[k]["docks"][c];
      EXPECT_EQ(ids[vc["active"].get<size_t>()], gc["active"]);
      EXPECT_EQ(ids[vc["passive"].get<size_t>()], gc["passive"]);
      EXPECT_EQ(vc["face"], gc["face"]);
      EXPECT_EQ(vc["orientation"], gc["orientation"]);
    }
  }
  EXPECT_EQ(k, n3.size());
  EXPECT_GT(k, 0u);
  fs::remove_all(dir);
}

TEST(CliEnumerate, ThreadCountsGiveTheSameOutput) {
  const auto dir = test::tempDir("enum_threads");
  const std::string a = (dir / "a.jsonl").string(), b = (dir / "b.jsonl").string();
  const auto one = runM2r("enumerate --modules 6 --level non_isomorphic --threads 1 --list '" + a + "' --json");
  const auto two = runM2r("enumerate --modules 6 --level non_isomorphic --threads 2 --list '" + b + "' --json");
  ASSERT_EQ(one.exit_code, 0) << one.err;
  ASSERT_EQ(two.exit_code, 0) << two.err;
  EXPECT_EQ(counts(parseOut(one)), counts(parseOut(two)));
  EXPECT_EQ(test::readText(a), test::readText(b));
  fs::remove_all(dir);
}

// The single-process tool needs no MPI at run time: m2r does not link libmpi (the plugin does).
TEST(CliEnumerate, M2rDoesNotLinkMpi) {
  const auto dir = test::tempDir("enum_ldd");
  const std::string out = (dir / "ldd").string();
  ASSERT_EQ(std::system((std::string("ldd '") + M2R_BINARY_DIR + "/bin/m2r' > '" + out + "'").c_str()), 0);
  const std::string libs = test::readText(out);
  EXPECT_NE(libs.find("libc.so"), std::string::npos) << libs;
  EXPECT_EQ(libs.find("libmpi"), std::string::npos) << libs;
  const std::string plugin = std::string(M2R_BINARY_DIR) + "/bin/libm2r_mpi.so";
  if (fs::exists(plugin)) {
    ASSERT_EQ(std::system(("ldd '" + plugin + "' > '" + out + "'").c_str()), 0);
    EXPECT_NE(test::readText(out).find("libmpi"), std::string::npos);
  }
  fs::remove_all(dir);
}

TEST(CliEnumerate, TwoMpiRanksPrintWhatOneProcessPrints) {
  if (std::system("command -v mpirun > /dev/null") != 0) GTEST_SKIP() << "mpirun not installed (Debian openmpi-bin)";
  ASSERT_TRUE(fs::exists(std::string(M2R_BINARY_DIR) + "/bin/libm2r_mpi.so")) << "the MPI plugin was not built";
  const auto dir = test::tempDir("enum_mpi");
  const std::string a = (dir / "one.jsonl").string(), b = (dir / "two.jsonl").string();
  const std::string ca = (dir / "one.csv").string(), cb = (dir / "two.csv").string();
  const auto single = runM2r("enumerate --modules 6 --list '" + a + "' --required-torque '" + ca + "' --json");
  ASSERT_EQ(single.exit_code, 0) << single.err;
  const std::string out = (dir / "out").string(), err = (dir / "err").string();
  // Under AddressSanitizer (.ci/run) LeakSanitizer would report OpenMPI's process-lifetime allocations: OpenMPI
  // dlcloses its MCA components before exit, so their frames show as "<unknown module>" and no suppression can name
  // them (google/sanitizers#89). Leak checking is switched off for the two ranks only; memory errors still abort, and
  // the same enumeration runs leak-checked in one process above. Without ASan the variable is ignored.
  const std::string cmd = std::string("cd '") + M2R_SOURCE_DIR + "' && ASAN_OPTIONS=\"${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0\" mpirun --allow-run-as-root --oversubscribe -np 2 '" + M2R_BINARY_DIR +
                          "/bin/m2r' enumerate --modules 6 --list '" + b + "' --required-torque '" + cb + "' --json > '" + out + "' 2> '" + err + "'";
  const int status = std::system(cmd.c_str());
  ASSERT_EQ(WIFEXITED(status) ? WEXITSTATUS(status) : -1, 0) << test::readText(err);
  test::CliResult two;
  two.out = test::readText(out);
  const json j2 = parseOut(two);
  EXPECT_EQ(j2["ranks"], 2);
  EXPECT_EQ(counts(j2), counts(parseOut(single)));
  EXPECT_EQ(test::readText(b), test::readText(a));
  EXPECT_EQ(test::readText(cb), test::readText(ca));
  EXPECT_FALSE(fs::exists(cb + ".parts"));
  fs::remove_all(dir);
}

TEST(CliEnumerate, ReportOpensInHeadlessChromiumWithTableAndPictures) {
  // The render tests' headless-Chromium helpers (fresh profile, no network): tests/apps/render/chromium.sh.
  auto chromium = [](const std::string& call) {
    return std::system((std::string("bash -c 'source \"") + M2R_SOURCE_DIR + "/tests/apps/render/chromium.sh\" && " + call + "'").c_str());
  };
  if (chromium("[[ -n $M2R_CHROMIUM ]]") != 0) GTEST_SKIP() << "chromium not installed (scripts/setup-deps.sh installs it)";
  const auto dir = test::tempDir("enum_report");
  const auto r = runM2r("enumerate --modules 4 --load-case cantilever --report '" + dir.string() + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const fs::path page = dir / "index.html";
  ASSERT_TRUE(fs::exists(page));
  for (const char* f : {"counts.json", "counts.csv", "distributions.json", "gallery-n3.jsonl"}) EXPECT_TRUE(fs::exists(dir / f)) << f;
  const std::string dom = (dir / "dom.html").string();
  ASSERT_EQ(chromium("m2r_chromium_dom \"" + page.string() + "\" \"" + dom + "\""), 0) << test::readText(dom + ".log");
  const std::string html = test::readText(dom);
  ASSERT_FALSE(html.empty());
  // The counts table with a row per n, holding the library's numbers.
  EXPECT_NE(html.find("id=\"counts\""), std::string::npos);
  for (int n = 1; n <= 4; ++n) {
    const EnumerationCounts lib = libraryCounts(n, EnumerationLevel::Feasible);
    for (std::uint64_t v : {lib.descriptions, lib.non_isomorphic, lib.feasible}) {
      const std::string cell = ">" + std::to_string(v) + "<";
      EXPECT_NE(html.find(cell), std::string::npos) << "n = " << n << ": " << cell;
    }
  }
  // Every non-isomorphic feasible configuration of n <= 3 has its picture, plus plots and the best/worst
  // pictures.
  auto count = [&](const std::string& what) { return countOf(html, what); };
  EXPECT_NE(html.find("id=\"gallery-n3\""), std::string::npos);
  size_t gallery = 0;
  for (int n = 1; n <= 3; ++n) gallery += libraryCounts(n, EnumerationLevel::Feasible).feasible;
  const size_t svgs = count("<svg");
  EXPECT_GE(svgs, gallery + 1u + 4u) << "inline pictures in the DOM";
  EXPECT_GE(count("class=\"face\""), 100u) << "the assembly drawings have no box faces";
  fs::remove_all(dir);
}

// One row of the --required-torque CSV.
struct RequiredRow {
  int modules = 0;
  std::string kind, slots, load_case, base;
  double load_ratio = 0, required = 0, rating = 0;
  bool stable = false;
};

std::vector<RequiredRow> readRequired(const std::string& path) {
  std::vector<RequiredRow> rows;
  const std::vector<std::string> ls = lines(path);
  EXPECT_FALSE(ls.empty()) << path;
  if (ls.empty()) return rows;
  EXPECT_EQ(ls[0], "modules,kind,slots,load_case,load_ratio,required_Nm,rating_Nm,best_base,base_symmetry,stable");
  for (size_t i = 1; i < ls.size(); ++i) {
    std::vector<std::string> f;
    std::stringstream ss(ls[i]);
    for (std::string cell; std::getline(ss, cell, ',');) f.push_back(cell);
    if (ls[i].back() == ',') f.push_back("");
    EXPECT_EQ(f.size(), 10u) << path << ":" << i + 1 << ": " << ls[i];
    if (f.size() != 10) continue;
    RequiredRow r;
    r.modules = std::stoi(f[0]);
    r.kind = f[1];
    r.slots = f[2];
    r.load_case = f[3];
    r.load_ratio = f[4] == "inf" ? std::numeric_limits<double>::infinity() : std::stod(f[4]);
    r.required = f[5] == "inf" ? std::numeric_limits<double>::infinity() : std::stod(f[5]);
    r.rating = std::stod(f[6]);
    r.base = f[7];
    r.stable = f[9] == "true";
    EXPECT_TRUE(r.kind == "tree" || r.kind == "ring") << ls[i];
    if (std::isfinite(r.load_ratio)) {
      EXPECT_NEAR(r.required, r.load_ratio * r.rating, 1e-12 * std::max(1.0, r.required)) << ls[i];
    }
    EXPECT_EQ(r.base.empty(), !std::isfinite(r.required)) << ls[i];
    rows.push_back(r);
  }
  return rows;
}

TEST(CliEnumerate, RequiredTorqueCsvHoldsEveryConfigurationAndItsFeasibleCount) {
  const auto dir = test::tempDir("enum_required");
  for (const std::string lc : {"floor", "cantilever", "motion"}) {
    const int n = lc == "motion" ? 3 : 5;
    const std::string csv = (dir / (lc + ".csv")).string();
    const auto r = runM2r("enumerate --modules " + std::to_string(n) + " --load-case " + lc + " --required-torque '" + csv + "' --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json j = parseOut(r);
    EXPECT_EQ(j["load_case"], lc);
    const std::vector<RequiredRow> rows = readRequired(csv);
    const std::uint64_t rings = lc == "floor" ? j["rings"].get<std::uint64_t>() : 0;
    const std::uint64_t feasible = j["feasible"].get<std::uint64_t>() + (lc == "floor" ? j["feasible_rings"].get<std::uint64_t>() : 0);
    EXPECT_EQ(rows.size(), j["non_isomorphic"].get<std::uint64_t>() + rings) << lc;
    std::uint64_t within = 0, ring_rows = 0;
    std::set<std::string> keys;
    for (const RequiredRow& row : rows) {
      EXPECT_EQ(row.modules, n);
      EXPECT_EQ(row.load_case, lc);
      EXPECT_DOUBLE_EQ(row.rating, 1.5);
      within += row.required <= 1.5 ? 1 : 0;
      ring_rows += row.kind == "ring" ? 1 : 0;
      EXPECT_TRUE(keys.insert(row.kind + row.slots).second) << row.slots;
    }
    EXPECT_EQ(within, feasible) << lc;
    EXPECT_EQ(ring_rows, rings) << lc;
    EXPECT_FALSE(fs::exists(csv + ".parts"));
    if (lc != "cantilever") {
      EXPECT_EQ(j["exact_load_ratios"], true);
      EXPECT_EQ(j["best"].is_null(), j["feasible"] == 0) << lc;
      // The count-only run (no CSV) decides the same configurations.
      const json plain = parseOut(runM2r("enumerate --modules " + std::to_string(n) + " --load-case " + lc + " --json"));
      EXPECT_EQ(plain["feasible"], j["feasible"]) << lc;
      EXPECT_EQ(plain["feasible_rings"], j["feasible_rings"]) << lc;
    }
    if (lc == "motion") {
      EXPECT_TRUE(j["feasible_rings"].is_null());
    }
  }
  // Threads and an interrupted, resumed run give the same file.
  const std::string full = (dir / "full.csv").string(), two = (dir / "two.csv").string(), resumed = (dir / "resumed.csv").string();
  const std::string ck = (dir / "ck.json").string();
  ASSERT_EQ(runM2r("enumerate --modules 6 --threads 1 --required-torque '" + full + "'").exit_code, 0);
  ASSERT_EQ(runM2r("enumerate --modules 6 --threads 2 --required-torque '" + two + "'").exit_code, 0);
  EXPECT_EQ(test::readText(two), test::readText(full));
  const auto part = runM2r("enumerate --modules 6 --required-torque '" + resumed + "' --checkpoint '" + ck + "' --stop-after 20");
  EXPECT_EQ(part.exit_code, 130) << part.err;
  EXPECT_TRUE(fs::exists(resumed + ".parts")) << "the parts of an interrupted run with a checkpoint stay";
  ASSERT_EQ(runM2r("enumerate --modules 6 --required-torque '" + resumed + "' --checkpoint '" + ck + "'").exit_code, 0);
  EXPECT_EQ(test::readText(resumed), test::readText(full));
  EXPECT_FALSE(fs::exists(resumed + ".parts"));
  fs::remove_all(dir);
}

TEST(CliEnumerate, LoadCaseAndRequiredTorqueMistakesExitTwo) {
  const auto dir = test::tempDir("enum_required_bad");
  const std::string file = (dir / "file").string();
  std::ofstream(file) << "x\n";
  auto expectTwo = [](const std::string& args, const std::vector<std::string>& says) {
    const auto r = runM2r(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    for (const std::string& w : says) EXPECT_NE(r.err.find(w), std::string::npos) << args << "\n" << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  };
  expectTwo("enumerate --modules 3 --load-case ceiling", {"--load-case", "ceiling", "floor, cantilever or motion"});
  expectTwo("enumerate --modules 3 --required-torque '" + dir.string() + "'", {"--required-torque", dir.string(), "is a directory"});
  expectTwo("enumerate --modules 3 --required-torque '" + file + "/x.csv'", {"--required-torque", file + "/x.csv"});
  expectTwo("enumerate --modules 3 --required-torque ''", {"--required-torque: expected an output"});
  expectTwo("enumerate --modules 3 --level non_isomorphic --required-torque '" + (dir / "x.csv").string() + "'",
            {"--required-torque", "level feasible"});
  EXPECT_FALSE(fs::exists(dir / "x.csv"));
  fs::remove_all(dir);
}

TEST(CliEnumerate, ReportPlotsTheRequiredRatingCurvesOfBothStaticLoadCases) {
  const auto dir = test::tempDir("enum_report_curves");
  const auto r = runM2r("enumerate --modules 4 --report '" + dir.string() + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string html = test::readText((dir / "index.html").string());
  for (const std::string lc : {"floor", "cantilever"}) {
    const std::string title = "Required motor rating, " + lc + " load case";
    const size_t at = html.find(title);
    ASSERT_NE(at, std::string::npos) << title;
    const size_t begin = html.rfind("<svg", at), end = html.find("</svg>", at);
    ASSERT_TRUE(begin != std::string::npos && end != std::string::npos);
    const auto svg = test::parseXml(html.substr(begin, end + 6 - begin));
    ASSERT_TRUE(svg) << title;
    // One line per n plus the dashed rating, in a plot area.
    size_t lines_drawn = 0;
    bool area = false;
    std::function<void(const test::XmlNode&)> walk = [&](const test::XmlNode& node) {
      if (node.name == "polyline") ++lines_drawn;
      if (node.name == "rect" && node.hasClass("plot-area")) area = true;
      for (const auto& c : node.children) walk(*c);
    };
    walk(*svg);
    EXPECT_GE(lines_drawn, 5u) << title;
    EXPECT_TRUE(area) << title;
    EXPECT_NE(svg->allText().find("1.5 N·m"), std::string::npos) << title;
  }
  // The histogram behind the curve, for N: every non-isomorphic tree and ring, the feasible ones at most 1500 mN·m.
  const json d = json::parse(test::readText((dir / "distributions.json").string()));
  std::uint64_t total = 0, within = 0;
  for (auto it = d["required_mNm"].begin(); it != d["required_mNm"].end(); ++it) {
    total += it.value().get<std::uint64_t>();
    const int bin = std::stoi(it.key());
    if (bin >= 0 && bin <= 1500) within += it.value().get<std::uint64_t>();
  }
  const json j = parseOut(r);
  EXPECT_EQ(total, j["non_isomorphic"].get<std::uint64_t>() + j["rings"].get<std::uint64_t>());
  EXPECT_EQ(within, j["feasible"].get<std::uint64_t>() + j["feasible_rings"].get<std::uint64_t>());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace m2r
