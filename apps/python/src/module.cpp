// The compiled half of the Python package m2r (docs/python.md): `_m2r`, imported by m2r/__init__.py.
#include <Python.h>

#include "bindings.hpp"
#include "m2r/topology/errors.hpp"

namespace py = pybind11;

PYBIND11_MODULE(_m2r, m) {
  m.doc() = "m2r: modular self-reconfigurable robots (M²rBot) — the C++ libraries' Python bindings (docs/python.md)";
#ifdef M2R_VERSION
  m.attr("__version__") = M2R_VERSION;
#endif
  // m2r::InputError -> m2r.InputError with the same message as the CLI's "m2r: error: ..." line (without the
  // prefix) and the file and line as attributes.
  // Never destroyed (a static py::object would be released after the interpreter finalized).
  static auto& input_error = *new py::exception<m2r::InputError>(m, "InputError", PyExc_Exception);
  input_error.doc() =
      "Bad user input (a file, a value): str(e) is the CLI's message, 'FILE:LINE: message'; e.file and e.line "
      "(0 when unknown) name where.";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const m2r::InputError& e) {
      py::object instance = py::handle(input_error.ptr())(e.what());
      instance.attr("file") = e.file();
      instance.attr("line") = e.line();
      PyErr_SetObject(input_error.ptr(), instance.ptr());
    }
  });
  m2r::python::bindTopology(m);
  m2r::python::bindDynamics(m);
  m2r::python::bindEnumeration(m);
  m2r::python::bindPlanner(m);
  m2r::python::bindSwarm(m);
  m2r::python::bindReport(m);
}
