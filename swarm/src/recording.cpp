// Recordings (recording.hpp, docs/recording-format.md): JSON Lines written as the run goes, read back line by
// line with nlohmann::json (yaml-cpp is far too slow for files of millions of lines).
//
// Byte-identical output for identical input: every number is printed by std::to_chars (locale-independent),
// positions rounded to 1e-6 m, quaternions (w >= 0) to 1e-7, angles to 1e-6 rad and times to 1e-9 s; the
// header by nlohmann::json's dump (shortest round-trip numbers), as are strings and the end object.
#include "m2r/swarm/recording.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <stdexcept>

#include "m2r/planner/builtin_spec.hpp"
#include "m2r/planner/world_state.hpp"
#include "m2r/topology/errors.hpp"
#include "m2r/topology/input_file.hpp"
#include "m2r/topology/se3.hpp"
#include "m2r/topology/text.hpp"

namespace m2r::swarm {

namespace {

using Json = nlohmann::json;
using OrderedJson = nlohmann::ordered_json;

/// Changes smaller than this (m, rad) since a module was last written are not written again.
constexpr double kChangeThreshold = 1e-5;

/// `v` rounded to `decimals` decimals, trailing zeros and point removed, "-0" as "0".
void appendFixed(std::string& out, double v, int decimals) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, decimals);
  std::string_view s(buf, static_cast<size_t>(r.ptr - buf));
  if (s.find('.') != std::string_view::npos) {
    while (s.back() == '0') s.remove_suffix(1);
    if (s.back() == '.') s.remove_suffix(1);
  }
  if (s == "-0") s = "0";
  out += s;
}

std::string jsonString(const std::string& s) {
  return Json(s).dump(-1, ' ', false, Json::error_handler_t::replace);
}

bool isBuiltin(const ModuleSpec& spec) { return &spec == &defaultModuleSpec() || spec.source == defaultModuleSpec().source; }

double rotationAngle(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
  const double c = std::clamp(0.5 * ((A.transpose() * B).trace() - 1.0), -1.0, 1.0);
  return std::acos(c);
}

}  // namespace

// ---------------------------------------------------------------------------------------------- writer

struct RecordingWriter::Impl {
  std::string path, part;
  std::FILE* file = nullptr;
  std::uint64_t bytes = 0;
  size_t modules = 0;
  bool first = true;
  bool finished = false;
  std::vector<Eigen::Isometry3d> last_T;
  std::vector<double> last_alpha;
  std::string line;

  void write(const std::string& text) {
    if (std::fwrite(text.data(), 1, text.size(), file) != text.size() || std::fflush(file) != 0)
      throw InputError(part, 0, std::string("cannot write the recording: ") + std::strerror(errno));
    bytes += text.size();
  }
};

RecordingWriter::RecordingWriter(const std::string& path, const RecordingHeader& header) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.path = path;
  s.part = path + ".part";
  s.modules = header.modules.size();
  OrderedJson h;
  h["format"] = "m2r-recording";
  h["version"] = 1;
  h["physics"] = header.physics;
  h["seed"] = header.seed;
  h["time_step"] = header.time_step;
  h["record_period"] = header.record_period;
  h["modules"] = header.modules;
  const ModuleSpec& spec = header.scene.spec ? *header.scene.spec : defaultModuleSpec();
  h["spec"] = spec.name;
  if (!isBuiltin(spec)) {
    if (header.module_yaml.empty())
      throw std::invalid_argument("RecordingWriter: the module type '" + spec.name + "' (from '" + spec.source +
                                  "') is not the built-in one, and RecordingHeader::module_yaml does not carry its text");
    h["module"] = header.module_yaml;
  }
  OrderedJson scene = OrderedJson::parse(planner::sceneToJson(header.scene));
  scene.erase("module");  // a path on the writer's machine: the header carries the text instead
  h["scene"] = std::move(scene);
  std::error_code ec;
  const auto parent = std::filesystem::path(s.part).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent, ec);
  s.file = std::fopen(s.part.c_str(), "wb");
  if (!s.file) throw InputError(s.part, 0, std::string("cannot write the recording: ") + std::strerror(errno));
  s.write(h.dump(-1, ' ', false, Json::error_handler_t::replace) + "\n");
}

