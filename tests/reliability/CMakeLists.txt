# Fault tests (docs/reliability.md): outputs that are not regular files, write errors, signals, kill -9 and resume,
# a full disk, a scenario edited under a running batch, memory that stays flat over many plans, plans on two threads.
set(HERD_RELIABILITY_TESTS output_test.cc batch_faults_test.cc memory_test.cc plan_threads_test.cc)
add_executable(reliability_tests ${HERD_RELIABILITY_TESTS})
target_link_libraries(reliability_tests PRIVATE herd::mission GTest::gtest_main Threads::Threads herd_warnings)
target_compile_definitions(reliability_tests PRIVATE HERD_BIN="$<TARGET_FILE:herd>"
                                                     HERD_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
add_dependencies(reliability_tests herd)
# The batch fault tests (batches with -j 2) and plan_threads_test.cc use threads: ThreadSanitizer runs them (scripts/test --sanitize=thread).
gtest_discover_tests(reliability_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS threads)

# The caps on hostile input: single-threaded, and reading 1 GiB sparse files, so not part of the ThreadSanitizer run.
add_executable(limits_tests limits_test.cc)
target_link_libraries(limits_tests PRIVATE herd::mission GTest::gtest_main herd_warnings)
target_compile_definitions(limits_tests PRIVATE HERD_BIN="$<TARGET_FILE:herd>" HERD_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
gtest_discover_tests(limits_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# Hostile input through the command line (deep JSON, bytes that are not UTF-8, mistyped results files, an output
# that is an input, a merge racing a batch): a few seconds, single-threaded but for the batch the merge races.
add_executable(hostile_tests hostile_test.cc)
target_link_libraries(hostile_tests PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json herd_warnings)
target_compile_definitions(hostile_tests PRIVATE HERD_BIN="$<TARGET_FILE:herd>" HERD_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
add_dependencies(hostile_tests herd)
gtest_discover_tests(hostile_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# herd reads what it writes: a result at the trajectory cap through summary, render and view, with their peak
# memory (about a minute in Release; label heavy, not in the sanitized suite).
if(HERD_BUILD_HEAVY_TESTS)
  add_executable(reliability_heavy_tests trajectory_cap_test.cc)
  target_link_libraries(reliability_heavy_tests PRIVATE herd::mission GTest::gtest_main herd_warnings)
  target_compile_definitions(reliability_heavy_tests PRIVATE HERD_BIN="$<TARGET_FILE:herd>"
                                                             HERD_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
  add_dependencies(reliability_heavy_tests herd)
  gtest_discover_tests(reliability_heavy_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS heavy TIMEOUT 900)
endif()
