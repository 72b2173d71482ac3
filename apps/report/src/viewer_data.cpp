// The viewer's data (viewer_data.hpp, docs/viewer.md "Data"): assemblies with their sampled joint tables,
// plans and recordings as tracks of body poses.
#include "m2r/report/viewer_data.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <stdexcept>

#include "m2r/dynamics/contact_statics.hpp"
#include "m2r/dynamics/model.hpp"
#include "m2r/planner/floor_docking.hpp"
#include "m2r/planner/joint_planner.hpp"
#include "m2r/planner/world_state.hpp"
#include "m2r/report/plan_report.hpp"
#include "m2r/report/svg_assembly.hpp"
#include "m2r/report/svg_common.hpp"
#include "m2r/report/viewer_page.hpp"
#include "m2r/topology/errors.hpp"
#include "m2r/topology/floor_contact.hpp"
#include "m2r/topology/forward_kinematics.hpp"
#include "m2r/topology/module_pose.hpp"
#include "m2r/topology/text.hpp"

namespace m2r::report {

using planner::Action;
using planner::ActionType;
using planner::WorldState;

namespace {

// Numbers written as JSON text are rounded to 1e-7 (0.1 µm, 1e-7 of a quaternion component): far below
// anything drawn, and the page stays small (nlohmann writes the shortest text that reads back exactly).
// Beyond 1e15 the rounding would overflow (v * 1e7) or change nothing a double holds: v is kept.
double r7(double v) { return std::isfinite(v) && std::abs(v) <= 1e15 ? std::round(v * 1e7) / 1e7 : v; }
ViewerJson numberOrNull(double v) { return std::isfinite(v) ? ViewerJson(r7(v)) : ViewerJson(nullptr); }
// Most multiples of the step an assembly's slider holds (docs/viewer.md "Sampling"): a full turn at 5
// degrees; and the fewest the table's byte budget may coarsen it to before the assembly is refused.
constexpr double kMaxJointMultiples = 73;
constexpr double kMinJointMultiples = 5;
// m: a drive's turn counts as this times its angle in sampleDrive's steps (kTurnRadius, planner/src/drive_planner.cpp).
constexpr double kTurnRadius = 0.05;

ViewerJson vec3(const Eigen::Vector3d& v) { return ViewerJson::array({r7(v.x()), r7(v.y()), r7(v.z())}); }

ViewerJson modulesJson(const std::vector<std::string>& ids) {
  ViewerJson out = ViewerJson::array();
  for (size_t i = 0; i < ids.size(); ++i)
    out.push_back({{"id", ids[i]},
                   {"color_a", frameTone(static_cast<int>(i), 0).hex()},
                   {"color_b", frameTone(static_cast<int>(i), 1).hex()}});
  return out;
}

ViewerJson docksJson(const ModuleSpec& spec, const std::vector<Connection>& connections) {
  ViewerJson out = ViewerJson::array();
  for (const Connection& c : connections)
    out.push_back({{"active", c.active},
                   {"passive", c.passive},
                   {"face", spec.faces.at(static_cast<size_t>(c.face)).name},
                   {"orientation", c.orientation}});
  return out;
}

ViewerJson obstaclesJson(const std::vector<planner::Obstacle>& obstacles) {
  ViewerJson out = ViewerJson::array();
  for (const planner::Obstacle& o : obstacles)
    out.push_back({{"center", vec3(o.center)}, {"size", vec3(o.size)}, {"yaw", r7(o.yaw)}});
  return out;
}

ViewerJson common(const std::string& kind, const std::string& title, const std::string& source, const ModuleSpec& spec,
                  const std::vector<std::string>& ids) {
  ViewerJson j;
  j["format"] = "m2r-view";
  j["version"] = 1;
  j["kind"] = kind;
  j["title"] = title;
  j["source"] = source;
  j["module_type"] = moduleTypeJson(spec);
  j["modules"] = modulesJson(ids);
  return j;
}

// Body poses (2 per module: U_a, U_b) of a world state.
std::vector<Eigen::Isometry3d> worldBodies(const WorldState& w) {
  std::vector<Eigen::Isometry3d> out;
  out.reserve(static_cast<size_t>(2 * w.size()));
  for (const planner::WorldModule& m : w.modules) {
    out.push_back(m.T_world_module);
    out.push_back(moduleFramePose(*w.spec, m.T_world_module, m.alpha, 1));
  }
  return out;
}

// ---- Assemblies --------------------------------------------------------------------------------------

// The states of one assembly: poses at a joint vector (rested on the floor or at the base pose), and on the
// floor the contact statics.
class AssemblyStates {
 public:
  AssemblyStates(const Assembly& a, bool floor)
      : tree_(std::make_shared<const KinematicTree>(buildKinematicTree(a))), data_(*tree_), floor_(floor) {
    if (floor_) {
      model_ = std::make_unique<dynamics::Model>(dynamics::buildModel(tree_));
      statics_ = std::make_unique<dynamics::ContactStaticsData>(*model_);
    }
  }

