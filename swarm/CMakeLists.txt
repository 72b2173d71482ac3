# m2r::swarm — the swarm simulator (docs/swarm.md). Links planner and below. Box2D (the planar physics) and
# MuJoCo (the mujoco physics) are its own dependencies, linked privately by path so that the exported
# package needs neither find_package in consumers.
find_package(box2d REQUIRED CONFIG)
find_package(mujoco REQUIRED)
add_library(m2r_swarm
  src/physics.cpp)
add_library(m2r::swarm ALIAS m2r_swarm)
# World files and recordings (world.hpp, recording.hpp).
target_sources(m2r_swarm PRIVATE src/world.cpp src/recording.cpp src/recording_check.cpp)
# Sensors and the latch (sensors.hpp, latch.hpp).
target_sources(m2r_swarm PRIVATE src/sensors.cpp src/latch.cpp)
# The two physics (planar_physics.hpp: Box2D; mujoco_physics.hpp: MuJoCo).
target_sources(m2r_swarm PRIVATE src/planar_physics.cpp src/mujoco_physics.cpp)
# Controllers, the coordinator and the simulation loop (controller.hpp, coordinator.hpp, simulator.hpp).
target_sources(m2r_swarm PRIVATE src/controller.cpp src/coordinator.cpp src/simulator.cpp)
target_include_directories(m2r_swarm PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_include_directories(m2r_swarm PRIVATE ${PROJECT_SOURCE_DIR}/topology/src)
get_target_property(M2R_BOX2D_INCLUDE box2d::box2d INTERFACE_INCLUDE_DIRECTORIES)
get_target_property(M2R_MUJOCO_INCLUDE mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(m2r_swarm SYSTEM PRIVATE ${M2R_BOX2D_INCLUDE} ${M2R_MUJOCO_INCLUDE})
target_link_libraries(m2r_swarm PUBLIC m2r::planner
                      PRIVATE $<TARGET_FILE:box2d::box2d> $<TARGET_FILE:mujoco::mujoco>
                              yaml-cpp nlohmann_json::nlohmann_json fcl TBB::tbb)
