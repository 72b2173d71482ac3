// m2r/topology/text.hpp and input_file.hpp: the one number parser and formatter, the XML escaper, the name
// check, and the one reader of user files, against independent oracles (strtod/bit patterns, a UTF-8
// decoder written here, the file system itself).
#include "m2r/topology/text.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>

#include "m2r/topology/errors.hpp"
#include "m2r/topology/input_file.hpp"
#include "topology_test_util.hpp"

namespace m2r {
namespace {

namespace fs = std::filesystem;
using test::expectInputError;

TEST(ParseNumber, SubnormalsAndUnderflowAreNumbersOverflowIsNot) {
  const double denorm_min = std::numeric_limits<double>::denorm_min();
  EXPECT_EQ(parseNumber("4.9406564584124654e-324"), denorm_min);
  EXPECT_EQ(parseNumber("1e-310"), 1e-310);
  EXPECT_TRUE(std::fpclassify(*parseNumber("1e-310")) == FP_SUBNORMAL);
  EXPECT_EQ(parseNumber("-2.2250738585072014e-308"), -std::numeric_limits<double>::min());
  EXPECT_EQ(parseNumber("1e-400"), 0.0);  // below the smallest subnormal: rounds to zero, still a number
  EXPECT_EQ(parseNumber("1.7976931348623157e308"), std::numeric_limits<double>::max());
  for (const char* bad : {"1e309", "-1e400", "inf", "-inf", "nan", "NaN", "infinity", "", " ", "1.5x", "x1", "1,5",
                          "1 2", "--1", "0x"})
    EXPECT_FALSE(parseNumber(bad).has_value()) << "'" << bad << "'";
  EXPECT_EQ(parseNumber("  -0.25\t"), -0.25);
  EXPECT_EQ(parseNumber("1e3"), 1000.0);
}

TEST(FormatNumber, RoundTripIsExactForRandomBitPatterns) {
  const unsigned seed = 20261216;
  std::mt19937_64 rng(seed);
  for (int trial = 0; trial < 20000; ++trial) {
    const std::uint64_t bits = rng();
    double v = 0;
    std::memcpy(&v, &bits, sizeof v);
    if (!std::isfinite(v)) continue;
    const std::string s = formatNumber(v);
    const auto back = parseNumber(s);
    ASSERT_TRUE(back.has_value()) << "seed " << seed << " trial " << trial << ": '" << s << "'";
    EXPECT_EQ(*back, v == 0 ? 0.0 : v) << "seed " << seed << " trial " << trial << ": '" << s << "'";
  }
  EXPECT_EQ(formatNumber(-0.0), "0");
  EXPECT_EQ(formatNumber(0.1), "0.1");
  EXPECT_EQ(formatNumber(std::numeric_limits<double>::denorm_min()), "5e-324");
  EXPECT_EQ(formatNumber(std::nan("")), "nan");
  EXPECT_EQ(formatNumber(-HUGE_VAL), "-inf");
}

TEST(FormatNumber, FixedDecimalsDropTrailingZeros) {
  EXPECT_EQ(formatNumber(-0.0001, 2), "0");
  EXPECT_EQ(formatNumber(1.5, 3), "1.5");
  EXPECT_EQ(formatNumber(2.0, 2), "2");
  EXPECT_EQ(formatNumber(-12.345, 1), "-12.3");
  EXPECT_EQ(formatNumber(1e300, 0), formatNumber(1e300));  // too long for fixed point: the shortest form
}

// Oracle: C's printf, which formatScientific() must match digit for digit (plot tick labels used it).
TEST(FormatScientific, MatchesPrintfAndReadsBack) {
  std::mt19937_64 rng(20261216);
  std::uniform_real_distribution<double> exponent(-300, 300), mantissa(-10, 10);
  for (int k = 0; k < 2000; ++k) {
    const double v = mantissa(rng) * std::pow(10.0, exponent(rng));
    const int digits = static_cast<int>(rng() % 18);
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*e", digits, v);
    ASSERT_EQ(formatScientific(v, digits), buf) << "seed 20261216, k " << k;
  }
  EXPECT_EQ(formatScientific(1.5e6, 2), "1.50e+06");
  EXPECT_EQ(formatScientific(-3e-5, 0), "-3e-05");
  EXPECT_EQ(formatScientific(-0.0, 1), "0.0e+00");
  EXPECT_EQ(formatScientific(std::numeric_limits<double>::infinity(), 3), "inf");
  EXPECT_EQ(formatScientific(std::nan(""), 3), "nan");
  EXPECT_EQ(formatScientific(12345.0, 99), formatScientific(12345.0, 17));  // digits clamped to 0..17
}

TEST(MessageValue, ShortValuesAsIsLongOnesCutWithTheirSize) {
  EXPECT_EQ(messageValue("0.5"), "0.5");
  EXPECT_EQ(messageValue(std::string(kMessageValueBytes, 'x')), std::string(kMessageValueBytes, 'x'));
  const std::string big(5u << 20, '7');
  const std::string m = messageValue(big);
  EXPECT_EQ(m, std::string(kMessageValueBytes, '7') + "\u2026(5242880 bytes)");
  // Cut at a character boundary: 59 ASCII bytes then a 3-byte character straddling byte 60.
  const std::string utf8 = std::string(59, 'a') + "\u2026" + std::string(100, 'b');
  EXPECT_EQ(messageValue(utf8), std::string(59, 'a') + "\u2026(" + std::to_string(utf8.size()) + " bytes)");
  EXPECT_EQ(messageValue("a\x01" "b"), "a\\x01b");  // printable() as well
}

// Independent oracle: decodes `s` as UTF-8 (RFC 3629) and checks that an XML 1.0 parser would accept it as
// the text of an element or of a quoted attribute: only allowed characters, no markup, known entities.
::testing::AssertionResult isXmlText(const std::string& s) {
  for (size_t i = 0; i < s.size();) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    const int len = c < 0x80 ? 1 : c >= 0xF0 && c < 0xF5 ? 4 : c >= 0xE0 ? 3 : c >= 0xC2 && c < 0xE0 ? 2 : 0;
    if (len == 0 || i + len > s.size()) return ::testing::AssertionFailure() << "bad UTF-8 lead at " << i;
    std::uint32_t cp = len == 1 ? c : len == 2 ? (c & 0x1F) : len == 3 ? (c & 0x0F) : (c & 0x07);
    for (int k = 1; k < len; ++k) {
      const unsigned char b = static_cast<unsigned char>(s[i + k]);
      if ((b & 0xC0) != 0x80) return ::testing::AssertionFailure() << "bad continuation at " << i + k;
      cp = (cp << 6) | (b & 0x3F);
    }
    if ((len == 3 && cp < 0x800) || (len == 4 && (cp < 0x10000 || cp > 0x10FFFF)) || (cp >= 0xD800 && cp <= 0xDFFF))
      return ::testing::AssertionFailure() << "overlong or surrogate at " << i;
    const bool allowed = cp == 0x9 || cp == 0xA || cp == 0xD || (cp >= 0x20 && cp != 0xFFFE && cp != 0xFFFF);
    if (!allowed) return ::testing::AssertionFailure() << "U+" << std::hex << cp << " not allowed in XML";
    if (c == '<' || c == '>' || c == '"' || c == '\'') return ::testing::AssertionFailure() << "raw " << c << " at " << i;
    if (c == '&') {
      bool known = false;
      for (const char* e : {"&amp;", "&lt;", "&gt;", "&quot;", "&#39;"}) known = known || s.compare(i, std::strlen(e), e) == 0;
      if (!known) return ::testing::AssertionFailure() << "unknown entity at " << i;
    }
    i += static_cast<size_t>(len);
  }
  return ::testing::AssertionSuccess();
}

TEST(XmlEscape, AnyBytesBecomeWellFormedText) {
  EXPECT_EQ(xmlEscape("<a href=\"x\">&'</a>"), "&lt;a href=&quot;x&quot;&gt;&amp;&#39;&lt;/a&gt;");
  EXPECT_EQ(xmlEscape("m\xC3\xBC" "dule \xE2\x86\x92 \xF0\x9F\xA4\x96"), "m\xC3\xBC" "dule \xE2\x86\x92 \xF0\x9F\xA4\x96");
  EXPECT_EQ(xmlEscape(std::string("a\0b", 3)), "a\xEF\xBF\xBD" "b");
  EXPECT_EQ(xmlEscape("\xC0\xAF"), "\xEF\xBF\xBD\xEF\xBF\xBD");  // overlong '/'
  const unsigned seed = 7;
  std::mt19937 rng(seed);
  for (int trial = 0; trial < 5000; ++trial) {
    std::string s(rng() % 24, ' ');
    for (char& c : s) c = static_cast<char>(trial % 2 ? rng() % 256 : "<>&\"'-\xC3\xA9\xE2\x82\xAC\x01\x7F"[rng() % 14]);
    EXPECT_TRUE(isXmlText(xmlEscape(s))) << "seed " << seed << " trial " << trial;
    const std::string comment = xmlCommentText(s);
    EXPECT_TRUE(isXmlText(comment)) << "seed " << seed << " trial " << trial;
    EXPECT_EQ(comment.find("--"), std::string::npos) << comment;
    EXPECT_TRUE(comment.empty() || comment.back() != '-') << comment;
  }
  EXPECT_EQ(xmlCommentText("a--b---"), "a- -b- - - ");
}

TEST(NameProblem, Utf8WithoutControlCharacters) {
  for (const char* good : {"m1", "a:b", "#x", "a b", "<&>\"'", "--", "m\xC3\xBC", "\xE2\x86\x92", "\xF0\x9F\xA4\x96",
                           "\xEF\xBF\xBD"})
    EXPECT_FALSE(nameProblem(good).has_value()) << good << ": " << *nameProblem(good);
  struct Bad {
    std::string text, pattern;
  };
  for (const Bad& b : {Bad{"", "empty"}, Bad{"a\tb", "U\\+0009"}, Bad{"a\nb", "U\\+000A"}, Bad{"\x7F", "U\\+007F"},
                       Bad{"\xC2\x85", "U\\+0085"}, Bad{std::string("a\0", 2), "U\\+0000"},
                       Bad{"\xFF", "0xFF.*UTF-8"}, Bad{"ab\xC3", "0xC3 at offset 2"}, Bad{"\xED\xA0\x80", "UTF-8"},
                       Bad{"\xEF\xBF\xBE", "U\\+FFFE"}, Bad{"\xE0\x80\xAF", "UTF-8"}}) {
    const auto why = nameProblem(b.text);
    ASSERT_TRUE(why.has_value()) << printable(b.text);
    EXPECT_TRUE(std::regex_search(*why, std::regex(b.pattern))) << *why;
  }
  EXPECT_EQ(printable("a\x01\xFF" "b\xC3\xA9"), "a\\x01\\xFFb\xC3\xA9");
}

// ---- readInputFile -----------------------------------------------------------------------------------

struct TempDir {
  fs::path dir = fs::temp_directory_path() / ("m2r_text_test_" + std::to_string(::getpid()));
  TempDir() {
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~TempDir() {
    std::error_code ec;
    fs::permissions(dir, fs::perms::owner_all, fs::perm_options::add, ec);
    fs::remove_all(dir, ec);
  }
};

TEST(ReadInputFile, RegularFilesOnly) {
  TempDir t;
  const std::string file = (t.dir / "a.yaml").string();
  std::ofstream(file) << "modules: [m1]\n";
  EXPECT_EQ(readInputFile(file, "assembly file"), "modules: [m1]\n");
  expectInputError([&] { readInputFile(t.dir.string(), "assembly file"); }, t.dir.string(), 0, {"is a directory"});
  expectInputError([] { readInputFile("/dev/zero", "assembly file"); }, "/dev/zero", 0,
                   {"character device", "regular file"});
  expectInputError([] { readInputFile("/dev/null", "module file"); }, "/dev/null", 0, {"character device"});
  const std::string fifo = (t.dir / "fifo.yaml").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0) << std::strerror(errno);
  expectInputError([&] { readInputFile(fifo, "trajectory file"); }, fifo, 0, {"FIFO", "regular file"});  // does not block
  const std::string missing = (t.dir / "missing.yaml").string();
  expectInputError([&] { readInputFile(missing, "assembly file"); }, missing, 0, {"cannot read the assembly file", "No such file"});
  const std::string under = file + "/x.yaml";  // a path under a regular file
  expectInputError([&] { readInputFile(under, "assembly file"); }, under, 0, {"Not a directory"});
  const std::string long_name = (t.dir / (std::string(300, 'n') + ".yaml")).string();
  expectInputError([&] { readInputFile(long_name, "assembly file"); }, long_name, 0, {"File name too long"});
  expectInputError([] { readInputFile("", "assembly file"); }, "", 0, {"empty"});
}

TEST(ReadInputFile, SizeLimit) {
  TempDir t;
  const std::string file = (t.dir / "big.csv").string();
  std::ofstream(file) << std::string(1000, 'x');
  EXPECT_EQ(readInputFile(file, "trajectory file", 1000).size(), 1000u);
  expectInputError([&] { readInputFile(file, "trajectory file", 999); }, file, 0, {"1000 bytes", "limit"});
  EXPECT_EQ(kMaxInputFileBytes, std::size_t{64} << 20);
  // A sparse file just over the default limit is refused from its size, before anything is read.
  const std::string sparse = (t.dir / "sparse.yaml").string();
  { std::ofstream(sparse) << ""; }
  fs::resize_file(sparse, kMaxInputFileBytes + 1);
  expectInputError([&] { readInputFile(sparse, "trajectory file"); }, sparse, 0, {"67108865 bytes", "64 MiB"});
  EXPECT_EQ(kMaxYamlFileBytes, std::size_t{16} << 20);
}

TEST(ReadInputFile, PermissionDenied) {
  if (::geteuid() == 0) GTEST_SKIP() << "running as root: permissions do not apply";
  TempDir t;
  const std::string file = (t.dir / "locked.yaml").string();
  std::ofstream(file) << "modules: [m1]\n";
  fs::permissions(file, fs::perms::none);
  expectInputError([&] { readInputFile(file, "assembly file"); }, file, 0, {"Permission denied"});
}

}  // namespace
}  // namespace m2r
