# Benchmarks (Google Benchmark, Release; not run by the tests). Peers (Orocos KDL, DART) run in the same
# binary on the same exported URDF and states, so every figure is also a ratio. docs/performance.md.
find_package(benchmark REQUIRED)
include(${PROJECT_SOURCE_DIR}/cmake/M2rPeers.cmake)

add_executable(m2r_bench_dynamics dynamics_bench.cpp)
target_link_libraries(m2r_bench_dynamics PRIVATE m2r::dynamics m2r_peer_kdl m2r_peer_dart benchmark::benchmark)
# peer_models.hpp: the same KDL/DART wrappers the oracle tests use
target_include_directories(m2r_bench_dynamics PRIVATE ${PROJECT_SOURCE_DIR}/tests/dynamics)
target_compile_definitions(m2r_bench_dynamics PRIVATE M2R_SOURCE_DIR_BENCH="${PROJECT_SOURCE_DIR}")

# Enumeration throughput (docs/performance.md, "Enumeration"): levels, n = 6..8, one and two threads.
add_executable(m2r_bench_enumeration enumeration_bench.cpp)
target_link_libraries(m2r_bench_enumeration PRIVATE m2r::topology m2r::dynamics benchmark::benchmark)

# Contact statics on the floor (docs/performance.md, "Contact statics"): the CLP-backed LP for 10 modules.
add_executable(m2r_bench_contact_statics contact_statics_bench.cpp)
target_link_libraries(m2r_bench_contact_statics PRIVATE m2r::dynamics benchmark::benchmark)
target_compile_definitions(m2r_bench_contact_statics PRIVATE M2R_SOURCE_DIR_BENCH="${PROJECT_SOURCE_DIR}")

# The drive-to-dock planner through ompl::tools::Benchmark (docs/performance.md, "Drive planning"): OMPL's
# standard log for Planner Arena. It builds the problem with planDrive()'s own setup (planner/src/
# ompl_support.hpp, private to the library and its benchmark), so it links OMPL itself.
find_package(ompl REQUIRED)
add_executable(m2r_bench_drive_planner drive_planner_benchmark.cpp)
target_include_directories(m2r_bench_drive_planner PRIVATE ${PROJECT_SOURCE_DIR}/planner/src)
# drive_footprint.hpp: the module footprint and box obstacles of tests/planner/drive_planner_test.cpp
target_include_directories(m2r_bench_drive_planner PRIVATE ${PROJECT_SOURCE_DIR}/tests/planner)
target_include_directories(m2r_bench_drive_planner SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
target_link_libraries(m2r_bench_drive_planner PRIVATE m2r::planner ${OMPL_LIBRARIES})

# Profiling driver of the sequence search (docs/performance.md, "Reconfiguration planning"): fixed seeded
# start/goal pairs planned and replayed, median and p95 of the planning time; run it under perf or callgrind.
add_executable(m2r_plan_search_profile plan_search_profile.cpp)
target_link_libraries(m2r_plan_search_profile PRIVATE m2r::planner)
# planner_test_util.hpp: the seeded start/goal builders of tests/planner/sequence_test.cpp
target_include_directories(m2r_plan_search_profile PRIVATE ${PROJECT_SOURCE_DIR}/tests/planner)

# Reconfiguration planning over seeded random start/goal pairs (docs/performance.md, "Reconfiguration
# planning"): m2r_bench_plan [--modules 4,6,8,10,12] [--pairs 50] [--seed 1] [--time-limit 10] [--log F] [--dump DIR].
add_executable(m2r_bench_plan plan_benchmark.cpp)
target_link_libraries(m2r_bench_plan PRIVATE m2r::planner CLI11::CLI11 nlohmann_json::nlohmann_json)
target_include_directories(m2r_bench_plan PRIVATE ${PROJECT_SOURCE_DIR}/tests/planner)  # --upright's trees
if(M2R_BUILD_TESTS)
  # A smoke run: three pairs of four modules, every plan replayed (exit 1 if one does not replay).
  add_test(NAME plan_benchmark_smoke COMMAND m2r_bench_plan --modules 4 --pairs 3 --time-limit 2)
  set_tests_properties(plan_benchmark_smoke PROPERTIES LABELS slow TIMEOUT 120)
  # Bad flags, an unwritable log, a --dump directory that cannot be made and an empty --log or --dump path
  # exit 2 with a message, before any planning.
  add_test(NAME plan_benchmark_bad_input
           COMMAND sh -c "for a in '--relaxed-time-limit nan' '--time-limit nan' '--relaxed-time-limit -1' '--toppling-budget nan' '--toppling-budget 1.5' '--full-budget-joints -1' '--full-budget-joints x' '--joint-time-limit 0' '--joint-time-limit nan' '--drive-time-limit -1' '--drive-time-limit inf' '--log /dev/null/x' '--dump /dev/null/x' '--dump /etc/passwd'; do \
                          $<TARGET_FILE:m2r_bench_plan> --modules 2 --pairs 1 $a 2>&1 | grep -q 'm2r_bench_plan: error: --' || exit 1; \
                          $<TARGET_FILE:m2r_bench_plan> --modules 2 --pairs 1 $a >/dev/null 2>&1; [ $? -eq 2 ] || exit 1; done; \
                          for f in --log --dump; do \
                          $<TARGET_FILE:m2r_bench_plan> --modules 2 --pairs 1 $f '' 2>&1 | grep -q \"error: $f: expected a path\" || exit 1; \
                          $<TARGET_FILE:m2r_bench_plan> --modules 2 --pairs 1 $f '' >/dev/null 2>&1; [ $? -eq 2 ] || exit 1; done")
  set_tests_properties(plan_benchmark_bad_input PROPERTIES LABELS cli TIMEOUT 60)
endif()

# The planar swarm physics at scale (docs/performance.md, "Swarm: planar physics"): one Box2D step plus a fan
# of 5 ultrasonic rays per module, 100 to 30 000 wandering modules.
add_executable(m2r_bench_swarm_physics bench_swarm_physics.cpp)
target_link_libraries(m2r_bench_swarm_physics PRIVATE m2r::swarm benchmark::benchmark TBB::tbb)

# World collision on 50 free modules beside FCL's own broadphase on the same boxes (docs/performance.md,
# "World collision"): m2r_bench_world_collision.
add_executable(m2r_bench_world_collision world_collision_bench.cpp)
target_link_libraries(m2r_bench_world_collision PRIVATE m2r::planner fcl benchmark::benchmark)
if(M2R_BUILD_TESTS)
  # A smoke run: every query a few times (times are not checked: they belong to the benchmark).
  add_test(NAME world_collision_benchmark_smoke COMMAND m2r_bench_world_collision --benchmark_min_time=0.01)
  set_tests_properties(world_collision_benchmark_smoke PROPERTIES LABELS slow TIMEOUT 120)
endif()
