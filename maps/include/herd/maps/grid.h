// A dense occupancy grid (2-D cells or 3-D voxels): what every map file becomes before it is a World.
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <vector>

#include "herd/maps/world.h"

namespace herd::maps {

//! Largest grids built by rasterising, extruding or generating (file readers have their own limits).
constexpr std::size_t kMaxGridCells2d = std::size_t{1} << 28;
constexpr std::size_t kMaxGridCells3d = std::size_t{1} << 25;
//! Range of a map file's resolution [m] (map_server YAML, OctoMap header) and of a map_server origin's
//! coordinates: within it every cell edge and map extent stays far from overflow in the distance field's squares.
constexpr double kMinMapResolution = 1e-6;
constexpr double kMaxMapResolution = 1e3;
constexpr double kMaxMapCoordinate = 1e9;

//! State of one cell/voxel as the map file states it; the unknown policy is applied later, by the World.
enum class Cell : std::uint8_t { kFree = 0, kOccupied = 1, kUnknown = 2 };

//! Occupancy counts of a grid.
struct CellCounts {
  std::size_t occupied{0};  //!< cells marked occupied
  std::size_t free{0};      //!< cells marked free
  std::size_t unknown{0};   //!< cells never observed
};

//! A dense grid. Cell (i, j, k) covers [origin + (i, j, k) * resolution, origin + (i+1, j+1, k+1) * resolution);
//! j grows with y (row 0 is the bottom, unlike a PGM image whose row 0 is the top).
struct Grid {
  int dimension{2};                                  //!< 2 or 3
  int nx{0};                                         //!< cells along x
  int ny{0};                                         //!< cells along y
  int nz{1};                                         //!< cells along z (1 in 2-D)
  double resolution{0.05};                           //!< cell edge [m]
  Eigen::Vector3d origin{Eigen::Vector3d::Zero()};   //!< lower corner of cell (0, 0, 0) [m]
  std::vector<Cell> cells;                           //!< nx * ny * nz cells, index i + nx * (j + ny * k)

  //! Creates a grid of the given size with every cell set to `fill`.
  static Grid filled(int dimension, int nx, int ny, int nz, double resolution, const Eigen::Vector3d& origin,
                     Cell fill);

  std::size_t size() const { return cells.size(); }  //!< number of cells
  std::size_t index(int i, int j, int k = 0) const {
    return static_cast<std::size_t>(i) + static_cast<std::size_t>(nx) * (static_cast<std::size_t>(j) +
                                                                         static_cast<std::size_t>(ny) * k);
  }
  Cell at(int i, int j, int k = 0) const { return cells[index(i, j, k)]; }  //!< cell state (no bounds check)
  bool inside(int i, int j, int k = 0) const {  //!< true if (i, j, k) is a cell of the grid
    return i >= 0 && j >= 0 && k >= 0 && i < nx && j < ny && k < nz;
  }
  //! Centre of cell (i, j, k) [m]; z is 0 in 2-D.
  Eigen::Vector3d center(int i, int j, int k = 0) const;
  //! Cell containing p, possibly outside the grid; z ignored in 2-D.
  Eigen::Vector3i cell_of(const Eigen::Vector3d& p) const;
  Bounds bounds() const;      //!< the region the grid covers [m]
  CellCounts counts() const;  //!< how many cells of each state
};

//! Extrudes a 2-D grid into a 3-D grid of the given height [m] (z from 0): each column repeats its cell.
Grid extrude(const Grid& grid2d, double height);

//! The cells of a grid that overlap a box [m] (z ignored in 2-D). Throws MapError if they are none.
Grid crop(const Grid& grid, const Bounds& box);

//! The layer of a 3-D grid that contains height z [m], as a 2-D grid. Throws MapError if z is outside.
Grid slice(const Grid& grid3d, double z);

}  // namespace herd::maps
