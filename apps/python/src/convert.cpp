// Argument conversion and results of the Python module (bindings.hpp).
#include <cmath>
#include <cstring>
#include <sstream>
#include <thread>

#include <Python.h>

#include "bindings.hpp"

namespace m2r::python {

namespace {

std::string shapeText(const std::vector<Eigen::Index>& shape) {
  std::ostringstream s;
  s << "(";
  for (size_t i = 0; i < shape.size(); ++i) {
    if (i) s << ", ";
    if (shape[i] < 0)
      s << "n";
    else
      s << shape[i];
  }
  if (shape.size() == 1) s << ",";
  s << ")";
  return s.str();
}

std::string describe(const py::handle& obj) {
  if (py::isinstance<py::array>(obj)) {
    const py::array a = py::reinterpret_borrow<py::array>(obj);
    std::vector<Eigen::Index> shape;
    for (py::ssize_t i = 0; i < a.ndim(); ++i) shape.push_back(static_cast<Eigen::Index>(a.shape(i)));
    return std::string(py::str(a.dtype())) + " array of shape " + shapeText(shape);
  }
  return std::string("an object of type ") + std::string(py::str(py::type::handle_of(obj).attr("__name__")));
}

[[noreturn]] void wrong(const char* name, const std::vector<Eigen::Index>& expected, const py::handle& obj) {
  throw py::value_error(std::string(name) + ": expected a float64 array of shape " + shapeText(expected) + ", got " +
                        describe(obj));
}

// A float64 ndarray for obj: obj itself when it is one, else a conversion of a list or tuple of numbers.
// Other dtypes are refused rather than cast (a silent cast from float32 or int hides a caller's mistake).
py::array asFloatArray(const py::handle& obj, const char* name, const std::vector<Eigen::Index>& expected) {
  if (py::isinstance<py::array_t<double>>(obj)) return py::reinterpret_borrow<py::array>(obj);
  if (py::isinstance<py::array>(obj)) wrong(name, expected, obj);
  if (py::isinstance<py::list>(obj) || py::isinstance<py::tuple>(obj)) {
    py::array a;
    try {
      a = py::array_t<double, py::array::forcecast>::ensure(obj);
    } catch (const py::error_already_set&) {
    }
    if (!a) {
      PyErr_Clear();
      throw py::value_error(std::string(name) + ": expected a float64 array of shape " + shapeText(expected) +
                            ", got a sequence that is not a list of numbers of that shape");
    }
    return a;
  }
  wrong(name, expected, obj);
}

}  // namespace

ConstVecMap vectorArg(const py::handle& obj, const char* name, Eigen::Index n, py::object& keep) {
  // The fast path (the call overhead of rnea(), docs/performance.md): a 1-D float64 ndarray in native byte
  // order of the right length with a positive element stride is mapped as it is, read through the numpy
  // structs without a Python call. `obj` is borrowed from the caller's arguments and outlives the map.
  const auto& api = py::detail::npy_api::get();
  if (api.PyArray_Check_(obj.ptr())) {
    const auto* a = py::detail::array_proxy(obj.ptr());
    const auto* d = py::detail::array_descriptor_proxy(a->descr);
    if (a->nd == 1 && d->type_num == py::detail::npy_api::NPY_DOUBLE_ && d->byteorder != '>' &&
        (n < 0 || a->dimensions[0] == n) && a->strides[0] > 0 &&
        a->strides[0] % static_cast<py::ssize_t>(sizeof(double)) == 0)
      return ConstVecMap(reinterpret_cast<const double*>(a->data), static_cast<Eigen::Index>(a->dimensions[0]),
                         Eigen::InnerStride<>(a->dimensions[0] > 1 ? a->strides[0] / static_cast<py::ssize_t>(sizeof(double)) : 1));
  }
  const std::vector<Eigen::Index> expected{n};
  py::array a = asFloatArray(obj, name, expected);
  if (a.ndim() != 1 || (n >= 0 && a.shape(0) != n)) wrong(name, expected, a);
  const py::ssize_t stride = a.strides(0);
  if (stride <= 0 || stride % static_cast<py::ssize_t>(sizeof(double)) != 0) {
    // Negative, zero or unaligned strides: a contiguous copy (Eigen maps positive element strides only).
    a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  }
  keep = a;
  const auto step = static_cast<Eigen::Index>(a.strides(0) / static_cast<py::ssize_t>(sizeof(double)));
  return ConstVecMap(static_cast<const double*>(a.data()), static_cast<Eigen::Index>(a.shape(0)),
                     Eigen::InnerStride<>(a.shape(0) > 1 ? step : 1));
}

Eigen::MatrixXd matrixArg(const py::handle& obj, const char* name, Eigen::Index rows, Eigen::Index cols) {
  const std::vector<Eigen::Index> expected{rows, cols};
  const py::array a = asFloatArray(obj, name, expected);
  if (a.ndim() != 2 || (rows >= 0 && a.shape(0) != rows) || (cols >= 0 && a.shape(1) != cols))
    wrong(name, expected, a);
  const Eigen::Index r = a.shape(0), c = a.shape(1);
  Eigen::MatrixXd m(r, c);
  const auto* base = static_cast<const char*>(a.data());
  for (Eigen::Index i = 0; i < r; ++i)
    for (Eigen::Index j = 0; j < c; ++j)
      std::memcpy(&m(i, j), base + i * a.strides(0) + j * a.strides(1), sizeof(double));  // may be unaligned
  return m;
}

Eigen::Vector3d vec3Arg(const py::handle& obj, const char* name, const Eigen::Vector3d& fallback) {
  if (obj.is_none()) return fallback;
  py::object keep;
  const ConstVecMap v = vectorArg(obj, name, 3, keep);
  if (!v.allFinite()) throw py::value_error(std::string(name) + ": expected finite values");
  return v;
}

Eigen::Isometry3d poseArg(const py::handle& obj, const char* name) {
  const Eigen::MatrixXd m = matrixArg(obj, name, 4, 4);
  const Eigen::Matrix3d R = m.topLeftCorner<3, 3>();
  if (!m.allFinite() || (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-9 ||
      R.determinant() < 0 || m.row(3).cwiseAbs().sum() - 1 != 0 || m(3, 3) != 1)
    throw py::value_error(std::string(name) + ": expected a rigid 4x4 pose (rotation block orthonormal to 1e-9, "
                          "determinant +1, last row [0, 0, 0, 1])");
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = m.topRightCorner<3, 1>();
  return T;
}

py::array_t<double> toNumpy(const Eigen::VectorXd& v) {
  // Straight through numpy's C API: pybind11's array_t constructor builds shape and stride vectors on the
  // heap, a measurable part of a sub-microsecond call.
  const auto& api = py::detail::npy_api::get();
  py::ssize_t dims[1] = {static_cast<py::ssize_t>(v.size())};
  PyObject* a = api.PyArray_NewFromDescr_(api.PyArray_Type_, api.PyArray_DescrFromType_(py::detail::npy_api::NPY_DOUBLE_),
                                          1, dims, nullptr, nullptr, 0, nullptr);
  if (!a) throw py::error_already_set();
  if (v.size()) std::copy(v.data(), v.data() + v.size(), reinterpret_cast<double*>(py::detail::array_proxy(a)->data));
  return py::reinterpret_steal<py::array_t<double>>(a);
}

py::array_t<double> toNumpy(const Eigen::MatrixXd& m) {
  py::array_t<double> a({static_cast<py::ssize_t>(m.rows()), static_cast<py::ssize_t>(m.cols())});
  auto r = a.mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) r(i, j) = m(i, j);
  return a;
}

py::array_t<double> poseToNumpy(const Eigen::Isometry3d& T) {
  return toNumpy(Eigen::MatrixXd(T.matrix()));
}

py::array_t<double> posesToNumpy(const std::vector<Eigen::Isometry3d>& Ts) {
  py::array_t<double> a({static_cast<py::ssize_t>(Ts.size()), py::ssize_t{4}, py::ssize_t{4}});
  auto r = a.mutable_unchecked<3>();
  for (size_t k = 0; k < Ts.size(); ++k)
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) r(static_cast<py::ssize_t>(k), i, j) = Ts[k].matrix()(i, j);
  return a;
}

