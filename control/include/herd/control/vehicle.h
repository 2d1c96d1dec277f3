// Herder vehicles (docs/vehicles.md): how a herder's velocity command u [m/s] moves it. The integrator is the
// paper's herder (d_dot = u); the double integrator and the unicycle add acceleration, speed and turn-rate limits.
// The step chain (herd/control/simulation.h) calls advance() once per step, after the safety layer.
#pragma once

#include "herd/control/vec.h"
#include "herd/control/params.h"

namespace herd::control {

//! The per-herder vehicle state the models read and write.
struct VehicleState {
  Vec3 position{Vec3::Zero()};  //!< d_j [m] (the unicycle's axle centre)
  Vec3 velocity{Vec3::Zero()};  //!< velocity over the last step [m/s]
  double heading{0.0};          //!< psi [rad] (unicycle; others leave it)
  double speed{0.0};            //!< |v| (double integrator) or signed forward speed v (unicycle) [m/s]
};

//! A herder vehicle model.
class HerderVehicle {
 public:
  virtual ~HerderVehicle() = default;
  //! Advances one herder by dt under the velocity command u [m/s] (limits of `p` applied).
  virtual void advance(const HerderParams& p, double dt, const Vec3& u, VehicleState* s) const = 0;
  //! True when the model has a heading (recorded as trajectory.herder_heading).
  virtual bool has_heading() const { return false; }
};

//! The model of `kind` (a static instance).
const HerderVehicle& herder_vehicle(VehicleKind kind);

//! The unicycle's point-offset tracking law: the point e ahead of the axle, p = d + e (cos psi, sin psi), tracks
//! u: v = cos psi u_x + sin psi u_y, omega = (-sin psi u_x + cos psi u_y) / e (the inverse of p_dot = J (v, omega)).
struct UnicycleCommand {
  double v{0.0};      //!< forward speed [m/s]
  double omega{0.0};  //!< turn rate [rad/s]
};
UnicycleCommand point_offset_law(double psi, const Vec3& u, double offset);

//! One exact step of the unicycle x_dot = v cos psi, y_dot = v sin psi, psi_dot = omega (an arc of radius
//! v/omega, a segment when omega = 0); psi is kept in (-pi, pi].
void unicycle_step(double v, double omega, double dt, Vec3* position, double* psi);

}  // namespace herd::control
