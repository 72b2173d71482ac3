# m2r::swarm — simulator of many mobile modules (not yet implemented). Links planner and below.
add_library(m2r_swarm INTERFACE)
add_library(m2r::swarm ALIAS m2r_swarm)
target_link_libraries(m2r_swarm INTERFACE m2r::planner)
