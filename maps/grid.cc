#include "herd/maps/grid.h"

#include <cmath>
#include <sstream>

namespace herd::maps {

Grid Grid::filled(int dimension, int nx, int ny, int nz, double resolution, const Eigen::Vector3d& origin,
                  Cell fill) {
  Grid g;
  g.dimension = dimension;
  g.nx = nx;
  g.ny = ny;
  g.nz = dimension == 2 ? 1 : nz;
  g.resolution = resolution;
  g.origin = origin;
  if (dimension == 2) g.origin.z() = 0.0;
  g.cells.assign(static_cast<std::size_t>(g.nx) * g.ny * g.nz, fill);
  return g;
}

Eigen::Vector3d Grid::center(int i, int j, int k) const {
  Eigen::Vector3d c = origin + resolution * Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5);
  if (dimension == 2) c.z() = 0.0;
  return c;
}

Eigen::Vector3i Grid::cell_of(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d q = (p - origin) / resolution;
  return {static_cast<int>(std::floor(q.x())), static_cast<int>(std::floor(q.y())),
          dimension == 2 ? 0 : static_cast<int>(std::floor(q.z()))};
}

Bounds Grid::bounds() const {
  Bounds b;
  b.min = origin;
  b.max = origin + resolution * Eigen::Vector3d(nx, ny, nz);
  if (dimension == 2) {
    b.min.z() = 0.0;
    b.max.z() = 0.0;
  }
  return b;
}

CellCounts Grid::counts() const {
  CellCounts c;
  for (Cell s : cells) {
    if (s == Cell::kOccupied) {
      ++c.occupied;
    } else if (s == Cell::kFree) {
      ++c.free;
    } else {
      ++c.unknown;
    }
  }
  return c;
}

Grid extrude(const Grid& grid2d, double height) {
  if (grid2d.dimension != 2) throw MapError("extrude", "the grid is already 3-D");
  if (!(height > 0.0) || !std::isfinite(height)) {
    std::ostringstream msg;
    msg << "must be > 0, got " << height;
    throw MapError("extrude", "height", msg.str());
  }
  const double layers = std::ceil(height / grid2d.resolution - 1e-9);
  if (layers * static_cast<double>(grid2d.cells.size()) > static_cast<double>(kMaxGridCells3d)) {
    std::ostringstream msg;
    msg << layers << " layers of " << grid2d.cells.size() << " cells exceed the limit of "
        << kMaxGridCells3d << " voxels";
    throw MapError("extrude", "height", msg.str());
  }
  const int nz = std::max(1, static_cast<int>(layers));
  Grid g = Grid::filled(3, grid2d.nx, grid2d.ny, nz, grid2d.resolution, grid2d.origin, Cell::kFree);
  const std::size_t layer = grid2d.cells.size();
  for (int k = 0; k < nz; ++k) std::copy(grid2d.cells.begin(), grid2d.cells.end(), g.cells.begin() + layer * k);
  return g;
}

Grid crop(const Grid& grid, const Bounds& box) {
  int lo[3], hi[3];
  const int n[3] = {grid.nx, grid.ny, grid.nz};
  for (int a = 0; a < 3; ++a) {
    const bool flat = a == 2 && grid.dimension == 2;
    const double l = (box.min[a] - grid.origin[a]) / grid.resolution, h = (box.max[a] - grid.origin[a]) / grid.resolution;
    lo[a] = flat ? 0 : static_cast<int>(std::max(0.0, std::floor(l + 1e-9)));
    hi[a] = flat ? 1 : static_cast<int>(std::min<double>(n[a], std::ceil(h - 1e-9)));
    if (hi[a] <= lo[a]) {
      const Bounds b = grid.bounds();
      std::ostringstream msg;
      msg << "the bounds [" << box.min.transpose() << "] .. [" << box.max.transpose()
          << "] m do not overlap the map's [" << b.min.transpose() << "] .. [" << b.max.transpose() << "] m";
      throw MapError("crop", "bounds", msg.str());
    }
  }
  const Eigen::Vector3d origin = grid.origin + grid.resolution * Eigen::Vector3d(lo[0], lo[1], lo[2]);
  Grid g = Grid::filled(grid.dimension, hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], grid.resolution, origin,
                        Cell::kUnknown);
  for (int k = lo[2]; k < hi[2]; ++k)
    for (int j = lo[1]; j < hi[1]; ++j) {
      const auto src = grid.cells.begin() + static_cast<std::ptrdiff_t>(grid.index(lo[0], j, k));
      std::copy(src, src + (hi[0] - lo[0]), g.cells.begin() + static_cast<std::ptrdiff_t>(g.index(0, j - lo[1], k - lo[2])));
    }
  return g;
}

Grid slice(const Grid& grid3d, double z) {
  if (grid3d.dimension != 3) throw MapError("slice", "the grid is already 2-D");
  const int k = static_cast<int>(std::floor((z - grid3d.origin.z()) / grid3d.resolution));
  if (!std::isfinite(z) || k < 0 || k >= grid3d.nz) {
    std::ostringstream msg;
    msg << "must lie in [" << grid3d.origin.z() << ", "
        << grid3d.origin.z() + grid3d.nz * grid3d.resolution << "), got " << z;
    throw MapError("slice", "z", msg.str());
  }
  Grid g = Grid::filled(2, grid3d.nx, grid3d.ny, 1, grid3d.resolution, grid3d.origin, Cell::kFree);
  const std::size_t layer = g.cells.size();
  std::copy(grid3d.cells.begin() + layer * k, grid3d.cells.begin() + layer * (k + 1), g.cells.begin());
  return g;
}

}  // namespace herd::maps
