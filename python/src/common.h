// Shared helpers of the bindings: JSON <-> Python, numpy arrays of positions, the world cache, Ctrl-C.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "herd/control/formation.h"
#include "herd/mission/run.h"

namespace herd::py_bind {
namespace py = pybind11;
using control::Vec3;
using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

//! JSON value into the equal Python object (dict, list, str, float, int, bool, None).
py::object to_py(const nlohmann::json& j);
//! Python object (JSON-able) into JSON; raises TypeError/ValueError for what JSON cannot hold, and herd.InputError
//! naming `source` for nesting deeper than mission::kMaxJsonDepth (the C++ readers' limit; deeper than Python's
//! own recursion limit too).
//! NaN and inf raise herd.InputError naming the dotted key (`key` + the path inside obj); numpy scalars and arrays
//! are numbers and lists.
nlohmann::json from_py(py::handle obj, const std::string& source = "<dict>", const std::string& key = "");

//! Positions [m] as a new (rows, dim) float64 array owned by numpy.
Array positions(const std::vector<Vec3>& p, int dim);
//! One position [m] as a new (dim,) array.
Array position(const Vec3& p, int dim);
//! A (N, dim) array (or one point of shape (dim,)) into positions; InputError naming `key` (other shapes, NaN, inf).
std::vector<Vec3> points_from(py::handle obj, int dim, const std::string& key, bool* single = nullptr);

//! The worlds of the scenarios run from Python, loaded once per (map file, unknown policy). Thread-safe. Shared
//! ownership: the module holds it (a function-local static, released at exit) and each caller holds its copy for
//! as long as it uses the cache, so a run still going at exit (GIL released) keeps it alive; no leak.
std::shared_ptr<mission::WorldCache> world_cache();

//! Runs fn(cancel) on a worker thread with the GIL released while this thread checks for Ctrl-C every 20 ms
//! (PyErr_CheckSignals): on a signal the library's cancellation flag is set, fn is waited for and the Python
//! error (KeyboardInterrupt) is raised. Exceptions of fn are re-thrown here.
template <class Fn>
auto interruptible(Fn fn) -> decltype(fn(static_cast<const std::atomic<bool>*>(nullptr))) {
  using R = decltype(fn(static_cast<const std::atomic<bool>*>(nullptr)));
  std::atomic<bool> cancel{false};
  std::optional<R> out;
  std::exception_ptr error;
  std::mutex mutex;
  std::condition_variable cv;
  bool finished = false, interrupted = false;
  {
    py::gil_scoped_release release;
    std::thread worker([&] {
      try {
        out.emplace(fn(&cancel));
      } catch (...) {
        error = std::current_exception();
      }
      const std::lock_guard<std::mutex> lock(mutex);
      finished = true;
      cv.notify_all();
    });
    for (;;) {
      std::unique_lock<std::mutex> lock(mutex);
      if (cv.wait_for(lock, std::chrono::milliseconds(20), [&] { return finished; })) break;
      lock.unlock();
      if (interrupted) continue;
      py::gil_scoped_acquire gil;
      if (PyErr_CheckSignals() != 0) {
        interrupted = true;
        cancel = true;
      }
    }
    worker.join();
  }
  if (interrupted) throw py::error_already_set();
  if (error) std::rethrow_exception(error);
  return std::move(*out);
}

void bind_errors(py::module_& m);
void bind_scenario(py::module_& m);
void bind_world(py::module_& m);
void bind_run(py::module_& m);
void bind_batch(py::module_& m);
void bind_simulator(py::module_& m);
void bind_env(py::module_& m);

}  // namespace herd::py_bind
