add_executable(control_tests
  speed_map_test.cc kinematics_test.cc formulas_test.cc lyapunov_test.cc closed_loop_test.cc strombom_test.cc)
target_link_libraries(control_tests PRIVATE herd::control GTest::gtest_main herd_warnings)
gtest_discover_tests(control_tests DISCOVERY_TIMEOUT 60)
