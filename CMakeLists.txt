cmake_minimum_required(VERSION 3.22)
project(m2r VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(M2R_BUILD_TESTS "Build the test suite" ON)
option(M2R_BUILD_BENCHMARKS "Build the benchmarks (Google Benchmark, peers)" ON)
option(M2R_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

add_compile_options(-Wall -Wextra -Wpedantic)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # GCC 12 (Debian 12's compiler) reports impossible 2^63-byte copies in libstdc++'s inlined
  # `"text" + std::string` at -O2 (-Wrestrict, -Wstringop-overread): known false positives, gone in GCC 13.
  # Silenced so that a real warning is not lost among them.
  add_compile_options(-Wno-restrict -Wno-stringop-overread)
endif()
if(M2R_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # The instrumentation makes GCC's flow analysis report std::regex and std::function members as
    # "may be used uninitialized"; the plain build, which checks the same code, has no such warning.
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED COMPONENTS graph)
find_package(yaml-cpp REQUIRED)
find_package(fcl REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(TBB REQUIRED)  # the enumeration's thread pool (topology/src/enumeration_runner.cpp)

include(cmake/M2rHelpers.cmake)

add_subdirectory(topology)
add_subdirectory(dynamics)
add_subdirectory(planner)
add_subdirectory(swarm)
add_subdirectory(apps)

if(M2R_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(M2R_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

include(cmake/M2rInstall.cmake)
if(M2R_BUILD_TESTS AND NOT M2R_SANITIZE)
  add_test(NAME cmake_export_consumer
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/cmake_export/run.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(cmake_export_consumer PROPERTIES LABELS "cli;no_sanitizer" TIMEOUT 120)
endif()
