# herd::render: pictures for review. Typed mission results and batch lines as self-contained SVG (docs/render.md).
# Public headers: render.h (entry points, options, panel transforms) and palette.h (the fixed colours); the others
# are internal (detail namespace).
# The animated viewer's script and style sheet are compiled in (cmake/embed.cmake), so a page needs no other file.
set(HERD_VIEW_ASSETS ${CMAKE_CURRENT_SOURCE_DIR}/viewer/view.js ${CMAKE_CURRENT_SOURCE_DIR}/viewer/view.css)
set(HERD_VIEW_ASSETS_H ${CMAKE_CURRENT_BINARY_DIR}/generated/herd/render/view_assets.h)
add_custom_command(OUTPUT ${HERD_VIEW_ASSETS_H}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${HERD_VIEW_ASSETS_H} "-DINPUTS=${HERD_VIEW_ASSETS}" "-DNAMES=kViewJs;kViewCss"
          -P ${PROJECT_SOURCE_DIR}/cmake/embed.cmake
  DEPENDS ${HERD_VIEW_ASSETS} ${PROJECT_SOURCE_DIR}/cmake/embed.cmake
  COMMENT "Embedding the viewer's script and style sheet"
  VERBATIM)  # the lists' semicolons reach cmake -P quoted, not as shell command separators
find_package(ZLIB REQUIRED)
herd_add_library(render
  SOURCES batch_data.cc charts.cc compare_chart.cc map_layers.cc panels.cc render.cc run_view.cc svg_writer.cc
  raster.cc view_data.cc html.cc html_view.cc video.cc ${HERD_VIEW_ASSETS_H}
  PUBLIC herd::mission nlohmann_json::nlohmann_json
  PRIVATE herd::maps ZLIB::ZLIB)
target_include_directories(herd_render PRIVATE $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>)
