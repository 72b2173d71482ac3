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
  src/viewer_data.cpp)
add_library(m2r::report ALIAS m2r_report)
target_include_directories(m2r_report PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
# The plan report (plan_report.hpp) reads plans and recomputes torques: planner and dynamics.
target_link_libraries(m2r_report PUBLIC m2r::topology m2r::planner)
# The viewer's data (viewer_data.hpp) reads swarm recordings and is JSON.
target_link_libraries(m2r_report PUBLIC m2r::swarm nlohmann_json::nlohmann_json)