  ViewerJson state(const Eigen::VectorXd& q) {
    ViewerJson s;
    ViewerJson contacts = ViewerJson::array();
    if (!floor_) {
      forwardKinematics(*tree_, data_, q);
      s["poses"] = poses();
      s["stable"] = nullptr;
      s["load_ratio"] = nullptr;
      s["contacts"] = contacts;
      return s;
    }
    const RestOnFloorResult rest = restOnFloor(*tree_, data_, q);
    s["poses"] = poses();
    bool stable = rest.stable;
    double load = std::numeric_limits<double>::quiet_NaN();
    try {
      const dynamics::ContactStaticsResult r = dynamics::contactStatics(*model_, *statics_, q);
      stable = r.stable;
      if (std::isfinite(r.load_ratio) && r.tau.size() == model_->nq) {
        load = r.load_ratio;
        for (const dynamics::ContactForce& f : r.forces)
          contacts.push_back({{"point", vec3(f.contact.p_world)}, {"force", vec3(f.force_world)}});
      }
    } catch (const InputError&) {
      // a loop that these angles do not close: not a state of the assembly, no statics (not sampled: see
      // jointSamples())
    }
    s["stable"] = stable;
    s["load_ratio"] = numberOrNull(load);
    s["contacts"] = contacts;
    return s;
  }

  // Lowest and highest body origin x, y seen so far (for the floor's size).
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;

 private:
  ViewerJson poses() {
    ViewerJson p = ViewerJson::array();
    for (const auto& frames : data_.T_world_frame)
      for (const Eigen::Isometry3d& T : frames) {
        for (const double v : poseJson7(T)) p.push_back(v);
        lo = lo.cwiseMin(T.translation().head<2>());
        hi = hi.cwiseMax(T.translation().head<2>());
      }
    return p;
  }

