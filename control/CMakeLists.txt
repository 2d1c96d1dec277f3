# herd::control: the paper's herding controller and the closed-loop simulator. Depends on Eigen only.
add_library(herd_control STATIC
  params.cc speed_map.cc formation.cc controller.cc herd_model.cc strategy.cc simulation.cc flocking.cc parallel.cc
  neighbours.cc   obstacles.cc vehicle.cc avoidance.cc corridor.cc printable.cc moving.cc state.cc)
add_library(herd::control ALIAS herd_control)
set_target_properties(herd_control PROPERTIES EXPORT_NAME control OUTPUT_NAME herd_control)
target_compile_features(herd_control PUBLIC cxx_std_17)
target_include_directories(herd_control PUBLIC
  $<BUILD_INTERFACE:${HERD_BUILD_INCLUDE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(herd_control PUBLIC herd::core Eigen3::Eigen Threads::Threads PRIVATE $<BUILD_INTERFACE:herd_warnings>
  $<BUILD_INTERFACE:nanoflann::nanoflann>)  # header-only, used in neighbours.cc only
install(TARGETS herd_control EXPORT herdTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES printable.h params.h random.h vec.h state.h workspace.h speed_map.h formation.h controller.h herd_model.h strategy.h simulation.h flocking.h parallel.h neighbours.h obstacles.h vehicle.h avoidance.h corridor.h moving.h
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/herd/control)
