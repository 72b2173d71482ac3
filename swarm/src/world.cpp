// World files (world.hpp, docs/world-format.md): a scene in the planner's schema plus the simulation
// settings, sensor noise, faults and a goal. The scene part is read by the planner's own scene reader
// (parseScene with the world's keys as extra_keys), so that every scene rule and message holds here too.
#include "m2r/swarm/world.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <map>
#include <numeric>
#include <set>
#include <string_view>
#include <yaml-cpp/yaml.h>

#include "assembly_node.hpp"  // topology/src: the assembly schema from a parsed node
#include "m2r/planner/builtin_spec.hpp"
#include "m2r/swarm/sensors.hpp"
#include "m2r/topology/input_file.hpp"
#include "m2r/topology/text.hpp"
#include "yaml_reader.hpp"  // topology/src: checked YAML access with file and line

namespace m2r::swarm {

const char* toString(Behaviour behaviour) {
  switch (behaviour) {
    case Behaviour::Idle: return "idle";
    case Behaviour::Wander: return "wander";
  }
  return "?";
}

namespace {

using detail::YamlReader;

const std::vector<std::string> kWorldKeys = {"simulation", "noise", "faults", "goal"};

// Limits of the settings (docs/world-format.md, "Keys").
constexpr double kMaxTimeStep = 0.1;     // s
constexpr double kMaxRecordRate = 1000;  // Hz

// The text of `node` alone, at its own line and column: every byte of `text` outside the node's extent
// becomes a blank (newlines kept), so that a reader of the result names the world file's lines. A flow node
// ends at its matching bracket; a block node at the next key (of any of `maps`, its enclosing mappings)
// that starts after it.
std::string nodeText(const std::string& text, const YAML::Node& node, const std::vector<YAML::Node>& maps) {
  const int mark = node.Mark().pos;
  if (mark < 0 || static_cast<size_t>(mark) >= text.size()) return text;
  const size_t begin = static_cast<size_t>(mark);
  size_t end = text.size();
  if (text[begin] == '{' || text[begin] == '[') {
    int depth = 0;
    char quote = 0;
    for (size_t i = begin; i < text.size(); ++i) {
      const char c = text[i];
      if (quote) {
        if (quote == '"' && c == '\\') ++i;
        else if (c == quote) quote = 0;
        continue;
      }
      if (c == '"' || c == '\'') quote = c;
      else if (c == '{' || c == '[') ++depth;
      else if ((c == '}' || c == ']') && --depth == 0) {
        end = i + 1;
        break;
      }
    }
  } else {
    for (const YAML::Node& m : maps)
      for (const auto& kv : m) {
        const int p = kv.first.Mark().pos;
        if (p > mark) end = std::min(end, static_cast<size_t>(p));
      }
  }
  std::string out = text;
  for (size_t i = 0; i < out.size(); ++i)
    if ((i < begin || i >= end) && out[i] != '\n') out[i] = ' ';
  return out;
}

std::uint64_t toSeed(const YamlReader& r, const YAML::Node& n, const std::string& what) {
  if (!n.IsScalar()) r.fail(n, what + ": expected an integer in [0, 2^64), got " + YamlReader::describe(n));
  const std::string& s = n.Scalar();
  std::uint64_t v = 0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || p != s.data() + s.size() || !std::isdigit(static_cast<unsigned char>(s[0])))
    r.fail(n, what + ": expected an integer in [0, 2^64), got " + YamlReader::describe(n));
  return v;
}

double inRange(const YamlReader& r, const YAML::Node& n, const std::string& what, double lo, bool lo_open, double hi) {
  const double v = r.toDouble(n, what);
  if (!((lo_open ? v > lo : v >= lo) && v <= hi))
    r.fail(n, what + ": expected a number in " + (lo_open ? "(" : "[") + formatNumber(lo) + ", " + formatNumber(hi) +
                  "], got " + YamlReader::describe(n));
  return v;
}

Behaviour toBehaviour(const YamlReader& r, const YAML::Node& n, const std::string& what) {
  if (n.IsScalar() && n.Scalar() == "idle") return Behaviour::Idle;
  if (n.IsScalar() && n.Scalar() == "wander") return Behaviour::Wander;
  r.fail(n, what + ": expected idle or wander, got " + YamlReader::describe(n));
}

void readSimulation(const YamlReader& r, const YAML::Node& n, SimSettings& s) {
  r.checkKeys(n, "simulation", {"time_step", "seed", "duration", "record_rate", "behaviour"});
  if (n["time_step"].IsDefined()) s.time_step = inRange(r, n["time_step"], "simulation.time_step", 0, true, kMaxTimeStep);
  if (n["seed"].IsDefined()) s.seed = toSeed(r, n["seed"], "simulation.seed");
  if (n["duration"].IsDefined()) s.duration = inRange(r, n["duration"], "simulation.duration", 0, true, kMaxSimDuration);
  if (n["record_rate"].IsDefined())
    s.record_rate = inRange(r, n["record_rate"], "simulation.record_rate", 0, true, kMaxRecordRate);
  if (n["behaviour"].IsDefined()) s.behaviour = toBehaviour(r, n["behaviour"], "simulation.behaviour");
}

void readNoise(const YamlReader& r, const YAML::Node& n, NoiseSettings& s) {
  r.checkKeys(n, "noise", {"ultrasonic", "infrared_bearing", "infrared_intensity"});
  if (n["ultrasonic"].IsDefined()) s.ultrasonic = r.nonNegative(n["ultrasonic"], "noise.ultrasonic");
  if (n["infrared_bearing"].IsDefined()) s.infrared_bearing = r.nonNegative(n["infrared_bearing"], "noise.infrared_bearing");
  if (n["infrared_intensity"].IsDefined())
    s.infrared_intensity = r.nonNegative(n["infrared_intensity"], "noise.infrared_intensity");
}

void readFaults(const YamlReader& r, const YAML::Node& n, const planner::Scene& scene, FaultSettings& f) {
  r.checkKeys(n, "faults", {"dock_failure", "sensor_dropout", "deaths"});
  if (n["dock_failure"].IsDefined()) f.dock_failure = inRange(r, n["dock_failure"], "faults.dock_failure", 0, false, 1);
  if (n["sensor_dropout"].IsDefined())
    f.sensor_dropout = inRange(r, n["sensor_dropout"], "faults.sensor_dropout", 0, false, 1);
  if (!n["deaths"].IsDefined() || n["deaths"].IsNull()) return;
  const YAML::Node list = n["deaths"];
  if (!list.IsSequence()) r.fail(list, "faults.deaths: expected a list of {module, time}, got " + YamlReader::describe(list));
  std::map<std::string, int> seen;
  for (size_t k = 0; k < list.size(); ++k) {
    const std::string what = "faults.deaths[" + std::to_string(k) + "]";
    const YAML::Node e = list[k];
    r.checkKeys(e, what, {"module", "time"});
    ModuleDeath d;
    d.line = YamlReader::lineOf(e);
    d.module = r.toString(r.require(e, "module", what), what + ".module");
    if (scene.find(d.module).first < 0)
      r.fail(e["module"], what + ".module: unknown module id '" + messageValue(d.module) + "' (not in the scene)");
    if (const auto [it, inserted] = seen.emplace(d.module, d.line); !inserted)
      r.fail(e["module"], what + ".module: module '" + messageValue(d.module) + "' already dies (line " +
                              std::to_string(it->second) + ")");
    d.time = inRange(r, r.require(e, "time", what), what + ".time", 0, false, kMaxSimDuration);
    f.deaths.push_back(d);
  }
}

planner::SceneLoadOptions goalOptions(const planner::Scene& scene) {
  planner::SceneLoadOptions o;
  o.default_spec = scene.spec;
  return o;
}

// An InputError from the inline goal's text, with "what: " before its message (its file and line kept).
[[noreturn]] void rethrowInGoal(const YamlReader& r, const YAML::Node& n, const std::string& what, const InputError& e) {
  std::string message = e.what();
  const std::string prefix = e.file() + ":" + (e.line() > 0 ? std::to_string(e.line()) + ":" : std::string()) + " ";
  if (!e.file().empty() && message.rfind(prefix, 0) == 0) message = message.substr(prefix.size());
  if (e.line() > 0) throw InputError(e.file(), e.line(), what + ": " + message);
  r.fail(n, what + ": " + message);
}

// An InputError from a goal file, named at the world's `goal` line (as a scene names a bad assembly file).
[[noreturn]] void failInGoal(const YamlReader& r, const YAML::Node& n, const std::string& what, const InputError& e) {
  r.fail(n, what + ": " + e.what());
}

void checkGoalSpec(const YamlReader& r, const YAML::Node& n, const std::string& what, const ModuleSpec& goal_spec,
                   const planner::Scene& scene) {
  if (!planner::sameModuleFile(goal_spec, *scene.spec))
    r.fail(n, what + ": module type '" + messageValue(goal_spec.name) + "' from '" + messageValue(goal_spec.source) +
                  "', but the world's modules are '" + messageValue(scene.spec->name) + "' from '" +
                  messageValue(scene.spec->source) + "'");
}

void readCopies(const YamlReader& r, const YAML::Node& n, const planner::Scene& scene, GoalSpec& g) {
  r.checkKeys(n, "goal", {"assembly", "count"});
  const YAML::Node a = r.require(n, "assembly", "goal");
  AssemblyLoadOptions aopt;
  aopt.default_spec = scene.spec;
  if (a.IsScalar()) {
    std::filesystem::path p = r.toString(a, "goal.assembly");
    if (p.is_relative()) p = std::filesystem::path(r.source()).parent_path() / p;
    try {
      g.assembly = loadAssembly(p.string(), aopt);
    } catch (const InputError& e) {
      failInGoal(r, a, "goal.assembly", e);
    }
    g.source = p.string();
  } else {
    std::string name = "goal";
    if (a.IsMap() && a["modules"].IsDefined() && a["modules"].IsSequence() && a["modules"].size() > 0 &&
        a["modules"][0].IsScalar() && !nameProblem(a["modules"][0].Scalar()))
      name = a["modules"][0].Scalar();
    try {
      g.assembly = detail::parseAssemblyNode(r, a, name, aopt);
    } catch (const InputError& e) {
      rethrowInGoal(r, a, "goal.assembly", e);
    }
    g.source = r.source();
  }
  checkGoalSpec(r, a, "goal.assembly", *g.assembly.spec, scene);
  g.assembly.spec = scene.spec;
  if (g.assembly.support == AssemblySupport::Base)
    r.fail(a, "goal.assembly: support: base (held by its base module) cannot be a goal: the simulated assemblies "
              "rest on the floor");
  const int size = g.assembly.size();
  const int n_modules = scene.moduleCount();
  if (n["count"].IsDefined()) {
    const long c = r.toInt(n["count"], "goal.count");
    if (c < 1) r.fail(n["count"], "goal.count: expected an integer >= 1, got " + YamlReader::describe(n["count"]));
    if (c > n_modules / size)
      r.fail(n["count"], "goal.count: " + std::to_string(c) + (c == 1 ? " copy" : " copies") + " of the " + std::to_string(size) +
                             "-module assembly '" + messageValue(g.assembly.name) + (c == 1 ? "' needs " : "' need ") +
                             std::to_string(static_cast<long long>(c) * size) + " modules, but the scene has " +
                             std::to_string(n_modules));
    g.count = static_cast<int>(c);
  } else {
    g.count = n_modules / size;
    if (g.count < 1)
      r.fail(a, "goal.assembly: the assembly '" + messageValue(g.assembly.name) + "' has " + std::to_string(size) +
                    " modules, more than the scene's " + std::to_string(n_modules));
  }
  g.kind = GoalSpec::Kind::Copies;
}

void readGoal(const YamlReader& r, const std::string& text, const YAML::Node& root, const planner::Scene& scene,
              GoalSpec& g) {
  const YAML::Node n = root["goal"];
  g.line = YamlReader::lineOf(n);
  if (n.IsNull()) return;  // `goal:` with nothing: no goal
  if (n.IsScalar()) {
    std::filesystem::path p = r.toString(n, "goal");
    if (p.is_relative()) p = std::filesystem::path(r.source()).parent_path() / p;
    try {
      g.scene = planner::loadSceneOrAssembly(p.string(), goalOptions(scene));
    } catch (const InputError& e) {
      failInGoal(r, n, "goal", e);
    }
    g.source = p.string();
    g.kind = GoalSpec::Kind::Scene;
  } else if (n.IsMap() && n["assemblies"].IsDefined()) {
    try {
      g.scene = planner::parseScene(nodeText(text, n, {root}), r.source(), goalOptions(scene));
    } catch (const InputError& e) {
      rethrowInGoal(r, n, "goal", e);
    }
    g.source = r.source();
    g.kind = GoalSpec::Kind::Scene;
  } else if (n.IsMap() && n["assembly"].IsDefined()) {
    readCopies(r, n, scene, g);
    return;
  } else {
    r.fail(n, "goal: expected a scene or assembly file, an inline scene (a mapping with 'assemblies') or "
              "{assembly: FILE or inline, count: K}, got " + YamlReader::describe(n));
  }
  checkGoalSpec(r, n, "goal", *g.scene.spec, scene);
  if (g.scene.moduleCount() != scene.moduleCount())
    r.fail(n, "goal: the goal has " + std::to_string(g.scene.moduleCount()) + " modules, the world's scene " +
                  std::to_string(scene.moduleCount()) +
                  " (a goal scene uses every module; {assembly: A, count: K} builds copies from some of them)");
}

// The world's own sections of a block-style world file, every other byte a blank (newlines kept, so lines,
// columns and offsets stay those of the file): the scene part, read already by the scene reader, is not
// parsed a second time (yaml-cpp takes seconds for 30 000 modules). Returns the text unchanged when it is not
// plainly a block mapping whose top-level keys each start a line (flow style, JSON, complex keys, a line
// this scan cannot place): then the whole text is parsed.
std::string worldSections(const std::string& text) {
  static const std::vector<std::string> kSceneKeys = {"name", "module", "floor", "obstacles", "assemblies"};
  std::string out(text.size(), ' ');
  bool keep = false, seen_content = false;
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    const std::string_view line(text.data() + start, end - start);
    const char c = line.empty() ? ' ' : line[0];
    if (c == '{' || c == '[') return text;  // a flow mapping (JSON): parse it all
    const size_t first = line.find_first_not_of(" \t\r");
    if (!seen_content && first != std::string_view::npos && line[first] != '#') {
      seen_content = true;
      if (first > 0) return text;  // an indented top-level mapping: its keys do not start lines
    }
    if (c != ' ' && c != '\t' && c != '\r' && c != '#' && !(c == '-' && (line.size() == 1 || line[1] == ' '))) {
      // A line at column 0 that is no comment and no entry of a block sequence: a top-level key, or give up.
      std::string key;
      size_t i = 0;
      if (c == '"' || c == '\'') {
        const size_t close = line.find(c, 1);
        if (close == std::string_view::npos) return text;
        key = std::string(line.substr(1, close - 1));
        i = close + 1;
      } else {
        while (i < line.size() && (std::isalnum(static_cast<unsigned char>(line[i])) || line[i] == '_')) ++i;
        key = std::string(line.substr(0, i));
      }
      while (i < line.size() && line[i] == ' ') ++i;
      if (key.empty() || i >= line.size() || line[i] != ':' ||
          (i + 1 < line.size() && line[i + 1] != ' ' && line[i + 1] != '\r'))
        return text;
      const bool world = std::find(kWorldKeys.begin(), kWorldKeys.end(), key) != kWorldKeys.end();
      const bool scene = std::find(kSceneKeys.begin(), kSceneKeys.end(), key) != kSceneKeys.end();
      if (!world && !scene) return text;
      keep = world;
    }
    if (keep) std::copy(line.begin(), line.end(), out.begin() + static_cast<std::ptrdiff_t>(start));
    if (end < text.size()) out[end] = '\n';
    start = end + 1;
  }
  return out;
}

}  // namespace

