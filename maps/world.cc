// World::load: picks the reader from the file name; the default raster of any world.
#include "herd/maps/world.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "herd/maps/grid.h"
#include "herd/maps/grid_world.h"
#include "herd/maps/map_file.h"
#include "herd/maps/primitives.h"

namespace herd::maps {

std::unique_ptr<World> World::load(const std::string& path, const LoadOptions& options) {
  if (map_format(path) == MapFormat::kPrimitives) return make_scene_world(read_scene(path));
  return make_grid_world(read_grid(path), options);
}

Grid World::to_grid(double resolution) const {
  const double res = resolution > 0.0 ? resolution : (this->resolution() > 0.0 ? this->resolution() : 0.1);
  const Bounds b = bounds();
  const int d = dimension();
  const Eigen::Vector3d extent = b.max - b.min;
  auto cells_along = [&](int a) { return std::max(1.0, std::ceil(extent[a] / res - 1e-9)); };
  const double fx = cells_along(0), fy = cells_along(1), fz = d == 3 ? cells_along(2) : 1.0;
  const double limit = static_cast<double>(d == 2 ? kMaxGridCells2d : kMaxGridCells3d);
  if (fx * fy * fz > limit)
    throw MapError("to_grid: a raster at " + std::to_string(res) + " m would exceed " +
                   std::to_string(static_cast<std::size_t>(limit)) + " cells; use a coarser resolution");
  const int nx = static_cast<int>(fx), ny = static_cast<int>(fy), nz = static_cast<int>(fz);
  Grid g = Grid::filled(d, nx, ny, nz, res, b.min, Cell::kFree);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        if (clearance(g.center(i, j, k)) < 0.0) g.cells[g.index(i, j, k)] = Cell::kOccupied;
  return g;
}

}  // namespace herd::maps