RecordingWriter::~RecordingWriter() {
  if (impl_ && impl_->file) std::fclose(impl_->file);
}

void RecordingWriter::frame(double t, const std::vector<Eigen::Isometry3d>& T_world_module, const std::vector<double>& alpha) {
  Impl& s = *impl_;
  if (s.finished) throw std::logic_error("RecordingWriter::frame after finish()");
  if (T_world_module.size() != s.modules || alpha.size() != s.modules)
    throw std::invalid_argument("RecordingWriter::frame: expected " + std::to_string(s.modules) + " poses and angles, got " +
                                std::to_string(T_world_module.size()) + " and " + std::to_string(alpha.size()));
  if (s.first) {
    s.last_T = T_world_module;
    s.last_alpha = alpha;
  }
  std::string& out = s.line;
  out.assign("{\"t\":");
  appendFixed(out, t, 9);
  out += ",\"m\":[";
  bool any = false;
  for (size_t i = 0; i < s.modules; ++i) {
    const Eigen::Isometry3d& T = T_world_module[i];
    if (!s.first && (T.translation() - s.last_T[i].translation()).norm() <= kChangeThreshold &&
        rotationAngle(T.linear(), s.last_T[i].linear()) <= kChangeThreshold &&
        std::abs(alpha[i] - s.last_alpha[i]) <= kChangeThreshold)
      continue;
    s.last_T[i] = T;
    s.last_alpha[i] = alpha[i];
    Eigen::Quaterniond q(T.linear());
    q.normalize();
    if (q.w() < 0) q.coeffs() = -q.coeffs();
    if (any) out += ',';
    any = true;
    out += '[';
    out += std::to_string(i);
    for (int k = 0; k < 3; ++k) {
      out += ',';
      appendFixed(out, T.translation()[k], 6);
    }
    for (const double c : {q.w(), q.x(), q.y(), q.z()}) {
      out += ',';
      appendFixed(out, c, 7);
    }
    out += ',';
    appendFixed(out, alpha[i], 6);
    out += ']';
  }
  s.first = false;
  if (!any) return;  // nothing moved: no line
  out += "]}\n";
  s.write(out);
}

void RecordingWriter::event(const RecordedEvent& e) {
  Impl& s = *impl_;
  if (s.finished) throw std::logic_error("RecordingWriter::event after finish()");
  std::string out = "{\"t\":";
  appendFixed(out, e.t, 9);
  out += ",\"event\":" + jsonString(e.type);
  for (const auto& [key, value] : {std::pair{"active", &e.active}, std::pair{"passive", &e.passive},
                                   std::pair{"face", &e.face}, std::pair{"module", &e.module}})
    if (!value->empty()) out += std::string(",\"") + key + "\":" + jsonString(*value);
  if (e.type == "dock" || e.type == "dock_failed" || e.orientation != 0)
    out += ",\"orientation\":" + std::to_string(e.orientation);
  if (!e.detail.empty()) out += ",\"detail\":" + jsonString(e.detail);
  out += "}\n";
  s.write(out);
}

void RecordingWriter::finish(double t, const std::string& end_json) {
  Impl& s = *impl_;
  if (s.finished) throw std::logic_error("RecordingWriter::finish called twice");
  OrderedJson end = OrderedJson::parse(end_json, nullptr, false);
  if (end.is_discarded() || !end.is_object())
    throw std::invalid_argument("RecordingWriter::finish: the end is not a JSON object: " + end_json.substr(0, 80));
  std::string out = "{\"t\":";
  appendFixed(out, t, 9);
  out += ",\"end\":" + end.dump(-1, ' ', false, Json::error_handler_t::replace) + "}\n";
  s.write(out);
  s.finished = true;
  const int closed = std::fclose(s.file);
  s.file = nullptr;
  if (closed != 0) throw InputError(s.part, 0, std::string("cannot write the recording: ") + std::strerror(errno));
  std::error_code ec;
  std::filesystem::rename(s.part, s.path, ec);
  if (ec) throw InputError(s.path, 0, "cannot move the recording into place: " + ec.message());
}

