# herd view and herd render --video: the page in headless Chromium (positions on screen against the result JSON,
# deep links, console errors, no request leaving the file, size), the video through ffprobe and a decoded frame,
# bad input. chromium, ffmpeg (ffprobe) and libpng-dev come from scripts/deps.sh; a test whose tool is missing
# skips and says which.
find_package(PNG REQUIRED)
find_program(HERD_CHROMIUM NAMES chromium chromium-browser)
find_program(HERD_FFMPEG ffmpeg)
find_program(HERD_FFPROBE ffprobe)
foreach(tool HERD_CHROMIUM HERD_FFMPEG HERD_FFPROBE)
  if(NOT ${tool})
    set(${tool} "")
  endif()
endforeach()
add_executable(view_tests view_test.cc)
target_link_libraries(view_tests PRIVATE herd::render herd::mission GTest::gtest_main PNG::PNG herd_warnings)
target_compile_definitions(view_tests PRIVATE
  HERD_EXE="$<TARGET_FILE:herd>"
  HERD_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
  HERD_CHROMIUM="${HERD_CHROMIUM}"
  HERD_FFMPEG="${HERD_FFMPEG}"
  HERD_FFPROBE="${HERD_FFPROBE}")
add_dependencies(view_tests herd)
gtest_discover_tests(view_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
