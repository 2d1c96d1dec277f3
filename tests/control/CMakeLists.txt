add_executable(control_tests
  speed_map_test.cc kinematics_test.cc formulas_test.cc lyapunov_test.cc closed_loop_test.cc strombom_test.cc walls_test.cc
  vehicle_test.cc neighbours_test.cc corridor_test.cc lanes_test.cc)
target_link_libraries(control_tests PRIVATE herd::control GTest::gtest_main herd_warnings)
gtest_discover_tests(control_tests DISCOVERY_TIMEOUT 60)

# Large herds (docs/large-herds.md): the per-sheep work runs on threads, so ThreadSanitizer runs these.
add_executable(large_herd_tests large_herd_test.cc)
target_link_libraries(large_herd_tests PRIVATE herd::control GTest::gtest_main herd_warnings)
gtest_discover_tests(large_herd_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS threads TIMEOUT 600)

# 20,000-sheep far-field checks against the exact sum (minutes under sanitizers): label heavy.
if(HERD_BUILD_HEAVY_TESTS)
  add_executable(large_herd_heavy_tests large_herd_heavy_test.cc)
  target_link_libraries(large_herd_heavy_tests PRIVATE herd::control GTest::gtest_main herd_warnings)
  gtest_discover_tests(large_herd_heavy_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS heavy TIMEOUT 900)
endif()

# control/'s layout rules: no thread_local, no header reaching up to simulation.h (docs/controller.md).
add_test(NAME ControlLayout.NoThreadLocalNoArrowUp
         COMMAND ${CMAKE_COMMAND} -DDIR=${PROJECT_SOURCE_DIR}/control -P ${CMAKE_CURRENT_SOURCE_DIR}/control_layout.cmake)