  std::shared_ptr<const KinematicTree> tree_;
  KinematicsData data_;
  bool floor_;
  std::unique_ptr<dynamics::Model> model_;
  std::unique_ptr<dynamics::ContactStaticsData> statics_;
};

// The slider's angles: the multiples of `step` inside [lower, upper], the limits and the value (at most
// max_multiples + 3 angles); `step` is coarsened to (upper - lower) / (max_multiples - 1) when the limits
// are wider than that (a module file's limits of +-1e20 rad give 73 multiples, not 1e21). `loop`: the
// assembly has a loop anywhere (!isTree()); its joints are coupled (one joint alone does not keep the docks
// closed), so every slider of it holds the value only.
std::vector<double> jointSamples(const JointSpec& j, double value, double step, bool loop, double max_multiples) {
  std::vector<double> s = {value};
  if (!loop) {
    s.push_back(j.lower);
    s.push_back(j.upper);
    const double range = j.upper - j.lower;
    const double coarse = range / (max_multiples - 1);
    if (coarse > step * (1 + 1e-9)) step = coarse;
    if (std::isfinite(step)) {
      // The multiples k * step, k0 <= k <= k1; their count is bounded by the coarsening above (and taken in
      // double: k0 may be beyond any integer type when the limits are far from 0 and close together).
      const double k0 = std::ceil(j.lower / step - 1e-9), k1 = std::floor((j.upper + 1e-12) / step);
      const int count = k1 >= k0 ? static_cast<int>(std::min(k1 - k0 + 1, max_multiples + 2)) : 0;
      for (int i = 0; i < count; ++i) s.push_back(std::clamp((k0 + i) * step, j.lower, j.upper));
    }
  }
  std::sort(s.begin(), s.end());
  std::vector<double> out;
  for (const double v : s)
    if (out.empty() || v - out.back() > 1e-9) out.push_back(v);
    else if (v == value) out.back() = value;  // the file's value exactly, not a neighbour within 1e-9
  return out;
}

// ---- Plans -------------------------------------------------------------------------------------------

double totalOf(const std::vector<double>& dt) {
  double s = 0;
  for (const double d : dt) s += d;
  return s;
}

// Sample times t_start + the cumulative dt, scaled so that the last is t_start + duration.
std::vector<double> sampleTimes(double t_start, double duration, const std::vector<double>& dt) {
  const double total = totalOf(dt);
  const double scale = total > 0 ? duration / total : 0;
  std::vector<double> t;
  double acc = 0;
  for (const double d : dt) {
    acc += d;
    t.push_back(t_start + acc * scale);
  }
  return t;
}

ViewerJson eventJson(double t, const std::string& type, int active, int passive, const std::string& face,
                     int orientation, const Eigen::Vector3d& at) {
  return {{"t", t}, {"type", type}, {"active", active}, {"passive", passive}, {"face", face},
          {"orientation", orientation}, {"at", vec3(at)}};
}

ViewerJson pathPoints(const std::vector<planner::Pose2>& poses) {
  ViewerJson pts = ViewerJson::array();
  for (const planner::Pose2& p : poses) pts.push_back({r7(p.x()), r7(p.y()), 0.0});
  return pts;
}

int indexIn(const WorldState& w, const std::string& id) {
  const int i = w.indexOf(id);
  if (i < 0) throw std::invalid_argument("viewer: the plan names module '" + id + "', which is not in the scene");
  return i;
}

}  // namespace

// ---- Public ------------------------------------------------------------------------------------------

ViewerJson poseJson7(const Eigen::Isometry3d& T) {
  const Eigen::Quaterniond q(T.rotation());
  const Eigen::Vector3d p = T.translation();
  return ViewerJson::array({r7(p.x()), r7(p.y()), r7(p.z()), r7(q.x()), r7(q.y()), r7(q.z()), r7(q.w())});
}

ViewerJson moduleTypeJson(const ModuleSpec& spec) {
  ViewerJson frames = ViewerJson::array();
  for (const FrameSpec& f : spec.frames) {
    ViewerJson boxes = ViewerJson::array();
    for (const Box& b : f.boxes) boxes.push_back({{"center", vec3(b.center)}, {"size", vec3(b.size)}});
    frames.push_back({{"boxes", boxes}});
  }
  ViewerJson faces = ViewerJson::array();
  for (const FaceSpec& f : spec.faces)
    faces.push_back({{"name", f.name},
                     {"frame", f.frame},
                     {"role", f.role == FaceRole::Active ? "active" : "passive"},
                     {"pose", poseJson7(f.T_frame_face)}});
  return {{"name", spec.name},
          {"edge", spec.edge},
          {"frames", frames},
          {"faces", faces},
          {"sensors",
           {{"ultrasonic", {{"half_angle", spec.sensors.ultrasonic.half_angle}, {"max_range", spec.sensors.ultrasonic.max_range}}},
            {"infrared",
             {{"receiver_half_angle", spec.sensors.infrared.receiver_half_angle},
              {"max_range", spec.sensors.infrared.max_range}}}}}};
}

ViewerJson assemblyViewerData(const std::vector<ViewerAssembly>& list, const std::string& source,
                              const ViewerOptions& opt) {
  if (list.empty()) throw std::invalid_argument("assemblyViewerData: no assembly");
  if (!(opt.joint_step > 0)) throw std::invalid_argument("assemblyViewerData: joint_step must be > 0");
  const ModuleSpec& spec = *list.front().assembly.spec;
  const std::string title = !opt.title.empty() ? opt.title
                            : list.size() == 1 ? list.front().assembly.name
                                               : std::to_string(list.size()) + " assemblies";
  // The top-level modules: the largest assembly's (colours go by index, so every assembly's own list is a
  // prefix of it in colour).
  const ViewerAssembly* largest = &list.front();
  for (const ViewerAssembly& va : list)
    if (va.assembly.size() > largest->assembly.size()) largest = &va;
  ViewerJson j = common("assembly", title, source, spec, largest->assembly.ids);
  bool any_floor = false;
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  ViewerJson assemblies = ViewerJson::array();
  for (const ViewerAssembly& va : list) {
    const Assembly& a = va.assembly;
    const int n = a.size();
    const JointSpec& joint = a.spec->joint;
    Eigen::VectorXd q = va.q.size() == n ? va.q : Eigen::VectorXd::Zero(n);
    for (int i = 0; i < n; ++i)
      if (!(q[i] >= joint.lower - 1e-12 && q[i] <= joint.upper + 1e-12))
        throw InputError(a.source, 0, "the angle " + formatNumber(q[i]) + " of module '" + a.ids[static_cast<size_t>(i)] +
                                          "' is outside the joint limits [" + formatNumber(joint.lower) + ", " +
                                          formatNumber(joint.upper) + "] rad");
    const bool floor = va.support == AssemblySupport::Floor;
    any_floor = any_floor || floor;
    AssemblyStates states(a, floor);
    ViewerJson e;
    e["name"] = va.name.empty() ? a.name : va.name;
    e["source"] = a.source;
    e["support"] = floor ? "floor" : "base";
    e["modules"] = modulesJson(a.ids);
    e["docks"] = docksJson(*a.spec, a.connections);
    const ViewerJson rest = states.state(q);
    // The table is n rows of states of n modules: its size grows as n^2 x samples. The slider's multiples
    // are cut (every joint alike) until the table's estimate (each state as large as the rest state) fits
    // the budget; below kMinJointMultiples, or for a loop (one state per joint), the assembly is refused.
    const double state_bytes = static_cast<double>(rest.dump().size() + 1);
    const bool loop = !a.isTree();
    const double budget = static_cast<double>(opt.max_table_bytes);
    double multiples = std::min(kMaxJointMultiples, std::floor((joint.upper - joint.lower) / opt.joint_step + 1e-9) + 1);
    if (loop ? n * state_bytes > budget : n * (multiples + 3) * state_bytes > budget) {
      multiples = std::floor(budget / (n * state_bytes)) - 3;
      if (loop || multiples < kMinJointMultiples) {
        const double need = n * (loop ? 1 : kMinJointMultiples + 3) * state_bytes;
        throw InputError(a.source, 0, "the assembly of " + std::to_string(n) + " modules is too large to view: its slider "
                                      "table would take about " + std::to_string(static_cast<long long>(need / 1e6)) +
                                      " MB " + (loop ? std::string("at one state per joint (a loop)") : "even at the coarsest slider (" +
                                      std::to_string(static_cast<int>(kMinJointMultiples)) + " steps over the joint range)") +
                                      ", more than the budget of " + std::to_string(opt.max_table_bytes / 1000000) +
                                      " MB (docs/viewer.md, \"Sizes\")");
      }
    }
    ViewerJson joints = ViewerJson::array();
    std::vector<std::vector<double>> samples;
    for (int i = 0; i < n; ++i) {
      samples.push_back(jointSamples(joint, q[i], opt.joint_step, loop, multiples));
      ViewerJson s = ViewerJson::array();
      for (const double v : samples.back()) s.push_back(v);
      joints.push_back({{"module", a.ids[static_cast<size_t>(i)]},
                        {"lower", joint.lower},
                        {"upper", joint.upper},
                        {"value", q[i]},
                        {"samples", s}});
    }
    e["joints"] = joints;
    e["rest"] = rest;
    ViewerJson table = ViewerJson::array();
    for (int i = 0; i < n; ++i) {
      ViewerJson row = ViewerJson::array();
      for (const double v : samples[static_cast<size_t>(i)]) {
        Eigen::VectorXd qk = q;
        qk[i] = v;
        row.push_back(qk == q ? e["rest"] : states.state(qk));
      }
      table.push_back(row);
    }
    e["table"] = table;
    lo = lo.cwiseMin(states.lo);
    hi = hi.cwiseMax(states.hi);
    assemblies.push_back(e);
  }
  if (any_floor) {
    // Centred on the origin: twice the farthest body origin, plus a module edge each side, in 0.25 m steps.
    const double reach = std::max({std::abs(lo.x()), std::abs(hi.x()), std::abs(lo.y()), std::abs(hi.y()), 0.0});
    const double size = std::max(0.5, std::ceil((2 * reach + 2 * spec.edge) / 0.25) * 0.25);
    j["floor"] = {{"size", {size, size}}};
  } else {
    j["floor"] = nullptr;
  }
  j["obstacles"] = ViewerJson::array();
  j["docks"] = assemblies.front()["docks"];
  j["assemblies"] = assemblies;
  return j;
}

ViewerJson planViewerData(const planner::Plan& plan, const std::string& source, const std::string& verdict,
                          const ViewerOptions& opt) {
  if (!plan.start.spec) throw std::invalid_argument("planViewerData: the plan's start has no module type");
  WorldState world = planner::worldFromScene(plan.start);
  const ModuleSpec& spec = *world.spec;
  std::vector<std::string> ids;
  for (const planner::WorldModule& m : world.modules) ids.push_back(m.id);
  const std::string start_name = plan.start.source.empty() ? plan.start.name : plan.start.source;
  const std::string goal_name = plan.goal.source.empty() ? plan.goal.name : plan.goal.source;
  ViewerJson j = common("plan", opt.title.empty() ? "Plan: " + start_name + " → " + goal_name : opt.title, source, spec, ids);
  j["floor"] = {{"size", {world.floor.size_x, world.floor.size_y}}};
  j["obstacles"] = obstaclesJson(world.obstacles);
  j["docks"] = docksJson(spec, world.connections);

  TrackBuilder track(2 * world.size());
  track.add(plan.actions.empty() ? 0.0 : std::min(0.0, plan.actions.front().t_start), worldBodies(world));
  ViewerJson events = ViewerJson::array(), actions = ViewerJson::array(), paths = ViewerJson::array(),
             torque = ViewerJson::array();
  const planner::DriveLimits limits{spec.wheels.max_speed, spec.wheels.track};
  const double v_joint = spec.joint.velocity;
  // The track's time must not go back (the page refuses it): actions run one after another, as the
  // replay checker requires (planner/src/replay.cpp).
  double previous_end = -std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < plan.actions.size(); ++k) {
    const Action& a = plan.actions[k];
    const double t_end = a.t_start + a.duration;
    const std::string what = "plan.actions[" + std::to_string(k) + "]";
    if (!std::isfinite(a.t_start) || !(a.duration >= 0) || !std::isfinite(t_end))
      throw InputError(source, 0, what + ": t " + formatNumber(a.t_start) + " s and duration " + formatNumber(a.duration) +
                                      " s do not end at a finite time");
    if (a.t_start < previous_end)
      throw InputError(source, 0, what + ": starts at " + formatNumber(a.t_start) + " s, before the previous action's end at " +
                                      formatNumber(previous_end) + " s (the viewer plays actions one after another)");
    previous_end = t_end;
    ViewerJson moved = ViewerJson::array();
    switch (a.type) {
      case ActionType::SetJoints: {
        std::vector<int> comp;
        const std::vector<Eigen::VectorXd> path = setJointsPath(world, a, comp);
        for (const int i : comp) moved.push_back(i);
        if (path.empty()) break;
        double travel = 0;
        for (size_t i = 1; i < path.size(); ++i) travel += (path[i] - path[i - 1]).cwiseAbs().maxCoeff();
        const double resolution = std::max(opt.joint_resolution, travel / std::max(1, opt.max_joint_samples - 1));
        const std::vector<Eigen::VectorXd> samples = planner::sampleJointPath(path, resolution);
        std::vector<double> dt;
        for (size_t s = 1; s < samples.size(); ++s)
          dt.push_back((samples[s] - samples[s - 1]).cwiseAbs().maxCoeff() / (v_joint > 0 ? v_joint : 1.0));
        const std::vector<double> t = sampleTimes(a.t_start, a.duration, dt);
        // The samples between the ends (the last is the action's end state, below), each rested from where
        // the turn began and settled, as the planner and the replay rest it.
        for (size_t s = 1; s + 1 < samples.size(); ++s) {
          WorldState scratch = world;
          planner::setComponentJoints(scratch, comp, samples[s], planner::jointTurnRest());
          track.add(t[s - 1], worldBodies(scratch));
        }
        const JointLoadCurve load = jointLoadAlong(world, a, {opt.joint_resolution, opt.max_joint_samples});
        ViewerJson lj = ViewerJson::array();
        for (const auto& series : load.load) {
          ViewerJson row = ViewerJson::array();
          for (const double v : series) row.push_back(numberOrNull(v));
          lj.push_back(row);
        }
        ViewerJson lt = ViewerJson::array();
        for (const double v : load.t) lt.push_back(v);
        torque.push_back({{"action", k}, {"joints", load.ids}, {"t", lt}, {"load", lj}});
        break;
      }
      case ActionType::Drive: {
        const int i = indexIn(world, a.module);
        moved.push_back(i);
        if (a.drive_path.size() < 2) break;
        // The resolution is coarsened so that the drive has about max_drive_samples samples at most (a
        // drive of 2 km at 1 cm would be 200 000 frames); the reach counts a turn as kTurnRadius x its angle,
        // as sampleDrive does (planner/src/drive_planner.cpp).
        double reach = 0;
        for (size_t s = 1; s < a.drive_path.size(); ++s)
          reach += std::max((a.drive_path[s].head<2>() - a.drive_path[s - 1].head<2>()).norm(),
                            kTurnRadius * std::abs(planner::angleDiff(a.drive_path[s].z(), a.drive_path[s - 1].z())));
        if (!std::isfinite(reach))
          throw InputError(source, 0, what + ": the drive path's length is not finite");
        const double resolution = std::max(opt.drive_resolution, reach / std::max(1, opt.max_drive_samples));
        const std::vector<planner::Pose2> samples = planner::sampleDrive(a.drive_path, resolution);
        std::vector<double> dt;
        for (size_t s = 1; s < samples.size(); ++s) {
          const double d = (samples[s].head<2>() - samples[s - 1].head<2>()).norm();
          dt.push_back(d > 1e-12 ? d / limits.max_speed
                                 : std::abs(planner::angleDiff(samples[s].z(), samples[s - 1].z())) / limits.turnRate());
        }
        const std::vector<double> t = sampleTimes(a.t_start, a.duration, dt);
        WorldState scratch = world;
        for (size_t s = 1; s + 1 < samples.size(); ++s) {
          scratch.modules[static_cast<size_t>(i)].T_world_module = planner::uprightPose(spec, samples[s]);
          track.add(t[s - 1], worldBodies(scratch));
        }
        paths.push_back({{"action", k}, {"points", pathPoints(a.drive_path)}});
        break;
      }
      case ActionType::Dock: {
        const int i = indexIn(world, a.active), p = indexIn(world, a.passive);
        moved.push_back(i);
        moved.push_back(p);
        if (a.approach.size() >= 2) {
          const planner::Pose2 from = a.approach.front(), to = a.approach.back();
          const double dist = (to.head<2>() - from.head<2>()).norm();
          if (!std::isfinite(dist)) throw InputError(source, 0, what + ": the approach's length is not finite");
          const double approach_time = std::min(a.duration, dist / limits.max_speed);
          // Counted in double, at most max_drive_samples (an approach of 1e12 m at 1 cm: 1e14 steps).
          const int steps = static_cast<int>(
              std::clamp(std::ceil(dist / opt.drive_resolution), 1.0, static_cast<double>(std::max(1, opt.max_drive_samples))));
          WorldState scratch = world;
          for (int s = 1; s <= steps; ++s) {
            const double f = static_cast<double>(s) / steps;
            planner::Pose2 pose = from + f * (to - from);
            pose.z() = from.z() + f * planner::angleDiff(to.z(), from.z());
            scratch.modules[static_cast<size_t>(i)].T_world_module = planner::uprightPose(spec, pose);
            if (s < steps || approach_time < a.duration) track.add(a.t_start + f * approach_time, worldBodies(scratch));
          }
          paths.push_back({{"action", k}, {"points", pathPoints(a.approach)}});
        }
        break;
      }
      case ActionType::Undock: moved.push_back(indexIn(world, a.active)); break;
    }
    // The action's end: the world as applyActionForView leaves it, and the dock / undock event there.
    if (a.type == ActionType::Undock) {
      const int i = indexIn(world, a.active);
      for (const Connection& c : world.connections)
        if (c.active == i) {
          const planner::WorldModule& m = world.modules[static_cast<size_t>(c.passive)];
          events.push_back(eventJson(t_end, "undock", i, c.passive, spec.faces.at(static_cast<size_t>(c.face)).name,
                                     c.orientation, moduleFacePose(spec, m.T_world_module, m.alpha, c.face).translation()));
        }
    }
    applyActionForView(world, a);
    if (a.type == ActionType::Dock) {
      const int i = indexIn(world, a.active), p = indexIn(world, a.passive);
      const planner::WorldModule& m = world.modules[static_cast<size_t>(p)];
      const int face = spec.faceIndex(a.face);
      events.push_back(eventJson(t_end, "dock", i, p, a.face, a.orientation,
                                 moduleFacePose(spec, m.T_world_module, m.alpha, face).translation()));
    }
    track.add(t_end, worldBodies(world));
    actions.push_back({{"type", planner::toString(a.type)},
                       {"t_start", a.t_start},
                       {"duration", a.duration},
                       {"text", describeAction(a)},
                       {"modules", moved}});
  }
  j["track"] = track.json();
  j["events"] = events;
  j["plan"] = {{"duration", plan.duration()},
               {"verdict", verdict.empty() ? "planned" : verdict},
               {"actions", actions},
               {"paths", paths},
               {"torque", torque}};
  return j;
}

