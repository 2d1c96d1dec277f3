# herd::render: SVG well-formedness (xmllint), rasterisation (rsvg-convert), pixel checks (libpng), size, bad input;
# and mission::result_from_json, which the renderer reads results with. libpng is needed here only (decoding the
# rasterised pictures), not by herd::render. The tools come from scripts/deps.sh (libxml2-utils, librsvg2-bin,
# libpng-dev).
find_package(PNG REQUIRED)
find_program(HERD_XMLLINT xmllint REQUIRED)
find_program(HERD_RSVG_CONVERT rsvg-convert REQUIRED)
add_executable(render_tests render_test.cc)
target_link_libraries(render_tests PRIVATE herd::render herd::mission GTest::gtest_main PNG::PNG herd_warnings)
target_compile_definitions(render_tests PRIVATE
  HERD_EXE="$<TARGET_FILE:herd>"
  HERD_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
  HERD_XMLLINT="${HERD_XMLLINT}"
  HERD_RSVG_CONVERT="${HERD_RSVG_CONVERT}")
add_dependencies(render_tests herd)
gtest_discover_tests(render_tests DISCOVERY_TIMEOUT 60)
