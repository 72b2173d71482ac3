#include "dynamics_cli.hpp"

#include <iomanip>
#include <sstream>

#include "m2r/topology/errors.hpp"

namespace m2r::cli {

void addStateArgs(CLI::App* sub, StateArgs& args, bool rates) {
  sub->add_option("--q", args.q, "Motor angles alpha [rad], one per module in file order (default: zeros)");
  if (rates) {
    sub->add_option("--qd", args.qd, "Joint rates [rad/s], module order (default: zeros)");
    sub->add_option("--qdd", args.qdd, "Joint accelerations [rad/s^2], module order (default: zeros)");
  }
  sub->add_option("--gravity", args.gravity, "Gravity gx,gy,gz in the world frame [m/s^2] (default: 0,0,-9.81)");
}

DynamicsState parseState(const StateArgs& args, const dynamics::Model& model) {
  DynamicsState s;
  const int n = model.nq;
  s.q = args.q.empty() ? Eigen::VectorXd::Zero(n) : parseVector(args.q, "--q", n);
  s.qd = args.qd.empty() ? Eigen::VectorXd::Zero(n) : parseVector(args.qd, "--qd", n);
  s.qdd = args.qdd.empty() ? Eigen::VectorXd::Zero(n) : parseVector(args.qdd, "--qdd", n);
  s.gravity = args.gravity.empty() ? dynamics::kStandardGravity : Eigen::Vector3d(parseVector(args.gravity, "--gravity", 3));
  for (int i = 0; i < n; ++i)
    if (s.q[i] < model.lower[i] - 1e-12 || s.q[i] > model.upper[i] + 1e-12)
      throw InputError("--q: angle " + std::to_string(s.q[i]) + " of module '" + model.joint_names[i] +
                       "' is outside the joint limits [" + std::to_string(model.lower[i]) + ", " +
                       std::to_string(model.upper[i]) + "] rad");
  return s;
}

dynamics::Model buildDynamicsModel(const Assembly& a) { return dynamics::buildModel(buildKinematicTree(a)); }

void printJointTable(std::ostream& os, const dynamics::Model& model,
                     const std::vector<std::pair<std::string, Eigen::VectorXd>>& columns) {
  os << std::left << std::setw(10) << "joint";
  for (const auto& [name, v] : columns) os << std::right << std::setw(14) << name;
  os << "\n";
  for (int i = 0; i < model.nq; ++i) {
    os << std::left << std::setw(10) << model.joint_names[i];
    for (const auto& [name, v] : columns) os << std::right << std::setw(14) << v[i];
    os << "\n";
  }
}

std::string timeSeriesCsv(const std::vector<std::string>& header, const std::vector<double>& t,
                          const std::vector<const Eigen::MatrixXd*>& blocks, int precision) {
  std::ostringstream os;
  os.precision(precision);
  for (size_t i = 0; i < header.size(); ++i) os << (i ? "," : "") << header[i];
  os << "\n";
  for (size_t k = 0; k < t.size(); ++k) {
    os << t[k];
    for (const Eigen::MatrixXd* b : blocks)
      for (Eigen::Index c = 0; c < b->cols(); ++c) os << "," << (*b)(static_cast<Eigen::Index>(k), c);
    os << "\n";
  }
  return os.str();
}

std::vector<std::string> torqueCsvHeader(const dynamics::Model& model) {
  std::vector<std::string> header{"t"};
  for (const auto& id : model.joint_names) header.push_back("tau_" + id);
  return header;
}

}  // namespace m2r::cli
