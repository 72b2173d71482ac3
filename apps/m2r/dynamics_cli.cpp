#include "dynamics_cli.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>

#include "m2r/topology/errors.hpp"
#include "m2r/topology/text.hpp"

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
      throw InputError("--q: angle " + formatNumber(s.q[i]) + " of module '" + model.joint_names[i] +
                       "' is outside the joint limits [" + formatNumber(model.lower[i]) + ", " +
                       formatNumber(model.upper[i]) + "] rad");
  return s;
}

void requireFinite(const Eigen::MatrixXd& values, const std::string& quantity, const dynamics::Model& model,
                   const std::string& cause) {
  for (Eigen::Index c = 0; c < values.cols(); ++c)
    for (Eigen::Index r = 0; r < values.rows(); ++r) {
      const double v = values(r, c);
      if (std::isfinite(v)) continue;
      std::string where;
      if (values.cols() == 1 && values.rows() == model.nq) {
        where = "module '" + model.joint_names[static_cast<size_t>(r)] + "'";
      } else if (values.rows() == model.nq && values.cols() == model.nq) {
        where = "entry (" + model.joint_names[static_cast<size_t>(r)] + ", " +
                model.joint_names[static_cast<size_t>(c)] + ")";
      } else if (values.cols() == model.nq) {
        where = "row " + std::to_string(r + 1) + ", module '" + model.joint_names[static_cast<size_t>(c)] + "'";
      } else {
        where = "entry " + std::to_string(r * values.cols() + c + 1);
      }
      throw InputError(quantity + " overflowed: " + where + " is " + formatNumber(v) +
                       ", beyond double precision (inputs: " + cause + "; expected inputs of physical size)");
    }
}

void requireFiniteFeasibility(const dynamics::FeasibilityResult& r, const dynamics::Model& model,
                              const std::string& cause) {
  requireFinite(r.tau, "the joint torque tau(t)", model, cause);
  requireFinite(r.peak, "the peak torque", model, cause);
  requireFinite(r.margin, "the torque margin", model, cause);
  requireFinite(r.speed_peak, "the peak joint speed", model, cause);
  if (!std::isfinite(r.max_scale) || !std::isfinite(r.scale_limit))
    throw InputError("the amplitude scale overflowed (max scale " + formatNumber(r.max_scale) + " of " +
                     formatNumber(r.scale_limit) + "), beyond double precision (inputs: " + cause + ")");
}

std::string overflowInputs(const Assembly& a, const std::vector<std::pair<std::string, bool>>& flags) {
  std::string out;
  auto add = [&out](const std::string& s) { out += (out.empty() ? "" : ", ") + s; };
  if (a.spec && a.spec->source.rfind("<builtin", 0) != 0) add("module file " + messageValue(a.spec->source));
  for (const auto& [flag, given] : flags)
    if (given) add(flag);
  if (out.empty()) add("assembly file " + messageValue(a.source.empty() ? std::string("(built in code)") : a.source));
  return out;
}

dynamics::Model buildDynamicsModel(const Assembly& a) {
  dynamics::Model model = dynamics::buildModel(buildKinematicTree(a));
  dynamics::requireTree(model, "the dynamics model");
  return model;
}

void printSpeedExcess(std::ostream& os, const dynamics::Model& model, const Eigen::VectorXd& speed_peak,
                      const Eigen::VectorXd& speed_limit) {
  Eigen::Index m = 0;
  (speed_peak.array() / speed_limit.array()).maxCoeff(&m);
  os << "speed:    " << model.joint_names[m] << " turns at up to " << speed_peak[m] << " rad/s, beyond its speed limit of "
     << speed_limit[m] << " rad/s\n";
}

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
