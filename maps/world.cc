// World::load: picks the reader from the file name; the default raster of any world.
#include "herd/maps/world.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "herd/maps/grid.h"
#include "herd/maps/grid_world.h"
#include "herd/maps/map_file.h"
#include "herd/maps/primitives.h"

namespace herd::maps {

std::unique_ptr<World> World::load(const std::string& path, const LoadOptions& options) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  auto since = [](Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); };
  std::unique_ptr<World> w;
  double read = 0.0;
  if (map_format(path) == MapFormat::kPrimitives && !options.region.bounds) {
    Scene scene = read_scene(path);
    read = since(t0);
    w = make_scene_world(std::move(scene));
  } else {
    Grid grid = read_grid(path, options.region);
    read = since(t0);
    w = make_grid_world(std::move(grid), options);  // fills load_times_.distance_field
  }
  w->load_times_.read = read;
  return w;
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
    throw MapError("to_grid", "resolution", "a raster at " + std::to_string(res) + " m would exceed " +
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
