#pragma once
// Shared pieces of the Python module's bindings (docs/python.md): argument conversion with clear errors,
// numpy results, and the stop condition of long calls (Ctrl-C). One bind_*.cpp per layer.
#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "m2r/topology/termination.hpp"

namespace m2r::python {

namespace py = pybind11;

/// A read-only float64 vector argument: a numpy float64 array of shape (n,) (any strides; zero-copy into the
/// library's Eigen::Ref when contiguous, else Eigen copies it into the Ref's temporary), or a list/tuple of
/// numbers. Anything else raises ValueError naming `name` and the expected
/// shape. n < 0 accepts any length.
using ConstVecMap = Eigen::Map<const Eigen::VectorXd, 0, Eigen::InnerStride<>>;
ConstVecMap vectorArg(const py::handle& obj, const char* name, Eigen::Index n, py::object& keep);

/// A float64 matrix argument of shape (rows, cols) (negative: any), copied into an Eigen matrix (any order
/// or strides). ValueError naming `name` otherwise.
Eigen::MatrixXd matrixArg(const py::handle& obj, const char* name, Eigen::Index rows, Eigen::Index cols);

/// A 3-vector argument (gravity, points); `fallback` when obj is None.
Eigen::Vector3d vec3Arg(const py::handle& obj, const char* name, const Eigen::Vector3d& fallback);

/// A 4x4 pose argument (rigid: the rotation block orthonormal to 1e-9, last row 0 0 0 1).
Eigen::Isometry3d poseArg(const py::handle& obj, const char* name);

/// Results: new numpy arrays (copies) owned by Python.
py::array_t<double> toNumpy(const Eigen::VectorXd& v);
py::array_t<double> toNumpy(const Eigen::MatrixXd& m);
py::array_t<double> poseToNumpy(const Eigen::Isometry3d& T);
/// A list of poses as an (n, 4, 4) array.
py::array_t<double> posesToNumpy(const std::vector<Eigen::Isometry3d>& Ts);
/// A read-only view of a vector/matrix held by `owner` (a Data's buffer); the view keeps `owner` alive.
py::array viewOf(const Eigen::VectorXd& v, const py::handle& owner);
py::array viewOf(const Eigen::MatrixXd& m, const py::handle& owner);

/// json.loads of a JSON text (the CLI's JSON as Python dicts and lists).
py::object jsonLoads(const std::string& text);

/// The stop condition of a long call made with the GIL released: polls Python's signal handlers
/// (PyErr_CheckSignals under the GIL, from the thread that holds the interpreter's main thread, at most every
/// 20 ms) and becomes true when one raised (Ctrl-C: KeyboardInterrupt). After the call, raiseIfInterrupted()
/// re-raises that exception.
class InterruptGuard {
 public:
  InterruptGuard();
  /// The condition to pass to the algorithm (copies share the state).
  const TerminationCondition& condition() const { return condition_; }
  bool interrupted() const { return state_->interrupted.load(); }
  /// Call with the GIL held, after the algorithm returned: throws py::error_already_set for the pending
  /// KeyboardInterrupt (or whatever the handler raised).
  void raiseIfInterrupted() const;

 private:
  struct State {
    std::atomic<bool> interrupted{false};
    std::atomic<long long> last_poll_ns{0};
    bool main_thread = false;
  };
  std::shared_ptr<State> state_;
  TerminationCondition condition_;
};

void bindTopology(py::module_& m);
void bindDynamics(py::module_& m);
void bindEnumeration(py::module_& m);
void bindPlanner(py::module_& m);
void bindSwarm(py::module_& m);
void bindReport(py::module_& m);

}  // namespace m2r::python
