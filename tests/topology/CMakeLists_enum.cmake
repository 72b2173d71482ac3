# Enumeration, symmetry and canonical-form tests (docs/enumeration.md). Included from tests/CMakeLists.txt.
set(M2R_ENUM_TEST_DIR ${CMAKE_CURRENT_LIST_DIR})
# Label unit, 60 s: the longest case takes 1.6 s in Release (docs/testing.md).
set(M2R_TEST_TIMEOUT 60)
m2r_add_test(topology_symmetry_test SOURCES ${M2R_ENUM_TEST_DIR}/symmetry_test.cpp LIBS m2r::topology)
m2r_add_test(topology_canonical_test SOURCES ${M2R_ENUM_TEST_DIR}/canonical_test.cpp LIBS m2r::topology)
m2r_add_test(topology_enumeration_test SOURCES ${M2R_ENUM_TEST_DIR}/enumeration_test.cpp LIBS m2r::topology)
# The floor and motion load cases against contact statics (the LP of m2r::dynamics) called directly. The
# brute force over every description of n <= 5 (37 s in Release, 530 s under ASan) is label slow: it runs in
# the Release pass, the other cases of this file exercise the same code under the sanitizers.
m2r_add_test(topology_enumeration_floor_test SOURCES ${M2R_ENUM_TEST_DIR}/enumeration_floor_test.cpp
             LIBS m2r::topology m2r::dynamics TIMEOUT 300
             GROUP "EnumerationFloor.CountsMatchABruteForceOverEveryDescription" slow 300)
# m2r enumerate as a subprocess (CLI, checkpoints, MPI, report); lives with the other CLI tests.
m2r_add_test(enumerate_cli_test SOURCES ${M2R_ENUM_TEST_DIR}/../apps/enumerate_cli_test.cpp
             LIBS m2r::topology m2r::dynamics nlohmann_json::nlohmann_json LABEL cli TIMEOUT 60
             GROUP "*Mpi*" mpi 60 GROUP "*Chromium*" render 60)
add_dependencies(enumerate_cli_test m2r)
m2r_add_test(topology_termination_test SOURCES ${M2R_ENUM_TEST_DIR}/termination_test.cpp LIBS m2r::topology)
m2r_add_test(topology_module_lattice_test SOURCES ${M2R_ENUM_TEST_DIR}/module_lattice_test.cpp LIBS m2r::topology)
# The installed m2r under mpirun: the MPI plugin is installed with it and found next to it (../lib/m2r).
if(NOT M2R_SANITIZE)
  add_test(NAME enumerate_installed_mpi
           COMMAND bash ${M2R_ENUM_TEST_DIR}/../apps/enumerate_installed_mpi.sh ${PROJECT_BINARY_DIR})
  set_tests_properties(enumerate_installed_mpi PROPERTIES LABELS "mpi;no_sanitizer" TIMEOUT 300 SKIP_RETURN_CODE 77)
endif()
