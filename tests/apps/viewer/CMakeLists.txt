# The 3-D viewer's page (docs/viewer.md) in headless Chromium: pages written by viewerPageHtml from data of
# make_data.mjs, opened by run_page.mjs (puppeteer-core from apps/viewer/node_modules). Label render; each
# case takes 3-8 s (the frame-rate probe 10 s).
m2r_add_test(viewer_page_test SOURCES viewer_page_test.cpp LIBS m2r::report nlohmann_json::nlohmann_json
             LABEL unit TIMEOUT 30)
add_executable(m2r_view_page view_page.cpp)
target_link_libraries(m2r_view_page PRIVATE m2r::report)
set_target_properties(m2r_view_page PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
find_program(M2R_NODE NAMES node nodejs REQUIRED)
foreach(case assembly plan recording bad fps)
  if(case STREQUAL fps)
    set(name viewer_fps_10000)
  else()
    set(name viewer_page_${case})
  endif()
  add_test(NAME ${name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/viewer_test.sh ${M2R_NODE} $<TARGET_FILE:m2r_view_page>
                   ${CMAKE_CURRENT_BINARY_DIR}/out-${case} ${case}
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(${name} PROPERTIES TIMEOUT 60 LABELS render)
endforeach()