ViewerJson recordingViewerData(const swarm::Recording& rec, const ViewerOptions& opt) {
  const swarm::RecordingHeader& h = rec.header;
  if (!h.scene.spec) throw std::invalid_argument("recordingViewerData: the recording's scene has no module type");
  // Nothing to play (the page refuses an empty track): the end line, after the header and the events, is
  // where a frame was expected.
  if (rec.frames.empty())
    throw InputError(rec.source, static_cast<int>(2 + rec.events.size()),
                     "the recording has no frame (no line with \"m\" before the end line): nothing to view");
  const WorldState world = planner::worldFromScene(h.scene);
  const ModuleSpec& spec = *world.spec;
  const int n = static_cast<int>(h.modules.size());
  std::map<std::string, int> index;
  for (int i = 0; i < n; ++i) index[h.modules[static_cast<size_t>(i)]] = i;
  const auto idx = [&](const std::string& id) {
    const auto it = index.find(id);
    return it == index.end() ? -1 : it->second;
  };
  ViewerJson j = common("recording", opt.title.empty() ? "Recording: " + rec.source : opt.title, rec.source, spec, h.modules);
  j["floor"] = {{"size", {world.floor.size_x, world.floor.size_y}}};
  j["obstacles"] = obstaclesJson(world.obstacles);
  j["docks"] = docksJson(spec, world.connections);

  const auto bodies = [&](const swarm::RecordingCursor& c) {
    std::vector<Eigen::Isometry3d> out;
    out.reserve(static_cast<size_t>(2 * n));
    for (int i = 0; i < n; ++i) {
      out.push_back(c.T_world_module[static_cast<size_t>(i)]);
      out.push_back(moduleFramePose(spec, c.T_world_module[static_cast<size_t>(i)], c.alpha[static_cast<size_t>(i)], 1));
    }
    return out;
  };
  // The kept frames at `rate`: the first, then the first frame at least 1 / rate after the last kept one,
  // and the last frame.
  const auto build = [&](double rate) {
    TrackBuilder track(2 * n);
    swarm::RecordingCursor cursor(rec);
    const size_t count = rec.frames.size();
    double next = -std::numeric_limits<double>::infinity();
    for (size_t k = 0; k < count; ++k) {
      const double t = rec.frames[k].t;
      if (k + 1 < count && t < next - 1e-9) continue;
      cursor.advanceTo(k);
      track.add(t, bodies(cursor));
      next = t + 1 / rate;
    }
    return track;
  };
  const double own_rate = h.record_period > 0 ? 1 / h.record_period : opt.default_rate;
  double rate = opt.rate > 0 ? opt.rate : std::min(opt.default_rate, own_rate);
  TrackBuilder track = build(rate);
  if (!(opt.rate > 0))
    while (track.dataBytes() > opt.max_track_bytes && track.frames() > 2) {
      rate /= 2;
      track = build(rate);
    }

  ViewerJson events = ViewerJson::array(), deaths = ViewerJson::array();
  double duration = rec.frames.empty() ? 0 : rec.frames.back().t;
  auto cursor = std::make_unique<swarm::RecordingCursor>(rec);
  double cursor_t = -std::numeric_limits<double>::infinity();
  for (const swarm::RecordedEvent& e : rec.events) {
    duration = std::max(duration, e.t);
    if (e.type == "death") deaths.push_back({{"t", e.t}, {"module", idx(e.module)}});
    if (e.type != "dock" && e.type != "undock" && e.type != "dock_failed") continue;
    if (e.t < cursor_t) cursor = std::make_unique<swarm::RecordingCursor>(rec);
    cursor_t = e.t;
    // The state at the event: every frame at or before its time.
    const auto last = std::upper_bound(rec.frames.begin(), rec.frames.end(), e.t,
                                       [](double t, const swarm::RecordedFrame& f) { return t < f.t; });
    if (last != rec.frames.begin()) cursor->advanceTo(static_cast<size_t>(last - rec.frames.begin() - 1));
    const int active = idx(e.active), passive = idx(e.passive);
    const int face = spec.faceIndex(e.face);
    Eigen::Vector3d at = Eigen::Vector3d::Zero();
    if (passive >= 0 && face >= 0) {
      at = moduleFacePose(spec, cursor->T_world_module[static_cast<size_t>(passive)], cursor->alpha[static_cast<size_t>(passive)], face)
               .translation();
    } else if (active >= 0) {
      const int c0 = spec.faceIndex("C0");
      at = c0 >= 0 ? moduleFacePose(spec, cursor->T_world_module[static_cast<size_t>(active)], cursor->alpha[static_cast<size_t>(active)], c0)
                         .translation()
                   : cursor->T_world_module[static_cast<size_t>(active)].translation();
    }
    events.push_back(eventJson(e.t, e.type, active, passive, e.face, e.orientation, at));
  }
  ViewerJson end = nullptr;
  try {
    end = ViewerJson::parse(rec.end.json);
  } catch (const nlohmann::json::exception&) {
    end = rec.end.json;  // kept as text
  }
  j["track"] = track.json();
  j["events"] = events;
  j["recording"] = {{"physics", h.physics},
                    {"seed", h.seed},
                    {"duration", duration},
                    {"rate", rate},
                    {"deaths", deaths},
                    {"end", end}};
  return j;
}

