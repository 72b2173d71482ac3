# m2r::report tests: unit tests of the SVG and HTML writers (sources one folder up, tests/apps/report_*.cpp),
# the `m2r draw` CLI, and a render test that opens the pictures and a report in headless Chromium.
set(M2R_REPORT_TESTS ${CMAKE_CURRENT_SOURCE_DIR}/..)
# Labels: the writers' tests unit, `m2r draw` cli, Chromium render; every case takes < 0.2 s in Release,
# the Chromium test 7 s (docs/testing.md).
set(M2R_TEST_LABEL unit)
set(M2R_TEST_TIMEOUT 30)
m2r_add_test(report_svg_assembly_test SOURCES ${M2R_REPORT_TESTS}/report_svg_assembly_test.cpp LIBS m2r::report)
m2r_add_test(report_svg_plot_test SOURCES ${M2R_REPORT_TESTS}/report_svg_plot_test.cpp LIBS m2r::report)
m2r_add_test(report_svg_scene_test SOURCES ${M2R_REPORT_TESTS}/report_svg_scene_test.cpp LIBS m2r::report)
# The plan report on a hand-made plan; its Chromium case is label render.
m2r_add_test(report_plan_test SOURCES ${M2R_REPORT_TESTS}/report_plan_test.cpp LIBS m2r::report
             GROUP "*Chromium*" render 60)
add_dependencies(report_plan_test m2r)  # its CLI case runs m2r plan --report
m2r_add_test(report_html_test SOURCES ${M2R_REPORT_TESTS}/report_html_test.cpp LIBS m2r::report)
# The viewer's track encoding (viewer_data.hpp).
m2r_add_test(report_viewer_data_test SOURCES ${M2R_REPORT_TESTS}/report_viewer_data_test.cpp LIBS m2r::report)
m2r_add_test(report_draw_cli_test SOURCES ${M2R_REPORT_TESTS}/report_draw_cli_test.cpp LIBS m2r::report nlohmann_json::nlohmann_json
             LABEL cli TIMEOUT 60)
add_dependencies(report_draw_cli_test m2r)

# Helpers of the render test (kept out of bin/, which holds what users run).
find_package(PNG REQUIRED)
add_executable(m2r_png_stats png_stats.cpp)
target_link_libraries(m2r_png_stats PRIVATE PNG::PNG)
add_executable(m2r_render_samples render_samples.cpp)
m2r_test_paths_library()
target_link_libraries(m2r_render_samples PRIVATE m2r::report m2r_test_paths)
target_compile_options(m2r_render_samples PRIVATE -include ${PROJECT_SOURCE_DIR}/tests/support/test_paths.hpp)
set_target_properties(m2r_png_stats m2r_render_samples PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
add_test(NAME report_render_chromium
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/render_test.sh $<TARGET_FILE:m2r> $<TARGET_FILE:m2r_render_samples>
                 $<TARGET_FILE:m2r_png_stats> ${CMAKE_CURRENT_BINARY_DIR}/out
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(report_render_chromium PROPERTIES TIMEOUT 60 LABELS render)
