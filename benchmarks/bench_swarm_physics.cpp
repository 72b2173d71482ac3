// The planar physics at scale (swarm/include/m2r/swarm/planar_physics.hpp; docs/performance.md, "Swarm:
// planar physics"): N free modules scattered at 4 modules / m^2 (a jittered 0.5 m grid, random yaws) wander
// with random wheel commands and turn away when the forward (middle) ray of their ultrasonic fan sees something closer
// than 0.1 m. One iteration = one physics step of dt (10 ms unless said) plus, every `ray_every` steps, one fan of 5 rays
// per module (the ultrasonic cone of the module file: +-15 deg, 2 m), cast on `threads` threads (the
// queries are const and thread-safe; the step itself is single-threaded). Counters: steps_per_s and
// realtime_factor (simulated s per wall s), both per wall second.
//
// Names: BM_PlanarWander/modules:N/threads:T/ray_every:K/dt_ms:D. K = 1, D = 10 is the benchmark as
// specified (the fan every 10 ms step); K = 5 casts the fan at the ultrasonic's 20 Hz; D = 50 and 100 are
// larger physics steps (ARGoS ticks at 100 ms by default).
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <random>
#include <vector>

#include "m2r/planner/floor_docking.hpp"
#include "m2r/swarm/planar_physics.hpp"

namespace {

using namespace m2r;
using namespace m2r::swarm;


planner::WorldState scatter(int n, std::uint64_t seed) {
  auto spec = std::make_shared<ModuleSpec>(defaultModuleSpec());
  const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  const double pitch = 0.5;  // 4 modules / m^2
  planner::WorldState w;
  w.spec = spec;
  w.floor.size_x = w.floor.size_y = side * pitch;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.15, 0.15), yaw(-M_PI, M_PI);
  const Eigen::Isometry3d up = planner::uprightPose(*spec, Pose2::Zero());
  for (int i = 0; i < n; ++i) {
    const double x = (i % side + 0.5) * pitch - 0.5 * side * pitch + jitter(rng);
    const double y = (i / side + 0.5) * pitch - 0.5 * side * pitch + jitter(rng);
    Eigen::Isometry3d T = up;
    T.linear() = Eigen::AngleAxisd(yaw(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T.translation().head<2>() = Eigen::Vector2d(x, y);
    w.modules.push_back({"m" + std::to_string(i), T, 0.0});
  }
  return w;
}

void BM_PlanarWander(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  const int ray_every = static_cast<int>(state.range(2));
  const double kDt = 1e-3 * static_cast<double>(state.range(3));
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));
  const planner::WorldState world = scatter(n, 1);
  const ModuleSpec& spec = *world.spec;
  auto physics = makePlanarPhysics(world);
  const UltrasonicSpec& us = spec.sensors.ultrasonic;
  const FaceSpec& c0 = spec.face(spec.activeFace());
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> speed(0.03, spec.wheels.max_speed);
  std::uniform_int_distribution<int> hold(50, 300);
  std::vector<WheelCommand> command(static_cast<size_t>(n));
  std::vector<int> until(static_cast<size_t>(n), 0);
  std::vector<double> nearest(static_cast<size_t>(n), us.max_range);
  std::vector<Eigen::Rotation2Dd> fan;  // the rays' offsets from C0's normal
  for (int k = 0; k < us.rays; ++k) fan.emplace_back(us.half_angle * (2.0 * k / (us.rays - 1) - 1.0));
  long step = 0;
  for (auto _ : state) {
    if (step % ray_every == 0) {
      tbb::parallel_for(tbb::blocked_range<int>(0, n, 256), [&](const tbb::blocked_range<int>& r) {
        for (int i = r.begin(); i != r.end(); ++i) {
          const Eigen::Isometry3d T = physics->T_world_module(i) * c0.T_frame_face;
          const Eigen::Vector2d normal = T.linear().col(2).head<2>().normalized();  // C0's, on the floor
          double forward = us.max_range;
          for (int k = 0; k < us.rays; ++k) {
            const Eigen::Vector2d d = fan[static_cast<size_t>(k)] * normal;
            const RayHit h = physics->rayCast(T.translation(), Eigen::Vector3d(d.x(), d.y(), 0), us.max_range, i);
            if (k == us.rays / 2) forward = h.distance;
          }
          nearest[static_cast<size_t>(i)] = forward;
        }
      });
    }
    for (int i = 0; i < n; ++i) {
      const size_t s = static_cast<size_t>(i);
      if (nearest[s] < 0.1) {
        command[s] = {-0.05, 0.05};  // turn away on the spot
        until[s] = static_cast<int>(step) + 30;
      } else if (step >= until[s]) {
        command[s] = {speed(rng), speed(rng)};
        until[s] = static_cast<int>(step) + hold(rng);
      }
      physics->setWheels(i, command[s]);
    }
    physics->step(kDt);
    ++step;
  }
  state.counters["modules"] = n;
  state.counters["steps_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["realtime_factor"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * kDt, benchmark::Counter::kIsRate);
}

void configurations(benchmark::internal::Benchmark* b) {
  for (const long n : {100, 1000, 10000, 30000}) {
    b->Args({n, 1, 1, 10});   // as specified: dt 10 ms, the fan every step, one thread
    b->Args({n, 2, 1, 10});   // the fan on two threads
    b->Args({n, 2, 5, 10});   // the fan at the ultrasonic's 20 Hz
    b->Args({n, 2, 1, 50});   // dt 50 ms (the fan at 20 Hz)
    b->Args({n, 2, 1, 100});  // dt 100 ms, ARGoS's default tick (the fan at 10 Hz)
  }
}

BENCHMARK(BM_PlanarWander)
    ->Apply(configurations)
    ->ArgNames({"modules", "threads", "ray_every", "dt_ms"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