bool isWorldText(const std::string& text) {
  // As planner::isSceneText, in one parse: without the words (or an escape that could spell them) no keys.
  if (text.find('\\') == std::string::npos) {
    if (text.find("assemblies") == std::string::npos) return false;
    bool any = false;
    for (const std::string& k : kWorldKeys) any = any || text.find(k) != std::string::npos;
    if (!any) return false;
  }
  try {
    const YAML::Node root = YAML::Load(text);
    if (!root.IsMap() || !root["assemblies"].IsDefined()) return false;
    for (const std::string& k : kWorldKeys)
      if (root[k].IsDefined()) return true;
  } catch (const YAML::Exception&) {
  }
  return false;
}

World parseWorld(const std::string& text, const std::string& source, const planner::SceneLoadOptions& options) {
  planner::SceneLoadOptions sopt = options;
  sopt.extra_keys.insert(sopt.extra_keys.end(), kWorldKeys.begin(), kWorldKeys.end());
  World w;
  w.source = source;
  w.scene = planner::parseScene(text, source, sopt);
  if (w.scene.spec && w.scene.spec != options.default_spec && w.scene.spec.get() != &defaultModuleSpec())
    w.module_yaml = readInputFile(w.scene.spec->source, "module file", kMaxYamlFileBytes);  // just parsed from it
  const YamlReader r(source);
  std::string sections = worldSections(text);
  if (sections.find_first_not_of(" \t\r\n") == std::string::npos) return w;  // no world keys: the defaults
  YAML::Node root;
  try {
    root = YAML::Load(sections);
    if (!root.IsMap()) throw YAML::Exception(YAML::Mark::null_mark(), "not a mapping");
  } catch (const YAML::Exception&) {  // e.g. an alias of an anchor in the scene part: read the whole text
    sections = text;
    root = r.parse(text);
  }
  const std::string& text_read = sections;
  if (root["simulation"].IsDefined() && !root["simulation"].IsNull()) readSimulation(r, root["simulation"], w.simulation);
  if (root["noise"].IsDefined() && !root["noise"].IsNull()) readNoise(r, root["noise"], w.noise);
  if (root["faults"].IsDefined() && !root["faults"].IsNull()) readFaults(r, root["faults"], w.scene, w.faults);
  if (root["goal"].IsDefined()) readGoal(r, text_read, root, w.scene, w.goal);
  return w;
}