std::uint64_t RecordingWriter::bytesWritten() const { return impl_->bytes; }

// ---------------------------------------------------------------------------------------------- reader

namespace {

const std::set<std::string> kEventTypes = {"dock", "undock", "dock_failed", "switch", "ir", "death", "replan", "stall"};

struct LineReader {
  const std::string& path;
  int line = 0;

  [[noreturn]] void fail(const std::string& message) const { throw InputError(path, line, message); }

  const Json& require(const Json& j, const char* key, const char* what) const {
    const auto it = j.find(key);
    if (it == j.end()) fail(std::string(what) + ": missing key '" + key + "'");
    return *it;
  }
  double number(const Json& j, const std::string& what) const {
    if (!j.is_number()) fail(what + ": expected a number, got " + messageValue(j.dump()));
    const double v = j.get<double>();
    if (!std::isfinite(v)) fail(what + ": expected a finite number");
    return v;
  }
  std::string text(const Json& j, const std::string& what) const {
    if (!j.is_string()) fail(what + ": expected a string, got " + messageValue(j.dump()));
    return j.get<std::string>();
  }
  long long integer(const Json& j, const std::string& what) const {
    if (j.is_number_unsigned() && j.get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<long long>::max()))
      fail(what + ": expected an integer below 2^63, got " + messageValue(j.dump()));  // get<long long> would wrap
    if (j.is_number_integer()) return j.get<long long>();
    if (j.is_number_float()) {
      const double v = j.get<double>();
      if (std::isfinite(v) && v == std::floor(v) && std::abs(v) < 9e15) return static_cast<long long>(v);
    }
    fail(what + ": expected an integer, got " + messageValue(j.dump()));
  }
  /// An integer in [lo, hi] (an int field: a larger value is refused, never truncated).
  int integerIn(const Json& j, const std::string& what, long long lo, long long hi) const {
    const long long v = integer(j, what);
    if (v < lo || v > hi)
      fail(what + ": expected an integer in " + std::to_string(lo) + ".." + std::to_string(hi) + ", got " +
           messageValue(j.dump()));
    return static_cast<int>(v);
  }
};

constexpr long long kIntMax = std::numeric_limits<int>::max();

