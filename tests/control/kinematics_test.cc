// Kinematic reduction (Propositions 1 and 3): herders placed by the corrected formation make the potential field
// (eq. 2) move the sheep at exactly v(Delta) b_x. The printed eqs. 11 and 24 do not (ERRATA rows 4, 13).
#include <gtest/gtest.h>

#include <cmath>

#include "herd/control/formation.h"
#include "herd/control/random.h"
#include "herd/control/speed_map.h"

namespace herd::control {
namespace {
constexpr double kPi = 3.14159265358979323846;

Mat3 random_rotation(Rng& rng) {
  Eigen::Quaterniond q(rng.gaussian(), rng.gaussian(), rng.gaussian(), rng.gaussian());
  return q.normalized().toRotationMatrix();
}

TEST(KinematicReduction, TwoDCorrectedEq11GivesVBx) {
  Rng rng(2018);
  for (int m = 2; m <= 12; ++m) {
    for (int trial = 0; trial < 200; ++trial) {
      const double r = rng.uniform(0.3, 3.0), gain = rng.uniform(0.2, 3.0), psi = rng.uniform(-kPi, kPi);
      const SpeedMap map(2, m, r, gain);
      const double spread = rng.uniform(0.0, map.branch_end());
      const Vec3 s(rng.uniform(-20, 20), rng.uniform(-20, 20), 0.0);
      const Mat3 R = rotation_zyx(0.0, 0.0, psi);
      std::vector<Vec3> rho, dogs;
      formation_offsets(m, r, spread, 0.0, &rho);
      for (const Vec3& o : rho) dogs.push_back(s + R * o);
      const Vec3 sdot = repulsion_velocity(s, dogs, gain, 1e-12);
      const Vec3 expected = map.speed(spread) * R.col(0);
      EXPECT_LE((sdot - expected).norm(), 1e-9 * map.max_speed()) << "m=" << m << " spread=" << spread;
      // Every herder sits on the circle of radius r, behind the herd for Delta < pi (eq. 6 with alpha = psi+pi+D_j).
      for (const Vec3& d : dogs) EXPECT_NEAR((d - s).norm(), r, 1e-12);
    }
  }
}

TEST(KinematicReduction, ThreeDCorrectedEq24GivesVBx) {
  Rng rng(2017);
  for (int m = 4; m <= 12; ++m) {
    for (SpeedBranch branch : {SpeedBranch::kFullMonotone, SpeedBranch::kPaper}) {
      for (int trial = 0; trial < 150; ++trial) {
        const double r = rng.uniform(0.3, 3.0), gain = rng.uniform(0.2, 3.0);
        const SpeedMap map(3, m, r, gain, branch);
        const double spread = rng.uniform(0.0, map.branch_end());
        const Vec3 s(rng.uniform(-20, 20), rng.uniform(-20, 20), rng.uniform(-20, 20));
        const Mat3 R = random_rotation(rng);
        std::vector<Vec3> rho, dogs;
        formation_offsets(m, r, spread, kPi, &rho);
        for (const Vec3& o : rho) dogs.push_back(s + R * o);
        const Vec3 sdot = repulsion_velocity(s, dogs, gain, 1e-12);
        const Vec3 expected = map.speed(spread) * R.col(0);
        EXPECT_LE((sdot - expected).norm(), 1e-9 * map.max_speed()) << "m=" << m << " spread=" << spread;
        for (const Vec3& d : dogs) EXPECT_NEAR((d - s).norm(), r, 1e-12);
      }
    }
  }
}

TEST(KinematicReduction, PrintedEq11IsTheMirrorImageAndFails) {
  // d_j = s + r [cos(psi + D_j), -sin(psi + D_j)] as printed puts the herders in front: the herd does not move
  // along b_x at v.
  const int m = 4;
  const double r = 1.0, psi = 0.7, spread = 1.0;
  const SpeedMap map(2, m, r, 1.0);
  std::vector<Vec3> dogs;
  for (int j = 1; j <= m; ++j) {
    const double a = psi + spread * spread_coefficient(j, m);
    dogs.emplace_back(r * std::cos(a), -r * std::sin(a), 0.0);
  }
  const Vec3 sdot = repulsion_velocity(Vec3::Zero(), dogs, 1.0, 1e-12);
  const Vec3 expected = map.speed(spread) * Vec3(std::cos(psi), std::sin(psi), 0.0);
  EXPECT_GT((sdot - expected).norm(), 1.0);
}

TEST(KinematicReduction, PrintedEq24MovesTheHerdAlongBy) {
  // Body offsets r [-sin Da cos Db, -cos Da cos Db, -sin Db] as printed permute x and y (ERRATA row 13).
  const int m = 7;
  const double r = 1.0, spread = 2.0;
  const SpeedMap map(3, m, r, 1.0);
  std::vector<Vec3> dogs;
  for (int j = 1; j <= m; ++j) {
    const double a = spread * spread_coefficient(j, m), b = kPi * spread_coefficient(j, m);
    dogs.emplace_back(-r * std::sin(a) * std::cos(b), -r * std::cos(a) * std::cos(b), -r * std::sin(b));
  }
  const Vec3 sdot = repulsion_velocity(Vec3::Zero(), dogs, 1.0, 1e-12);
  EXPECT_NEAR(sdot.x(), 0.0, 1e-12);
  EXPECT_NEAR(sdot.y(), map.speed(spread), 1e-12);  // moves along b_y, not b_x
  EXPECT_GT((sdot - map.speed(spread) * Vec3::UnitX()).norm(), 0.5);
}

TEST(KinematicReduction, PrintedSignOfEq7PullsTheHerdBackwards) {
  // Eq. 7 as printed has a leading minus; the potential field of the corrected formation pushes along +b_x.
  const SpeedMap map(2, 5, 1.0, 1.0);
  std::vector<Vec3> rho;
  formation_offsets(5, 1.0, 1.0, 0.0, &rho);
  const Vec3 sdot = repulsion_velocity(Vec3::Zero(), rho, 1.0, 1e-12);
  EXPECT_GT(sdot.x(), 0.0);
  EXPECT_NEAR(sdot.x(), map.speed(1.0), 1e-12);
}

TEST(Repulsion, SingularityGuardKeepsVelocityFinite) {
  const std::vector<Vec3> dogs{Vec3::Zero()};
  const Vec3 v = repulsion_velocity(Vec3::Zero(), dogs, 1.0, 1e-3);
  EXPECT_TRUE(v.allFinite());
  const Vec3 w = repulsion_velocity(Vec3(1e-9, 0, 0), dogs, 1.0, 1e-3);
  EXPECT_TRUE(w.allFinite());
  EXPECT_LE(w.norm(), 1.0 / (1e-3 * 1e-3) + 1e-6);
}

}  // namespace
}  // namespace herd::control
