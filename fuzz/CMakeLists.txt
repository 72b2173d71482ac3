# libFuzzer targets for the file readers (docs/testing.md). A separate configuration, built with clang:
#   scripts/fuzz.sh [SECONDS]        (configures build-fuzz/ from this folder with CXX=clang++)
# The library is built from the repository root below with -fsanitize=fuzzer-no-link,address,undefined so
# that libFuzzer sees the coverage of the parsers; the tests, benchmarks and apps are not built.
cmake_minimum_required(VERSION 3.22)
project(m2r_fuzz LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "the fuzzers need clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
set(M2R_BUILD_TESTS OFF CACHE BOOL "" FORCE)
set(M2R_BUILD_BENCHMARKS OFF CACHE BOOL "" FORCE)
set(M2R_SANITIZE OFF CACHE BOOL "" FORCE)
set(M2R_BUILD_PYTHON OFF CACHE BOOL "" FORCE)  # the Python module (apps/python) is not fuzzed
add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                    -fno-omit-frame-pointer)
add_link_options(-fsanitize=address,undefined)
add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/.. m2r)

# m2r_add_fuzzer(NAME SOURCE LIBS...): one libFuzzer binary in build-fuzz/bin/.
function(m2r_add_fuzzer name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${name} PRIVATE M2R_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/..")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endfunction()

m2r_add_fuzzer(m2r_fuzz_assembly fuzz_assembly.cpp m2r::topology)
m2r_add_fuzzer(m2r_fuzz_module_spec fuzz_module_spec.cpp m2r::topology)
m2r_add_fuzzer(m2r_fuzz_trajectory_csv fuzz_trajectory_csv.cpp m2r::dynamics)
add_custom_target(m2r_fuzzers DEPENDS m2r_fuzz_assembly m2r_fuzz_module_spec m2r_fuzz_trajectory_csv)
