# Tests of m2r::swarm (swarm/include/m2r/swarm/), one executable per header's algorithm.
# Sensors and the latch (sensors.hpp, latch.hpp), on a test double of the physics (box_world_physics.hpp).
# Each runs in about 0.1 s in Release; 10 s leaves room for the sanitizer build.
m2r_add_test(swarm_sensors_test SOURCES sensors_test.cpp LIBS m2r::swarm LABEL unit TIMEOUT 10)
m2r_add_test(swarm_latch_test SOURCES latch_test.cpp LIBS m2r::swarm LABEL unit TIMEOUT 10)
# The sensors on the real planar physics (needs planar_physics.cpp's makePlanarPhysics).
m2r_add_test(swarm_sensors_planar_test SOURCES sensors_planar_test.cpp LIBS m2r::swarm LABEL unit TIMEOUT 10)
# The MuJoCo physics (mujoco_physics.hpp); the test also compiles the MJCF text with MuJoCo on its own.
include(${PROJECT_SOURCE_DIR}/cmake/M2rPeers.cmake)
m2r_add_test(swarm_mujoco_physics_test SOURCES mujoco_physics_test.cpp LIBS m2r::swarm m2r_peer_mujoco LABEL unit
             TIMEOUT 10)
# World files and random worlds (world.hpp, docs/world-format.md).
m2r_add_test(swarm_world_test SOURCES world_test.cpp LIBS m2r::swarm fcl TIMEOUT 60)
# Recordings: writer, reader, cursor and the independent re-check (recording.hpp, docs/recording-format.md).
m2r_add_test(swarm_recording_test SOURCES recording_test.cpp LIBS m2r::swarm fcl TIMEOUT 60)
# The planar physics (Box2D): drive closed forms, friction, collisions, rays, docks, joints and stall.
m2r_add_test(swarm_planar_physics_test SOURCES planar_physics_test.cpp LIBS m2r::swarm LABEL unit TIMEOUT 60)
# The controllers, the coordinator and the simulation loop (controller.hpp, coordinator.hpp, simulator.hpp).
# Each runs in well under 2 s in Release (the simulator test: 11 runs in about 1 s); 30 s leaves room for the
# sanitizer build.
m2r_add_test(swarm_controller_test SOURCES controller_test.cpp LIBS m2r::swarm LABEL unit TIMEOUT 30)
m2r_add_test(swarm_coordinator_test SOURCES coordinator_test.cpp LIBS m2r::swarm LABEL unit TIMEOUT 30)
m2r_add_test(swarm_simulator_test SOURCES simulator_test.cpp LIBS m2r::swarm LABEL unit TIMEOUT 30)
