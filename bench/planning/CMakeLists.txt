# Planning benchmarks on the real maps in data/maps (needs herd::maps to load them).
add_executable(planning_bench planning_bench.cc)
target_link_libraries(planning_bench PRIVATE herd::planning herd::maps herd_ompl_objects benchmark::benchmark
  $<BUILD_INTERFACE:herd_warnings>)
target_compile_definitions(planning_bench PRIVATE HERD_DATA_DIR="${PROJECT_SOURCE_DIR}/data")

# The OMPL plugin's load cost (the first route of a process pays it; docs/planning.md "OMPL as a plugin").
add_executable(ompl_load ompl_load.cc)
target_link_libraries(ompl_load PRIVATE herd::planning herd::maps $<BUILD_INTERFACE:herd_warnings>)
