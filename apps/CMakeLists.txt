add_subdirectory(m2r)
