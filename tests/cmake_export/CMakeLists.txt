# A user's project: finds an installed m2r and builds against it (run by tests/cmake_export/run.sh).
cmake_minimum_required(VERSION 3.22)
project(m2r_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(m2r REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE m2r::dynamics)
