// Herder strategies: where the herders go, chosen by `controller.strategy`. The step chain's second link
// (docs/controller.md): from the herd estimates and the route target to one desired position (slot) per herder.
#pragma once

#include <limits>
#include <vector>

#include "herd/control/controller.h"
#include "herd/control/params.h"

namespace herd::control {

struct State;
struct Mission;

//! What a strategy sees at one step.
struct StrategyInput {
  const Controller& controller;       //!< the point-offset controller (its speed map and formation)
  const Vec3& herd;                   //!< the herders' shared herd estimate h [m]
  const std::vector<Vec3>& estimates; //!< each herder's own herd estimate (one entry = all the same) [m]
  const Vec3& target;                 //!< the route target (waypoint or lookahead carrot) [m]
  double max_spread_rate{std::numeric_limits<double>::infinity()};  //!< formation spread rate limit [rad/s]
  double max_turn_rate{std::numeric_limits<double>::infinity()};    //!< formation turn rate limit |omega| [rad/s]
};

//! A herder strategy. Implementations are stateless; their state (heading, modes) lives in State.
class HerderStrategy {
 public:
  virtual ~HerderStrategy() = default;
  //! Desired herder positions d_j* [m] into state->report.desired (resized to the herders); may update strategy state.
  virtual void desired(const Model& model, const StrategyInput& in, State* state) const = 0;
  //! The point whose distance to the goal decides success under goal.success = center, for herd position
  //! `herd` [m]; waypoints switch on it too.
  virtual Vec3 tracked_point(const Model& model, const Controller& controller, const State& state,
                             const Vec3& herd) const = 0;
  //! Advances the strategy's own state by dt [s] at the end of the step (point offset: the heading).
  virtual void advance(const Model&, const Controller&, State*, double) const {}
};

//! The strategy of `kind` (a process-wide, stateless instance).
const HerderStrategy& herder_strategy(StrategyKind kind);

namespace strombom {
//! f(N) = r_a N^(2/3): an agent farther than this from the centre of mass must be collected [m].
double collect_threshold(double r_a, std::size_t n);
//! Collecting point: r_a behind `agent` as seen from the centre of mass `centre` [m].
Vec3 collecting_point(const Vec3& agent, const Vec3& centre, double r_a);
//! Driving point: r_a sqrt(N) behind the centre of mass, away from `target`, turned by `angle` about z [m].
Vec3 driving_point(const Vec3& centre, const Vec3& target, double r_a, std::size_t n, double angle = 0.0);
//! The slot turned by the shepherd's heading noise: herder + |slot - herder| unit(unit(slot - herder) + e eps) [m]
//! (the paper's H_s' with noise weight e and eps a random unit vector); the slot itself when e = 0.
Vec3 noisy_slot(const Vec3& herder, const Vec3& slot, double e, const Vec3& eps);
//! Agents farther than f(N) from the centre, farthest first (indices).
std::vector<std::size_t> strays(const std::vector<Vec3>& agents, const Vec3& centre, double r_a);
}  // namespace strombom

}  // namespace herd::control
