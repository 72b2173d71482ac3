# Tests of m2r::swarm (swarm/include/m2r/swarm/), one executable per header's algorithm.
# World files and random worlds (world.hpp, docs/world-format.md).
m2r_add_test(swarm_world_test SOURCES world_test.cpp LIBS m2r::swarm fcl TIMEOUT 60)
# Recordings: writer, reader, cursor and the independent re-check (recording.hpp, docs/recording-format.md).
m2r_add_test(swarm_recording_test SOURCES recording_test.cpp LIBS m2r::swarm fcl TIMEOUT 60)
