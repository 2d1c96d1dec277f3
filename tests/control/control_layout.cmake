# The layout rules of control/ (docs/controller.md "Parameters, state and workspace"), checked over its sources:
#   1. no `thread_local` anywhere: a step's buffers live in a Workspace passed down explicitly;
#   2. no header but simulation.h's own includes simulation.h: State is in state.h, Vec3 in vec.h.
# Usage: cmake -DDIR=<source>/control -P control_layout.cmake
file(GLOB sources "${DIR}/*.h" "${DIR}/*.cc" "${DIR}/include/herd/control/*.h")
if(NOT sources)
  message(FATAL_ERROR "control_layout: no sources under ${DIR}")
endif()
set(bad "")
foreach(f ${sources})
  file(READ "${f}" text)
  get_filename_component(name "${f}" NAME)
  if(text MATCHES "thread_local")
    string(APPEND bad "\n  ${name}: thread_local (rule: buffers go in control::Workspace)")
  endif()
  if(name MATCHES "\\.h$" AND text MATCHES "#include \"herd/control/simulation.h\"")
    string(APPEND bad "\n  ${name}: includes simulation.h (rule: State is in state.h)")
  endif()
endforeach()
if(bad)
  message(FATAL_ERROR "control/ breaks its layout rules:${bad}")
endif()
list(LENGTH sources count)
message(STATUS "control_layout: ${count} files, no thread_local, no header includes simulation.h")
