# The error model (herd/core/error.h): one table of inputs, one per error kind (error_table.json), read by this gtest over
# the command line and by python/tests/test_error_table.py over the Python package.
add_executable(error_tests error_table_test.cc)
target_link_libraries(error_tests PRIVATE herd::mission GTest::gtest_main herd_warnings)
target_compile_definitions(error_tests PRIVATE HERD_BIN="$<TARGET_FILE:herd>" HERD_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
  HERD_ERROR_TABLE="${CMAKE_CURRENT_SOURCE_DIR}/error_table.json")
add_dependencies(error_tests herd)
gtest_discover_tests(error_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
add_test(NAME Errors.NoStdThrowsInTheLibraries COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/no_std_throws.sh ${PROJECT_SOURCE_DIR})
