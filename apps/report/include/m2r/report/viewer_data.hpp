#pragma once
// The data the 3-D viewer's page plays (docs/viewer.md, "Data"): one JSON object per page, of kind
// "assembly" (one or several assemblies with a sampled joint table), "plan" (a planner::Plan as a track of
// body poses, its events, actions, paths and joint loads) or "recording" (a swarm recording downsampled
// to a track). m2r computes every pose here (forward kinematics, resting on the floor, the contact statics,
// the plan's paths, the simulator's frames); the page (viewer_page.hpp) only draws them.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "m2r/planner/plan.hpp"
#include "m2r/swarm/recording.hpp"
#include "m2r/topology/assembly.hpp"

namespace m2r::report {

using ViewerJson = nlohmann::ordered_json;

/// The sampling choices (docs/viewer.md, "Sampling").
struct ViewerOptions {
  std::string title;                   ///< "" = a title from the input
  double joint_step = 5 * M_PI / 180;  ///< rad between an assembly's slider samples
  double joint_resolution = 0.02;      ///< rad (max-norm) between a plan's set_joints samples
  int max_joint_samples = 400;         ///< per set_joints action; the resolution is coarsened to stay below
  double drive_resolution = 0.01;      ///< m between a drive's or an approach's samples (and this / 0.05 m rad of turn)
  int max_drive_samples = 1000;        ///< per drive or approach; the resolution is coarsened to stay below
  double rate = 0;                     ///< Hz of a recording's kept frames; 0 = the default (below)
  double default_rate = 10;            ///< Hz when rate = 0 (at most the recording's own rate) ...
  std::uint64_t max_track_bytes = 50'000'000;  ///< ... halved until the track's base64 data fits this
  std::uint64_t max_table_bytes = 50'000'000;  ///< an assembly's slider table: its samples cut to fit, or refused
};

/// One assembly to show: its joint vector `q` (empty: zeros) and its support.
struct ViewerAssembly {
  Assembly assembly;
  Eigen::VectorXd q;
  AssemblySupport support = AssemblySupport::Floor;
  std::string name;  ///< "" = assembly.name
};

/// `module_type` (docs/viewer.md): boxes, faces (T_frame_face as a pose), sensor cones.
ViewerJson moduleTypeJson(const ModuleSpec& spec);
/// A pose as [x, y, z, qx, qy, qz, qw].
ViewerJson poseJson7(const Eigen::Isometry3d& T);

/// kind "assembly". Every assembly has the module type of the first. Throws InputError when a joint
/// value is outside the joint limits, or when an assembly's slider table does not fit max_table_bytes at
/// the fewest samples (docs/viewer.md "Sizes").
ViewerJson assemblyViewerData(const std::vector<ViewerAssembly>& assemblies, const std::string& source,
                              const ViewerOptions& options = {});
/// kind "plan". `verdict` is shown in the page ("" = "planned").
ViewerJson planViewerData(const planner::Plan& plan, const std::string& source, const std::string& verdict = "",
                          const ViewerOptions& options = {});
/// kind "recording".
ViewerJson recordingViewerData(const swarm::Recording& recording, const ViewerOptions& options = {});

/// The page of `data` (viewer_page.hpp): its title, the data as JSON text (invalid UTF-8 in a file name
/// replaced by U+FFFD rather than refused).
std::string viewerPage(const ViewerJson& data);

/// A track (docs/viewer.md "tracks") being built: frames of every body's pose; each frame keeps only the
/// bodies whose float32 pose changed, and a frame becomes a key frame (every body) when the entries written
/// since the last key frame reach `key_every` times the body count (frame 0 is always a key frame).
class TrackBuilder {
 public:
  explicit TrackBuilder(int bodies, double key_every = 4);
  void add(double t, const std::vector<Eigen::Isometry3d>& T_world_body);
  int frames() const { return static_cast<int>(t_.size()); }
  std::size_t dataBytes() const;  ///< base64 characters of `data`
  ViewerJson json() const;

 private:
  int bodies_;
  double key_every_;
  std::vector<double> t_;
  std::vector<int> keys_;
  std::vector<std::int64_t> offsets_;
  std::vector<float> data_;
  std::vector<float> last_;  ///< 7 per body
  std::int64_t since_key_ = 0;
};

/// base64 (RFC 4648, with padding) of float32 numbers, little-endian; and back (for tests and tools).
std::string encodeFloat32(const std::vector<float>& values);
std::vector<float> decodeFloat32(const std::string& base64);

/// The body poses of a track at frame k (7 per body, docs/viewer.md): key frame at or before k, then the
/// frames after it. For tests and tools; throws std::invalid_argument on a malformed track.
std::vector<float> trackPosesAt(const ViewerJson& track, int bodies, int frame);

}  // namespace m2r::report