py::array viewOf(const Eigen::VectorXd& v, const py::handle& owner) {
  py::array a(py::dtype::of<double>(), {static_cast<py::ssize_t>(v.size())}, {py::ssize_t{sizeof(double)}},
              v.data(), owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

py::array viewOf(const Eigen::MatrixXd& m, const py::handle& owner) {
  // Eigen is column-major: element (i, j) at (i + j * rows) doubles.
  py::array a(py::dtype::of<double>(), {static_cast<py::ssize_t>(m.rows()), static_cast<py::ssize_t>(m.cols())},
              {py::ssize_t{sizeof(double)}, static_cast<py::ssize_t>(sizeof(double) * m.rows())}, m.data(), owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

py::object jsonLoads(const std::string& text) {
  // Never destroyed: a static py::object would be released after the interpreter finalized.
  static py::object* loads = new py::object(py::module_::import("json").attr("loads"));
  return (*loads)(py::str(text));
}

namespace {
long long nowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
}  // namespace

InterruptGuard::InterruptGuard() : state_(std::make_shared<State>()) {
  // Constructed with the GIL held, on the thread that makes the call: signal handlers run on the main thread
  // only, so only a call made there can see Ctrl-C (from another thread the stop condition never fires).
  const py::module_ threading = py::module_::import("threading");
  state_->main_thread = threading.attr("current_thread")().is(threading.attr("main_thread")());
  const std::thread::id caller = std::this_thread::get_id();
  std::shared_ptr<State> s = state_;
  condition_ = TerminationCondition([s, caller] {
    if (s->interrupted.load(std::memory_order_relaxed)) return true;
    if (!s->main_thread || std::this_thread::get_id() != caller) return false;  // TBB workers: the flag only
    const long long now = nowNs();
    if (now - s->last_poll_ns.load(std::memory_order_relaxed) < 20'000'000) return false;
    s->last_poll_ns.store(now, std::memory_order_relaxed);
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) {  // the handler raised: the exception stays set until raiseIfInterrupted
      s->interrupted.store(true);
      return true;
    }
    return false;
  });
}

void InterruptGuard::raiseIfInterrupted() const {
  if (!state_->interrupted.load()) return;
  if (!PyErr_Occurred()) PyErr_SetNone(PyExc_KeyboardInterrupt);
  throw py::error_already_set();
}

}  // namespace m2r::python
