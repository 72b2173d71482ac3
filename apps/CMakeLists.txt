add_subdirectory(report)
add_subdirectory(m2r)
add_subdirectory(python)  # the Python module (optional: M2R_BUILD_PYTHON, docs/python.md)
