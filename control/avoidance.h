// The herders' safety layer (herders.avoidance, docs/vehicles.md): ORCA half-planes between herders (van den Berg
// et al. 2011), then a clearance push away from obstacles through the ObstacleField that mission/ fills from the
// map. step() uses it when herders.avoidance.enabled and no other SafetyLayer is given.
#pragma once

#include "herd/control/obstacles.h"
#include "herd/control/simulation.h"

namespace herd::control {

class HerderAvoidance final : public SafetyLayer {
 public:
  //! `obstacles` may be null (free space: herder-herder avoidance only).
  explicit HerderAvoidance(const ObstacleField* obstacles) : obstacles_(obstacles) {}
  //! herder_velocity[j] (the command u_j) -> the velocity closest to it found by cyclic projection on the ORCA
  //! half-planes of every other herder within reach, then the obstacle push; 2-D (x, y).
  void filter(const Model& model, const State& state, std::vector<Vec3>* herder_velocity) const override;

 private:
  const ObstacleField* obstacles_;
};

//! One ORCA half-plane for the agent at p_a moving at v_a against the agent at p_b moving at v_b (combined radius
//! R, horizon tau, step dt for the already-overlapping case): velocities v with (v - point) . normal >= 0 are
//! allowed. Each agent takes half of the avoidance.
struct OrcaPlane {
  Vec3 point{Vec3::Zero()};
  Vec3 normal{Vec3::Zero()};  //!< unit, in the x-y plane
};
OrcaPlane orca_plane(const Vec3& p_a, const Vec3& v_a, const Vec3& p_b, const Vec3& v_b, double radius, double tau,
                     double dt);

}  // namespace herd::control
