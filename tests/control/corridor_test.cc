// The certified carrot's climb-back rule (docs/closed_loop.md, "Route following"): a herd centre that starts below
// rho is certified only along rollouts that regain clearance at the corridor's climb slope [m/m]. The formation's
// turn-rate limit (acceleration-limited herders, item 5 there) in the run's point-offset strategy and the rollout.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "herd/control/corridor.h"
#include "herd/control/simulation.h"
#include "herd/control/state.h"
#include "herd/control/strategy.h"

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

// The point-offset strategy's body rates with the turn limit `rate` [rad/s], herd at the origin heading +x (2-D) or
// along the 3-D body frame's identity, target g.
Vec3 strategy_omega(int dim, const Vec3& g, double rate) {
  Model m = model2d();
  m.controller.dimension = dim;
  m.herders.count = dim == 3 ? 6 : 4;
  const Controller ctrl(m);
  State st;
  st.t = 1.0;
  const Vec3 h = Vec3::Zero();
  const std::vector<Vec3> estimates{h};
  const double inf = std::numeric_limits<double>::infinity();
  herder_strategy(StrategyKind::kPointOffset).desired(m, StrategyInput{ctrl, h, estimates, g, inf, rate}, &st);
  return st.report.last_control.omega;
}

TEST(Corridor, TheTurnRateLimitScalesTheBodyRatesDown) {
  const double inf = std::numeric_limits<double>::infinity();
  for (int dim : {2, 3}) {
    const Vec3 g(1.0, 3.0, dim == 3 ? -2.0 : 0.0);  // ahead, to the left (and below): the controller turns
    const Vec3 free = strategy_omega(dim, g, inf);
    ASSERT_GT(free.norm(), 0.1) << dim;
    // Below the free rate: the same direction, at the limit.
    const Vec3 held = strategy_omega(dim, g, 0.25 * free.norm());
    EXPECT_NEAR(held.norm(), 0.25 * free.norm(), 1e-12) << dim;
    EXPECT_NEAR(held.normalized().dot(free.normalized()), 1.0, 1e-12) << dim;
    // Above it: unchanged.
    const Vec3 same = strategy_omega(dim, g, 2.0 * free.norm());
    EXPECT_EQ(same, free) << dim;
  }
}

}  // namespace
}  // namespace herd::control