std::string viewerPage(const ViewerJson& data) {
  const std::string json = data.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  const auto title = data.find("title");
  return viewerPageHtml(title != data.end() && title->is_string() ? title->get<std::string>() : "", json);
}

// ---- Tracks ------------------------------------------------------------------------------------------

TrackBuilder::TrackBuilder(int bodies, double key_every) : bodies_(bodies), key_every_(key_every) {}

void TrackBuilder::add(double t, const std::vector<Eigen::Isometry3d>& T) {
  if (static_cast<int>(T.size()) != bodies_) throw std::invalid_argument("TrackBuilder::add: wrong body count");
  const bool key = t_.empty() || static_cast<double>(since_key_) >= key_every_ * bodies_;
  t_.push_back(t);
  offsets_.push_back(static_cast<std::int64_t>(data_.size()));
  if (key) {
    keys_.push_back(static_cast<int>(t_.size()) - 1);
    since_key_ = 0;
    last_.assign(static_cast<size_t>(7 * bodies_), std::numeric_limits<float>::quiet_NaN());
  }
  for (int b = 0; b < bodies_; ++b) {
    const Eigen::Quaterniond q(T[static_cast<size_t>(b)].rotation());
    const Eigen::Vector3d p = T[static_cast<size_t>(b)].translation();
    const float pose[7] = {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()),
                           static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z()),
                           static_cast<float>(q.w())};
    float* last = &last_[static_cast<size_t>(7 * b)];
    if (!key && std::equal(pose, pose + 7, last)) continue;
    std::copy(pose, pose + 7, last);
    data_.push_back(static_cast<float>(b));
    data_.insert(data_.end(), pose, pose + 7);
    if (!key) ++since_key_;
  }
}