World loadWorld(const std::string& path, const planner::SceneLoadOptions& options) {
  return parseWorld(readInputFile(path, "world file", kMaxYamlFileBytes), path, options);
}

// ---------------------------------------------------------------------------------------------- writing

namespace {

std::string indent(const std::string& text, const std::string& prefix) {
  std::string out;
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    if (end > start) out += prefix;
    out.append(text, start, end - start);
    out += '\n';
    start = end + 1;
  }
  return out;
}

}  // namespace

std::string worldToYaml(const World& w) {
  std::string out = planner::sceneToYaml(w.scene);
  auto num = [](double v) { return formatNumber(v + 0.0); };
  const SimSettings& s = w.simulation;
  out += "simulation: {time_step: " + num(s.time_step) + ", seed: " + std::to_string(s.seed) + ", duration: " +
         num(s.duration) + ", record_rate: " + num(s.record_rate) + ", behaviour: " + toString(s.behaviour) + "}\n";
  std::string noise;
  for (const auto& [key, v] : {std::pair{"ultrasonic", w.noise.ultrasonic},
                               std::pair{"infrared_bearing", w.noise.infrared_bearing},
                               std::pair{"infrared_intensity", w.noise.infrared_intensity}})
    if (v) noise += std::string(noise.empty() ? "" : ", ") + key + ": " + num(*v);
  if (!noise.empty()) out += "noise: {" + noise + "}\n";
  const FaultSettings& f = w.faults;
  out += "faults:\n  dock_failure: " + num(f.dock_failure) + "\n  sensor_dropout: " + num(f.sensor_dropout) + "\n";
  if (!f.deaths.empty()) {
    YAML::Emitter e;
    e << YAML::BeginSeq;
    for (const ModuleDeath& d : f.deaths)
      e << YAML::Flow << YAML::BeginMap << YAML::Key << "module" << YAML::Value << d.module << YAML::Key << "time"
        << YAML::Value << num(d.time) << YAML::EndMap;
    e << YAML::EndSeq;
    out += "  deaths:\n" + indent(e.c_str(), "    ");
  }
  switch (w.goal.kind) {
    case GoalSpec::Kind::None: break;
    case GoalSpec::Kind::Scene: out += "goal:\n" + indent(planner::sceneToYaml(w.goal.scene), "  "); break;
    case GoalSpec::Kind::Copies:
      out += "goal:\n  count: " + std::to_string(w.goal.count) + "\n  assembly:\n" +
             indent(assemblyToYaml(w.goal.assembly), "    ");
      break;
  }
  return out;
}

