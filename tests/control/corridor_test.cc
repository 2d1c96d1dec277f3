// The certified carrot's climb-back rule (docs/closed_loop.md, "Route following"): a herd centre that starts below
// rho is certified only along rollouts that regain clearance at the corridor's climb slope [m/m].
#include <gtest/gtest.h>

#include <cmath>

#include "herd/control/corridor.h"
#include "herd/control/simulation.h"

namespace herd::control {
namespace {

// A wall along y = 0: the clearance of p is its height [m].
class HalfPlane : public ObstacleField {
 public:
  double clearance(const Vec3& p) const override { return p.y(); }
  int dimension() const override { return 2; }
};

Model model2d() {
  Model m;
  m.controller.dimension = 2;
  m.controller.radius = 1.0;
  m.herders.count = 4;
  return m;
}

// Certifies the carrot 4 m ahead on the herd's heading theta [rad], the herd centre at height y0 [m] and rho 1 m:
// the rollout is the straight line h + d (cos theta, sin theta), whose clearance climbs by sin theta per metre.
bool straight_rollout_certifies(double theta, double y0, double climb, std::vector<Vec3>* path) {
  const Model m = model2d();
  const Controller ctrl(m);
  const HalfPlane wall;
  Corridor cor;
  cor.field = &wall;
  cor.clearance = 1.0;
  cor.step = 0.01;
  cor.climb = climb;
  ControlState s;
  s.psi = theta;
  const Vec3 h(0.0, y0, 0.0), b(std::cos(theta), std::sin(theta), 0.0);
  return certify_carrot(cor, ctrl, s, h, h + 4.0 * b, 2, path);
}

TEST(Corridor, ARolloutFromBelowRhoMustClimbAtTheSlope) {
  std::vector<Vec3> path;
  // Along the wall, below rho: "no closer" certifies it; the climb rule does not.
  EXPECT_TRUE(straight_rollout_certifies(0.0, 0.9, 0.0, &path));
  EXPECT_FALSE(straight_rollout_certifies(0.0, 0.9, 0.2, &path));
  // Closed form: accepted exactly when sin theta >= climb (the level min(rho, y0 + climb d) along the line).
  for (double climb : {0.1, 0.2, 0.4}) {
    const double edge = std::asin(climb);
    EXPECT_TRUE(straight_rollout_certifies(edge + 0.02, 0.9, climb, &path)) << climb;
    EXPECT_FALSE(straight_rollout_certifies(edge - 0.02, 0.9, climb, &path)) << climb;
  }
  // The accepted rollout is the straight line, and it went on past rho: the level stops rising at rho.
  ASSERT_TRUE(straight_rollout_certifies(0.5, 0.9, 0.2, &path));
  ASSERT_GE(path.size(), 2u);
  EXPECT_GT(path.back().y(), 1.0);
  for (const Vec3& q : path) EXPECT_NEAR(q.y() - 0.9, std::tan(0.5) * q.x(), 1e-9);
  // Above rho the rule changes nothing: a herd along the wall at 1.2 m keeps rho either way; at 0.99 m it does not.
  EXPECT_TRUE(straight_rollout_certifies(0.0, 1.2, 0.2, &path));
  EXPECT_TRUE(straight_rollout_certifies(-0.04, 1.2, 0.2, &path));  // dips 0.16 m over 4 m, stays above 1 m
  EXPECT_FALSE(straight_rollout_certifies(-0.04, 0.99, 0.0, &path));
}

}  // namespace
}  // namespace herd::control
