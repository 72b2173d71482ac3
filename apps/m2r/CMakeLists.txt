add_executable(m2r main.cpp)
target_link_libraries(m2r PRIVATE m2r::swarm CLI11::CLI11 nlohmann_json::nlohmann_json)
