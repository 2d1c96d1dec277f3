# herd::maps: map files (ROS map_server, OctoMap, primitives JSON) as collision worlds.
find_package(PNG REQUIRED)  # map_server PNG images (libpng-dev, scripts/deps.sh)
find_package(JPEG REQUIRED)  # map_server JPEG images (libjpeg62-turbo-dev, scripts/deps.sh)
add_library(herd_maps
  distance_field.cc
  grid_exact.cc
  exact_geometry.cc
  file_bytes.cc
  generate.cc
  grid.cc
  grid_world.cc
  image.cc
  jpeg_image.cc
  map_file.cc
  octomap_file.cc
  octomap_stand_in.cc
  pgm.cc
  png.cc
  primitives.cc
  ros_map.cc
  scene_world.cc
  stb_images.cc
  warning.cc
  world.cc)
add_library(herd::maps ALIAS herd_maps)
set_target_properties(herd_maps PROPERTIES EXPORT_NAME maps OUTPUT_NAME herd_maps)
target_compile_features(herd_maps PUBLIC cxx_std_17)
target_include_directories(herd_maps PUBLIC
  $<BUILD_INTERFACE:${HERD_BUILD_INCLUDE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(herd_maps SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(herd_maps
  PUBLIC herd::core Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE herd::control fcl ${OCTOMAP_LIBRARIES} yaml-cpp PNG::PNG JPEG::JPEG $<BUILD_INTERFACE:herd_warnings>)
install(TARGETS herd_maps EXPORT herdTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
# Public headers only (distance_field.h, exact_geometry.h and file_bytes.h are internal).
install(FILES world.h grid.h grid_world.h primitives.h map_file.h ros_map.h pgm.h image.h png.h octomap_file.h octomap_stand_in.h generate.h
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/herd/maps)
