// herd._herd: the compiled part of the Python package `herd` (docs/python.md).
#include "common.h"

PYBIND11_MODULE(_herd, m) {
  m.doc() = "Robotic herding with planned routes: bindings of herd::mission, herd::maps and herd::control";
  using namespace herd::py_bind;
  bind_errors(m);
  bind_scenario(m);
  bind_world(m);
  bind_run(m);
  bind_batch(m);
  bind_simulator(m);
  bind_env(m);
}
