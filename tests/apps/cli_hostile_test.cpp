// The m2r CLI against hostile input, run as a subprocess: every case ends in exit 0 or exit 2 with a message
// naming the file or flag and the value; never a signal, a hang, exit 1 or a silently wrong answer.
// Filesystem errors, non-regular and oversized files, sizes the user controls, overflowing numbers, poses
// far from the origin, and names that XML must carry (every written XML file is parsed back).
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>

#include "cli_run.hpp"
#include "m2r/topology/assembly.hpp"
#include "report_test_xml.hpp"

namespace m2r {
namespace {

namespace fs = std::filesystem;
using test::runM2r;
const std::string kTwoBranch = "examples/assemblies/two-branch.yaml";

std::string q(const std::string& s) { return "'" + s + "'"; }  // shell-quote (no ' in our paths)

void writeFile(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

// Exit 2 and every pattern found in stderr.
void expectExit2(const test::CliResult& r, const std::vector<std::string>& patterns, const std::string& what) {
  EXPECT_EQ(r.exit_code, 2) << what << "\nstdout: " << r.out << "\nstderr: " << r.err;
  EXPECT_EQ(r.err.find("internal error"), std::string::npos) << what << ": " << r.err;
  for (const std::string& p : patterns)
    EXPECT_TRUE(std::regex_search(r.err, std::regex(p))) << what << ": stderr '" << r.err << "' does not match /" << p << "/";
}

// ---- filesystem errors are exit 2 naming the path and the reason -----------------------------------------

TEST(CliHostile, OutputPathsTheSystemRefuses) {
  const fs::path dir = test::tempDir("hostile_out");
  const fs::path file = dir / "plain.txt";
  writeFile(file, "x");
  const std::string long_name = (dir / (std::string(300, 'n') + ".svg")).string();
  struct Case {
    std::string out;
    std::vector<std::string> patterns;
  };
  for (const Case& c : {Case{(file / "under.urdf").string(), {"under\\.urdf", "folder", "exists|Not a directory"}},
                        Case{dir.string(), {"is a directory"}},
                        Case{long_name, {"nnnn\\.svg", "File name too long"}},
                        Case{"/proc/m2r-no-such/x.urdf", {"x\\.urdf", "cannot"}}}) {
    expectExit2(runM2r("export " + kTwoBranch + " --format urdf -o " + q(c.out)), c.patterns, "export -o " + c.out);
    expectExit2(runM2r("draw " + kTwoBranch + " -o " + q(c.out)), c.patterns, "draw -o " + c.out);
    if (c.out != dir.string())  // --plot names a folder: an existing one is what it wants
      expectExit2(runM2r("check " + kTwoBranch + " --plot " + q(c.out)), {"cannot|directory|too long"}, "check --plot " + c.out);
  }
  // The temporary file has a short name of its own: a target name at the length limit still works.
  const fs::path at_limit = dir / (std::string(251, 'a') + ".xml");
  const auto ok = runM2r("export " + kTwoBranch + " --format mjcf -o " + q(at_limit.string()));
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_TRUE(fs::is_regular_file(at_limit));
  // The written file has the mode a newly created one would have (0666 less the umask, 022 under sh -c
  // unless the environment sets another): not the temporary file's 0600.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  EXPECT_EQ(static_cast<unsigned>(fs::status(at_limit).permissions()) & 0777u, 0666u & ~static_cast<unsigned>(mask));
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".m2r-tmp"), std::string::npos) << "left behind: " << e.path();
  fs::remove_all(dir);
}

// Every command that writes files goes through the one writer: a path under a regular file is exit 2 naming it.
TEST(CliHostile, EveryWriterReportsAPathUnderAFile) {
  const fs::path dir = test::tempDir("hostile_writers");
  const fs::path file = dir / "plain";
  writeFile(file, "x");
  const std::string under = (file / "sub").string();
  for (const std::string& args : {"enumerate --modules 3 --list " + q(under + "/l.jsonl"),
                                 "enumerate --modules 3 --checkpoint " + q(under + "/c.json"),
                                 "enumerate --modules 3 --report " + q(under), "paper --out " + q(under),
                                 "check " + kTwoBranch + " --plot " + q(under)})
    expectExit2(runM2r(args), {"plain/sub", "Not a directory"}, args);
  fs::remove_all(dir);
}

// ---- reading: regular files only, at once, within the size limit --------------------------------------

TEST(CliHostile, InputsThatAreNotRegularFiles) {
  const fs::path dir = test::tempDir("hostile_in");
  const fs::path fifo = dir / "fifo.yaml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const fs::path file = dir / "plain.yaml";
  writeFile(file, "modules: [m1]\n");
  struct Case {
    std::string path, pattern;
  };
  for (const Case& c : {Case{fifo.string(), "FIFO"}, Case{"/dev/zero", "character device"}, Case{dir.string(), "is a directory"},
                        Case{(file / "x.yaml").string(), "Not a directory"},
                        Case{(dir / (std::string(300, 'n') + ".yaml")).string(), "File name too long"}}) {
    expectExit2(runM2r("validate " + q(c.path)), {std::regex_replace(c.path, std::regex("[.]"), "\\."), c.pattern}, "validate " + c.path);
    expectExit2(runM2r("validate " + kTwoBranch + " --module " + q(c.path)), {c.pattern}, "--module " + c.path);
    expectExit2(runM2r("check " + kTwoBranch + " --trajectory " + q(c.path)), {c.pattern}, "--trajectory " + c.path);
  }
  // Over the size limit (a sparse file: no disk used), refused from its size.
  const fs::path big = dir / "big.yaml";
  writeFile(big, "");
  fs::resize_file(big, (std::uintmax_t{16} << 20) + 1);
  expectExit2(runM2r("validate " + q(big.string())), {"big\\.yaml", "16777217 bytes", "16 MiB"}, "16 MiB + 1");
  expectExit2(runM2r("validate " + kTwoBranch + " --module " + q(big.string())), {"module file", "16 MiB"}, "module 16 MiB + 1");
  const fs::path big_csv = dir / "big.csv";
  writeFile(big_csv, "");
  fs::resize_file(big_csv, (std::uintmax_t{16} << 20) + 1);  // a trajectory may be larger: read (and refused as CSV)
  expectExit2(runM2r("check " + kTwoBranch + " --trajectory " + q(big_csv.string())), {"big\\.csv:1:"}, "csv 16 MiB + 1");
  fs::resize_file(big_csv, (std::uintmax_t{64} << 20) + 1);
  expectExit2(runM2r("check " + kTwoBranch + " --trajectory " + q(big_csv.string())), {"big\\.csv", "64 MiB"}, "csv 64 MiB + 1");
  fs::remove_all(dir);
}

// ---- sizes the user controls ---------------------------------------------------------------------------

TEST(CliHostile, CheckTimeGridIsBounded) {
  for (const std::string grid : {"--t-end 1e300 --dt 1e-300", "--t-end 1e15 --dt 1e-9", "--t-end 10001 --dt 0.01",
                                   "--t-end 1e308 --dt 4.9e-324"}) {
    const auto r = runM2r("check " + kTwoBranch + " --A 0.1,0,0,0,0,0 --B 1,1,1,1,1,1 " + grid + " --json");
    expectExit2(r, {"--t-end", "--dt", "limit of 1000000"}, grid);
    EXPECT_EQ(r.out.find("\"samples\""), std::string::npos) << r.out;
  }
  // At the limit: 10000 s in steps of 0.01 s are 1000001 instants, one too many; 9999.99 s are exactly the limit.
  const auto at = runM2r("check " + kTwoBranch + " --A 0,0,0,0,0,0 --B 1,1,1,1,1,1 --t-end 9999.99 --dt 0.01 --json");
  ASSERT_EQ(at.exit_code, 0) << at.err;
  EXPECT_EQ(nlohmann::json::parse(at.out)["samples"], 1000000);
  for (const std::string bad : {"--dt inf", "--t-end inf", "--dt nan", "--dt 0", "--t-end -1"})
    expectExit2(runM2r("check " + kTwoBranch + " --A 0.1,0,0,0,0,0 --B 1,1,1,1,1,1 " + bad), {bad.substr(0, bad.find(' '))}, bad);
}

TEST(CliHostile, BenchIterationsAreBounded) {
  for (const std::string n : {"0", "-5", "10000001", "99999999999"})
    expectExit2(runM2r("bench " + kTwoBranch + " --iterations " + n), {"--iterations"}, n);
  const auto ok = runM2r("bench " + kTwoBranch + " --iterations 1 --json");
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
}

TEST(CliHostile, TrajectoryRowsAreBounded) {
  const fs::path dir = test::tempDir("hostile_rows");
  const fs::path csv = dir / "long.csv";
  {
    std::ofstream out(csv);
    const std::string zeros = ",0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0\n";
    for (long k = 0; k <= 1000000; ++k) out << k << zeros;
  }
  expectExit2(runM2r("check " + kTwoBranch + " --trajectory " + q(csv.string())),
              {"long\\.csv:1000001:", "more than 1000000 rows"}, "1000001 rows");
  fs::remove_all(dir);
}

// ---- numbers -------------------------------------------------------------------------------------------

TEST(CliHostile, SubnormalNumbersAreNumbers) {
  const auto m = runM2r("model " + kTwoBranch + " --q 1e-310,0,0,0,0,4.9e-324 --qd 2.2e-308,0,0,0,0,0 --json");
  ASSERT_EQ(m.exit_code, 0) << m.err;
  const fs::path dir = test::tempDir("hostile_sub");
  const fs::path csv = dir / "sub.csv";
  writeFile(csv, "0,1e-310,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0\n0.01,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,4.9e-324\n");
  const auto c = runM2r("check " + kTwoBranch + " --trajectory " + q(csv.string()) + " --json");
  ASSERT_EQ(c.exit_code, 0) << c.err;
  EXPECT_EQ(nlohmann::json::parse(c.out)["samples"], 2);
  fs::remove_all(dir);
}

TEST(CliHostile, OverflowIsExitTwoNamingTheQuantity) {
  struct Case {
    std::string args;
    std::vector<std::string> patterns;
  };
  const std::string q05 = " --q 0.5,0.5,0.5,0.5,0.5,0.5";  // away from zero, where C and N vanish for this robot
  for (const Case& c : {Case{"model " + kTwoBranch + q05 + " --qd 1e200,1e200,1e200,1e200,1e200,1e200 --json", {"--qd", "tau", "overflowed", "is (-?inf|nan)"}},
                        Case{"model " + kTwoBranch + q05 + " --gravity 0,0,-1.7e308 --json", {"--gravity", "gravity torque N", "overflowed"}},
                        Case{"model " + kTwoBranch + q05 + " --paper --qd 1e200,1e200,1e200,1e200,1e200,1e200 --json", {"--qd", "overflowed"}},
                        Case{"check " + kTwoBranch + q05 + " --gravity 1.7e308,1.7e308,-1.7e308 --json", {"--gravity", "tau\\(t\\) overflowed"}},
                        Case{"check " + kTwoBranch + " --A 0.5,0.5,0.5,0.5,0.5,0.5 --B 1e200,1,1,1,1,1 --json", {"--A, --B", "overflowed"}}}) {
    const auto r = runM2r(c.args);
    expectExit2(r, c.patterns, c.args);
    EXPECT_EQ(r.out.find("null"), std::string::npos) << r.out;
  }
  const fs::path dir = test::tempDir("hostile_over");
  const fs::path csv = dir / "fast.csv";
  writeFile(csv, "0,0,0,0,0,0,0,1e200,1e200,1e200,1e200,1e200,1e200,0,0,0,0,0,0\n0.01,0,0,0,0,0,0,1e200,1e200,1e200,1e200,1e200,1e200,0,0,0,0,0,0\n");
  expectExit2(runM2r("check " + kTwoBranch + " --trajectory " + q(csv.string()) + " --json"), {"fast\\.csv", "overflowed"}, "csv");
  fs::remove_all(dir);
}

// ---- far from the origin -------------------------------------------------------------------------------

TEST(CliHostile, FarBasePoseIsRefusedBeyondTheBoundAndExactWithinIt) {
  const fs::path dir = test::tempDir("hostile_far");
  const std::string body = "modules: [m1, m2, m3]\nconnections:\n  - {active: m2, passive: m1, face: C2, orientation: 0}\n"
                           "  - {active: m3, passive: m2, face: C1, orientation: 1}\n";
  for (const std::string x : {"1e16", "1e22", "-3e6"}) {
    const fs::path f = dir / ("far" + x + ".yaml");
    writeFile(f, "base_pose: {xyz: [" + x + ", 0, 0.05]}\n" + body);
    for (const std::string cmd : {"validate", "kinematics", "model"})
      expectExit2(runM2r(cmd + " " + q(f.string())), {"far.*\\.yaml:1:", "base_pose\\.xyz", "limit of 1000000 m"}, cmd + " " + x);
    expectExit2(runM2r("draw " + q(f.string()) + " -o " + q((dir / "far.svg").string())), {"limit"}, "draw " + x);
  }
  // Within the bound, the kinematics at 1e6 m equal those at the origin shifted (no false self-collision).
  const fs::path near = dir / "near.yaml", origin = dir / "origin.yaml";
  writeFile(near, "base_pose: {xyz: [600000, -800000, 0]}\n" + body);  // |xyz| = 1e6 m exactly: on the bound
  writeFile(origin, "base_pose: {xyz: [0, 0, 0]}\n" + body);
  const auto a = runM2r("kinematics " + q(near.string()) + " --q 0.3,-0.5,0.7"), b = runM2r("kinematics " + q(origin.string()) + " --q 0.3,-0.5,0.7");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  ASSERT_EQ(b.exit_code, 0) << b.err;
  const auto ja = nlohmann::json::parse(a.out), jb = nlohmann::json::parse(b.out);
  EXPECT_EQ(ja["collision"], jb["collision"]);
  EXPECT_EQ(ja["collision"], false);
  for (size_t m = 0; m < 3; ++m)
    for (int r = 0; r < 3; ++r) {
      const double shift = r == 0 ? 600000 : r == 1 ? -800000 : 0;
      EXPECT_NEAR(ja["modules"][m]["T_world_a"][r][3].get<double>() - shift, jb["modules"][m]["T_world_a"][r][3].get<double>(), 1e-8);
    }
  const auto d = runM2r("draw " + q(near.string()) + " -o " + q((dir / "near.svg").string()));
  EXPECT_EQ(d.exit_code, 0) << d.err;
  fs::remove_all(dir);
}

// A view direction is a direction whatever its length: huge and tiny components give the same picture.
TEST(CliHostile, ViewDirectionOfAnyLength) {
  const fs::path dir = test::tempDir("hostile_view");
  std::string svg[3];
  int i = 0;
  for (const std::string v : {"1,1,1", "1e308,1e308,1e308", "1e-310,1e-310,1e-310"}) {
    const fs::path out = dir / ("v" + std::to_string(i) + ".svg");
    const auto r = runM2r("draw " + kTwoBranch + " --view=" + v + " -o " + q(out.string()));
    ASSERT_EQ(r.exit_code, 0) << v << ": " << r.err;
    svg[i++] = test::readText(out.string());
  }
  EXPECT_EQ(svg[1], svg[0]);
  EXPECT_EQ(svg[2], svg[0]);
  expectExit2(runM2r("draw " + kTwoBranch + " --view=0,0,0 -o " + q((dir / "z.svg").string())), {"--view", "non-zero"}, "zero view");
  fs::remove_all(dir);
}

// ---- text: names XML must carry, names that are not text ----------------------------------------------

TEST(CliHostile, AwkwardNamesGiveWellFormedXmlEverywhere) {
  const fs::path dir = test::tempDir("hostile_xml") / "a--b <&> \"d\" --";
  fs::create_directories(dir);
  const fs::path f = dir / "na--me--.yaml";
  writeFile(f, "name: \"<robot> & 'x' \\\"y\\\" -- \u00fc\u2192\"\nmodules: [\"<m1>\", \"a&b\", \"--\", \"'q'\", \"\\\"d\\\"\", \"m\u00fc\u2192\U0001F916\"]\n"
               "connections:\n"
               "  - {active: \"a&b\", passive: \"<m1>\", face: C2, orientation: 0}\n"
               "  - {active: \"--\", passive: \"a&b\", face: C2, orientation: 0}\n"
               "  - {active: \"'q'\", passive: \"--\", face: C1, orientation: 0}\n"
               "  - {active: \"\\\"d\\\"\", passive: \"'q'\", face: C3, orientation: 0}\n"
               "  - {active: \"m\u00fc\u2192\U0001F916\", passive: \"\\\"d\\\"\", face: C2, orientation: 1}\n");
  ASSERT_EQ(runM2r("validate " + q(f.string())).exit_code, 0) << runM2r("validate " + q(f.string())).err;
  for (const std::string out : {"out.urdf", "out.xml"}) {
    const auto r = runM2r("export " + q(f.string()) + " --format " + (out == "out.urdf" ? "urdf" : "mjcf") + " -o " + q((dir / out).string()));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string xml = test::readText((dir / out).string());
    EXPECT_NO_THROW(test::parseXml(xml)) << xml;
    const auto root = test::parseXml(xml);
    bool found = false;
    for (const auto* j : root->all("joint")) found = found || j->attr("name") == "m\u00fc\u2192\U0001F916";
    EXPECT_TRUE(found) << xml;
    const size_t c0 = xml.find("<!--"), c1 = xml.find("-->");
    ASSERT_NE(c1, std::string::npos);
    EXPECT_EQ(xml.substr(c0 + 4, c1 - c0 - 4).find("--"), std::string::npos) << xml.substr(c0, c1 - c0 + 3);
  }
  const auto d = runM2r("draw " + q(f.string()) + " --labels -o " + q((dir / "out.svg").string()));
  ASSERT_EQ(d.exit_code, 0) << d.err;
  const auto svg = test::parseXml(test::readText((dir / "out.svg").string()));
  EXPECT_NE(svg->allText().find("<robot> & 'x'"), std::string::npos);
  const auto p = runM2r("check " + q(f.string()) + " --plot " + q((dir / "plots").string()));
  ASSERT_EQ(p.exit_code, 0) << p.err;
  EXPECT_NO_THROW(test::parseXml(test::readText((dir / "plots" / "torques.svg").string())));
  fs::remove_all(dir.parent_path());
}

TEST(CliHostile, NamesThatAreNotTextAreExitTwo) {
  const fs::path dir = test::tempDir("hostile_names");
  struct Case {
    std::string text, pattern;
    int line;
  };
  for (const Case& c : {Case{"modules: [m1, \"m\\x01\"]\n", "U\\+0001", 1}, Case{"modules: [m1,\n  \"m\\t2\"]\n", "U\\+0009", 2},
                        Case{"name: \"a\\u0085b\"\nmodules: [m1]\n", "U\\+0085", 1},
                        Case{std::string("modules: [m1, m\xC3\x28]\n"), "not valid UTF-8", 1},
                        Case{std::string("modules: [m1, \xED\xA0\x80]\n"), "not valid UTF-8", 1}}) {
    const fs::path f = dir / "bad.yaml";
    writeFile(f, c.text);
    expectExit2(runM2r("validate " + q(f.string())), {"bad\\.yaml:" + std::to_string(c.line) + ":", c.pattern}, c.text);
  }
  fs::remove_all(dir);
}

// ---- outputs: an existing target that is not a regular file is never replaced -------------------------

// A FIFO, a device node made in the temporary folder (never a real /dev entry) or a link to either is exit 2
// "not a regular file" naming the path, before any work, and is left as it was; a link to a regular file is
// followed: the file it leads to is written and the link stays.
TEST(CliHostile, OutputTargetsThatAreNotRegularFilesAreRefused) {
  const fs::path dir = test::tempDir("hostile_special");
  const fs::path fifo = dir / "fifo.out";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const fs::path fifo_link = dir / "fifo-link.out";
  fs::create_symlink(fifo, fifo_link);
  std::vector<fs::path> targets{fifo, fifo_link};
  const fs::path node = dir / "null-node.out";  // as root only: a character device (1, 3) in the temp folder
  if (::mknod(node.c_str(), S_IFCHR | 0600, makedev(1, 3)) == 0) targets.push_back(node);
  const fs::path plot = dir / "plot", paper = dir / "paper";
  fs::create_directories(plot);
  fs::create_directories(paper);
  ASSERT_EQ(::mkfifo((plot / "torques.svg").c_str(), 0600), 0);
  ASSERT_EQ(::mkfifo((paper / "com.csv").c_str(), 0600), 0);
  auto check = [](const test::CliResult& r, const std::string& path, const std::string& flag, const std::string& what) {
    expectExit2(r, {flag, std::regex_replace(path, std::regex("[.]"), "\\."), "not a regular file"}, what);
    EXPECT_EQ(r.out, "") << what << ": the refusal comes before any work";
  };
  for (const fs::path& t : targets) {
    check(runM2r("export " + kTwoBranch + " --format urdf -o " + q(t.string())), t.string(), "-o", "export " + t.string());
    check(runM2r("draw " + kTwoBranch + " -o " + q(t.string())), t.string(), "-o", "draw " + t.string());
    check(runM2r("draw --module-only -o " + q(t.string())), t.string(), "-o", "draw --module-only " + t.string());
  }
  check(runM2r("check " + kTwoBranch + " --plot " + q(plot.string())), (plot / "torques.svg").string(), "--plot", "check --plot");
  check(runM2r("paper --out " + q(paper.string())), (paper / "com.csv").string(), "--out", "paper --out");
  expectExit2(runM2r("paper --out " + q(fifo.string())), {"--out", "fifo\\.out", "not a directory"}, "paper --out FIFO");
  for (const fs::path& t : targets) EXPECT_FALSE(fs::is_regular_file(fs::symlink_status(t))) << t << " was replaced";
  EXPECT_TRUE(fs::is_fifo(fs::status(fifo)));
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(fifo_link)));
  EXPECT_TRUE(fs::is_fifo(plot / "torques.svg"));
  EXPECT_TRUE(fs::is_fifo(paper / "com.csv"));
  // A link to a regular file: the file it leads to gets the content, the link stays a link.
  const fs::path real = dir / "real.urdf", link = dir / "link.urdf";
  writeFile(real, "old");
  fs::create_symlink(real, link);
  const auto ok = runM2r("export " + kTwoBranch + " --format urdf -o " + q(link.string()));
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(link)));
  EXPECT_NE(test::readText(real.string()).find("<robot"), std::string::npos);
  fs::remove_all(dir);
}

