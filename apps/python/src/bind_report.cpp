// The 3-D viewer (docs/viewer.md): its data (report/viewer_data.hpp) as Python dicts, and its page
// (report/viewer_page.hpp) as HTML text, the page `m2r view` writes.
#include <cmath>

#include "bindings.hpp"
#include "handles.hpp"
#include "scene_handle.hpp"
#include "m2r/report/viewer_data.hpp"
#include "m2r/report/viewer_page.hpp"

namespace m2r::python {

using namespace pybind11::literals;

namespace {

report::ViewerOptions viewerOptions(const std::string& title, double rate) {
  report::ViewerOptions o;
  o.title = title;
  if (!(rate >= 0) || !std::isfinite(rate)) throw py::value_error("rate: expected a finite number of Hz >= 0 (0: the default)");
  o.rate = rate;
  return o;
}

py::dict toDict(const report::ViewerJson& j) { return jsonLoads(j.dump()).cast<py::dict>(); }

// A dict (or its JSON text) in the schema of docs/viewer.md.
report::ViewerJson dataArg(const py::handle& data) {
  std::string text;
  if (py::isinstance<py::str>(data)) {
    text = data.cast<std::string>();
  } else if (py::isinstance<py::dict>(data)) {
    text = py::module_::import("json").attr("dumps")(data).cast<std::string>();
  } else {
    throw py::type_error("data: expected the viewer's data as a dict or JSON text (docs/viewer.md)");
  }
  try {
    return report::ViewerJson::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw py::value_error(std::string("data: not JSON: ") + e.what());
  }
}

AssemblySupport supportArg(const py::handle& support, const Assembly& a) {
  if (support.is_none()) return a.support;
  const std::string s = support.cast<std::string>();
  if (s == "floor") return AssemblySupport::Floor;
  if (s == "base") return AssemblySupport::Base;
  throw py::value_error("support: expected 'floor' or 'base', got '" + s + "'");
}

}  // namespace

void bindReport(py::module_& m) {
  m.def("viewer_data_assembly", [](const py::object& assemblies, const py::object& q, const py::object& support,
                                   const std::string& source, const std::string& title) {
    std::vector<AssemblyHandle> list;
    if (py::isinstance<AssemblyHandle>(assemblies)) {
      list.push_back(assemblies.cast<AssemblyHandle>());
    } else {
      for (const py::handle h : assemblies) list.push_back(h.cast<AssemblyHandle>());
    }
    if (list.empty()) throw py::value_error("assemblies: expected at least one m2r.Assembly");
    std::vector<report::ViewerAssembly> in;
    for (const AssemblyHandle& h : list) {
      report::ViewerAssembly va;
      va.assembly = *h.assembly;
      va.support = supportArg(support, va.assembly);
      if (!q.is_none()) {
        if (list.size() != 1) throw py::value_error("q: applies to one assembly (give each its own call)");
        py::object keep;
        va.q = vectorArg(q, "q", va.assembly.size(), keep);
      }
      in.push_back(std::move(va));
    }
    return toDict(report::assemblyViewerData(in, source.empty() ? list.front().assembly->source : source,
                                             viewerOptions(title, 0)));
  }, "assemblies"_a, "q"_a = py::none(), "support"_a = py::none(), "source"_a = "", "title"_a = "",
        "The viewer's data (kind 'assembly', docs/viewer.md) of one m2r.Assembly or a list of them: poses at q "
        "(default zeros) and the sampled joint table, resting on the floor or at the base pose (support: "
        "'floor' or 'base', default the file's), as `m2r view ASSEMBLY`.");
  m.def("viewer_data_plan", [](const PlanHandle& p, const std::string& source, const std::string& verdict,
                               const std::string& title) {
    return toDict(report::planViewerData(*p.plan, source, verdict, viewerOptions(title, 0)));
  }, "plan"_a, "source"_a = "", "verdict"_a = "", "title"_a = "",
        "The viewer's data (kind 'plan') of an m2r.Plan, as `m2r view PLAN.json`.");
  m.def("viewer_data_recording", [](const RecordingHandle& r, double rate, const std::string& title) {
    return toDict(report::recordingViewerData(*r.recording, viewerOptions(title, rate)));
  }, "recording"_a, "rate"_a = 0.0, "title"_a = "",
        "The viewer's data (kind 'recording') of an m2r.Recording, frames kept at `rate` Hz (0: the default), "
        "as `m2r view REC --rate`.");
  m.def("viewer_page", [](const py::handle& data) { return report::viewerPage(dataArg(data)); }, "data"_a,
        "The self-contained HTML page of the viewer's data (a dict or JSON text), the page `m2r view` writes.");
  m.def("viewer_page_html", [](const std::string& title, const py::handle& data) {
    return report::viewerPageHtml(title, dataArg(data).dump());
  }, "title"_a, "data"_a, "The page with an explicit title (report::viewerPageHtml).");
}

}  // namespace m2r::python
