// World::load: picks the reader from the file name; the default raster of any world.
#include "maps/world.h"

#include <algorithm>
#include <cmath>

#include "maps/grid.h"
#include "maps/grid_world.h"
#include "maps/map_file.h"
#include "maps/primitives.h"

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
  const int nx = std::max(1, static_cast<int>(std::ceil(extent.x() / res - 1e-9)));
  const int ny = std::max(1, static_cast<int>(std::ceil(extent.y() / res - 1e-9)));
  const int nz = d == 3 ? std::max(1, static_cast<int>(std::ceil(extent.z() / res - 1e-9))) : 1;
  if (static_cast<double>(nx) * ny * nz > 1e9) throw MapError("to_grid: more than 1e9 cells");
  Grid g = Grid::filled(d, nx, ny, nz, res, b.min, Cell::kFree);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        if (clearance(g.center(i, j, k)) < 0.0) g.cells[g.index(i, j, k)] = Cell::kOccupied;
  return g;
}

}  // namespace herd::maps
