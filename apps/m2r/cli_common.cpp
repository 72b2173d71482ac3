#include "cli_common.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>

#include "m2r/topology/errors.hpp"
#include "m2r/topology/text.hpp"

namespace m2r::cli {

void addAssemblyArgs(CLI::App* sub, AssemblyArgs& args) {
  sub->add_option("FILE", args.file, "Assembly file (YAML or JSON)")->required();
  sub->add_option("--module", args.module_file,
                  "Module file for assemblies that name none (default: the built-in M2rBot, modules/m2rbot.yaml)");
}

Assembly loadAssemblyArg(const AssemblyArgs& args) {
  AssemblyLoadOptions opt;
  if (!args.module_file.empty()) opt.default_spec = std::make_shared<const ModuleSpec>(loadModuleSpec(args.module_file));
  return loadAssembly(args.file, opt);
}

Eigen::VectorXd parseVector(const std::string& text, const std::string& flag, int expected) {
  std::vector<double> values;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto b = item.find_first_not_of(" \t");
    const auto e = item.find_last_not_of(" \t");
    const std::string t = b == std::string::npos ? "" : item.substr(b, e - b + 1);
    const std::optional<double> v = parseNumber(t);
    if (!v)
      throw InputError(flag + ": expected comma-separated finite numbers, got '" + messageValue(t) + "' in '" +
                       messageValue(text) + "'");
    values.push_back(*v);
  }
  if (!text.empty() && text.back() == ',') throw InputError(flag + ": trailing comma in '" + messageValue(text) + "'");
  if (expected >= 0 && static_cast<int>(values.size()) != expected)
    throw InputError(flag + ": expected " + std::to_string(expected) + " values (one per module, in file order), got " +
                     std::to_string(values.size()) + " in '" + messageValue(text) + "'");
  return Eigen::Map<Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
}

CLI::Validator finiteNumber() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        return parseNumber(text) ? "" : "expected a finite number, got '" + messageValue(text) + "'";
      },
      "FINITE", "finite number");
}

CLI::Validator positiveFiniteNumber() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const std::optional<double> v = parseNumber(text);
        return v && *v > 0 ? "" : "expected a finite number > 0, got '" + messageValue(text) + "'";
      },
      "POSITIVE", "positive finite number");
}

CLI::Validator numberInRange(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        const std::optional<double> v = parseNumber(text);
        return v && *v >= lo && *v <= hi ? ""
                                         : "expected a finite number in [" + formatNumber(lo) + ", " +
                                               formatNumber(hi) + "], got '" + messageValue(text) + "'";
      },
      "NUMBER", "number in range");
}

CLI::Validator nonEmptyText() {
  return CLI::Validator(
      [](std::string& text) -> std::string { return text.empty() ? "expected a value, got an empty one" : ""; },
      "TEXT", "non-empty");
}

CLI::Validator seedNumber() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        std::uint64_t v = 0;
        const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
        return !text.empty() && ec == std::errc() && end == text.data() + text.size()
                   ? ""
                   : "expected an integer in 0..18446744073709551615, got '" + messageValue(text) + "'";
      },
      "SEED", "seed");
}

namespace {

std::string reason(int err) { return std::strerror(err); }

// The umask, read once. Linux shows it in /proc/self/status, which reads it without changing it; setting and
// restoring it with umask() would race with threads creating files meanwhile (enumeration workers do).
mode_t processUmask() {
  static const mode_t mask = [] {
    std::ifstream status("/proc/self/status");
    std::string line;
    while (std::getline(status, line))
      if (line.rfind("Umask:", 0) == 0) return static_cast<mode_t>(std::strtoul(line.c_str() + 6, nullptr, 8));
    const mode_t m = ::umask(0);
    ::umask(m);
    return m;
  }();
  return mask;
}

// What kind of file an existing path is, in words, or "" when it is a regular file or does not exist.
std::string nonRegularKind(const struct stat& st) {
  if (S_ISREG(st.st_mode)) return "";
  if (S_ISDIR(st.st_mode)) return "a directory";
  if (S_ISCHR(st.st_mode)) return "a character device";
  if (S_ISBLK(st.st_mode)) return "a block device";
  if (S_ISFIFO(st.st_mode)) return "a FIFO";
  if (S_ISSOCK(st.st_mode)) return "a socket";
  return "not a regular file";
}

// The path writeFileAtomic() renames onto: `path` itself, or the file a symbolic link at `path` leads to
// (so that the link survives). Throws InputError if what is there is not a regular file.
std::string resolveOutput(const std::string& path, const std::string& flag) {
  const std::string who = flag.empty() ? path : flag + ": " + path;
  struct stat lst {};
  if (::lstat(path.c_str(), &lst) != 0) return path;  // missing (or unreachable: the writer reports why)
  if (!S_ISLNK(lst.st_mode)) {
    const std::string kind = nonRegularKind(lst);
    if (!kind.empty()) throw InputError(who + ": not a regular file (it is " + kind + "); expected a file name to write");
    return path;
  }
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return path;  // a dangling link: replaced by the file
  const std::string kind = nonRegularKind(st);
  if (!kind.empty())
    throw InputError(who + ": not a regular file (a symbolic link to " + kind + "); expected a file name to write");
  std::error_code ec;
  const std::filesystem::path target = std::filesystem::canonical(path, ec);
  return ec ? path : target.string();
}

// The nearest existing ancestor of `path` must be a folder (the writers create the missing ones).
void checkAncestorIsFolder(const std::string& flag, const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  for (fs::path p = fs::path(path).parent_path(); !p.empty(); p = p.parent_path()) {
    const fs::file_status ps = fs::status(p, ec);
    if (ps.type() == fs::file_type::not_found) {
      if (p == p.parent_path()) break;
      continue;
    }
    if (ps.type() != fs::file_type::directory)
      throw InputError(path, 0, flag + ": cannot create the folder " + fs::path(path).parent_path().string() + ": " + p.string() +
                                    " is not a folder (" + std::make_error_code(std::errc::not_a_directory).message() + ")");
    break;
  }
}

}  // namespace

