// herd.Result: a mission's typed result, with numpy views of its trajectory as copies.
#pragma once

#include "common.h"

#include "herd/mission/result.h"

namespace herd::py_bind {

struct PyResult {
  std::shared_ptr<const mission::Result> result;
  //! Built on first use, shared by the copies (accessed with the GIL held): Result.outcome as JSON text.
  struct Cache {
    std::optional<std::string> outcome;
  };
  std::shared_ptr<Cache> cache{std::make_shared<Cache>()};
};

//! The world of `scenario`: `world` when given (checked against the scenario's dimension), else the cache's.
std::shared_ptr<const maps::World> world_for(const mission::Scenario& scenario, py::handle world);

}  // namespace herd::py_bind
