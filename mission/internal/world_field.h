// The map's obstacles as control/ sees them: an ObstacleField over a maps::World's distance field.
#pragma once

#include <algorithm>

#include "herd/control/obstacles.h"
#include "herd/maps/world.h"

namespace herd::mission::internal {

class WorldField final : public control::ObstacleField {
 public:
  explicit WorldField(const maps::World& world) : world_(world) {}
  double clearance(const control::Vec3& p) const override { return world_.clearance(p); }
  //! One cell edge (5 cm for exact primitives): central differences across the cells around p [m].
  double gradient_step() const override { return world_.resolution() > 0.0 ? world_.resolution() : 0.05; }
  int dimension() const override { return world_.dimension(); }

 private:
  const maps::World& world_;
};

}  // namespace herd::mission::internal
