// The herd's wall response (herd.walls, herd/control/obstacles.h) against analytic obstacle fields: the default gradient,
// the slide's closed form, and closed loops that drive sheep into a wall (2-D) and a ball (3-D).
#include <gtest/gtest.h>

#include <cmath>

#include "herd/control/obstacles.h"
#include "herd/control/simulation.h"

namespace herd::control {
namespace {

//! Obstacle = the half-space x >= wall: clearance wall - x.
class HalfSpace final : public ObstacleField {
 public:
  explicit HalfSpace(double wall, int dim = 2) : wall_(wall), dim_(dim) {}
  double clearance(const Vec3& p) const override { return wall_ - p.x(); }
  int dimension() const override { return dim_; }

 private:
  double wall_;
  int dim_;
};

//! Obstacle = the ball of radius r at c: clearance |p - c| - r.
class Ball final : public ObstacleField {
 public:
  Ball(const Vec3& c, double r, int dim) : c_(c), r_(r), dim_(dim) {}
  double clearance(const Vec3& p) const override { return (p - c_).norm() - r_; }
  int dimension() const override { return dim_; }

 private:
  Vec3 c_;
  double r_;
  int dim_;
};

HerdParams slide_herd(double body, double range) {
  HerdParams h;
  h.body_radius = body;
  h.walls.response = WallResponse::kSlide;
  h.walls.range = range;
  return h;
}

TEST(Walls, DefaultGradientIsTheUnitNormalOfTheField) {
  const Ball ball(Vec3(1, 2, 3), 0.5, 3);
  for (const Vec3& p : {Vec3(3, 2, 3), Vec3(-1, 0.5, 4), Vec3(1.2, 2.1, 2.9)}) {
    const Vec3 n = ball.gradient(p), exact = (p - Vec3(1, 2, 3)).normalized();
    const double h_over_d = ball.gradient_step() / (p - Vec3(1, 2, 3)).norm();
    EXPECT_LT((n - exact).norm(), h_over_d * h_over_d) << p.transpose();  // central differences: O((h/d)^2)
    EXPECT_NEAR(n.norm(), 1.0, 1e-12);
  }
  const Ball disc(Vec3(0, 0, 0), 1.0, 2);
  EXPECT_EQ(disc.gradient(Vec3(2, 1, 0.7)).z(), 0.0);  // a 2-D field has no z component
}

TEST(Walls, SlideRemovesTheInwardComponentWithTheDocumentedWeight) {
  const HalfSpace wall(0.0);  // obstacle x >= 0, outward normal -x
  const HerdParams h = slide_herd(0.1, 0.5);
  std::vector<Vec3> sheep{Vec3(-0.3, 0, 0), Vec3(-1.0, 0, 0), Vec3(-0.05, 0, 0), Vec3(-0.2, 0, 0)};
  std::vector<Vec3> v{Vec3(1, 1, 0), Vec3(1, 1, 0), Vec3(2, -1, 0), Vec3(-1, 0.5, 0)};
  slide_along_walls(h, wall, sheep, &v);
  EXPECT_NEAR(v[0].x(), 1.0 - 0.6, 1e-9);  // c = 0.3: w = (0.6 - 0.3)/0.5 = 0.6
  EXPECT_NEAR(v[0].y(), 1.0, 1e-12);       // the tangential part is kept
  EXPECT_EQ(v[1], Vec3(1, 1, 0));          // c = 1.0 >= body + range: untouched
  EXPECT_NEAR(v[2].x(), 0.0, 1e-9);        // c = 0.05 < body: w = 1, nothing into the wall
  EXPECT_NEAR(v[2].y(), -1.0, 1e-12);
  EXPECT_EQ(v[3], Vec3(-1, 0.5, 0));       // moving away from the wall: untouched
}

TEST(Walls, KeepOutMovesASheepBackToItsBodyRadius) {
  const Ball ball(Vec3(0, 0, 0), 1.0, 2);
  const HerdParams h = slide_herd(0.2, 0.5);
  std::vector<Vec3> sheep{Vec3(0.5, 0.5, 0), Vec3(3, 0, 0)};
  EXPECT_EQ(keep_out_of_walls(h, ball, &sheep), 1u);
  EXPECT_GE(ball.clearance(sheep[0]), 0.2);
  EXPECT_LT(ball.clearance(sheep[0]), 0.2 + 1e-3);
  EXPECT_NEAR(sheep[0].x(), sheep[0].y(), 1e-9);  // moved along the normal, not elsewhere
  EXPECT_EQ(sheep[1], Vec3(3, 0, 0));
}

struct Loop {
  double min_clearance{1e9};
  Vec3 final_sheep{Vec3::Zero()};
  std::size_t corrections{0};
};

// One sheep, four herders, goal behind the obstacle: the controller drives the herd straight into it.
Loop drive_into(const ObstacleField& field, int dim, const Vec3& goal, bool walls, bool give_field = true) {
  Model model;
  model.controller.dimension = dim;
  model.controller.radius = 1.0;
  model.herders.count = dim == 2 ? 4 : 6;
  model.herd.body_radius = 0.1;
  if (walls) model.herd.walls.response = WallResponse::kSlide;
  model.sim.duration = 60.0;
  const Controller ctrl(model);
  Mission mission;
  mission.goal = goal;
  std::vector<Vec3> dogs;
  for (int j = 0; j < model.herders.count; ++j) dogs.push_back(Vec3(-2.0 - 0.3 * j, 0.2 * j - 0.4, dim == 3 ? 0.1 * j : 0.0));
  State st = initial_state(model, ctrl, mission, {Vec3(-1, 0, 0)}, dogs);
  Workspace ws;  // the steps' scratch
  Loop out;
  for (int k = 0; k < 6000; ++k) {
    step(model, ctrl, mission, &st, &ws, nullptr, give_field ? &field : nullptr);
    out.min_clearance = std::min(out.min_clearance, field.clearance(st.sheep[0]));
  }
  out.final_sheep = st.sheep[0];
  out.corrections = st.report.wall_corrections;
  return out;
}

TEST(Walls, ASheepDrivenAtAWallStaysOutOnlyWithTheSlide) {
  const HalfSpace wall(2.0);
  const Loop off = drive_into(wall, 2, Vec3(6, 1, 0), false);
  EXPECT_LT(off.min_clearance, -1.0);  // without the response it walks into the wall
  const Loop on = drive_into(wall, 2, Vec3(6, 1, 0), true);
  EXPECT_GE(on.min_clearance, 0.1);    // never closer than its body radius, at any step
  EXPECT_GT(on.final_sheep.x(), 1.5);  // pressed against the wall ...
  EXPECT_GT(on.final_sheep.y(), 0.2);  // ... sliding along it towards the goal's y
}

TEST(Walls, ThreeDSchoolMemberSlidesAroundABall) {
  const Ball ball(Vec3(2, 0, 0), 0.8, 3);
  const Loop off = drive_into(ball, 3, Vec3(5, 0.2, 0.1), false);
  EXPECT_LT(off.min_clearance, 0.0);
  const Loop on = drive_into(ball, 3, Vec3(5, 0.2, 0.1), true);
  EXPECT_GE(on.min_clearance, 0.1);
  EXPECT_GT(on.final_sheep.x(), 2.8);  // it went round the ball to the far side
}

TEST(Walls, ResponseNoneIgnoresTheFieldBitForBit) {
  const HalfSpace wall(2.0);
  const Loop with_field = drive_into(wall, 2, Vec3(6, 1, 0), false, true);
  const Loop without = drive_into(wall, 2, Vec3(6, 1, 0), false, false);
  EXPECT_EQ(with_field.final_sheep, without.final_sheep);  // off by default: the paper's runs are unchanged
  EXPECT_EQ(with_field.corrections, 0u);
  EXPECT_EQ(Model().herd.walls.response, WallResponse::kNone);
}

}  // namespace
}  // namespace herd::control
