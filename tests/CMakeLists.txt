find_package(GTest REQUIRED)
include(GoogleTest)
# Test sources include their helpers as "tests/..."; the libraries' headers as <herd/...>.
include_directories(${PROJECT_SOURCE_DIR})
# Each area owns its folder of tests.
foreach(dir control maps planning apps batch render view errors cmake_export reliability fuzz)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt AND NOT dir IN_LIST HERD_SKIP_DIRS)
    add_subdirectory(${dir})
  endif()
endforeach()

# The repository stands alone: no file may refer to a folder beside it (tests/standalone_check.sh).
add_test(NAME Standalone.NoReferenceOutsideTheRepository
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/standalone_check.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
