#pragma once
// The recording of a simulation run (docs/recording-format.md): JSON Lines, one JSON object per line,
// written as the run goes (streamed to REC.part, renamed to REC when the run ends, interrupted or not).
//   line 1     header: {"format":"m2r-recording","version":1,"physics":..,"seed":..,"time_step":..,
//                       "record_period":..,"modules":[ids],"spec":<module type name>,"scene":<start scene>}
//              plus "module":<the module type's YAML text, RecordingHeader::module_yaml> when the module
//              type is not the built-in one
//   frames     {"t":T,"m":[[i,x,y,z,qw,qx,qy,qz,alpha],...]}: the modules whose pose or angle changed by
//              more than 1e-5 m / 1e-5 rad since they were last written (the first frame lists every module)
//   events     {"t":T,"event":"dock"|"undock"|"dock_failed"|"switch"|"ir"|"death"|"replan"|"stall",...}
//   last line  {"t":T,"end":{"completed":..,"modules":N,"docks":..,...}}: its absence means truncated
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "m2r/planner/scene.hpp"

namespace m2r::swarm {

struct RecordingHeader {
  std::string physics;             ///< "planar" or "mujoco"
  std::uint64_t seed = 0;
  double time_step = 0;
  double record_period = 0;
  std::vector<std::string> modules;  ///< ids; a module's index in frames is its position here
  planner::Scene scene;            ///< the start (its docks are the docks at t = 0)
  /// The YAML text `scene.spec` was parsed from, when it is not the built-in module type (written as the
  /// header's "module"; readRecording fills it from there). The writer reads no file: a header whose spec is
  /// not the built-in one and has no text here is refused (std::invalid_argument). World::module_yaml holds
  /// it for a world read from a file.
  std::string module_yaml;
};

struct ModuleSample {
  int module = -1;
  Eigen::Isometry3d T_world_module = Eigen::Isometry3d::Identity();
  double alpha = 0;
};

struct RecordedFrame {
  double t = 0;
  std::vector<ModuleSample> samples;  ///< only the modules that changed (see above)
  int line = 0;                       ///< line in the recording
};

struct RecordedEvent {
  double t = 0;
  std::string type;                   ///< "dock", "undock", "dock_failed", "switch", "ir", "death", "replan", "stall"
  std::string active, passive, face;  ///< dock / undock / dock_failed
  int orientation = 0;
  std::string module;                 ///< switch / ir / death / stall: the module
  std::string detail;                 ///< free text (replan reason, failure cause)
  int line = 0;                       ///< line in the recording
};

struct RecordingEnd {
  bool completed = false;
  int modules = 0;
  std::string json;  ///< the whole "end" object as written (the run's metrics)
};

struct Recording {
  std::string source;
  RecordingHeader header;
  std::vector<RecordedFrame> frames;
  std::vector<RecordedEvent> events;
  RecordingEnd end;
};

/// Streams a recording. Writes to `path` + ".part" and renames to `path` in finish(); a writer destroyed
/// without finish() leaves the .part file (a truncated recording, refused by readRecording).
class RecordingWriter {
 public:
  RecordingWriter(const std::string& path, const RecordingHeader& header);
  ~RecordingWriter();
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;
  /// A frame: every module's state; only the changed ones are written (all of them on the first call).
  void frame(double t, const std::vector<Eigen::Isometry3d>& T_world_module, const std::vector<double>& alpha);
  void event(const RecordedEvent& event);
  /// Writes the end line (`end_json`: a JSON object) and renames the file into place.
  void finish(double t, const std::string& end_json);
  std::uint64_t bytesWritten() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Reads a recording; throws InputError naming the file, the line and what is wrong (not a recording, an
/// unknown version, a malformed line, a module index out of range, time going backwards, no end line:
/// "truncated").
Recording readRecording(const std::string& path);

/// The state of every module at the time of frame `k` (frames carry only changes).
struct RecordingCursor {
  explicit RecordingCursor(const Recording& recording);
  void advanceTo(std::size_t frame);  ///< applies frames up to and including `frame`
  std::vector<Eigen::Isometry3d> T_world_module;
  std::vector<double> alpha;
  std::size_t next = 0;
 private:
  const Recording* recording_;
};

/// `m2r replay --recording`: re-checks a recording independently of the simulator: at every frame no two
/// modules' boxes (shrunk by the collision margin) overlap unless docked to each other, and none overlaps an
/// obstacle; every dock event is legal (a free C0, a free face, the faces back to back within the latch's
/// tolerances at that instant), every undock releases a dock that exists; the module count is the same at
/// the start and the end.
struct RecordingCheck {
  bool ok = false;
  int frames = 0;
  int events = 0;
  double t = 0;           ///< of the first violation
  int line = 0;           ///< in the recording
  std::string violation;  ///< one sentence, empty when ok
};
RecordingCheck checkRecording(const Recording& recording);

}  // namespace m2r::swarm
