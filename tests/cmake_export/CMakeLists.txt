# Installs herd into a scratch prefix and builds a tiny consumer with find_package(herd) against it.
add_test(NAME cmake_export_consumer
  COMMAND ${CMAKE_COMMAND}
    -DHERD_BINARY_DIR=${PROJECT_BINARY_DIR}
    -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/work
    -DSCENARIO_FILE=${PROJECT_SOURCE_DIR}/data/scenarios/depot-crossing.json
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
set_tests_properties(cmake_export_consumer PROPERTIES TIMEOUT 600)
