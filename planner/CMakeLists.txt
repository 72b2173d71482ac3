# m2r::planner — reconfiguration sequences and motion planning (docs/planner.md). Links dynamics and below;
# OMPL (motion planning) and FCL (collision, through topology) are its own dependencies.
find_package(ompl REQUIRED)
add_library(m2r_planner
  src/plan_verdict.cpp)
add_library(m2r::planner ALIAS m2r_planner)
# Scenes, the world state and its collision (scene.hpp, world_state.hpp, world_collision.hpp). The scene
# reader shares topology's checked YAML access (topology/src/yaml_reader.hpp, header only).
target_sources(m2r_planner PRIVATE
  src/scene.cpp
  src/world_collision.cpp
  src/world_state.cpp)
target_include_directories(m2r_planner PRIVATE ${PROJECT_SOURCE_DIR}/topology/src)
target_link_libraries(m2r_planner PRIVATE yaml-cpp fcl nlohmann_json::nlohmann_json)
# Motion planning with OMPL (drive_planner.hpp, joint_planner.hpp).
target_sources(m2r_planner PRIVATE src/drive_planner.cpp src/joint_planner.cpp)
# Plans as data and their replay (plan.hpp, replay.hpp). PLAN.json is written with nlohmann-json and read
# with yaml-cpp (JSON is YAML), whose line numbers name the offending value.
target_sources(m2r_planner PRIVATE src/plan.cpp src/replay.cpp)
target_link_libraries(m2r_planner PRIVATE yaml-cpp nlohmann_json::nlohmann_json fcl)
# Docking from the floor, the mapping bound and the sequence search (floor_docking.hpp, sequence.hpp).
target_sources(m2r_planner PRIVATE src/floor_docking.cpp src/dock_mapping.cpp src/sequence.cpp)
target_include_directories(m2r_planner PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
# OMPL's headers stay private (src/ only); its library is linked by path so that the exported package
# needs no find_package(ompl) in consumers.
target_include_directories(m2r_planner SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
target_link_libraries(m2r_planner PUBLIC m2r::dynamics PRIVATE ${OMPL_LIBRARIES})
