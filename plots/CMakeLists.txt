# Figures (cairo) and the HTML viewer page: a library of its own, so the installed switchdyn
# library keeps no dependency on cairo.
add_library(switchdyn_plots STATIC
  palette.cc
  canvas.cc
  figures.cc
  selection_figure.cc
  labels.cc
  flow_field.cc
  motion_inputs.cc
  viewer_page.cc
  ${CMAKE_CURRENT_BINARY_DIR}/viewer_template.cc)
target_link_libraries(switchdyn_plots PUBLIC switchdyn PkgConfig::Cairo)
target_compile_options(switchdyn_plots PRIVATE -Wall -Wextra)

# The viewer's page (HTML, CSS and script) lives in viewer_template.html and is compiled in as
# one string, so `switchdyn view` needs no file beside the binary.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/viewer_template.html)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/viewer_template.html SWITCHDYN_VIEWER_TEMPLATE)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/viewer_template.cc.in ${CMAKE_CURRENT_BINARY_DIR}/viewer_template.cc @ONLY)
