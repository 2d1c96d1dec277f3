# herd::planning: OMPL routes for the herd centre over a herd::maps::World. OMPL stays PRIVATE: no OMPL type
# appears in planning/planner.h (internal/ holds the OMPL glue and is not installed).
add_library(herd_planning STATIC
  planner.cc benchmark.cc internal/ompl_problem.cc internal/clearance_grid.cc internal/route.cc
  internal/shortest.cc)
add_library(herd::planning ALIAS herd_planning)
set_target_properties(herd_planning PROPERTIES EXPORT_NAME planning OUTPUT_NAME herd_planning)
target_compile_features(herd_planning PUBLIC cxx_std_17)
target_include_directories(herd_planning PUBLIC
  $<BUILD_INTERFACE:${HERD_BUILD_INCLUDE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# OMPL 1.5.2 has no CMake target; SYSTEM keeps its headers' warnings out of ours.
target_include_directories(herd_planning SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
target_link_libraries(herd_planning
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE ${OMPL_LIBRARIES} Threads::Threads $<BUILD_INTERFACE:herd_warnings>)
# planning only needs the World interface (maps/world.h); link the library once it exists.
if(TARGET herd_maps)
  target_link_libraries(herd_planning PUBLIC herd::maps)
  install(TARGETS herd_planning EXPORT herdTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(FILES planner.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/herd/planning)
endif()
