# m2r::report — pictures and pages: isometric SVG drawings of assemblies, SVG line plots and histograms,
# self-contained HTML reports. Returns strings; only the m2r executable writes files. Apps layer: may link
# anything below apps (topology now; dynamics, planner, swarm when a picture needs them).
add_library(m2r_report
  src/svg_common.cpp
  src/svg_canvas.cpp
  src/scene_projection.cpp
  src/painter_order.cpp
  src/svg_assembly.cpp
  src/plot_ticks.cpp
  src/svg_plot.cpp
  src/svg_scene.cpp
  src/plan_report.cpp
  src/html_report.cpp
  src/viewer_data.cpp
  src/viewer_page.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/viewer_script.cpp)
add_library(m2r::report ALIAS m2r_report)
target_include_directories(m2r_report PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
# The plan report (plan_report.hpp) reads plans and recomputes torques: planner and dynamics.
target_link_libraries(m2r_report PUBLIC m2r::topology m2r::planner)
# The viewer's data (viewer_data.hpp) reads swarm recordings and is JSON.
target_link_libraries(m2r_report PUBLIC m2r::swarm nlohmann_json::nlohmann_json)

# The 3-D viewer's script (viewer_page.hpp): apps/viewer/build.mjs bundles apps/viewer/src with three.js
# (from the npm packages pinned in apps/viewer/package-lock.json, installed by scripts/setup-deps.sh) and
# writes it as C++ defining viewerScript().
set(M2R_VIEWER_DIR ${PROJECT_SOURCE_DIR}/apps/viewer)
find_program(M2R_NODE NAMES node nodejs)
if(NOT M2R_NODE)
  message(FATAL_ERROR "node not found: the viewer's script (apps/viewer) is bundled with node at build time; "
                      "run scripts/setup-deps.sh (it installs Debian's nodejs and npm and the npm packages)")
endif()
if(NOT EXISTS ${M2R_VIEWER_DIR}/node_modules/three/package.json OR
   NOT EXISTS ${M2R_VIEWER_DIR}/node_modules/esbuild/package.json)
  message(FATAL_ERROR "${M2R_VIEWER_DIR}/node_modules lacks three or esbuild: run scripts/setup-deps.sh "
                      "(it runs `npm ci` in apps/viewer)")
endif()
file(GLOB M2R_VIEWER_SOURCES CONFIGURE_DEPENDS ${M2R_VIEWER_DIR}/src/*.js)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/viewer_script.cpp ${CMAKE_CURRENT_BINARY_DIR}/viewer.js
  COMMAND ${M2R_NODE} ${M2R_VIEWER_DIR}/build.mjs --cpp ${CMAKE_CURRENT_BINARY_DIR}/viewer_script.cpp
          --js ${CMAKE_CURRENT_BINARY_DIR}/viewer.js
  DEPENDS ${M2R_VIEWER_SOURCES} ${M2R_VIEWER_DIR}/build.mjs ${M2R_VIEWER_DIR}/package-lock.json
  COMMENT "Bundling the 3-D viewer (apps/viewer) with esbuild"
  VERBATIM)
