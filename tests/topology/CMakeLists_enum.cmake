# Enumeration, symmetry and canonical-form tests (docs/enumeration.md). Included from tests/CMakeLists.txt.
set(M2R_ENUM_TEST_DIR ${CMAKE_CURRENT_LIST_DIR})
# Label unit, 60 s: the longest case takes 1.6 s in Release (docs/testing.md).
set(M2R_TEST_TIMEOUT 60)
m2r_add_test(topology_symmetry_test SOURCES ${M2R_ENUM_TEST_DIR}/symmetry_test.cpp LIBS m2r::topology)
m2r_add_test(topology_canonical_test SOURCES ${M2R_ENUM_TEST_DIR}/canonical_test.cpp LIBS m2r::topology)
m2r_add_test(topology_enumeration_test SOURCES ${M2R_ENUM_TEST_DIR}/enumeration_test.cpp LIBS m2r::topology)
# m2r enumerate as a subprocess (CLI, checkpoints, MPI, report); lives with the other CLI tests.
m2r_add_test(enumerate_cli_test SOURCES ${M2R_ENUM_TEST_DIR}/../apps/enumerate_cli_test.cpp
             LIBS m2r::topology nlohmann_json::nlohmann_json LABEL cli TIMEOUT 60
             GROUP "*Mpi*" mpi 60 GROUP "*Chromium*" render 60)
add_dependencies(enumerate_cli_test m2r)
