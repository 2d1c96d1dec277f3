// herd.World: an immutable collision world (maps/world.h), shared with the missions that use it.
#pragma once

#include "common.h"

#include "herd/maps/world.h"

namespace herd::py_bind {

struct PyWorld {
  std::shared_ptr<const maps::World> world;
  std::string path;
  bool unknown_is_free{false};
};

}  // namespace herd::py_bind
