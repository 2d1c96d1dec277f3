// The herders' safety layer (herders.avoidance, docs/vehicles.md): ORCA half-planes between herders (van den Berg
// et al. 2011), then a clearance push away from obstacles through the ObstacleField that mission/ fills from the
// map. step() uses it when herders.avoidance.enabled and no other SafetyLayer is given.
#pragma once

#include <vector>

#include "herd/control/obstacles.h"
#include "herd/control/params.h"
#include "herd/control/state.h"
#include "herd/control/vec.h"

namespace herd::control {

//! The optional safety link of the step chain: may change the herder velocities the vehicle asks for (e.g.
//! herder-herder or obstacle avoidance) before the external command and the integration.
class SafetyLayer {
 public:
  virtual ~SafetyLayer() = default;
  //! Adjusts `herder_velocity[j]` [m/s] for the state at the start of the step.
  virtual void filter(const Model& model, const State& state, std::vector<Vec3>* herder_velocity) const = 0;
};

struct OrcaPlane;

class HerderAvoidance final : public SafetyLayer {
 public:
  //! `obstacles` may be null (free space: herder-herder avoidance only). `planes`: a buffer reused across calls
  //! (a Workspace's; null: one per call); one HerderAvoidance with a buffer serves one thread at a time.
  explicit HerderAvoidance(const ObstacleField* obstacles, std::vector<OrcaPlane>* planes = nullptr)
      : obstacles_(obstacles), planes_(planes) {}
  //! herder_velocity[j] (the command u_j) -> the velocity closest to it found by cyclic projection on the ORCA
  //! half-planes of every other herder within reach, then the obstacle push; 2-D (x, y).
  void filter(const Model& model, const State& state, std::vector<Vec3>* herder_velocity) const override;

 private:
  const ObstacleField* obstacles_;
  std::vector<OrcaPlane>* planes_;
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
