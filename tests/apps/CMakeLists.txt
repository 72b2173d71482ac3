# CLI tests: run build/bin/m2r as a subprocess. Each depends on the m2r target being built.
m2r_add_test(cli_topology_test SOURCES cli_topology_test.cpp LIBS m2r::topology nlohmann_json::nlohmann_json)
add_dependencies(cli_topology_test m2r)
m2r_add_test(cli_dynamics_test SOURCES cli_dynamics_test.cpp LIBS m2r::dynamics nlohmann_json::nlohmann_json)
add_dependencies(cli_dynamics_test m2r)
add_subdirectory(render)  # m2r::report unit, CLI and render tests (tests/apps/render/CMakeLists.txt)
m2r_add_test(cli_hostile_test SOURCES cli_hostile_test.cpp LIBS m2r::topology nlohmann_json::nlohmann_json)
add_dependencies(cli_hostile_test m2r)
