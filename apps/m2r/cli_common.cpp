#include "cli_common.hpp"

#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>

#include "m2r/topology/errors.hpp"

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
    size_t used = 0;
    double v = 0;
    try {
      v = std::stod(t, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (t.empty() || used != t.size() || !std::isfinite(v))
      throw InputError(flag + ": expected comma-separated numbers, got '" + t + "' in '" + text + "'");
    values.push_back(v);
  }
  if (!text.empty() && text.back() == ',') throw InputError(flag + ": trailing comma in '" + text + "'");
  if (expected >= 0 && static_cast<int>(values.size()) != expected)
    throw InputError(flag + ": expected " + std::to_string(expected) + " values (one per module, in file order), got " +
                     std::to_string(values.size()) + " in '" + text + "'");
  return Eigen::Map<Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
}

void writeFileAtomic(const std::string& path, const std::string& content) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  std::error_code ec;
  if (target.has_parent_path()) fs::create_directories(target.parent_path(), ec);
  if (fs::is_directory(target)) throw InputError(path, 0, "is a directory, expected a file name to write");
  std::random_device rd;
  const fs::path tmp = target.string() + ".tmp." + std::to_string(rd());
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw InputError(path, 0, "cannot write (could not create " + tmp.string() + ")");
    out << content;
    out.close();
    if (!out) {
      fs::remove(tmp, ec);
      throw InputError(path, 0, "cannot write (disk full or no permission?)");
    }
  }
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw InputError(path, 0, "cannot write: " + ec.message());
  }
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

void printJson(const Json& j) { std::cout << j.dump() << std::endl; }

}  // namespace m2r::cli
