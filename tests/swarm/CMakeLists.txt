# Tests of m2r::swarm (swarm/include/m2r/swarm/), one executable per header's algorithm.
# The planar physics (Box2D): drive closed forms, friction, collisions, rays, docks, joints and stall.
m2r_add_test(swarm_planar_physics_test SOURCES planar_physics_test.cpp LIBS m2r::swarm LABEL unit TIMEOUT 60)
