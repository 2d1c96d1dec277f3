// Exact obstacle geometry behind clearance_exact/collides_exact, built on FCL (kept out of this header).
#pragma once

#include <Eigen/Core>

#include <memory>
#include <vector>

#include "herd/maps/grid.h"

namespace herd::maps {

//! A set of solid obstacles: axis-aligned boxes, spheres, vertical cylinders and grid cells.
class ExactGeometry {
 public:
  ExactGeometry();
  ~ExactGeometry();
  ExactGeometry(ExactGeometry&&) noexcept;
  ExactGeometry& operator=(ExactGeometry&&) noexcept;

  void add_box(const Eigen::Vector3d& min, const Eigen::Vector3d& max);                   //!< corners [m]
  void add_sphere(const Eigen::Vector3d& center, double radius);                          //!< [m]
  void add_cylinder(const Eigen::Vector3d& center, double radius, double height);         //!< z axis [m]
  //! The cells i with `mask[i]` as solid squares (2-D: cubes straddling z = 0) or cubes (3-D).
  void add_cells(const Grid& grid, const std::vector<bool>& mask);
  //! Solid slabs enclosing the box [min, max] from outside (in 2-D only along x and y).
  void add_outside_of(const Eigen::Vector3d& min, const Eigen::Vector3d& max, int dimension);

  bool empty() const;
  //! Distance [m] from p to the nearest obstacle; 0 if p is inside one; +infinity if there is none.
  double distance(const Eigen::Vector3d& p) const;
  //! True if the ball of the given radius [m] at p touches an obstacle.
  bool collides(const Eigen::Vector3d& p, double radius) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace herd::maps
