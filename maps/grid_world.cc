#include "herd/maps/grid_world.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>

#include "maps/distance_field.h"
#include "maps/grid_exact.h"

namespace herd::maps {
namespace {

std::vector<bool> obstacle_mask(const Grid& grid, UnknownPolicy unknown) {
  std::vector<bool> m(grid.size());
  for (std::size_t i = 0; i < grid.size(); ++i)
    m[i] = grid.cells[i] == Cell::kOccupied || (grid.cells[i] == Cell::kUnknown && unknown == UnknownPolicy::kObstacle);
  return m;
}

nlohmann::json vec(const Eigen::Vector3d& v, int dim) {
  nlohmann::json a = nlohmann::json::array();
  for (int i = 0; i < dim; ++i) a.push_back(v[i]);
  return a;
}

class GridWorld final : public World {
 public:
  GridWorld(Grid grid, const LoadOptions& options, std::chrono::steady_clock::time_point t0)
      : grid_(std::move(grid)),
        options_(options),
        obstacle_(obstacle_mask(grid_, options.unknown)),
        field_(grid_, obstacle_),
        exact_(grid_, obstacle_, field_) {
    load_times_.distance_field = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }

  int dimension() const override { return grid_.dimension; }
  double resolution() const override { return grid_.resolution; }
  Bounds bounds() const override { return grid_.bounds(); }

  double clearance(const Eigen::Vector3d& p) const override { return field_.at(p); }

  double clearance_exact(const Eigen::Vector3d& p) const override { return exact_.clearance(planar(p)); }

  bool collides_exact(const Eigen::Vector3d& p, double radius) const override {
    return exact_.collides(planar(p), radius);
  }

  nlohmann::json info() const override {
    const Bounds b = bounds();
    const CellCounts n = grid_.counts();
    nlohmann::json j;
    j["kind"] = "grid";
    j["dimension"] = grid_.dimension;
    j["resolution"] = grid_.resolution;
    j["bounds"] = {{"min", vec(b.min, grid_.dimension)}, {"max", vec(b.max, grid_.dimension)}};
    j["width"] = grid_.nx;
    j["height"] = grid_.ny;
    if (grid_.dimension == 3) j["depth"] = grid_.nz;
    j["occupied"] = n.occupied;
    j["free"] = n.free;
    j["unknown"] = n.unknown;
    j["unknown_policy"] = options_.unknown == UnknownPolicy::kObstacle ? "obstacle" : "free";
    return j;
  }

  Grid to_grid(double) const override { return grid_; }

 private:
  Eigen::Vector3d planar(const Eigen::Vector3d& p) const {
    return grid_.dimension == 2 ? Eigen::Vector3d(p.x(), p.y(), 0.0) : p;
  }

  Grid grid_;
  LoadOptions options_;
  std::vector<bool> obstacle_;
  DistanceField field_;
  // FCL geometry made per tile on first use: loading costs no octree, and a query only the tiles around it.
  GridExact exact_;
};

}  // namespace

std::unique_ptr<World> make_grid_world(Grid grid, const LoadOptions& options) {
  if (grid.nx <= 0 || grid.ny <= 0 || grid.nz <= 0 || grid.cells.size() != static_cast<std::size_t>(grid.nx) * grid.ny * grid.nz)
    throw MapError("grid", "cells", "cell count does not match its size");
  if (!(grid.resolution > 0.0) || !std::isfinite(grid.resolution)) throw MapError("grid", "resolution", "must be > 0");
  return std::make_unique<GridWorld>(std::move(grid), options, std::chrono::steady_clock::now());
}

}  // namespace herd::maps
