// What the step chain knows of obstacles. control/ knows nothing of maps: mission/ implements ObstacleField from
// the map's distance field and hands it to simulate() (SimulateOptions::obstacles).
#pragma once

#include <vector>

#include "herd/control/vec.h"
#include "herd/control/params.h"

namespace herd::control {

//! A signed distance field of the world's obstacles.
class ObstacleField {
 public:
  virtual ~ObstacleField() = default;
  //! Signed distance from p to the nearest obstacle [m]; negative inside one.
  virtual double clearance(const Vec3& p) const = 0;
  //! Unit direction in which clearance grows fastest at p (away from the nearest obstacle); zero where flat.
  //! Default: central differences of clearance() over gradient_step(), in x, y (and z when dimension() is 3).
  virtual Vec3 gradient(const Vec3& p) const;
  //! Step of the default gradient's differences [m] (e.g. the map's cell edge).
  virtual double gradient_step() const { return 0.05; }
  //! 2 or 3: the coordinates the gradient spans.
  virtual int dimension() const = 0;
};

//! Wall response, velocity part (WallResponse::kSlide): for each sheep whose clearance is below body + range, the
//! component of v into the wall (-gradient) is removed with weight min(1, (body + range - c)/range) [m/s].
void slide_along_walls(const HerdParams& herd, const ObstacleField& field, const std::vector<Vec3>& sheep,
                       std::vector<Vec3>* velocity);

//! Wall response, position part: a sheep whose clearance ended below its body radius is moved out along the
//! gradient until it clears it (at most 4 moves); returns how many sheep were moved.
std::size_t keep_out_of_walls(const HerdParams& herd, const ObstacleField& field, std::vector<Vec3>* sheep);

}  // namespace herd::control
