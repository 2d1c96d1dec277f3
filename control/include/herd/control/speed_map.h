// The speed map of the reduced model: herd speed v as a function of the herders' angular spread,
// eq. 9 (2-D) and eq. 22 (3-D, Delta_beta fixed), with corrected signs (ERRATA rows 2, 3, 10, 11, 12).
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "herd/control/vec.h"

#include "herd/control/params.h"

namespace herd::control {

//! c_j = (2j - m - 1)/(2m - 2) for j = 1..m (ERRATA notation); c runs over [-1/2, 1/2].
double spread_coefficient(int j, int m);

//! v(Delta) = (G/r^2) sum_j cos(Delta c_j) cos(Delta_beta c_j); Delta_beta = 0 gives eq. 9 (2-D).
class SpeedMap {
 public:
  //! Throws ConfigError when m, r or G is out of range or the map is not strictly monotone (m = 3 in 3-D).
  SpeedMap(int dimension, int herders, double radius, double repulsion_gain,
           SpeedBranch branch = SpeedBranch::kFullMonotone, double spread_beta = 3.14159265358979323846);

  double speed(double spread) const;        //!< v(Delta) [m/s]
  double derivative(double spread) const;   //!< dv/dDelta [m/s/rad]
  //! Delta on the monotone branch with v(Delta) = v; v saturates to [min_speed(), max_speed()] [rad].
  double spread(double v) const;

  double max_speed() const { return v_max_; }        //!< v(0) [m/s]
  double min_speed() const { return v_min_; }        //!< v at the branch end (may be < 0) [m/s]
  double branch_end() const { return end_; }         //!< end of the monotone branch [rad]
  int herders() const { return m_; }
  int dimension() const { return dim_; }
  double radius() const { return r_; }
  double spread_beta() const { return beta_; }

 private:
  void speed_and_derivative(double spread, double* v, double* dv) const;

  int dim_, m_;
  double r_, gain_, beta_, scale_;
  std::vector<double> weight_;  // cos(Delta_beta c_j)
  double end_{0.0}, v_max_{0.0}, v_min_{0.0};
  // v at equal steps h_ over [0, end_], the inverse's starting bracket; shared by every copy of the map (the
  // speed-map cache and the many missions of a VectorEnv read one table, warm in the cache).
  std::shared_ptr<const std::vector<double>> tab_v_;
  double h_{0.0};
};

//! The sizing of `herd formation`: speed range, spread and herder offsets of m herders on radius r.
struct FormationSizing {
  int dimension{2};
  int herders{0};
  double radius{0.0};            //!< control radius r [m]
  double gain{1.0};              //!< repulsion gain G
  double min_speed{0.0};         //!< [m/s]
  double max_speed{0.0};         //!< [m/s]
  double speed{0.0};             //!< v(spread) [m/s]
  double spread{0.0};            //!< Delta [rad]
  double branch_end{0.0};        //!< end of the monotone branch [rad]
  double spread_beta{0.0};       //!< Delta_beta [rad] (3-D)
  std::vector<Vec3> offsets;     //!< body-frame offsets rho_j, heading +x [m]
};

//! Sizes a formation for the desired herd speed `speed` [m/s] (none: the largest). Throws ConfigError naming
//! the scenario key (dimension, herders.count, controller.radius, herd.repulsion_gain, controller.spread_beta)
//! or "speed" when the speed is outside the range.
FormationSizing size_formation(int dimension, int herders, double radius, double gain = 1.0,
                               std::optional<double> speed = std::nullopt,
                               SpeedBranch branch = SpeedBranch::kFullMonotone,
                               double spread_beta = 3.14159265358979323846);

}  // namespace herd::control
