# Planning tests: analytic worlds (tests/planning/analytic_world.h) and the real maps in data/maps. herd/maps/world.h has an
# out-of-line virtual, so both need the herd::maps library.
add_executable(planning_tests planner_test.cc)
target_link_libraries(planning_tests PRIVATE herd::planning herd::maps GTest::gtest_main
  $<BUILD_INTERFACE:herd_warnings>)
gtest_discover_tests(planning_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

add_executable(planning_map_tests map_routes_test.cc)
target_link_libraries(planning_map_tests PRIVATE herd::planning herd::maps GTest::gtest_main
  $<BUILD_INTERFACE:herd_warnings>)
target_compile_definitions(planning_map_tests PRIVATE HERD_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
gtest_discover_tests(planning_map_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)

# The default (shortest) route: closed-form lengths on analytic worlds, fail-fast; and against an independent
# shortest-route computation on the shipped maps.
add_executable(planning_shortest_tests shortest_test.cc)
target_link_libraries(planning_shortest_tests PRIVATE herd::planning herd::maps GTest::gtest_main
  $<BUILD_INTERFACE:herd_warnings>)
gtest_discover_tests(planning_shortest_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

add_executable(planning_map_shortest_tests map_shortest_test.cc)
target_link_libraries(planning_map_shortest_tests PRIVATE herd::planning herd::maps GTest::gtest_main
  $<BUILD_INTERFACE:herd_warnings>)
target_compile_definitions(planning_map_shortest_tests PRIVATE HERD_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
gtest_discover_tests(planning_map_shortest_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
# Bottleneck consistency: footprints swept across generated passages of known exact width (2-D and 3-D, raster and
# exact worlds); the refusal boundary, max_feasible_footprint and the absence of OMPL solves against an analytic oracle.
add_executable(planning_bottleneck_tests bottleneck_test.cc)
target_link_libraries(planning_bottleneck_tests PRIVATE herd::planning herd::maps GTest::gtest_main
  $<BUILD_INTERFACE:herd_warnings>)
gtest_discover_tests(planning_bottleneck_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# HerdShortest as an OMPL planner: OMPL's expectations through SimpleSetup (links the plugin's OMPL objects).
add_executable(planning_herd_shortest_tests herd_shortest_test.cc)
target_link_libraries(planning_herd_shortest_tests PRIVATE herd::planning herd::maps herd_ompl_objects
  GTest::gtest_main $<BUILD_INTERFACE:herd_warnings>)
gtest_discover_tests(planning_herd_shortest_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
