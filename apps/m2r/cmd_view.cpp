// m2r view FILE -o OUT.html [--rate HZ] [--title T] [--support base|floor] [--json]: the 3-D viewer's page
// (docs/viewer.md) of an assembly file, a plan (PLAN.json of `m2r plan`) or a recording (`m2r simulate
// --record`). The kind is read from the file itself; anything else (a scene, a world, a module file) is
// refused with exit 2 naming what it is and what view takes.
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string_view>

#include "cli_common.hpp"
#include "floor_cli.hpp"
#include "m2r/planner/plan.hpp"
#include "m2r/report/viewer_data.hpp"
#include "m2r/swarm/recording.hpp"
#include "m2r/swarm/world.hpp"
#include "m2r/topology/errors.hpp"
#include "m2r/topology/input_file.hpp"
#include "m2r/topology/text.hpp"

namespace m2r::cli {

namespace {

struct ViewArgs {
  AssemblyArgs assembly;
  std::string output, title, support;
  double rate = 0;
  bool json = false;
};

enum class ViewKind { Assembly, Plan, Recording };

const char* kTakes = "m2r view takes an assembly file (YAML or JSON), a plan (PLAN.json of m2r plan) or a recording "
                     "(m2r simulate --record)";

// The file's first line, at most `max_bytes` of it (a recording's header is one JSON line).
std::string readFirstLine(const std::string& path, std::size_t max_bytes) {
  std::ifstream in(path, std::ios::binary);
  std::string s;
  char buf[65536];
  while (s.size() < max_bytes && in.read(buf, sizeof buf).gcount() > 0) {
    const std::string_view chunk(buf, static_cast<std::size_t>(in.gcount()));
    const std::size_t nl = chunk.find('\n');
    s.append(chunk.substr(0, std::min(nl, max_bytes - s.size())));
    if (nl != std::string_view::npos) break;
  }
  return s;
}

// A recording's header line as RecordingWriter writes it begins so; a file whose first line is not JSON
// (a header cut short) but begins so is given to readRecording, which names the line.
constexpr std::string_view kRecordingStart = "{\"format\":\"m2r-recording\"";

// Whether `first_line` is one JSON object whose top-level "format" is "m2r-recording" (as readRecording
// requires of the header), so a plan or an assembly that merely mentions the word is not one.
bool isRecording(const std::string& first_line) {
  const nlohmann::json header = nlohmann::json::parse(first_line, nullptr, /*allow_exceptions=*/false);
  if (header.is_discarded()) return first_line.starts_with(kRecordingStart);
  return header.is_object() && header.contains("format") && header["format"] == "m2r-recording";
}

// What the file is, from its content. A file that does not parse is given to the reader its first bytes
// point to (plan, recording, else assembly), which names the line and the offending text.
ViewKind detectKind(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path, 0, "no such file (" + std::string(kTakes) + ")");
  if (!fs::is_regular_file(path, ec)) throw InputError(path, 0, "not a regular file (" + std::string(kTakes) + ")");
  // A recording (JSON lines, of any size: readRecording streams it) by its first line; anything else is
  // read whole, within the limit of the assembly and plan readers, before YAML holds it (about 75 bytes
  // per byte of text, topology/input_file.hpp).
  if (isRecording(readFirstLine(path, kMaxInputFileBytes))) return ViewKind::Recording;
  const std::string text = readInputFile(path, "assembly file or plan", kMaxYamlFileBytes);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception&) {
    if (text.find("\"m2r-plan\"") != std::string::npos) return ViewKind::Plan;
    return ViewKind::Assembly;  // loadAssembly reports the syntax error with its line
  }
  if (!root.IsMap())
    throw InputError(path, 1, std::string("expected a mapping at the top level, got ") +
                                  (root.IsSequence() ? "a list" : root.IsNull() ? "an empty file" : "a single value") +
                                  ": " + kTakes);
  const auto what = [&](const std::string& kind, int line) {
    throw InputError(path, line, "this is " + kind + ", not something m2r view shows: " + kTakes);
  };
  if (root["format"]) {
    const std::string format = root["format"].IsScalar() ? root["format"].Scalar() : "";
    if (format == "m2r-plan") return ViewKind::Plan;
    if (format == "m2r-recording") return ViewKind::Recording;
    what("a file of format '" + messageValue(format) + "'", root["format"].Mark().line + 1);
  }
  if (root["assemblies"]) {
    const bool world = swarm::isWorldText(text);
    what(world ? "a world file (docs/world-format.md; simulate it with m2r simulate --record REC and view REC)"
               : "a scene file (docs/scene-format.md; plan it with m2r plan and view PLAN.json)",
         root["assemblies"].Mark().line + 1);
  }
  if (root["frames"] || root["joint"] || root["faces"] || root["edge"])
    what("a module file (docs/module-model.md; view an assembly of it, or draw it with m2r draw --module-only)",
         1);
  if (root["modules"]) return ViewKind::Assembly;
  std::string keys;
  for (const auto& kv : root) keys += (keys.empty() ? "" : ", ") + messageValue(kv.first.as<std::string>(""));
  throw InputError(path, 1, "not an assembly file, a plan or a recording (top-level keys: " + keys + "): " + kTakes);
}

