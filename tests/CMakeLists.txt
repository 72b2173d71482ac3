include(GoogleTest)
find_package(GTest REQUIRED)
add_subdirectory(topology)
add_subdirectory(dynamics)
