// Closed-loop runs of the paper's free-space figures with the ERRATA parameter set.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "herd/control/random.h"
#include "herd/control/simulation.h"

namespace herd::control {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Start {
  std::vector<Vec3> sheep, dogs;
};

// Herd and herders uniform in [-10, 10]^dim, herders at least 0.5 m from every sheep (ERRATA parameters).
Start random_start(Rng& rng, int dim, int n, int m) {
  Start s;
  auto draw = [&] {
    Vec3 p = Vec3::Zero();
    for (int k = 0; k < dim; ++k) p[k] = rng.uniform(-10.0, 10.0);
    return p;
  };
  for (int i = 0; i < n; ++i) s.sheep.push_back(draw());
  while (static_cast<int>(s.dogs.size()) < m) {
    const Vec3 d = draw();
    bool ok = true;
    for (const auto& x : s.sheep) ok = ok && (d - x).norm() >= 0.5;
    if (ok) s.dogs.push_back(d);
  }
  return s;
}

Model paper_model(int dim, int m, double r) {
  Model model;
  model.controller.dimension = dim;
  model.controller.radius = r;
  model.herders.count = m;
  model.sim.duration = 100.0;
  model.sim.sample_interval = 1.0;
  return model;
}

TEST(ClosedLoop, Fig5ThirtyRandomStartsConverge) {
  const Model model = paper_model(2, 4, 1.0);
  const Controller ctrl(model);
  Rng rng(5);
  for (int trial = 0; trial < 30; ++trial) {
    const Start s = random_start(rng, 2, 1, 4);
    Mission mission;
    const Outcome out = simulate(model, ctrl, mission, initial_state(model, ctrl, mission, s.sheep, s.dogs));
    ASSERT_EQ(out.status, RunStatus::kReachedGoal) << "trial " << trial << ": " << out.reason;
    EXPECT_LT(*out.time_to_goal, 80.0) << "trial " << trial;  // ||p|| < 0.1 well before 100 s
    EXPECT_NEAR(out.final_goal_distance, model.controller.offset, 0.1 + 1e-9);  // herd at distance l
  }
}

TEST(ClosedLoop, Fig7ThreeDTenHerdersConverge) {
  const Model model = paper_model(3, 10, 1.0);
  const Controller ctrl(model);
  Rng rng(7);
  for (int trial = 0; trial < 10; ++trial) {
    const Start s = random_start(rng, 3, 1, 10);
    Mission mission;
    const Outcome out = simulate(model, ctrl, mission, initial_state(model, ctrl, mission, s.sheep, s.dogs));
    ASSERT_EQ(out.status, RunStatus::kReachedGoal) << "trial " << trial << ": " << out.reason;
    EXPECT_LT(*out.time_to_goal, 80.0);
  }
}

TEST(ClosedLoop, Fig8ThreeSheepConvergeOnlyWithTheFullBranch) {
  // Held at the goal until the end (not just touched once): the stall shows after the first approach.
  Model model = paper_model(3, 7, 2.0);
  model.sim.duration = 200.0;
  model.sim.stop_at_goal = false;
  const Controller ctrl(model);
  Model paper = model;
  paper.controller.branch = SpeedBranch::kPaper;
  const Controller paper_ctrl(paper);
  Rng rng(8);
  int paper_stalls = 0;
  for (int trial = 0; trial < 10; ++trial) {
    const Start s = random_start(rng, 3, 3, 7);
    Mission mission;
    const Outcome out = simulate(model, ctrl, mission, initial_state(model, ctrl, mission, s.sheep, s.dogs));
    ASSERT_EQ(out.status, RunStatus::kReachedGoal) << "trial " << trial << ": " << out.reason;
    EXPECT_LT(out.final_offset_distance, 0.1);
    const Outcome p = simulate(paper, paper_ctrl, mission, initial_state(paper, paper_ctrl, mission, s.sheep, s.dogs));
    paper_stalls += p.status != RunStatus::kReachedGoal;
  }
  // ERRATA row 12: the (0, 3 pi) branch cannot realise v* < 0 and stalls multi-sheep herds.
  EXPECT_GE(paper_stalls, 5);
}

// The 3-herder formation standing still (Delta = 4 pi/3: an equilateral triangle behind the heading, v = 0 in the
// paper's point model) of radius r around the origin, heading +x.
std::vector<Vec3> standstill_triangle(double r) {
  std::vector<Vec3> d;
  for (double a : {kPi / 3.0, kPi, 5.0 * kPi / 3.0}) d.push_back(r * Vec3(std::cos(a), std::sin(a), 0.0));
  return d;
}

// Mean over the sheep of eq. 2 as minus the central-difference gradient of the potential sum_j G / |x - d_j| [m/s].
Vec3 push_from_potential(const std::vector<Vec3>& sheep, const std::vector<Vec3>& d) {
  auto phi = [&](const Vec3& x) {
    double sum = 0.0;
    for (const Vec3& dj : d) sum += 1.0 / (x - dj).norm();
    return sum;
  };
  const double h = 1e-5;
  Vec3 mean = Vec3::Zero();
  for (const Vec3& s : sheep)
    for (int k = 0; k < 2; ++k) {
      Vec3 e = Vec3::Zero();
      e[k] = h;
      mean[k] -= (phi(s + e) - phi(s - e)) / (2.0 * h) / static_cast<double>(sheep.size());
    }
  return mean;
}

TEST(ClosedLoop, StandstillPushIsZeroOnOneSheepAndTheShapeTermOnAPair) {
  const Model model = paper_model(2, 3, 0.675);
  const Controller ctrl(model);
  State st;  // heading 0
  st.sheep = {Vec3::Zero()};
  EXPECT_LT(standstill_push(model, ctrl, st), 1e-9);  // the point model stops there
  double lo = 1e9, hi = 0.0;
  for (int k = 0; k < 12; ++k) {
    const double beta = kPi * k / 12.0;
    const Vec3 u(std::cos(beta), std::sin(beta), 0.0);
    for (double a : {0.01, 0.02, 0.128}) {
      st.sheep = {a * u, -a * u};
      const double push = standstill_push(model, ctrl, st);
      const double expect = push_from_potential(st.sheep, standstill_triangle(0.675)).norm();
      EXPECT_NEAR(push, expect, 1e-6 * expect + 1e-9) << "a " << a << ", beta " << beta;
      if (a == 0.02) {
        lo = std::min(lo, push);
        hi = std::max(hi, push);
        st.sheep = {0.01 * u, -0.01 * u};
        EXPECT_NEAR(push / standstill_push(model, ctrl, st), 4.0, 0.02);  // second order in the herd's extent
      }
    }
  }
  EXPECT_LT(hi / lo, 1.01);  // the triangle's quadratic term: the same size whatever the pair's orientation
  EXPECT_GT(lo, 0.005);
}

TEST(ClosedLoop, APairThreeHerdersCannotHoldStillMissesTheGoalAndSaysWhy) {
  // Two sheep 0.256 m apart (near their natural spacing), 3 herders on a 0.675 m ring, goal 3 m ahead: one sheep
  // reaches it, the pair is pushed about and never comes within the tolerance (generated offices, docs/closed_loop.md).
  Model model = paper_model(2, 3, 0.675);
  model.controller.offset = 0.87;
  model.sim.duration = 300.0;
  const Controller ctrl(model);
  Mission mission;
  mission.goal = Vec3(3.0, 0.0, 0.0);
  std::vector<Vec3> dogs = standstill_triangle(0.675);
  for (Vec3& d : dogs) d = -d;  // ahead of the herd: the first formation pushes it toward the goal
  for (int n : {1, 2}) {
    const std::vector<Vec3> sheep = n == 1 ? std::vector<Vec3>{Vec3::Zero()}
                                           : std::vector<Vec3>{Vec3(0.0, 0.128, 0.0), Vec3(0.0, -0.128, 0.0)};
    Simulation sim(model, ctrl, mission, initial_state(model, ctrl, mission, sheep, dogs));
    sim.run();
    const double push = standstill_push(model, ctrl, sim.state());
    const Outcome out = sim.finish();
    if (n == 1) {
      EXPECT_EQ(out.status, RunStatus::kReachedGoal) << out.reason;
      EXPECT_LT(push, 1e-9);
      continue;
    }
    EXPECT_EQ(out.status, RunStatus::kTimeout);
    EXPECT_GT(out.min_offset_distance, model.sim.goal_tolerance);  // never within the tolerance
    EXPECT_GT(push, 10.0 * model.controller.gain * model.sim.goal_tolerance);
    EXPECT_NE(out.reason.find("standing still, the formation pushes this herd of 2 sheep at"), std::string::npos)
        << out.reason;
  }
}

TEST(ClosedLoop, WaypointRunReachesItsLastWaypointInOrder) {
  Model model = paper_model(2, 4, 1.0);
  model.sim.duration = 400.0;
  model.sim.sample_interval = 0.1;
  const Controller ctrl(model);
  Mission mission;
  mission.waypoints = {Vec3(10, 0, 0), Vec3(10, 10, 0), Vec3(0, 10, 0)};
  mission.goal = Vec3(0, 10, 0);
  const std::vector<Vec3> dogs{Vec3(-2, 1, 0), Vec3(-2, -1, 0), Vec3(-3, 0, 0), Vec3(1, 2, 0)};
  const Outcome out = simulate(model, ctrl, mission, initial_state(model, ctrl, mission, {Vec3(0, 0, 0)}, dogs));
  ASSERT_EQ(out.status, RunStatus::kReachedGoal) << out.reason;
  // Targets are visited in order and the offset point passes within the switching tolerance of each waypoint.
  const auto& tr = out.trajectory;
  for (std::size_t k = 1; k < tr.target.size(); ++k) EXPECT_GE(tr.target[k], tr.target[k - 1]);
  for (const Vec3& w : mission.waypoints) {
    double best = 1e9;
    for (const auto& p : tr.offset_point) best = std::min(best, (p - w).norm());
    EXPECT_LT(best, model.sim.waypoint_tolerance + 0.1);
  }
}

TEST(ClosedLoop, SameSeedSameTrajectory) {
  Model model = paper_model(2, 4, 1.0);
  model.herd.motion_noise.magnitude = 0.5;
  model.herders.measurement_noise.magnitude = 0.2;
  const Controller ctrl(model);
  Mission mission;
  const std::vector<Vec3> dogs{Vec3(-2, 1, 0), Vec3(-2, -1, 0), Vec3(-3, 0, 0), Vec3(1, 2, 0)};
  const State st = initial_state(model, ctrl, mission, {Vec3(6, 6, 0)}, dogs);
  const Outcome a = simulate(model, ctrl, mission, st), b = simulate(model, ctrl, mission, st);
  ASSERT_EQ(a.trajectory.t.size(), b.trajectory.t.size());
  for (std::size_t k = 0; k < a.trajectory.t.size(); ++k)
    EXPECT_EQ(a.trajectory.herd[k][0], b.trajectory.herd[k][0]);
  model.sim.seed = 2;
  const State st2 = initial_state(model, ctrl, mission, {Vec3(6, 6, 0)}, dogs);
  const Outcome c = simulate(model, ctrl, mission, st2);
  EXPECT_NE(a.trajectory.herd[5][0], c.trajectory.herd[5][0]);
}

// control::Simulation stepped in chunks gives simulate()'s Outcome exactly (noise on, so the RNG stream counts).
TEST(ClosedLoop, SimulationSteppedInChunksIsSimulate) {
  Model model = paper_model(2, 4, 1.0);
  model.herd.motion_noise.magnitude = 0.5;
  model.sim.sample_interval = 0.1;
  const Controller ctrl(model);
  Mission mission;
  const std::vector<Vec3> dogs{Vec3(-2, 1, 0), Vec3(-2, -1, 0), Vec3(-3, 0, 0), Vec3(1, 2, 0)};
  const State st = initial_state(model, ctrl, mission, {Vec3(6, 6, 0)}, dogs);
  const Outcome whole = simulate(model, ctrl, mission, st);
  for (std::size_t chunk : {std::size_t{1}, std::size_t{7}, std::size_t{1000}}) {
    Simulation sim(model, ctrl, mission, st);
    std::size_t ran = 0;
    while (!sim.done()) ran += sim.advance(chunk);
    EXPECT_EQ(sim.advance(5), 0u);
    const Outcome part = sim.finish();
    EXPECT_EQ(ran, whole.steps);
    EXPECT_EQ(part.status, whole.status);
    EXPECT_EQ(part.time, whole.time);
    EXPECT_EQ(part.herder_distance, whole.herder_distance);
    ASSERT_EQ(part.trajectory.t, whole.trajectory.t);
    EXPECT_EQ(part.trajectory.herders.back(), whole.trajectory.herders.back());
  }
}

// An external command replaces the vehicle's velocity: the herder moves by command * dt.
TEST(ClosedLoop, ExternalHerderCommandIsHonoured) {
  const Model model = paper_model(2, 4, 1.0);
  const Controller ctrl(model);
  Mission mission;
  const std::vector<Vec3> dogs{Vec3(-2, 1, 0), Vec3(-2, -1, 0), Vec3(-3, 0, 0), Vec3(1, 2, 0)};
  Simulation sim(model, ctrl, mission, initial_state(model, ctrl, mission, {Vec3(6, 6, 0)}, dogs));
  sim.mutable_state().input.herder_command.assign(4, std::nullopt);
  sim.mutable_state().input.herder_command[2] = Vec3(0.5, -1.0, 0.0);
  EXPECT_EQ(sim.advance(10), 10u);
  EXPECT_LT((sim.state().herders[2] - (dogs[2] + 10 * model.sim.dt * Vec3(0.5, -1.0, 0.0))).norm(), 1e-12);
  EXPECT_GT((sim.state().herders[0] - dogs[0]).norm(), 0.01);  // the others follow their strategy
}

}  // namespace
}  // namespace herd::control
