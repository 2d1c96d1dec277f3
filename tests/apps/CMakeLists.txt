set(HERD_APP_TESTS cli_test.cc scenario_test.cc scenario_schema_test.cc strategies_test.cc large_herd_scenario_test.cc closed_loop_test.cc
  vehicles_test.cc stress_test.cc tracking_test.cc strombom_closed_loop_test.cc moving_obstacles_test.cc)
add_executable(app_tests ${HERD_APP_TESTS})
target_link_libraries(app_tests PRIVATE herd::mission GTest::gtest_main herd_warnings)
target_compile_definitions(app_tests PRIVATE
  HERD_BIN="$<TARGET_FILE:herd>"
  HERD_VERSION="${PROJECT_VERSION}"
  HERD_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
add_dependencies(app_tests herd)
gtest_discover_tests(app_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# Closed loops too long for the sanitized suite (label "heavy", docs/reliability.md): the 10,000-sheep gate run (about
# a minute) and 2 x 60 noisy room trials.
if(HERD_BUILD_HEAVY_TESTS)
  add_executable(heavy_tests large_herd_gate_test.cc noisy_room_test.cc stress_test.cc moving_heavy_test.cc)
  target_link_libraries(heavy_tests PRIVATE herd::mission GTest::gtest_main herd_warnings)
  target_compile_definitions(heavy_tests PRIVATE HERD_DATA_DIR="${PROJECT_SOURCE_DIR}/data" HERD_STRESS_HEAVY=1)
  gtest_discover_tests(heavy_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS heavy TIMEOUT 900)
endif()

# Herder vehicles off = main's results, byte for byte (docs/vehicles.md).
add_test(NAME Vehicles.DefaultsReproduceMainResultsByteForByte
  COMMAND ${CMAKE_COMMAND} -DHERD=$<TARGET_FILE:herd> -DSRC=${PROJECT_SOURCE_DIR}
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/defaults_golden -P ${CMAKE_CURRENT_SOURCE_DIR}/defaults_golden.cmake)
set_tests_properties(Vehicles.DefaultsReproduceMainResultsByteForByte PROPERTIES TIMEOUT 300)

# Ctrl-C / SIGTERM end an OMPL solve (a child herd run with RRTstar and a long time limit): exit 130.
add_executable(plan_cancel_tests plan_cancel_test.cc)
target_link_libraries(plan_cancel_tests PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main herd_warnings)
target_compile_definitions(plan_cancel_tests PRIVATE HERD_BIN="$<TARGET_FILE:herd>" HERD_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
add_dependencies(plan_cancel_tests herd)
gtest_discover_tests(plan_cancel_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
