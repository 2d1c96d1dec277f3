// The point-offset herding controller (Algorithms 1 and 2 with the ERRATA corrections).
#pragma once

#include <Eigen/Geometry>

#include <vector>

#include "herd/control/formation.h"
#include "herd/control/params.h"
#include "herd/control/speed_map.h"

namespace herd::control {

//! Controller state: the heading of the reduced vehicle (ERRATA row 6: a state, not recomputed).
struct ControlState {
  double psi{0.0};                                           //!< 2-D heading [rad]
  Eigen::Quaterniond q{Eigen::Quaterniond::Identity()};      //!< 3-D body orientation ^A R^B
};

//! What the controller asks for at one instant.
struct ControlOutput {
  Mat3 R{Mat3::Identity()};    //!< body frame (columns b_x, b_y, b_z)
  Vec3 p{Vec3::Zero()};        //!< offset point minus target: p = h - g + l b_x [m]
  double v{0.0};               //!< v* = -k b_x^T p (eqs. 12, 18) [m/s]
  Vec3 omega{Vec3::Zero()};    //!< body rates: 2-D (0, 0, -(k/l) b_y^T p); 3-D (0, (k/l) b_z^T p, -(k/l) b_y^T p)
  double spread{0.0};          //!< Delta* (2-D) or Delta_alpha* (3-D) from the inverse speed map [rad]
};

//! Scales out->omega down to |omega| <= max_turn_rate [rad/s] (no change when it is infinite or already within).
void limit_turn_rate(double max_turn_rate, ControlOutput* out);

//! Immutable once built; const methods are safe to call from many threads.
class Controller {
 public:
  //! Builds the speed map; throws ConfigError on impossible parameters.
  explicit Controller(const Model& model);

  //! Body frame of a controller state.
  Mat3 rotation(const ControlState& state) const;
  //! Eqs. 5/10/12 (2-D) and 17/18/23 (3-D), then the inverse speed map (eqs. 9/22).
  ControlOutput compute(const ControlState& state, const Vec3& herd_estimate, const Vec3& target) const;
  //! psi += omega_z dt (2-D); R <- R exp(hat(omega) dt) through the unit quaternion (3-D).
  void integrate(ControlState* state, const ControlOutput& out, double dt) const;
  //! Desired herder positions d_j* = h_j + R rho_j (corrected eqs. 11/24) around each herder's herd estimate.
  void desired_positions(const ControlOutput& out, const std::vector<Vec3>& estimates, std::vector<Vec3>* desired) const;
  //! Initial state whose b_x points from `from` to `to` (roll 0).
  ControlState facing(const Vec3& from, const Vec3& to) const;

  const SpeedMap& speed_map() const { return map_; }
  const ControllerParams& params() const { return p_; }

 private:
  ControllerParams p_;
  SpeedMap map_;
  PolarAngles polar_;  //!< the formation's polar angles (fixed by the herders and Delta_beta)
};

}  // namespace herd::control