void checkOutputPath(const std::string& path, const std::string& flag) {
  if (path.empty()) throw InputError(flag + ": expected an output file name, got an empty one");
  resolveOutput(path, flag);
  checkAncestorIsFolder(flag, path);
}

void checkOutputFolder(const std::string& dir, const std::string& flag, const std::vector<std::string>& files) {
  if (dir.empty()) throw InputError(flag + ": expected an output folder name, got an empty one");
  struct stat st {};
  if (::stat(dir.c_str(), &st) == 0 && !S_ISDIR(st.st_mode))
    throw InputError(flag + ": " + dir + ": not a directory (it is " +
                     (S_ISREG(st.st_mode) ? std::string("a regular file") : nonRegularKind(st)) +
                     "); expected a folder to write into");
  checkAncestorIsFolder(flag, dir);
  for (const std::string& f : files) checkOutputPath(dir + "/" + f, flag);
}

void writeFileAtomic(const std::string& path, const std::function<void(std::ostream&)>& write) {
  namespace fs = std::filesystem;
  if (path.empty()) throw InputError("expected an output file name, got an empty one");
  const fs::path target(resolveOutput(path, ""));
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError(path, 0, "cannot create the folder " + dir.string() + ": " + ec.message());
  // The temporary file sits beside the target (rename is atomic only within a file system) under a short
  // name of its own, so that a target name near the length limit does not make the temporary one too long.
  std::string tmp = (dir / ".m2r-tmp-XXXXXX").string();
  const int fd = ::mkstemp(tmp.data());
  if (fd < 0) throw InputError(path, 0, "cannot write into the folder " + dir.string() + ": " + reason(errno));
  // mkstemp makes the file 0600; give it the mode a newly created file would have (0666 less the umask).
  ::fchmod(fd, 0666 & ~processUmask());
  ::close(fd);
  auto fail = [&](const std::string& why) {
    fs::remove(tmp, ec);
    throw InputError(path, 0, "cannot write: " + why);
  };
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) fail("could not open the temporary file " + tmp);
    try {
      write(out);
    } catch (...) {
      out.close();
      fs::remove(tmp, ec);
      throw;
    }
    out.close();
    if (!out) fail("the disk may be full");
  }
  if (::rename(tmp.c_str(), target.c_str()) != 0) fail(reason(errno));
}

void writeFileAtomic(const std::string& path, const std::string& content) {
  writeFileAtomic(path, [&content](std::ostream& out) { out << content; });
}

Json poseJson(const Eigen::Isometry3d& T) {
  Json rows = Json::array();
  const Eigen::Matrix4d M = T.matrix();
  for (int r = 0; r < 4; ++r) rows.push_back({M(r, 0) + 0.0, M(r, 1) + 0.0, M(r, 2) + 0.0, M(r, 3) + 0.0});  // + 0.0: no -0 in output
  return rows;
}

Json vectorJson(const Eigen::VectorXd& v) {
  Json a = Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i] + 0.0);
  return a;
}

Json matrixJson(const Eigen::MatrixXd& m) {
  Json rows = Json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) rows.push_back(vectorJson(m.row(r).transpose()));
  return rows;
}

// replace: a string that is not UTF-8 (none should be: names are checked on input) must not abort the output.
void printJson(const Json& j) { std::cout << j.dump(-1, ' ', false, Json::error_handler_t::replace) << std::endl; }

}  // namespace m2r::cli
