# herd::render: pictures for review. Typed mission results and batch lines as self-contained SVG (docs/render.md).
# Public headers: render.h (entry points, options, panel transforms) and palette.h (the fixed colours); the others
# are internal (detail namespace).
add_library(herd_render STATIC
  batch_data.cc charts.cc compare_chart.cc map_layers.cc panels.cc render.cc run_view.cc svg_writer.cc)
add_library(herd::render ALIAS herd_render)
set_target_properties(herd_render PROPERTIES EXPORT_NAME render OUTPUT_NAME herd_render)
target_compile_features(herd_render PUBLIC cxx_std_17)
target_include_directories(herd_render PUBLIC
  $<BUILD_INTERFACE:${HERD_BUILD_INCLUDE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(herd_render
  PUBLIC herd::mission nlohmann_json::nlohmann_json
  PRIVATE herd::maps $<BUILD_INTERFACE:herd_warnings>)
install(TARGETS herd_render EXPORT herdTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES render.h palette.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/herd/render)
