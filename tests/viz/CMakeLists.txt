# Visualisation: figures (cairo), BVH export, progress lines, and the HTML viewer in headless
# Chromium.
switchdyn_test(viz_tests figures_test.cc bvh_writer_test.cc progress_test.cc)
target_link_libraries(viz_tests PRIVATE switchdyn_options)  # tools/progress.cc
find_package(ZLIB REQUIRED)
target_link_libraries(viz_tests PRIVATE switchdyn_plots ZLIB::ZLIB)

# plot / view / export-bvh end to end through the CLI, then the viewer page in headless Chromium
# (the script installs playwright-core under this build folder; exit 77 = skipped where no
# browser can be had).
add_test(NAME viz_cli_and_browser
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/viz_cli_test.sh $<TARGET_FILE:switchdyn_cli>
                 ${SWITCHDYN_SHARED_DATASETS} ${CMAKE_CURRENT_BINARY_DIR}/work ${CMAKE_CURRENT_BINARY_DIR}/node)
set_tests_properties(viz_cli_and_browser PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77 LABELS viz)