// ---- overflow names what overflowed and where it came from --------------------------------------------

TEST(CliHostile, PaperOverflowIsExitTwoNamingTheQuantity) {
  const auto r = runM2r("paper --B 1e308,1,1,1,1,1 --json");
  expectExit2(r, {"overflowed", "--B"}, "paper --B 1e308");
  EXPECT_EQ(r.out, "");
  for (const std::string a : {"nan", "inf", "-inf", "1e999", "0.1x"})
    expectExit2(runM2r("paper --A=" + a + " --json"), {"--A"}, "paper --A " + a);
}

// The module file's masses overflow: the message names the module file and no flag the user did not give.
TEST(CliHostile, OverflowFromTheModuleFileNamesTheModuleFile) {
  const fs::path dir = test::tempDir("hostile_mass");
  const std::string original = test::readText(std::string(M2R_SOURCE_DIR) + "/modules/m2rbot.yaml");
  // Inertias of 1e308 load (no bound on them) and overflow M(q); the message blames the module file and
  // only the flags the user gave.
  const std::string inertial = std::regex_replace(original, std::regex("(i[xyz]{2}): [0-9.]+e-4"), "$1: 1e308");
  ASSERT_NE(inertial, original);
  const fs::path mx = dir / "mx.yaml";
  writeFile(mx, inertial);
  const auto model = runM2r("model examples/assemblies/snake.yaml --module " + q(mx.string()) + " --json");
  expectExit2(model, {"M\\(q\\) overflowed", "inputs: module file [^;]*mx\\.yaml;"}, "model");
  EXPECT_EQ(model.err.find("--q"), std::string::npos) << model.err;
  EXPECT_EQ(model.err.find("--gravity"), std::string::npos) << model.err;
  EXPECT_EQ(model.out, "");
  const std::string sinus = "check examples/assemblies/snake.yaml --module " + q(mx.string()) +
                            " --A 0.1,0.1,0.1,0.1,0.1,0.1 --B 1,1,1,1,1,1";
  expectExit2(runM2r(sinus + " --json"), {"tau\\(t\\) overflowed", "inputs: module file [^;]*mx\\.yaml, --A, --B;"}, "check");
  // A flag the user did give is named as well.
  expectExit2(runM2r(sinus + " --gravity 0,0,-1 --json"), {"inputs: module file [^;]*mx\\.yaml, --A, --B, --gravity;"},
              "check --gravity");
  // Masses that large are refused when the module file is read (docs/module-model.md), naming file, line, key.
  writeFile(mx, std::regex_replace(original, std::regex("mass: 0\\.5"), "mass: 1e308"));
  for (const std::string cmd : {"check", "model"})
    expectExit2(runM2r(cmd + " examples/assemblies/snake.yaml --module " + q(mx.string()) + " --json"),
                {"mx\\.yaml:8: frames\\[0\\]\\.mass", "1e308"}, cmd + " mass");
  fs::remove_all(dir);
}

