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
add_library(herd_render STATIC
  batch_data.cc charts.cc compare_chart.cc map_layers.cc panels.cc render.cc run_view.cc svg_writer.cc
  raster.cc view_data.cc html.cc html_view.cc video.cc ${HERD_VIEW_ASSETS_H})
add_library(herd::render ALIAS herd_render)
set_target_properties(herd_render PROPERTIES EXPORT_NAME render OUTPUT_NAME herd_render)
target_compile_features(herd_render PUBLIC cxx_std_17)
target_include_directories(herd_render PUBLIC
  $<BUILD_INTERFACE:${HERD_BUILD_INCLUDE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(herd_render
  PUBLIC herd::mission nlohmann_json::nlohmann_json
  PRIVATE herd::maps ZLIB::ZLIB $<BUILD_INTERFACE:herd_warnings>)
target_include_directories(herd_render PRIVATE $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>)
install(TARGETS herd_render EXPORT herdTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES render.h palette.h view.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/herd/render)
