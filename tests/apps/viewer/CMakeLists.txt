# The 3-D viewer's page (docs/viewer.md) in headless Chromium: pages written by viewerPageHtml from data of
# make_data.mjs, opened by run_page.mjs (puppeteer-core from apps/viewer/node_modules). Label render.
add_executable(m2r_view_page view_page.cpp)
target_link_libraries(m2r_view_page PRIVATE m2r::report)
set_target_properties(m2r_view_page PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
find_program(M2R_NODE NAMES node nodejs REQUIRED)
add_test(NAME viewer_page_chromium
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/viewer_test.sh ${M2R_NODE} $<TARGET_FILE:m2r_view_page>
                 ${CMAKE_CURRENT_BINARY_DIR}/out
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(viewer_page_chromium PROPERTIES TIMEOUT 120 LABELS render)
add_test(NAME viewer_fps_10000
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/viewer_test.sh --fps ${M2R_NODE} $<TARGET_FILE:m2r_view_page>
                 ${CMAKE_CURRENT_BINARY_DIR}/out-fps
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(viewer_fps_10000 PROPERTIES TIMEOUT 120 LABELS render)