std::size_t TrackBuilder::dataBytes() const { return (data_.size() * 4 + 2) / 3 * 4; }

ViewerJson TrackBuilder::json() const {
  ViewerJson t = ViewerJson::array(), keys = ViewerJson::array(), offsets = ViewerJson::array();
  for (const double v : t_) t.push_back(v);
  for (const int k : keys_) keys.push_back(k);
  for (const std::int64_t o : offsets_) offsets.push_back(o);
  return {{"t", t}, {"keys", keys}, {"offsets", offsets}, {"data", encodeFloat32(data_)}};
}

namespace {
constexpr char kBase64[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
}  // namespace

std::string encodeFloat32(const std::vector<float>& values) {
  std::vector<unsigned char> bytes(values.size() * 4);
  for (size_t i = 0; i < values.size(); ++i) {
    std::uint32_t u;
    std::memcpy(&u, &values[i], 4);
    for (int b = 0; b < 4; ++b) bytes[4 * i + static_cast<size_t>(b)] = static_cast<unsigned char>(u >> (8 * b));
  }
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const std::uint32_t v = (std::uint32_t{bytes[i]} << 16) | (i + 1 < bytes.size() ? std::uint32_t{bytes[i + 1]} << 8 : 0) |
                            (i + 2 < bytes.size() ? std::uint32_t{bytes[i + 2]} : 0);
    out += kBase64[(v >> 18) & 63];
    out += kBase64[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? kBase64[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kBase64[v & 63] : '=';
  }
  return out;
}

std::vector<float> decodeFloat32(const std::string& text) {
  if (text.size() % 4 != 0) throw std::invalid_argument("decodeFloat32: base64 length not a multiple of 4");
  std::vector<unsigned char> bytes;
  for (size_t i = 0; i < text.size(); i += 4) {
    std::uint32_t v = 0;
    int pad = 0;
    for (int k = 0; k < 4; ++k) {
      const char c = text[i + static_cast<size_t>(k)];
      const char* p = c == '=' ? nullptr : std::strchr(kBase64, c);
      if (c == '=') ++pad;
      else if (p == nullptr || c == '\0') throw std::invalid_argument("decodeFloat32: not base64");
      v = (v << 6) | static_cast<std::uint32_t>(p ? p - kBase64 : 0);
    }
    bytes.push_back(static_cast<unsigned char>(v >> 16));
    if (pad < 2) bytes.push_back(static_cast<unsigned char>(v >> 8));
    if (pad < 1) bytes.push_back(static_cast<unsigned char>(v));
  }
  if (bytes.size() % 4 != 0) throw std::invalid_argument("decodeFloat32: not a whole number of float32");
  std::vector<float> out(bytes.size() / 4);
  for (size_t i = 0; i < out.size(); ++i) {
    std::uint32_t u = 0;
    for (int b = 0; b < 4; ++b) u |= std::uint32_t{bytes[4 * i + static_cast<size_t>(b)]} << (8 * b);
    std::memcpy(&out[i], &u, 4);
  }
  return out;
}

std::vector<float> trackPosesAt(const ViewerJson& track, int bodies, int frame) {
  const std::vector<float> data = decodeFloat32(track.at("data").get<std::string>());
  const auto offsets = track.at("offsets").get<std::vector<std::int64_t>>();
  const auto keys = track.at("keys").get<std::vector<int>>();
  if (frame < 0 || frame >= static_cast<int>(offsets.size())) throw std::invalid_argument("trackPosesAt: no such frame");
  int key = -1;
  for (const int k : keys)
    if (k <= frame) key = std::max(key, k);
  if (key < 0) throw std::invalid_argument("trackPosesAt: no key frame at or before the frame");
  std::vector<float> poses(static_cast<size_t>(7 * bodies), std::numeric_limits<float>::quiet_NaN());
  for (int k = key; k <= frame; ++k) {
    const auto from = offsets[static_cast<size_t>(k)];
    const auto to = k + 1 < static_cast<int>(offsets.size()) ? offsets[static_cast<size_t>(k) + 1]
                                                             : static_cast<std::int64_t>(data.size());
    if (from > to || to > static_cast<std::int64_t>(data.size()) || (to - from) % 8 != 0)
      throw std::invalid_argument("trackPosesAt: malformed offsets");
    for (auto e = from; e < to; e += 8) {
      const int b = static_cast<int>(data[static_cast<size_t>(e)]);
      if (b < 0 || b >= bodies) throw std::invalid_argument("trackPosesAt: body out of range");
      std::copy(&data[static_cast<size_t>(e) + 1], &data[static_cast<size_t>(e) + 8], &poses[static_cast<size_t>(7 * b)]);
    }
  }
  return poses;
}

}  // namespace m2r::report
