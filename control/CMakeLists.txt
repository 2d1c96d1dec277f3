# herd::control: the paper's herding controller and the closed-loop simulator. Depends on Eigen only.
herd_add_library(control
  SOURCES params.cc speed_map.cc formation.cc controller.cc herd_model.cc strategy.cc simulation.cc flocking.cc
          parallel.cc neighbours.cc obstacles.cc vehicle.cc avoidance.cc corridor.cc moving.cc state.cc
  PUBLIC herd::core Eigen3::Eigen Threads::Threads
  PRIVATE $<BUILD_INTERFACE:nanoflann::nanoflann>)  # header-only, used in neighbours.cc only
# The far field's AVX-512 walks (control/internal/lanes.h) must not fuse a multiply and an add into one rounding:
# every instruction set then gives the same bits.
set_source_files_properties(flocking.cc PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
