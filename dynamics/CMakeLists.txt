# m2r::dynamics — the automatic model of any tree assembly. Links topology only.
add_library(m2r_dynamics INTERFACE)
add_library(m2r::dynamics ALIAS m2r_dynamics)
target_include_directories(m2r_dynamics INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(m2r_dynamics INTERFACE m2r::topology)