// ---------------------------------------------------------------------------------------------- random

namespace {

// Largest distance of a full-size box corner of an upright module at alpha = 0 from its frame origin, in
// the floor plane: the module's footprint lies in this circle at any yaw.
double footprintRadius(const ModuleSpec& spec) {
  double r = 0;
  for (int f = 0; f < 2; ++f)
    for (const Box& b : spec.frames[f].boxes)
      for (int c = 0; c < 4; ++c) {
        const Eigen::Vector2d p = b.center.head<2>() + Eigen::Vector2d((c & 1 ? 0.5 : -0.5) * b.size.x(),
                                                                       (c & 2 ? 0.5 : -0.5) * b.size.y());
        r = std::max(r, p.norm());
      }
  for (const WheelContact& w : spec.wheels.contacts) r = std::max(r, w.point.head<2>().norm());
  return r;
}

}  // namespace

World randomWorld(const RandomWorldOptions& o) {
  if (o.modules < 1 || o.modules > kMaxAssemblyModules)
    throw InputError("--random: expected 1 to " + std::to_string(kMaxAssemblyModules) + " modules, got " +
                     std::to_string(o.modules));
  if (!(std::isfinite(o.density) && o.density > 0))
    throw InputError("--density: expected a positive number of modules per m^2, got " + formatNumber(o.density));
  if (o.group < 0 || o.group > o.modules)
    throw InputError("--group: expected 0 (no goal) to the " + std::to_string(o.modules) + " modules, got " +
                     std::to_string(o.group));
  const std::shared_ptr<const ModuleSpec> spec = planner::builtinSpecPtr();
  const int n = o.modules;
  // A jittered grid: k x k cells on a square floor of n / density m^2, n of them chosen at random, each module
  // anywhere in its cell with its footprint circle inside it, so that no two footprints overlap.
  const double side = std::ceil(std::sqrt(n / o.density) * 1e3) / 1e3;  // m, rounded up to the millimetre
  const int k = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  const double cell = side / k;
  const double radius = footprintRadius(*spec) + 1e-4;
  if (cell < 2 * radius)
    throw InputError("--density: " + formatNumber(o.density) + " modules per m^2 leaves cells of " +
                     formatNumber(cell * 1e3, 1) + " mm for modules " + formatNumber(2 * radius * 1e3, 1) +
                     " mm across; at most " + formatNumber(1.0 / (4 * radius * radius) * n / (double(k) * k), 2) +
                     " modules per m^2 fit");
  // The layout's own stream: module index -1 is no module's, so that it is none of the sensor streams the
  // simulator derives from the same seed (w.simulation.seed below). uniform() is [0, 1) from 53 random bits,
  // the same on every platform.
  ModuleRng rng(o.seed, -1);
  std::vector<int> cells(static_cast<size_t>(k) * k);
  std::iota(cells.begin(), cells.end(), 0);
  for (int i = 0; i < n; ++i) {  // partial Fisher-Yates: the first n cells are a uniform choice
    const size_t j = static_cast<size_t>(i) + static_cast<size_t>(rng.uniform() * static_cast<double>(cells.size() - i));
    std::swap(cells[static_cast<size_t>(i)], cells[std::min(j, cells.size() - 1)]);
  }
  constexpr double kPi = 3.14159265358979323846;
  World w;
  w.scene.name = "random-" + std::to_string(n) + "-seed-" + std::to_string(o.seed);
  w.scene.spec = spec;
  w.scene.floor.size_x = w.scene.floor.size_y = side;
  w.scene.assemblies.reserve(static_cast<size_t>(n));
  const double free = cell - 2 * radius;
  for (int i = 0; i < n; ++i) {
    const int c = cells[static_cast<size_t>(i)];
    planner::PlacedAssembly pa;
    pa.assembly.name = "m" + std::to_string(i + 1);
    pa.assembly.ids = {pa.assembly.name};
    pa.assembly.spec = spec;
    pa.x = -0.5 * side + (c % k) * cell + radius + free * rng.uniform();
    pa.y = -0.5 * side + (c / k) * cell + radius + free * rng.uniform();
    pa.yaw = -kPi + 2 * kPi * rng.uniform();
    pa.alpha = Eigen::VectorXd::Zero(1);
    w.scene.assemblies.push_back(std::move(pa));
  }
  planner::finalizeScene(w.scene);
  w.simulation.seed = o.seed;
  w.simulation.behaviour = o.behaviour;
  if (o.group > 0) {
    // A caterpillar, as examples/scenes/caterpillar.yaml: each C0 on the previous module's C2 with
    // orientation 0, so every module stands on its wheels and free modules docking from the floor build it
    // (the snake of examples/assemblies/snake.yaml, orientation 1, has modules on their sides: it cannot
    // be built from the floor, docs/planner.md "Docking from the floor").
    Assembly snake;
    snake.name = "caterpillar" + std::to_string(o.group);
    snake.spec = spec;
    const int c2 = spec->faceIndex("C2");
    for (int i = 0; i < o.group; ++i) snake.ids.push_back("s" + std::to_string(i + 1));
    for (int i = 1; i < o.group; ++i) snake.connections.push_back({i, i - 1, c2, 0, 0});
    finalizeAssembly(snake);
    w.goal.kind = GoalSpec::Kind::Copies;
    w.goal.assembly = std::move(snake);
    w.goal.count = n / o.group;
    // Time enough to build them: self-assembly into ten-module caterpillars takes about 200 simulated
    // seconds per metre of the floor's side (docs/performance.md, "Swarm: the whole simulator"; five-module
    // ones far less); the limit is twice that, within what a world file may say.
    w.simulation.duration = std::min(kMaxSimDuration, std::max(w.simulation.duration, std::ceil(400 * side)));
  }
  return w;
}

}  // namespace m2r::swarm
