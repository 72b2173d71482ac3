# m2r_add_test(NAME SOURCES... [LIBS ...]): one GoogleTest executable registered with CTest.
# Tests run with the repository root as working directory so they can find examples/ and modules/.
function(m2r_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE M2R_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             M2R_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60)
endfunction()