// ---- numeric flags: nan and inf are not numbers ----------------------------------------------------------

TEST(CliHostile, FloatingPointFlagsRefuseNanAndInf) {
  const fs::path dir = test::tempDir("hostile_nan");
  const std::string svg = q((dir / "x.svg").string());
  for (const std::string v : {"nan", "inf", "-inf", "1e999", "-1", "0"})
    expectExit2(runM2r("draw " + kTwoBranch + " -o " + svg + " --scale=" + v), {"--scale"}, "--scale " + v);
  const std::string sinus = "check " + kTwoBranch + " --A 0.1,0,0,0,0,0 --B 1,1,1,1,1,1 ";
  for (const std::string f : {"--dt", "--t-end"})
    for (const std::string v : {"nan", "inf", "-inf", "1e999"}) {
      expectExit2(runM2r(sinus + f + "=" + v), {f}, f + " " + v);
      expectExit2(runM2r("check " + kTwoBranch + " " + f + "=" + v), {f}, "static " + f + " " + v);
    }
  EXPECT_FALSE(fs::exists(dir / "x.svg"));
  const auto ok = runM2r("draw " + kTwoBranch + " -o " + svg + " --scale 250.5");
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  fs::remove_all(dir);
}

// ---- messages: values are shortened, numbers formatted the one way ----------------------------------------

