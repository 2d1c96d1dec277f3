// herd.Simulator's C++ side shared with the environments' core (env.cc): the class, a state snapshot without
// Python objects, and the step threads.
#pragma once

#include "common.h"

#include <cstdint>
#include <functional>

namespace herd::py_bind {

constexpr std::size_t kStepChunk = 4096;  //!< steps run between two checks for Ctrl-C

//! One simulator's state as plain numbers (what _states_many returns per row).
struct SimSnapshot {
  std::vector<Vec3> herd, herders, herder_velocity;  //!< [m], [m], [m/s] (zero before the first step)
  Vec3 target{Vec3::Zero()}, offset_point{Vec3::Zero()}, herd_mean{Vec3::Zero()};  //!< [m]
  double t{0.0}, herd_spread{0.0};                   //!< [s], [m]
  std::int64_t waypoint{0}, status{0};               //!< route index; herd.env.STATUS code
  std::int64_t herder_contacts{0}, sheep_contacts{0};
};

class PySimulator;
//! The Simulator behind a Python object (TypeError otherwise).
PySimulator& simulator_of(py::handle h);
//! Advances up to `steps` under `command` (none: the strategy); no Python objects, callable without the GIL.
std::size_t advance_nogil(PySimulator& s, std::size_t steps, const std::vector<Vec3>* command);
//! The current state; no Python objects, callable without the GIL.
void snapshot(const PySimulator& s, SimSnapshot* out);
//! The route the loop follows [m] (Simulator.route).
std::vector<Vec3> route_of(const PySimulator& s);
std::size_t herder_count(const PySimulator& s);
std::size_t sheep_count(const PySimulator& s);
int dimension_of(const PySimulator& s);
//! fn(0) here and fn(1) .. fn(workers - 1) on the step pool (started once); returns when all are done.
void run_parallel(int workers, const std::function<void(int)>& fn);
//! Threads worth waking for `work` simulation steps (about 256 steps per extra thread), at most `threads`, `rows`.
int step_workers(std::size_t work, int threads, std::size_t rows);

}  // namespace herd::py_bind
