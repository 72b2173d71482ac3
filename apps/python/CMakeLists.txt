# The Python module `m2r` (docs/python.md): pybind11 bindings over the libraries, no second implementation.
# Built against Debian's /usr/bin/python3 (the interpreter Debian's python3-numpy and python3-pytest serve;
# another python3 may come first on PATH). The package lands in build/python/m2r, so that
# `PYTHONPATH=build/python /usr/bin/python3 -c "import m2r"` works from the build tree; `cmake --install`
# puts it in <prefix>/lib/python3.X/dist-packages/m2r (M2R_PYTHON_INSTALL_DIR; on Debian's sys.path for the
# prefix /usr/local).
#
# Option M2R_BUILD_PYTHON: ON by default when the Python 3 headers (python3-dev) and pybind11 (pybind11-dev)
# are found; OFF with a message saying what is missing otherwise. Not built with M2R_SANITIZE (the extension
# would need the sanitizer runtime preloaded into the interpreter).
if(NOT Python_EXECUTABLE)
  if(Python3_EXECUTABLE)
    set(Python_EXECUTABLE ${Python3_EXECUTABLE})
  elseif(EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
endif()
find_package(Python 3 COMPONENTS Interpreter Development.Module QUIET)
if(Python_FOUND)
  # pybind11's package looks Python up again, and requires it: only once it is known to be there.
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 CONFIG QUIET)
  set(_m2r_pybind11_state ${pybind11_FOUND})
else()
  set(_m2r_pybind11_state "not looked up without Python")
endif()
set(_m2r_python_found OFF)
if(Python_FOUND AND pybind11_FOUND AND NOT M2R_SANITIZE)
  set(_m2r_python_found ON)
endif()
option(M2R_BUILD_PYTHON "Build the Python module m2r (pybind11; docs/python.md)" ${_m2r_python_found})
if(NOT M2R_BUILD_PYTHON)
  if(M2R_SANITIZE)
    message(STATUS "Python module m2r not built: M2R_SANITIZE is on")
  elseif(NOT _m2r_python_found)
    message(STATUS "Python module m2r not built: needs the Python 3 headers (Debian python3-dev, found: "
                   "${Python_FOUND} for ${Python_EXECUTABLE}) and pybind11 (Debian pybind11-dev, found: "
                   "${_m2r_pybind11_state}); bash scripts/setup-deps.sh installs both")
  endif()
  return()
endif()
if(NOT _m2r_python_found)
  message(FATAL_ERROR "M2R_BUILD_PYTHON is ON but the Python 3 headers (python3-dev) or pybind11 (pybind11-dev) "
                      "were not found for ${Python_EXECUTABLE}; run bash scripts/setup-deps.sh, or "
                      "-DM2R_BUILD_PYTHON=OFF")
endif()
message(STATUS "Python module m2r: ${Python_EXECUTABLE} (Python ${Python_VERSION}), pybind11 ${pybind11_VERSION}")

# A shared object links only position-independent code: the libraries it wraps are built with -fPIC.
set_target_properties(m2r_topology m2r_dynamics m2r_planner m2r_swarm m2r_report PROPERTIES
                      POSITION_INDEPENDENT_CODE ON)

set(M2R_PYTHON_DIR ${PROJECT_BINARY_DIR}/python/m2r)
# One translation unit per layer: pybind11 compiles slowly, a change rebuilds one file.
pybind11_add_module(m2r_python MODULE
  src/module.cpp
  src/convert.cpp
  src/bind_topology.cpp
  src/bind_dynamics.cpp
  src/bind_enumeration.cpp
  src/bind_planner.cpp
  src/bind_swarm.cpp
  src/bind_report.cpp)
target_link_libraries(m2r_python PRIVATE m2r::swarm m2r::report nlohmann_json::nlohmann_json)
target_compile_definitions(m2r_python PRIVATE M2R_VERSION="${PROJECT_VERSION}")
# pybind11 links with -flto; -flto=auto runs its link-time jobs in parallel (and without lto-wrapper's note
# about serial compilation).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_link_options(m2r_python PRIVATE -flto=auto)
endif()
set_target_properties(m2r_python PROPERTIES OUTPUT_NAME _m2r LIBRARY_OUTPUT_DIRECTORY ${M2R_PYTHON_DIR})
# The pure-Python half of the package and its type stubs, copied next to the extension.
set(_m2r_py_files __init__.py __init__.pyi _m2r.pyi py.typed)
foreach(f ${_m2r_py_files})
  add_custom_command(OUTPUT ${M2R_PYTHON_DIR}/${f}
                     COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/m2r/${f} ${M2R_PYTHON_DIR}/${f}
                     DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/m2r/${f})
  list(APPEND _m2r_py_outputs ${M2R_PYTHON_DIR}/${f})
endforeach()
add_custom_target(m2r_python_files ALL DEPENDS ${_m2r_py_outputs})
add_dependencies(m2r_python m2r_python_files)
# `m2r_python_package`: the whole package (extension and files), what the tests need.
add_custom_target(m2r_python_package DEPENDS m2r_python m2r_python_files)

# Debian's interpreter searches <prefix>/lib/python3.X/dist-packages for prefix /usr/local.
set(M2R_PYTHON_INSTALL_DIR "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages" CACHE STRING
    "Where `cmake --install` puts the Python package m2r, relative to the prefix")
install(TARGETS m2r_python LIBRARY DESTINATION ${M2R_PYTHON_INSTALL_DIR}/m2r)
foreach(f ${_m2r_py_files})
  install(FILES ${CMAKE_CURRENT_SOURCE_DIR}/m2r/${f} DESTINATION ${M2R_PYTHON_INSTALL_DIR}/m2r)
endforeach()
set(M2R_PYTHON_EXECUTABLE ${Python_EXECUTABLE} CACHE INTERNAL "the interpreter the module is built for")