TEST(CliHostile, MessagesEchoBoundedValues) {
  const fs::path dir = test::tempDir("hostile_echo");
  // A 5 MB CSV field.
  const fs::path csv = dir / "wide.csv";
  writeFile(csv, "0," + std::string(5u << 20, '9') + "x,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0\n");
  const auto r = runM2r("check " + kTwoBranch + " --trajectory " + q(csv.string()));
  expectExit2(r, {"wide\\.csv:1", "column 2", "bytes\\)"}, "5 MB field");
  EXPECT_LT(r.err.size(), 600u) << r.err.substr(0, 600);
  // A long flag value.
  const std::string long_q(100000, '1');
  const auto rq = runM2r("kinematics " + kTwoBranch + " --q " + long_q + "x,0,0,0,0,0");
  expectExit2(rq, {"--q", "100001 bytes"}, "long --q");
  EXPECT_LT(rq.err.size(), 600u) << rq.err.substr(0, 600);
  // A huge angle: formatNumber's shortest form, not std::to_string's 309 digits.
  for (const std::string cmd : {"kinematics", "model", "check", "draw"}) {
    const auto rh = runM2r(cmd + " " + kTwoBranch + " --q 1e308,0,0,0,0,0" + (cmd == "draw" ? " -o " + q((dir / "d.svg").string()) : ""));
    expectExit2(rh, {"--q", "angle 1e\\+308 ", "joint limits \\[-1\\.57"}, cmd + " --q 1e308");
    EXPECT_LT(rh.err.size(), 300u) << rh.err;
  }
  fs::remove_all(dir);
}

// ---- m2r paper runs from any folder (its example is compiled in) and labels the claims with the A given ----

TEST(CliHostile, PaperRunsOutsideTheRepositoryWithItsOwnA) {
  const fs::path dir = test::tempDir("hostile_paper_cwd");
  const std::string cmd = "cd " + q(dir.string()) + " && '" + M2R_BINARY_DIR + "/bin/m2r' paper --A 0.3 --out out --json > out.json 2> err.txt";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << test::readText((dir / "err.txt").string());
  const auto j = nlohmann::json::parse(test::readText((dir / "out.json").string()));
  EXPECT_EQ(j["A"], 0.3);
  bool labelled = false;
  for (const auto& c : j["claims"])
    if (c["id"] == "joint1_below_rating") {
      labelled = true;
      EXPECT_NE(c["claim"].get<std::string>().find("with A = 0.3"), std::string::npos) << c["claim"];
    }
  EXPECT_TRUE(labelled);
  EXPECT_TRUE(fs::is_regular_file(dir / "out" / "torques.csv"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace m2r
