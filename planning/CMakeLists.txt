# herd::planning: routes for the herd centre over a herd::maps::World. OMPL stays out of the library: its glue
# (internal/ompl_problem.cc, internal/ompl_plugin.cc) is the plugin libherd_ompl.so, loaded on first use
# (internal/ompl_loader.cc, docs/planning.md), so runs that never fall back to OMPL never load it.
herd_add_library(planning
  SOURCES planner.cc benchmark.cc internal/clearance_grid.cc internal/route.cc internal/shortest.cc internal/ompl_loader.cc
  PUBLIC herd::core herd::maps Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE ${CMAKE_DL_LIBS} Threads::Threads)

# The OMPL glue, as objects for the plugin and for bench/planning (which drives OMPL directly). OMPL 1.5.2 has no
# CMake target; SYSTEM keeps its headers' warnings out of ours.
# HerdShortest (internal/herd_shortest.cc) runs the grid search in the plugin: the plugin compiles those sources too
# (it needs nothing from the process; RTLD_LOCAL keeps its copies apart from herd_planning's).
add_library(herd_ompl_objects OBJECT internal/ompl_problem.cc internal/herd_shortest.cc internal/shortest.cc
  internal/clearance_grid.cc internal/route.cc)
target_include_directories(herd_ompl_objects PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/maps/include)
target_include_directories(herd_ompl_objects SYSTEM PUBLIC ${OMPL_INCLUDE_DIRS})
target_link_libraries(herd_ompl_objects PUBLIC herd::core Eigen3::Eigen nlohmann_json::nlohmann_json ${OMPL_LIBRARIES}
  PRIVATE $<BUILD_INTERFACE:herd_warnings>)
add_library(herd_ompl MODULE internal/ompl_plugin.cc)
target_link_libraries(herd_ompl PRIVATE herd_ompl_objects ${OMPL_LIBRARIES} $<BUILD_INTERFACE:herd_warnings>)
if(NOT HERD_SANITIZE AND NOT HERD_BUILD_FUZZ)  # (sanitizer runtimes come from the process)
  target_link_options(herd_ompl PRIVATE -Wl,--no-undefined)  # the plugin needs nothing from the process
endif()
# UBSan's vptr check would make the plugin need maps::World's typeinfo, which lives in the process's static herd_maps.
if("undefined" IN_LIST HERD_SANITIZE)
  target_compile_options(herd_ompl_objects PRIVATE -fno-sanitize=vptr)
  target_compile_options(herd_ompl PRIVATE -fno-sanitize=vptr)
endif()
set_target_properties(herd_ompl PROPERTIES OUTPUT_NAME herd_ompl)
add_dependencies(herd_planning herd_ompl)
target_compile_definitions(herd_planning PRIVATE
  HERD_OMPL_PLUGIN_BUILD="$<TARGET_FILE:herd_ompl>"
  HERD_OMPL_PLUGIN_INSTALL="${CMAKE_INSTALL_FULL_LIBDIR}/herd/$<TARGET_FILE_NAME:herd_ompl>")
install(TARGETS herd_ompl LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/herd)