// The header's scene without the scene reader's YAML pass (yaml-cpp needs seconds for the scene of 30 000
// modules): built from the JSON directly when it has exactly the shape sceneToJson writes, then validated
// by finalizeScene as parseScene would. Anything else (another shape, a name parseScene would refuse) gives
// nothing, and the caller reads it with parseScene, which names the problem.
std::optional<planner::Scene> sceneFromJson(const Json& j, const std::string& source,
                                            const std::shared_ptr<const ModuleSpec>& spec) {
  auto keysIn = [](const Json& o, std::initializer_list<const char*> keys) {
    if (!o.is_object()) return false;
    for (const auto& kv : o.items()) {
      bool ok = false;
      for (const char* k : keys) ok = ok || kv.key() == k;
      if (!ok) return false;
    }
    return true;
  };
  auto numbers = [](const Json& a, size_t n, double* out) {
    if (!a.is_array() || a.size() != n) return false;
    for (size_t i = 0; i < n; ++i) {
      if (!a[i].is_number()) return false;
      out[i] = a[i].get<double>();
    }
    return true;
  };
  auto name = [](const Json& v, std::string& out) {
    if (!v.is_string()) return false;
    out = v.get<std::string>();
    return !out.empty() && !nameProblem(out);
  };
  if (!keysIn(j, {"name", "floor", "obstacles", "assemblies"})) return std::nullopt;
  planner::Scene s;
  s.source = source;
  s.spec = spec;
  if (j.contains("name")) {
    if (!name(j["name"], s.name)) return std::nullopt;
  } else {  // as parseScene names a scene without a name
    const std::string stem = std::filesystem::path(source).stem().string();
    s.name = stem.empty() ? "scene" : nameProblem(stem) ? printable(stem) : stem;
  }
  if (j.contains("floor")) {
    double size[2];
    if (!keysIn(j["floor"], {"size"}) || !j["floor"].contains("size") || !numbers(j["floor"]["size"], 2, size))
      return std::nullopt;
    s.floor.size_x = size[0];
    s.floor.size_y = size[1];
  }
  if (j.contains("obstacles")) {
    if (!j["obstacles"].is_array()) return std::nullopt;
    for (const Json& o : j["obstacles"]) {
      planner::Obstacle ob;
      double c[3], z[3];
      if (!keysIn(o, {"name", "center", "size", "yaw"}) || !o.contains("name") || !name(o["name"], ob.name) ||
          !o.contains("center") || !numbers(o["center"], 3, c) || !o.contains("size") || !numbers(o["size"], 3, z) ||
          !o.contains("yaw") || !o["yaw"].is_number())
        return std::nullopt;
      ob.center = Eigen::Vector3d(c[0], c[1], c[2]);
      ob.size = Eigen::Vector3d(z[0], z[1], z[2]);
      ob.yaw = o["yaw"].get<double>();
      s.obstacles.push_back(ob);
    }
  }
  if (!j.contains("assemblies") || !j["assemblies"].is_array()) return std::nullopt;
  for (const Json& e : j["assemblies"]) {
    if (!keysIn(e, {"assembly", "pose", "joints"}) || !e.contains("assembly") || !e.contains("pose") ||
        !e.contains("joints"))
      return std::nullopt;
    const Json& a = e["assembly"];
    if (!keysIn(a, {"name", "modules", "base", "base_pose", "connections"}) || !a.contains("modules") ||
        !a["modules"].is_array() || a["modules"].empty() || !a.contains("base") || !a.contains("base_pose") ||
        !a.contains("connections") || !a["connections"].is_array())
      return std::nullopt;
    planner::PlacedAssembly pa;
    Assembly& as = pa.assembly;
    as.source = source;
    as.spec = spec;
    if (!a.contains("name") || !name(a["name"], as.name)) return std::nullopt;
    std::map<std::string, int> index;
    for (const Json& id : a["modules"]) {
      std::string text;
      if (!name(id, text) || !index.emplace(text, as.size()).second) return std::nullopt;
      as.ids.push_back(text);
    }
    std::string base;
    if (!name(a["base"], base) || !index.count(base)) return std::nullopt;
    as.base = index[base];
    double xyz[3], rpy[3];
    if (!keysIn(a["base_pose"], {"xyz", "rpy"}) || !a["base_pose"].contains("xyz") || !a["base_pose"].contains("rpy") ||
        !numbers(a["base_pose"]["xyz"], 3, xyz) || !numbers(a["base_pose"]["rpy"], 3, rpy))
      return std::nullopt;
    as.T_world_base = poseFromXyzRpy(Eigen::Vector3d(xyz[0], xyz[1], xyz[2]), Eigen::Vector3d(rpy[0], rpy[1], rpy[2]));
    for (const Json& c : a["connections"]) {
      std::string active, passive, face;
      if (!keysIn(c, {"active", "passive", "face", "orientation"}) || !c.contains("active") || !c.contains("passive") ||
          !c.contains("face") || !c.contains("orientation") || !name(c["active"], active) ||
          !name(c["passive"], passive) || !name(c["face"], face) || !c["orientation"].is_number_integer() ||
          !index.count(active) || !index.count(passive))
        return std::nullopt;
      const Json& n = c["orientation"];
      // Outside int (get<int> would truncate it): parseScene names the value.
      if (n.is_number_unsigned() ? n.get<std::uint64_t>() > static_cast<std::uint64_t>(kIntMax)
                                 : (n.get<long long>() < std::numeric_limits<int>::min() || n.get<long long>() > kIntMax))
        return std::nullopt;
      Connection con;
      con.active = index[active];
      con.passive = index[passive];
      con.face = spec->faceIndex(face);
      con.orientation = n.get<int>();
      if (con.face < 0 || spec->face(con.face).role != FaceRole::Passive || con.active == con.passive) return std::nullopt;
      as.connections.push_back(con);
    }
    double pose[3];
    const Json& p = e["pose"];
    if (!keysIn(p, {"x", "y", "yaw"}) || !p.contains("x") || !p.contains("y") || !p.contains("yaw")) return std::nullopt;
    if (!numbers(Json::array({p["x"], p["y"], p["yaw"]}), 3, pose)) return std::nullopt;
    pa.x = pose[0];
    pa.y = pose[1];
    pa.yaw = pose[2];
    if (!e["joints"].is_array() || e["joints"].size() != as.ids.size()) return std::nullopt;
    pa.alpha.resize(static_cast<Eigen::Index>(as.ids.size()));
    for (size_t i = 0; i < as.ids.size(); ++i) {
      if (!e["joints"][i].is_number()) return std::nullopt;
      pa.alpha[static_cast<Eigen::Index>(i)] = e["joints"][i].get<double>();
    }
    try {
      finalizeAssembly(as);
    } catch (const InputError&) {
      return std::nullopt;
    }
    s.assemblies.push_back(std::move(pa));
  }
  if (s.assemblies.empty()) return std::nullopt;
  planner::finalizeScene(s);  // the scene's own checks; its InputErrors stand
  return s;
}

}  // namespace

