# Planning benchmarks on the real maps in data/maps (needs herd::maps to load them).
if(NOT TARGET herd_maps)
  return()
endif()
add_executable(planning_bench planning_bench.cc)
target_include_directories(planning_bench SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
target_link_libraries(planning_bench PRIVATE herd::planning herd::maps ${OMPL_LIBRARIES} benchmark::benchmark
  $<BUILD_INTERFACE:herd_warnings>)
target_compile_definitions(planning_bench PRIVATE HERD_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
