// Propositions 2 and 4 under Assumption 1 (perfect tracking): |p| decays exponentially at rate k.
#include <gtest/gtest.h>

#include <cmath>

#include "herd/control/simulation.h"

namespace herd::control {
namespace {

void expect_exponential_decay(int dim, int m, const Vec3& start, const Vec3& goal) {
  Model model;
  model.controller.dimension = dim;
  model.herders.count = m;
  model.herders.perfect_tracking = true;
  model.herd.min_distance = 1e-9;
  model.controller.gain = 0.1;
  model.sim.dt = 0.001;
  model.sim.duration = 40.0;
  model.sim.goal_tolerance = 1e-3;
  model.sim.sample_interval = 1.0;
  const Controller ctrl(model);
  Mission mission;
  mission.goal = goal;
  const State st = initial_state(model, ctrl, mission, {start}, std::vector<Vec3>(m, Vec3::Zero()));
  const Outcome out = simulate(model, ctrl, mission, st);
  const auto& tr = out.trajectory;
  ASSERT_GT(tr.t.size(), 30u);
  const double p0 = tr.offset_distance.front();
  for (std::size_t k = 1; k < tr.t.size(); ++k) {
    const double predicted = p0 * std::exp(-model.controller.gain * tr.t[k]);
    EXPECT_NEAR(std::log(tr.offset_distance[k] / predicted), 0.0, 5e-3) << "t=" << tr.t[k];
    EXPECT_LT(tr.offset_distance[k], tr.offset_distance[k - 1]);
  }
}

TEST(Lyapunov, TwoDIdealSystemDecaysAtRateK) {
  expect_exponential_decay(2, 4, Vec3(6.0, -4.0, 0.0), Vec3::Zero());
  expect_exponential_decay(2, 3, Vec3(-3.0, 5.0, 0.0), Vec3(1.0, 1.0, 0.0));
}

TEST(Lyapunov, ThreeDIdealSystemDecaysAtRateK) {
  expect_exponential_decay(3, 7, Vec3(5.0, -4.0, 3.0), Vec3::Zero());
  expect_exponential_decay(3, 10, Vec3(-2.0, 6.0, -5.0), Vec3(1.0, 0.0, 2.0));
}

}  // namespace
}  // namespace herd::control
