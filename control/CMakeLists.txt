# herd::control: the paper's herding controller and the closed-loop simulator. Depends on Eigen only.
herd_add_library(control
  SOURCES params.cc speed_map.cc formation.cc controller.cc herd_model.cc strategy.cc simulation.cc flocking.cc
          parallel.cc neighbours.cc obstacles.cc vehicle.cc avoidance.cc corridor.cc moving.cc state.cc
  PUBLIC herd::core Eigen3::Eigen Threads::Threads
  PRIVATE $<BUILD_INTERFACE:nanoflann::nanoflann>)  # header-only, used in neighbours.cc only
# The far field (flocking.cc): no multiply and add fused into one rounding, as the AVX-512 walks could (every
# instruction set then gives the same bits, control/internal/lanes.h), and -O3 in optimised builds, whose walks it
# makes 1.2-1.3 times faster than -O2 (docs/large-herds.md).
set_source_files_properties(flocking.cc PROPERTIES
  COMPILE_OPTIONS "-ffp-contract=off;$<$<CONFIG:Release,RelWithDebInfo>:-O3>")
