# The m2r command-line tool. One cmd_*.cpp per subcommand; shared pieces in cli_common.*.
add_executable(m2r
  main.cpp
  cli_common.cpp
  cmd_validate.cpp
  cmd_kinematics.cpp
  cmd_export.cpp
  cmd_draw.cpp)
target_link_libraries(m2r PRIVATE m2r::swarm CLI11::CLI11 nlohmann_json::nlohmann_json)
target_link_libraries(m2r PRIVATE m2r::report)