Recording readRecording(const std::string& path) {
  namespace fs = std::filesystem;
  if (path.empty()) throw InputError("expected the path of a recording, got an empty one");
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw InputError(path, 0, "cannot read the recording: " + (ec ? ec.message() : "No such file"));
  if (fs::is_directory(st)) throw InputError(path, 0, "is a directory, expected a recording");
  if (!fs::is_regular_file(st)) throw InputError(path, 0, "is not a regular file, expected a recording");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, std::string("cannot read the recording: ") + std::strerror(errno));

  Recording rec;
  rec.source = path;
  LineReader r{path};
  std::string text;
  size_t n = 0;
  std::map<std::string, int> index;  // module id -> index
  bool have_end = false;
  bool first_frame = true;
  double last_t = 0;
  std::vector<char> in_frame;
  while (std::getline(in, text)) {
    ++r.line;
    const bool complete_line = !in.eof();  // getline stopped at a newline
    if (have_end) {
      if (text.empty() && !complete_line) break;
      r.fail("a line after the end line");
    }
    Json j = Json::parse(text, nullptr, false);
    if (j.is_discarded() || !j.is_object()) {
      if (!complete_line) r.fail("truncated: the last line is incomplete (the run did not finish writing)");
      if (r.line == 1) r.fail("not an m2r recording: the first line is not a JSON object");
      r.fail("malformed line: not a JSON object: " + messageValue(text));
    }
    if (r.line == 1) {
      const auto f = j.find("format");
      if (f == j.end() || !f->is_string() || f->get<std::string>() != "m2r-recording")
        r.fail("not an m2r recording: the header has no \"format\":\"m2r-recording\"");
      const Json& v = r.require(j, "version", "header");
      if (!v.is_number_integer() || v.get<long long>() != 1)
        r.fail("unknown recording version " + messageValue(v.dump()) + " (this m2r reads version 1)");
      RecordingHeader& h = rec.header;
      h.physics = r.text(r.require(j, "physics", "header"), "header.physics");
      const Json& seed = r.require(j, "seed", "header");
      if (!seed.is_number_unsigned() && !(seed.is_number_integer() && seed.get<long long>() >= 0))
        r.fail("header.seed: expected an integer >= 0, got " + messageValue(seed.dump()));
      h.seed = seed.get<std::uint64_t>();
      h.time_step = r.number(r.require(j, "time_step", "header"), "header.time_step");
      h.record_period = r.number(r.require(j, "record_period", "header"), "header.record_period");
      if (!(h.time_step > 0)) r.fail("header.time_step: expected a positive number");
      if (!(h.record_period > 0)) r.fail("header.record_period: expected a positive number");
      const Json& mods = r.require(j, "modules", "header");
      if (!mods.is_array()) r.fail("header.modules: expected a list of module ids");
      for (const Json& m : mods) {
        h.modules.push_back(r.text(m, "header.modules"));
        if (!index.emplace(h.modules.back(), static_cast<int>(index.size())).second)
          r.fail("header.modules: module id '" + messageValue(h.modules.back()) + "' given twice");
      }
      n = h.modules.size();
      planner::SceneLoadOptions opt;
      if (const auto m = j.find("module"); m != j.end()) {
        h.module_yaml = r.text(*m, "header.module");
        try {
          opt.default_spec = std::make_shared<const ModuleSpec>(parseModuleSpec(h.module_yaml, path + " (header.module)"));
        } catch (const InputError& e) {
          r.fail(std::string("header.module: ") + e.what());
        }
      }
      const Json& scene = r.require(j, "scene", "header");
      if (!scene.is_object()) r.fail("header.scene: expected a scene object");
      try {
        const std::shared_ptr<const ModuleSpec> spec =
            opt.default_spec ? opt.default_spec : planner::builtinSpecPtr();
        std::optional<planner::Scene> fast = sceneFromJson(scene, path, spec);
        h.scene = fast ? std::move(*fast) : planner::parseScene(scene.dump(), path, opt);
      } catch (const InputError& e) {
        if (e.line() > 0) throw;
        r.fail(std::string("header.scene: ") + e.what());
      }
      const planner::WorldState world = planner::worldFromScene(h.scene);
      bool same = world.size() == static_cast<int>(n);
      for (size_t i = 0; same && i < n; ++i) same = world.modules[i].id == h.modules[i];
      if (!same) r.fail("header.modules: the ids are not the scene's modules in scene order");
      in_frame.assign(n, 0);
      continue;
    }
    const double t = r.number(r.require(j, "t", "line"), "t");
    if (t < last_t) r.fail("time goes backwards: t " + formatNumber(t) + " after " + formatNumber(last_t));
    last_t = t;
    if (const auto e = j.find("end"); e != j.end()) {
      if (!e->is_object()) r.fail("end: expected an object");
      const Json& m = r.require(*e, "modules", "end");
      rec.end.modules = r.integerIn(m, "end.modules", 0, kIntMax);
      if (const auto c = e->find("completed"); c != e->end()) {
        if (!c->is_boolean()) r.fail("end.completed: expected true or false");
        rec.end.completed = c->get<bool>();
      }
      // The end object as written, keys in their order (the json type above sorts them).
      rec.end.json = OrderedJson::parse(text).at("end").dump(-1, ' ', false, Json::error_handler_t::replace);
      have_end = true;
      continue;
    }
    if (const auto m = j.find("m"); m != j.end()) {
      if (!m->is_array()) r.fail("m: expected a list of samples");
      RecordedFrame f;
      f.t = t;
      f.line = r.line;
      f.samples.reserve(m->size());
      for (const Json& a : *m) {
        if (!a.is_array() || a.size() != 9) r.fail("m: expected samples [i, x, y, z, qw, qx, qy, qz, alpha]");
        const long long i = r.integer(a[0], "m: module index");
        if (i < 0 || i >= static_cast<long long>(n))
          r.fail("m: module index " + std::to_string(i) + " out of range (the recording has " + std::to_string(n) +
                 " modules)");
        if (in_frame[static_cast<size_t>(i)]) r.fail("m: module index " + std::to_string(i) + " twice in one frame");
        in_frame[static_cast<size_t>(i)] = 1;
        double v[8];
        for (int k = 0; k < 8; ++k) v[k] = r.number(a[static_cast<size_t>(k + 1)], "m: sample of module " + std::to_string(i));
        Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
        if (std::abs(q.norm() - 1.0) > 1e-5)
          r.fail("m: the quaternion of module " + std::to_string(i) + " has norm " + formatNumber(q.norm(), 7) +
                 ", expected 1");
        ModuleSample s;
        s.module = static_cast<int>(i);
        s.T_world_module.linear() = q.normalized().toRotationMatrix();
        s.T_world_module.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
        s.alpha = v[7];
        f.samples.push_back(s);
      }
      for (const ModuleSample& s : f.samples) in_frame[static_cast<size_t>(s.module)] = 0;
      if (first_frame && f.samples.size() != n)
        r.fail("the first frame lists " + std::to_string(f.samples.size()) + " of the " + std::to_string(n) +
               " modules (it must list every module)");
      first_frame = false;
      rec.frames.push_back(std::move(f));
      continue;
    }
    if (const auto ev = j.find("event"); ev != j.end()) {
      RecordedEvent e;
      e.t = t;
      e.line = r.line;
      e.type = r.text(*ev, "event");
      if (!kEventTypes.count(e.type)) r.fail("unknown event '" + messageValue(e.type) + "'");
      auto id = [&](const char* key, bool required, std::string& out) {
        const auto it = j.find(key);
        if (it == j.end()) {
          if (required) r.fail(e.type + ": missing key '" + key + "'");
          return;
        }
        out = r.text(*it, e.type + "." + key);
        if (!index.count(out)) r.fail(e.type + "." + key + ": unknown module '" + messageValue(out) + "'");
      };
      const bool dock_kind = e.type == "dock" || e.type == "undock" || e.type == "dock_failed";
      id("active", dock_kind, e.active);
      id("passive", e.type == "dock", e.passive);
      id("module", e.type == "switch" || e.type == "ir" || e.type == "death" || e.type == "stall", e.module);
      if (const auto it = j.find("face"); it != j.end()) {
        e.face = r.text(*it, e.type + ".face");
        const int fi = rec.header.scene.spec->faceIndex(e.face);
        if (fi < 0 || rec.header.scene.spec->face(fi).role != FaceRole::Passive)
          r.fail(e.type + ".face: '" + messageValue(e.face) + "' is not a passive face of the module type");
      } else if (e.type == "dock") {
        r.fail("dock: missing key 'face'");
      }
      if (const auto it = j.find("orientation"); it != j.end())
        e.orientation = r.integerIn(*it, e.type + ".orientation", 0, kIntMax);
      else if (e.type == "dock")
        r.fail("dock: missing key 'orientation'");
      if (const auto it = j.find("detail"); it != j.end()) e.detail = r.text(*it, e.type + ".detail");
      rec.events.push_back(std::move(e));
      continue;
    }
    r.fail("malformed line: neither a frame (\"m\"), an event (\"event\") nor the end (\"end\")");
  }
  if (r.line == 0) throw InputError(path, 0, "truncated: the file is empty (not an m2r recording)");
  if (!have_end) throw InputError(path, r.line, "truncated: no end line (the run did not finish writing)");
  return rec;
}

// ---------------------------------------------------------------------------------------------- cursor

RecordingCursor::RecordingCursor(const Recording& recording) : recording_(&recording) {
  const planner::WorldState world = planner::worldFromScene(recording.header.scene);
  const size_t n = recording.header.modules.size();
  T_world_module.assign(n, Eigen::Isometry3d::Identity());
  alpha.assign(n, 0.0);
  for (size_t i = 0; i < n && i < world.modules.size(); ++i) {
    T_world_module[i] = world.modules[i].T_world_module;
    alpha[i] = world.modules[i].alpha;
  }
}

void RecordingCursor::advanceTo(std::size_t frame) {
  const auto& frames = recording_->frames;
  for (; next <= frame && next < frames.size(); ++next)
    for (const ModuleSample& s : frames[next].samples) {
      T_world_module[static_cast<size_t>(s.module)] = s.T_world_module;
      alpha[static_cast<size_t>(s.module)] = s.alpha;
    }
}

}  // namespace m2r::swarm
