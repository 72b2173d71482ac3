# Installation and a CMake package, so that users can `find_package(m2r)` and link m2r::topology,
# m2r::dynamics, ... (checked by tests/cmake_export, a tiny consumer project built against an install).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(_m2r_layers m2r_topology m2r_dynamics m2r_planner m2r_swarm)
set_target_properties(m2r_topology PROPERTIES EXPORT_NAME topology)
set_target_properties(m2r_dynamics PROPERTIES EXPORT_NAME dynamics)
set_target_properties(m2r_planner PROPERTIES EXPORT_NAME planner)
set_target_properties(m2r_swarm PROPERTIES EXPORT_NAME swarm)

install(TARGETS ${_m2r_layers} EXPORT m2rTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS m2r RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(layer topology dynamics planner)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${layer}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endforeach()
install(FILES ${PROJECT_SOURCE_DIR}/modules/m2rbot.yaml DESTINATION ${CMAKE_INSTALL_DATADIR}/m2r/modules)
install(EXPORT m2rTargets NAMESPACE m2r:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/m2r)

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/m2rConfig.cmake.in
  ${PROJECT_BINARY_DIR}/m2rConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/m2r)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/m2rConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/m2rConfig.cmake ${PROJECT_BINARY_DIR}/m2rConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/m2r)
