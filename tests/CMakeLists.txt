find_package(GTest REQUIRED)
include(GoogleTest)
# Test sources include their helpers as "tests/..." (the top-level include directory is the repository root).
# Each area owns its folder of tests.
foreach(dir control maps planning apps batch render view errors cmake_export reliability fuzz)
  add_subdirectory(${dir})
endforeach()

# The repository stands alone: no file may refer to a folder beside it (tests/standalone_check.sh).
add_test(NAME Standalone.NoReferenceOutsideTheRepository
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/standalone_check.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})

# Every include resolves in the source tree itself; no installed header includes a private one (README "Layout").
add_test(NAME Layout.EveryIncludeResolvesInTheSourceTree
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/include_check.py ${PROJECT_SOURCE_DIR})
