#include "m2r/dynamics/trajectory.hpp"

#include <cmath>
#include <algorithm>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "m2r/topology/errors.hpp"
#include "m2r/topology/input_file.hpp"
#include "m2r/topology/text.hpp"

namespace m2r::dynamics {

int SinusoidTrajectory::samples() const {
  if (!(dt > 0) || !(t_end > 0) || !std::isfinite(dt) || !std::isfinite(t_end))
    throw std::invalid_argument("SinusoidTrajectory: dt and t_end must be positive and finite, got dt = " +
                                formatNumber(dt) + ", t_end = " + formatNumber(t_end));
  const double count = std::round(t_end / dt) + 1;  // in double: t_end / dt may exceed every integer type
  if (!(count <= static_cast<double>(kMaxTrajectorySamples)))
    throw std::invalid_argument("SinusoidTrajectory: t_end / dt = " + formatNumber(t_end / dt) + " gives more than " +
                                std::to_string(kMaxTrajectorySamples) + " instants");
  return static_cast<int>(count);
}

void SinusoidTrajectory::evaluate(double t, double scale, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                                  Eigen::Ref<Eigen::VectorXd> qdd) const {
  for (Eigen::Index i = 0; i < A.size(); ++i) {
    const double amp = 0.5 * M_PI * scale * A[i];
    const double w = B[i] * M_PI;
    const double s = std::sin(w * t), c = std::cos(w * t);
    q[i] = amp * s;
    qd[i] = amp * w * c;
    qdd[i] = -amp * w * w * s;
  }
}

JointTrajectory sample(const SinusoidTrajectory& traj, double scale) {
  if (traj.A.size() != traj.B.size())
    throw std::invalid_argument("sample: A has " + std::to_string(traj.A.size()) + " entries but B has " +
                                std::to_string(traj.B.size()));
  if (!(traj.dt > 0) || !(traj.t_end > 0))
    throw std::invalid_argument("sample: dt and t_end must be positive, got dt = " + formatNumber(traj.dt) +
                                ", t_end = " + formatNumber(traj.t_end));
  const int K = traj.samples();
  const Eigen::Index n = traj.A.size();
  if (static_cast<double>(K) * static_cast<double>(n) > static_cast<double>(kMaxTrajectoryValues))
    throw std::invalid_argument("sample: " + std::to_string(K) + " instants of " + std::to_string(n) +
                                " joints exceed the limit of " + std::to_string(kMaxTrajectoryValues) + " values");
  JointTrajectory out;
  out.t.resize(K);
  out.q.resize(K, n);
  out.qd.resize(K, n);
  out.qdd.resize(K, n);
  Eigen::VectorXd q(n), qd(n), qdd(n);
  for (int k = 0; k < K; ++k) {
    out.t[k] = traj.time(k);
    traj.evaluate(out.t[k], scale, q, qd, qdd);
    out.q.row(k) = q.transpose();
    out.qd.row(k) = qd.transpose();
    out.qdd.row(k) = qdd.transpose();
  }
  return out;
}

namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

bool parseNumber(const std::string& field, double& v) {
  const std::optional<double> x = m2r::parseNumber(field);
  if (x) v = *x;
  return x.has_value();
}

}  // namespace

JointTrajectory parseTrajectoryCsv(const std::string& text, const std::string& source, int joints) {
  const int columns = 3 * joints + 1;
  const std::string layout = "t, q_1..q_" + std::to_string(joints) + ", qd_1..qd_" + std::to_string(joints) +
                             ", qdd_1..qdd_" + std::to_string(joints);
  const long max_rows = std::min(kMaxTrajectorySamples, kMaxTrajectoryValues / std::max(1, joints));
  std::vector<std::vector<double>> rows;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  bool first = true;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    std::vector<std::string> fields;
    std::stringstream ss(t);
    std::string f;
    while (std::getline(ss, f, ',')) fields.push_back(f);
    if (t.back() == ',') fields.push_back("");
    double v0 = 0;
    if (first && !parseNumber(fields[0], v0)) {  // a header
      first = false;
      if (static_cast<int>(fields.size()) != columns)
        throw InputError(source, line_no,
                         "header has " + std::to_string(fields.size()) + " columns, expected " +
                             std::to_string(columns) + " (" + layout + ")");
      continue;
    }
    first = false;
    if (static_cast<int>(fields.size()) != columns)
      throw InputError(source, line_no,
                       "expected " + std::to_string(columns) + " comma-separated numbers (" + layout + "), got " +
                           std::to_string(fields.size()));
    std::vector<double> row(columns);
    for (int c = 0; c < columns; ++c)
      if (!parseNumber(fields[c], row[c]))
        throw InputError(source, line_no,
                         "column " + std::to_string(c + 1) + ": expected a finite number, got '" +
                             messageValue(trim(fields[c])) + "'");
    if (rows.size() >= static_cast<size_t>(max_rows))
      throw InputError(source, line_no,
                       "more than " + std::to_string(max_rows) + " rows of " + std::to_string(joints) +
                           " joints (the limits are " + std::to_string(kMaxTrajectorySamples) + " rows and " +
                           std::to_string(kMaxTrajectoryValues) + " values per column block; docs/dynamics.md)");
    if (!rows.empty() && !(row[0] > rows.back()[0]))
      throw InputError(source, line_no,
                       "time " + messageValue(trim(fields[0])) + " does not increase (previous row has t = " +
                           formatNumber(rows.back()[0]) + ")");
    rows.push_back(std::move(row));
  }
  if (rows.empty()) throw InputError(source, 0, "no samples (expected rows of " + layout + ")");
  JointTrajectory out;
  const int K = static_cast<int>(rows.size());
  out.t.resize(K);
  out.q.resize(K, joints);
  out.qd.resize(K, joints);
  out.qdd.resize(K, joints);
  for (int k = 0; k < K; ++k) {
    out.t[k] = rows[k][0];
    for (int i = 0; i < joints; ++i) {
      out.q(k, i) = rows[k][1 + i];
      out.qd(k, i) = rows[k][1 + joints + i];
      out.qdd(k, i) = rows[k][1 + 2 * joints + i];
    }
  }
  return out;
}

JointTrajectory loadTrajectoryCsv(const std::string& path, int joints) {
  return parseTrajectoryCsv(readInputFile(path, "trajectory file"), path, joints);
}

}  // namespace m2r::dynamics
