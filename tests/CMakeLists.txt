find_package(GTest REQUIRED)
include(GoogleTest)
# Each area owns its folder of tests.
foreach(dir control maps planning apps batch render cmake_export)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt AND NOT dir IN_LIST HERD_SKIP_DIRS)
    add_subdirectory(${dir})
  endif()
endforeach()
