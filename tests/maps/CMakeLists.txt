# Tests of herd::maps: the real maps in data/maps, one property suite over every map kind, the bad-file corpus, the CLI.
add_executable(maps_tests
  bad_files_test.cc
  cli_test.cc
  crop_route_test.cc
  distance_field_test.cc
  formats_test.cc
  generate_test.cc
  jpeg_test.cc
  octomap_types_test.cc
  png_test.cc
  properties_test.cc
  real_maps_test.cc
  stb_image_test.cc
  test_support.cc
  yaml_keys_test.cc)
target_include_directories(maps_tests PRIVATE ${PROJECT_SOURCE_DIR} ${OCTOMAP_INCLUDE_DIRS})
find_package(ZLIB REQUIRED)  # CRCs of damaged PNGs
find_package(JPEG REQUIRED)  # a CMYK JPEG for jpeg_test.cc
# The JPEG tests' encoder and oracle (libjpeg-turbo-progs, scripts/deps.sh); without them those tests fail saying so.
find_program(HERD_CJPEG cjpeg)
find_program(HERD_DJPEG djpeg)
foreach(tool HERD_CJPEG HERD_DJPEG)
  if(NOT ${tool})
    set(${tool} "")
  endif()
endforeach()
target_link_libraries(maps_tests PRIVATE herd::maps ${OCTOMAP_LIBRARIES} ZLIB::ZLIB JPEG::JPEG GTest::gtest_main
                      herd_warnings)
target_compile_definitions(maps_tests PRIVATE
  HERD_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
  HERD_CORPUS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/corpus"
  HERD_IMAGES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/images"
  HERD_FUZZ_CORPUS_DIR="${PROJECT_SOURCE_DIR}/tests/fuzz/corpus"
  HERD_CJPEG="${HERD_CJPEG}"
  HERD_DJPEG="${HERD_DJPEG}")
target_compile_definitions(maps_tests PRIVATE HERD_BINARY="$<TARGET_FILE:herd>")
add_dependencies(maps_tests herd)
gtest_discover_tests(maps_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# The campus-size OctoMap (2 x 10^8 voxels in its box): minutes, label heavy (not in the sanitized suite).
if(HERD_BUILD_HEAVY_TESTS)
  add_executable(maps_heavy_tests large_octomap_test.cc test_support.cc)
  target_include_directories(maps_heavy_tests PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(maps_heavy_tests PRIVATE herd::maps GTest::gtest_main herd_warnings)
  target_compile_definitions(maps_heavy_tests PRIVATE HERD_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
                             HERD_BINARY="$<TARGET_FILE:herd>")
  add_dependencies(maps_heavy_tests herd)
  gtest_discover_tests(maps_heavy_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS heavy TIMEOUT 1800)
endif()

# libFuzzer entry points, one per parser (docs/maps.md says how to build and run them).
if(HERD_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "HERD_BUILD_FUZZ needs clang (CXX=clang++)")
  endif()
  foreach(name pgm png ros_yaml octomap primitives)
    add_executable(fuzz_${name} fuzz/${name}_fuzz.cc)
    target_link_libraries(fuzz_${name} PRIVATE herd::maps)
    target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  endforeach()
endif()
