// Geometry of the herder formation and the body frame of the reduced vehicle.
#pragma once

#include <vector>

#include "herd/control/vec.h"

namespace herd::control {

//! ZYX rotation R = Rz(yaw) Ry(pitch) Rx(roll) (ERRATA row 7, Sec. III-A).
Mat3 rotation_zyx(double roll, double pitch, double yaw);
//! hat(w): the right-handed skew matrix with hat(w) x = w x x (ERRATA row 9).
Mat3 hat(const Vec3& w);
//! Euler-angle rates [roll, pitch, yaw]_dot from body rates (eq. 14, ERRATA row 8).
Vec3 euler_rates(double roll, double pitch, const Vec3& omega_body);

//! Body-frame offsets rho_j of the m herders for spread Delta (2-D) or Delta_alpha (3-D) and polar spread
//! Delta_beta (0 in 2-D): rho_j = -r [cos(Da_j) cos(Db_j), sin(Da_j) cos(Db_j), sin(Db_j)], Da_j = Delta c_j.
//! d_j* = s + R rho_j is the corrected eq. 11 (2-D, R = Rz(psi); ERRATA row 4) and eq. 24 (ERRATA row 13).
void formation_offsets(int herders, double radius, double spread, double spread_beta, std::vector<Vec3>* offsets);
//! cos and sin of the polar angles Delta_beta c_j of the m herders (they depend on m and Delta_beta only).
struct PolarAngles {
  std::vector<double> cos_b, sin_b;
};
PolarAngles polar_angles(int herders, double spread_beta);
//! formation_offsets with the polar angles computed once (the Controller keeps them): the same offsets.
void formation_offsets(double radius, double spread, const PolarAngles& polar, std::vector<Vec3>* offsets);

//! Potential-field velocity of a point s repelled by herders d_j (eq. 2, ERRATA row 1):
//! G sum_j (s - d_j)/max(|s - d_j|, eps)^3.
Vec3 repulsion_velocity(const Vec3& s, const std::vector<Vec3>& herders, double gain, double min_distance);

}  // namespace herd::control
