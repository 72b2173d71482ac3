# The Python module's tests (pytest under the interpreter the module is built for, docs/python.md): one CTest
# test per file, label python. They import build/python/m2r and run build/bin/m2r as their oracle. Measured in
# Release on the 2-core machine (docs/testing.md); the timeouts are 10-60x that (a loaded machine).
set(_m2r_pytests
  test_stubs.py:30              # 0.5 s
  test_errors.py:30             # 1.4 s (the CLI once per bad file)
  test_numpy_args.py:30         # 0.4 s
  test_dynamics.py:30           # 0.5 s
  test_check_enumerate.py:30    # 1.2 s
  test_plan_sim.py:30           # 0.6 s
  test_refcount.py:30           # 1.1 s (10 000 calls per case)
  test_sigint.py:60             # 5.9 s (four children, each interrupted after 1-1.5 s)
  test_example.py:30            # 1.5 s
  test_viewer.py:30)            # pages of m2r view, compared byte for byte
foreach(entry ${_m2r_pytests})
  string(REPLACE ":" ";" parts ${entry})
  list(GET parts 0 file)
  list(GET parts 1 timeout)
  string(REGEX REPLACE "\\.py$" "" name ${file})
  add_test(NAME python_${name}
           COMMAND ${M2R_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/${file}
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(python_${name} PROPERTIES LABELS python TIMEOUT ${timeout}
                       ENVIRONMENT "M2R_BINARY_DIR=${PROJECT_BINARY_DIR};PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1")
endforeach()
