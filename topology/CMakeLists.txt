# m2r::topology — the module as data, assemblies, kinematics, collision, export. Links nothing of m2r.
set(M2R_DEFAULT_MODULE_FILE ${PROJECT_SOURCE_DIR}/modules/m2rbot.yaml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${M2R_DEFAULT_MODULE_FILE})
file(READ ${M2R_DEFAULT_MODULE_FILE} M2R_DEFAULT_MODULE_YAML)
configure_file(src/default_module.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/default_module.cpp @ONLY)

add_library(m2r_topology
  src/se3.cpp
  src/text.cpp
  src/input_file.cpp
  src/module_spec.cpp
  src/module_spec_floor.cpp
  src/floor_contact.cpp
  src/docking.cpp
  src/assembly.cpp
  src/kinematic_tree.cpp
  src/forward_kinematics.cpp
  src/collision.cpp
  src/export_urdf.cpp
  src/export_mjcf.cpp
  src/random_assembly.cpp
  src/symmetry.cpp
  src/canonical.cpp
  src/enumeration_closed_form.cpp
  src/enumeration_lattice.cpp
  src/enumeration_search.cpp
  src/enumeration_rings.cpp
  src/enumeration_feasibility.cpp
  src/enumeration_floor.cpp
  src/enumeration_statistics.cpp
  src/enumeration_runner.cpp
  src/termination.cpp
  src/cpus.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/default_module.cpp)
add_library(m2r::topology ALIAS m2r_topology)
target_include_directories(m2r_topology PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(m2r_topology
  PUBLIC Eigen3::Eigen
  PRIVATE yaml-cpp fcl Boost::graph nlohmann_json::nlohmann_json TBB::tbb)
