# m2r::planner — reconfiguration sequences and motion planning (not yet implemented). Links dynamics and below.
add_library(m2r_planner INTERFACE)
add_library(m2r::planner ALIAS m2r_planner)
target_link_libraries(m2r_planner INTERFACE m2r::dynamics)
