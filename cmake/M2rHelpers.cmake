# m2r_add_test(NAME SOURCES... [LIBS ...] [LABEL label] [TIMEOUT seconds]
#              [GROUP gtest-filter label seconds]...)
# One GoogleTest executable registered with CTest; every test case it holds gets the CTest label LABEL
# and the timeout TIMEOUT. Defaults: the variables M2R_TEST_LABEL and M2R_TEST_TIMEOUT when the calling
# folder sets them, else label unit and 120 s. Labels (docs/testing.md): unit (in-process library
# tests), cli (runs build/bin/m2r as a subprocess), render (headless Chromium), mpi (mpirun), slow (large
# inputs). Fit TIMEOUT to about 3-5x the measured time so that a hang costs little.
# Each GROUP gives the test cases matching a --gtest_filter pattern (e.g. "*Mpi*") their own label and
# timeout; they are left out of the executable's default group.
# Every timeout is multiplied by M2R_TEST_TIMEOUT_SCALE: 1 for the plain build, 10 under the sanitizers
# (ASan + UBSan run the same tests several times slower, and a CLI test's subprocesses are instrumented too).
# Tests run with the repository root as working directory so they can find examples/ and modules/.
if(M2R_SANITIZE)
  set(M2R_TEST_TIMEOUT_SCALE 10 CACHE STRING "Factor applied to every test timeout")
else()
  set(M2R_TEST_TIMEOUT_SCALE 1 CACHE STRING "Factor applied to every test timeout")
endif()
# The one object that holds the absolute paths (cmake/test_paths.cpp.in), made on first use.
macro(m2r_test_paths_library)
  if(NOT TARGET m2r_test_paths)
    configure_file(${PROJECT_SOURCE_DIR}/cmake/test_paths.cpp.in ${PROJECT_BINARY_DIR}/generated/test_paths.cpp @ONLY)
    add_library(m2r_test_paths STATIC ${PROJECT_BINARY_DIR}/generated/test_paths.cpp)
    target_include_directories(m2r_test_paths PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  endif()
endmacro()

function(m2r_add_test name)
  cmake_parse_arguments(ARG "" "LABEL;TIMEOUT" "SOURCES;LIBS;GROUP" ${ARGN})
  if(NOT ARG_LABEL)
    set(ARG_LABEL unit)
    if(M2R_TEST_LABEL)
      set(ARG_LABEL ${M2R_TEST_LABEL})
    endif()
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
    if(M2R_TEST_TIMEOUT)
      set(ARG_TIMEOUT ${M2R_TEST_TIMEOUT})
    endif()
  endif()
  math(EXPR ARG_TIMEOUT "${ARG_TIMEOUT} * ${M2R_TEST_TIMEOUT_SCALE}")
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  # M2R_SOURCE_DIR / M2R_BINARY_DIR come from tests/support/test_paths.hpp, force-included, so that no
  # absolute path is on the command line and ccache serves test objects across clone folders.
  m2r_test_paths_library()
  target_link_libraries(${name} PRIVATE m2r_test_paths)
  target_compile_options(${name} PRIVATE -include ${PROJECT_SOURCE_DIR}/tests/support/test_paths.hpp)
  list(LENGTH ARG_GROUP group_items)
  math(EXPR group_mod "${group_items} % 3")
  if(NOT group_mod EQUAL 0)
    message(FATAL_ERROR "m2r_add_test(${name}): GROUP takes three values (filter label seconds), got ${ARG_GROUP}")
  endif()
  set(excluded "")
  set(i 0)
  while(i LESS group_items)
    math(EXPR j1 "${i} + 1")
    math(EXPR j2 "${i} + 2")
    list(GET ARG_GROUP ${i} filter)
    list(GET ARG_GROUP ${j1} label)
    list(GET ARG_GROUP ${j2} seconds)
    math(EXPR seconds "${seconds} * ${M2R_TEST_TIMEOUT_SCALE}")
    gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
                         TEST_FILTER "${filter}" PROPERTIES LABELS ${label} TIMEOUT ${seconds})
    string(APPEND excluded "${excluded_sep}${filter}")
    set(excluded_sep ":")
    math(EXPR i "${i} + 3")
  endwhile()
  if(excluded)
    gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
                         TEST_FILTER "-${excluded}" PROPERTIES LABELS ${ARG_LABEL} TIMEOUT ${ARG_TIMEOUT})
  else()
    gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
                         PROPERTIES LABELS ${ARG_LABEL} TIMEOUT ${ARG_TIMEOUT})
  endif()
endfunction()
