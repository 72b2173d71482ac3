add_subdirectory(report)
add_subdirectory(m2r)
