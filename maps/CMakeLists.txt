# herd::maps: map files (ROS map_server, OctoMap, primitives JSON) as collision worlds.
find_package(PNG REQUIRED)  # map_server PNG images (libpng-dev, scripts/deps.sh)
find_package(JPEG REQUIRED)  # map_server JPEG images (libjpeg62-turbo-dev, scripts/deps.sh)
herd_add_library(maps
  SOURCES distance_field.cc grid_exact.cc exact_geometry.cc file_bytes.cc generate.cc grid.cc grid_world.cc image.cc
          jpeg_image.cc map_file.cc octomap_file.cc octomap_stand_in.cc pgm.cc png.cc primitives.cc ros_map.cc
          scene_world.cc stb_images.cc warning.cc world.cc
  PUBLIC herd::core Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE fcl ${OCTOMAP_LIBRARIES} yaml-cpp PNG::PNG JPEG::JPEG)
target_include_directories(herd_maps SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
