# herd::mission: the product's main job as a library: scenarios, run_mission (plan, start check, approach, the
# monitored closed loop), typed results and their JSON, batches with result sinks, statistics.
set(HERD_MISSION_SOURCES
  batch.cc compare.cc io.cc result.cc results_file.cc run.cc scenario.cc statistics.cc internal/closed_loop.cc internal/moving_monitor.cc)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/result_read.cc)
  list(APPEND HERD_MISSION_SOURCES result_read.cc)
endif()
add_library(herd_mission STATIC ${HERD_MISSION_SOURCES})
add_library(herd::mission ALIAS herd_mission)
set_target_properties(herd_mission PROPERTIES EXPORT_NAME mission OUTPUT_NAME herd_mission)
target_compile_features(herd_mission PUBLIC cxx_std_17)
target_include_directories(herd_mission PUBLIC
  $<BUILD_INTERFACE:${HERD_BUILD_INCLUDE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(herd_mission
  PUBLIC herd::control herd::maps herd::planning nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE $<BUILD_INTERFACE:herd_warnings>)
install(TARGETS herd_mission EXPORT herdTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES batch.h compare.h io.h result.h results_file.h run.h scenario.h statistics.h
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/herd/mission)
