// The viewer page (apps/report/include/m2r/report/viewer_page.hpp) once it lands; until then nothing.
#include "bindings.hpp"

namespace m2r::python {

void bindReport(py::module_&) {}

}  // namespace m2r::python
