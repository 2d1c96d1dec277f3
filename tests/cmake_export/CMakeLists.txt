# Installs herd into a scratch prefix and builds a tiny consumer with find_package(herd) against it.
# The consumer is built with this build's compiler, type and flags (a sanitized build's runtime must be linked
# into the consumer too).
set(consumer_cxx_flags "${CMAKE_CXX_FLAGS}")
set(consumer_link_flags "${CMAKE_EXE_LINKER_FLAGS}")
if(HERD_SANITIZE)
  list(JOIN HERD_SANITIZE_FLAGS " " flags)
  string(APPEND consumer_cxx_flags " ${flags}")
  string(APPEND consumer_link_flags " -fsanitize=${HERD_SANITIZE_LIST}")
endif()
add_test(NAME cmake_export_consumer
  COMMAND ${CMAKE_COMMAND}
    -DCONSUMER_CXX_COMPILER=${CMAKE_CXX_COMPILER}
    -DCONSUMER_BUILD_TYPE=${CMAKE_BUILD_TYPE}
    "-DCONSUMER_CXX_FLAGS=${consumer_cxx_flags}"
    "-DCONSUMER_LINKER_FLAGS=${consumer_link_flags}"
    -DHERD_BINARY_DIR=${PROJECT_BINARY_DIR}
    -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/work
    -DSCENARIO_FILE=${PROJECT_SOURCE_DIR}/data/scenarios/depot-crossing.json
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
set_tests_properties(cmake_export_consumer PROPERTIES TIMEOUT 600)