// -o must name a file in an existing folder: the page is one file, and a mistyped folder is refused rather
// than created.
void checkViewOutput(const std::string& out) {
  namespace fs = std::filesystem;
  checkOutputPath(out, "-o");
  const fs::path parent = fs::path(out).parent_path();
  if (parent.empty()) return;
  std::error_code ec;
  const fs::file_status st = fs::status(parent, ec);
  if (st.type() == fs::file_type::not_found || (ec && st.type() == fs::file_type::none))
    throw InputError("-o: the folder '" + messageValue(parent.string()) + "' does not exist (m2r view writes one file "
                     "into an existing folder)");
  if (!fs::is_directory(st))
    throw InputError("-o: '" + messageValue(parent.string()) + "' is not a folder, so '" + messageValue(out) +
                     "' cannot be written");
}

}  // namespace

void addViewCommand(CLI::App& app, int& exit_code) {
  auto* sub = app.add_subcommand(
      "view", "3-D viewer: one self-contained HTML page of an assembly, a plan or a recording (docs/viewer.md)");
  auto v = std::make_shared<ViewArgs>();
  addAssemblyArgs(sub, v->assembly);
  sub->get_option("FILE")->description("An assembly file (YAML or JSON), a PLAN.json of m2r plan, or a recording of "
                                       "m2r simulate --record");
  sub->add_option("-o,--output", v->output, "HTML file to write (in an existing folder)")->required()->check(nonEmptyText());
  sub->add_option("--rate", v->rate,
                  "A recording's kept frames per second of simulated time (default: 10 Hz or the recording's rate, "
                  "halved until the pose data fits 50 MB)")
      ->check(positiveFiniteNumber());
  sub->add_option("--title", v->title, "Title in the page's header (default: from the file)");
  CLI::Option* support = addSupportArg(
      sub, v->support, "An assembly's support: floor (rested on z = 0, contact forces) or base (at the file's base pose); "
                       "default: the file's support key");
  sub->add_flag("--json", v->json, "Print a summary {kind, modules, frames, bytes, output} as JSON");
  sub->callback([v, &exit_code, support] {
    checkViewOutput(v->output);
    const std::string& file = v->assembly.file;
    {
      std::error_code ec;
      if (std::filesystem::equivalent(v->output, file, ec) && !ec)
        throw InputError("-o: '" + messageValue(v->output) + "' is the input file '" + messageValue(file) +
                         "' (m2r view does not write over what it reads)");
    }
    const ViewKind kind = detectKind(file);
    if (kind != ViewKind::Assembly && support->count() > 0)
      throw InputError("--support: applies to an assembly file; '" + messageValue(file) + "' is a " +
                       (kind == ViewKind::Plan ? "plan" : "recording"));
    if (kind != ViewKind::Assembly && !v->assembly.module_file.empty())
      throw InputError("--module: applies to an assembly file; '" + messageValue(file) + "' is a " +
                       (kind == ViewKind::Plan ? "plan" : "recording") + ", which holds its module type");
    if (kind != ViewKind::Recording && v->rate > 0)
      throw InputError("--rate: applies to a recording; '" + messageValue(file) + "' is " +
                       (kind == ViewKind::Plan ? "a plan" : "an assembly file"));
    if (const auto why = nameProblem(v->title); why && !v->title.empty())
      throw InputError("--title: expected printable UTF-8 text, got '" + messageValue(v->title) + "' (" + *why + ")");
    report::ViewerOptions opt;
    opt.title = v->title;
    opt.rate = v->rate;
    report::ViewerJson data;
    std::string kind_name;
    int modules = 0, frames = 0;
    switch (kind) {
      case ViewKind::Assembly: {
        report::ViewerAssembly va;
        va.assembly = loadAssemblyArg(v->assembly);
        va.support = resolveSupport(v->support, va.assembly);
        data = report::assemblyViewerData({va}, file, opt);
        kind_name = "assembly";
        modules = va.assembly.size();
        for (const auto& row : data["assemblies"][0]["table"]) frames += static_cast<int>(row.size());
        break;
      }
      case ViewKind::Plan: {
        const planner::Plan plan = planner::loadPlan(file);
        data = report::planViewerData(plan, file, "", opt);
        kind_name = "plan";
        modules = static_cast<int>(data["modules"].size());
        frames = static_cast<int>(data["track"]["t"].size());
        break;
      }
      case ViewKind::Recording: {
        const swarm::Recording rec = swarm::readRecording(file);
        data = report::recordingViewerData(rec, opt);
        kind_name = "recording";
        modules = static_cast<int>(data["modules"].size());
        frames = static_cast<int>(data["track"]["t"].size());
        break;
      }
    }
    const std::string page = report::viewerPage(data);
    writeFileAtomic(v->output, page);
    if (v->json) {
      printJson(Json{{"kind", kind_name}, {"modules", modules}, {"frames", frames}, {"bytes", page.size()},
                     {"output", v->output}});
    } else {
      std::cout << "m2r view: wrote " << v->output << " (" << kind_name << ", " << modules << " modules, " << frames
                << (kind == ViewKind::Assembly ? " sampled states, " : " frames, ") << page.size() << " bytes)"
                << std::endl;
    }
    exit_code = 0;
  });
}

}  // namespace m2r::cli
