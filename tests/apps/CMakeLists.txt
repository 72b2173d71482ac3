# CLI tests: run build/bin/m2r as a subprocess. Each depends on the m2r target being built.
# Label cli, 60 s: every case takes < 0.2 s in Release (docs/testing.md).
set(M2R_TEST_LABEL cli)
set(M2R_TEST_TIMEOUT 60)
m2r_add_test(cli_topology_test SOURCES cli_topology_test.cpp LIBS m2r::topology nlohmann_json::nlohmann_json)
add_dependencies(cli_topology_test m2r)
m2r_add_test(cli_dynamics_test SOURCES cli_dynamics_test.cpp LIBS m2r::dynamics nlohmann_json::nlohmann_json)
add_dependencies(cli_dynamics_test m2r)
# 100 000-module files (docs/performance.md, "Large inputs"): up to 6 s per case in Release (50 s while the
# loader looked ids up by a linear scan).
m2r_add_test(cli_large_input_test SOURCES cli_large_input_test.cpp LIBS nlohmann_json::nlohmann_json
             LABEL slow TIMEOUT 120)
add_dependencies(cli_large_input_test m2r)
m2r_add_test(cli_floor_test SOURCES cli_floor_test.cpp LIBS m2r::dynamics nlohmann_json::nlohmann_json)
add_dependencies(cli_floor_test m2r)
# m2r view (apps/m2r/cmd_view.cpp): the pages' data against forward kinematics, the plan's world states and
# the recording's frames; bad inputs (docs/viewer.md).
m2r_add_test(cli_view_test SOURCES cli_view_test.cpp LIBS m2r::report nlohmann_json::nlohmann_json)
add_dependencies(cli_view_test m2r)
add_subdirectory(render)  # m2r::report unit, CLI and render tests (tests/apps/render/CMakeLists.txt)
add_subdirectory(viewer)  # the 3-D viewer's page in headless Chromium (tests/apps/viewer/CMakeLists.txt)
# The time grid at its limit is 10^6 contact-statics LPs on the floor (22 s in Release, 470 s under ASan):
# label slow, so it runs in the Release pass only.
m2r_add_test(cli_hostile_test SOURCES cli_hostile_test.cpp LIBS m2r::topology nlohmann_json::nlohmann_json
             GROUP "CliHostile.CheckTimeGridIsBounded" slow 120)
add_dependencies(cli_hostile_test m2r)
# m2r replay with hand-written plans (docs/planner.md, "Replay").
m2r_add_test(cli_replay_test SOURCES cli_replay_test.cpp LIBS nlohmann_json::nlohmann_json)
add_dependencies(cli_replay_test m2r)
# m2r plan and m2r replay (apps/m2r/cmd_plan.cpp): each case plans and replays small scenes (< 0.4 s each).
m2r_add_test(cli_plan_test SOURCES cli_plan_test.cpp LIBS Eigen3::Eigen nlohmann_json::nlohmann_json
             GROUP "*Chromium*" render 60)
add_dependencies(cli_plan_test m2r)
# m2r validate on scenes (planner scenes, docs/scene-format.md).
m2r_add_test(cli_scene_test SOURCES cli_scene_test.cpp LIBS m2r::planner nlohmann_json::nlohmann_json)
add_dependencies(cli_scene_test m2r)
# m2r simulate (the swarm simulator's command): plans executed, recordings and final scenes read back.
m2r_add_test(cli_simulate_test SOURCES cli_simulate_test.cpp LIBS nlohmann_json::nlohmann_json)
add_dependencies(cli_simulate_test m2r)
# m2r world, m2r validate on worlds, m2r replay --recording (docs/world-format.md, docs/recording-format.md).
m2r_add_test(cli_world_test SOURCES cli_world_test.cpp LIBS m2r::swarm nlohmann_json::nlohmann_json)
add_dependencies(cli_world_test m2r)
# The Python module (apps/python): pytest files, label python (tests/apps/python/CMakeLists.txt).
if(M2R_BUILD_PYTHON)
  add_subdirectory(python)
endif()
