# The m2r command-line tool. One cmd_*.cpp per subcommand; shared pieces in cli_common.*.
# `m2r paper`'s default assembly, compiled in (as topology compiles in modules/m2rbot.yaml) so that the
# command runs from any folder and when installed.
set(M2R_PAPER_EXAMPLE_FILE ${PROJECT_SOURCE_DIR}/examples/assemblies/two-branch.yaml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${M2R_PAPER_EXAMPLE_FILE})
file(READ ${M2R_PAPER_EXAMPLE_FILE} M2R_PAPER_EXAMPLE_YAML)
configure_file(paper_example.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/paper_example.cpp @ONLY)
add_executable(m2r
  ${CMAKE_CURRENT_BINARY_DIR}/paper_example.cpp
  main.cpp
  cli_common.cpp
  cmd_validate.cpp
  cmd_kinematics.cpp
  cmd_export.cpp
  cmd_draw.cpp
  dynamics_cli.cpp
  cmd_model.cpp
  cmd_check.cpp
  check_support.cpp
  floor_cli.cpp
  cmd_bench.cpp
  cmd_paper.cpp
  cmd_enumerate.cpp
  enumerate_io.cpp
  enumerate_report.cpp
  enumerate_mpi.cpp
  cmd_replay.cpp
  cmd_plan.cpp
  cmd_simulate.cpp
  cmd_world.cpp
  cmd_view.cpp)
target_link_libraries(m2r PRIVATE m2r::swarm CLI11::CLI11 nlohmann_json::nlohmann_json)
target_link_libraries(m2r PRIVATE m2r::report)
# m2r view tells the kind of its FILE from the parsed YAML/JSON (cmd_view.cpp).
target_link_libraries(m2r PRIVATE yaml-cpp)
# The version a checkpoint records (m2r enumerate refuses a checkpoint of another version).
target_compile_definitions(m2r PRIVATE M2R_VERSION="${PROJECT_VERSION}")

# m2r enumerate under mpirun: m2r loads libm2r_mpi.so from its own folder with dlopen (enumerate_mpi.hpp), so
# neither linking nor running m2r needs MPI. The plugin is built when MPI (Debian libopenmpi-dev) is found.
target_link_libraries(m2r PRIVATE ${CMAKE_DL_LIBS})
include(GNUInstallDirs)
file(RELATIVE_PATH _m2r_plugin_dir ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR} ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}/m2r)
target_compile_definitions(m2r PRIVATE M2R_MPI_PLUGIN_DIR="${_m2r_plugin_dir}")
find_package(MPI COMPONENTS CXX)
if(MPI_CXX_FOUND)
  add_library(m2r_mpi MODULE enumerate_mpi_plugin.cpp)
  target_link_libraries(m2r_mpi PRIVATE MPI::MPI_CXX)
  set_target_properties(m2r_mpi PROPERTIES OUTPUT_NAME m2r_mpi PREFIX lib LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
  add_dependencies(m2r m2r_mpi)
  # Installed next to m2r's libraries; m2r finds it relative to its own folder (M2R_MPI_PLUGIN_DIR).
  include(GNUInstallDirs)
  install(TARGETS m2r_mpi LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/m2r)
else()
  message(STATUS "MPI not found: m2r enumerate runs in one process only (no libm2r_mpi.so)")
endif()
