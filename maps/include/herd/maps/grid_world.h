// A World over a dense grid: distance field for speed, FCL over the cells for exactness.
#pragma once

#include <memory>

#include "herd/maps/grid.h"
#include "herd/maps/world.h"

namespace herd::maps {

//! The collision world of a grid under the given unknown policy.
std::unique_ptr<World> make_grid_world(Grid grid, const LoadOptions& options = {});

}  // namespace herd::maps
