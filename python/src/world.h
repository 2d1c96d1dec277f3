// herd.World: an immutable collision world (herd/maps/world.h), shared with the missions that use it.
#pragma once

#include "common.h"

#include "herd/maps/world.h"

namespace herd::py_bind {

struct PyWorld {
  std::shared_ptr<const maps::World> world;
  std::string path;             //!< the map file ("" for World.from_grid)
  bool unknown_is_free{false};
  //! World.from_grid: the grid's cells (0 free, 1 occupied, 2 unknown), shape and placement, kept for pickling.
  struct GridSource {
    py::object cells;  //!< int8 array as given (copied)
    double resolution{0.0};
    std::vector<double> origin;
  };
  std::shared_ptr<GridSource> grid;
};

}  // namespace herd::py_bind
