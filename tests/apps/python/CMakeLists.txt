# The Python module's tests (pytest under the interpreter the module is built for, docs/python.md): one CTest
# test per file, label python. They import build/python/m2r and run build/bin/m2r as their oracle. Measured in
# Release on the 2-core machine (docs/testing.md); the timeouts are 5-10x that.
set(_m2r_pytests
  test_stubs.py:30
  test_errors.py:60
  test_numpy_args.py:30
  test_dynamics.py:60
  test_check_enumerate.py:120
  test_plan_sim.py:180
  test_refcount.py:120
  test_sigint.py:120
  test_example.py:120)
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
