# herd::core: what every library shares: the error model (error.h). Header-only, depends on nothing.
add_library(herd_core INTERFACE)
add_library(herd::core ALIAS herd_core)
set_target_properties(herd_core PROPERTIES EXPORT_NAME core)
target_compile_features(herd_core INTERFACE cxx_std_17)
target_include_directories(herd_core INTERFACE
  $<BUILD_INTERFACE:${HERD_BUILD_INCLUDE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
install(TARGETS herd_core EXPORT herdTargets)
install(FILES error.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/herd/core)
