# herd batch / herd summarize: library-level tests (apps/batch_runner.h) and CLI tests of the herd binary.
add_executable(batch_tests batch_runner_test.cc batch_cli_test.cc compare_test.cc mission_run_test.cc records_test.cc)
target_link_libraries(batch_tests PRIVATE herd::mission GTest::gtest_main herd_warnings)
target_compile_definitions(batch_tests PRIVATE HERD_BIN="$<TARGET_FILE:herd>"
                                               HERD_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
                                               HERD_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
add_dependencies(batch_tests herd)
# Batches run missions on worker threads (and the CLI tests run herd batch --jobs 2): ThreadSanitizer runs these
# (scripts/test --sanitize=thread runs the tests labelled "threads").
gtest_discover_tests(batch_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS threads)
