// Stroembom et al. 2014: each rule against its formula on hand-made configurations, then closed loops of the
// shepherd with Stroembom agents (success over seeded trials, time growing with N, collect/drive switching).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "herd/control/herd_model.h"
#include "herd/control/random.h"
#include "herd/control/simulation.h"
#include "herd/control/strategy.h"

namespace herd::control {
namespace {

TEST(StrombomRules, CollectThresholdAndPoints) {
  // f(N) = r_a N^(2/3): r_a = 2, N = 27 -> 2 * 9 = 18 m.
  EXPECT_NEAR(strombom::collect_threshold(2.0, 27), 18.0, 1e-12);
  // Collecting point: r_a beyond the agent on the ray from the centre of mass.
  const Vec3 c(1.0, 1.0, 0.0), a(4.0, 5.0, 0.0);  // a - c = (3, 4), |.| = 5
  EXPECT_LT((strombom::collecting_point(a, c, 2.0) - Vec3(4.0 + 1.2, 5.0 + 1.6, 0.0)).norm(), 1e-12);
  // Driving point: r_a sqrt(N) behind the centre of mass, on the far side from the target.
  const Vec3 target(1.0, -9.0, 0.0);
  EXPECT_LT((strombom::driving_point(c, target, 2.0, 16) - Vec3(1.0, 1.0 + 8.0, 0.0)).norm(), 1e-12);
  // Turned by 90 degrees about z: (0, 1) -> (-1, 0).
  EXPECT_LT((strombom::driving_point(c, target, 2.0, 16, M_PI / 2) - Vec3(1.0 - 8.0, 1.0, 0.0)).norm(), 1e-12);
}

TEST(StrombomRules, StraysAreThoseBeyondTheThresholdFarthestFirst) {
  // N = 8, r_a = 1: f = 4 m. Agents at distance 1 (x5), 4.5, 6 and 3.9 from the origin (the centre we pass).
  std::vector<Vec3> a{{1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}, {0.6, 0.8, 0}, {4.5, 0, 0}, {0, 6, 0}, {0, -3.9, 0}};
  const auto s = strombom::strays(a, Vec3::Zero(), 1.0);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0], 6u);
  EXPECT_EQ(s[1], 5u);
}

TEST(StrombomRules, RepulsionAttractionAndHeadingVectors) {
  const std::vector<Vec3> a{{0, 0, 0}, {1, 0, 0}, {0, 1.5, 0}, {10, 0, 0}, {11, 0, 0}};
  // R_a of agent 0 with r_a = 2: away from agents 1 (-x) and 2 (-y), normalised: (-1, -1)/sqrt 2.
  const Vec3 ra = strombom::agent_repulsion(a, 0, 2.0);
  EXPECT_LT((ra - Vec3(-1, -1, 0) / std::sqrt(2.0)).norm(), 1e-12);
  EXPECT_EQ(strombom::agent_repulsion(a, 3, 0.5).norm(), 0.0);  // nobody within 0.5 m
  // Local centre of mass of agent 0 with n = 2: mean of agents 1 and 2.
  EXPECT_LT((strombom::local_centre(a, 0, 2) - Vec3(0.5, 0.75, 0)).norm(), 1e-12);
  // n larger than N - 1 is capped: the mean of all the others.
  EXPECT_LT((strombom::local_centre(a, 0, 100) - Vec3(22.0 / 4, 1.5 / 4, 0)).norm(), 1e-12);
  // R_s: two herders within r_s at (-3, 0) and (0, -4): unit((1, 0) + (0, 1)); a third beyond r_s is ignored.
  const Vec3 rs = strombom::herder_repulsion(Vec3::Zero(), {{-3, 0, 0}, {0, -4, 0}, {50, 0, 0}}, 10.0);
  EXPECT_LT((rs - Vec3(1, 1, 0) / std::sqrt(2.0)).norm(), 1e-12);
  // H' = unit(h H + c C + rho_a R_a + rho_s R_s + e eps) with the paper's weights.
  StrombomHerdParams p;
  const Vec3 H(1, 0, 0), C(0, 1, 0), eps(0, 0, 0);
  const Vec3 expected = (0.5 * H + 1.05 * C + 2.0 * ra + 1.0 * rs).normalized();
  EXPECT_LT((strombom::heading(p, H, C, ra, rs, eps) - expected).norm(), 1e-12);
}

TEST(StrombomRules, DefaultNeighboursAreAllTheOthersAndTheThreatIsTheNearestHerderWithinRs) {
  StrombomHerdParams p;
  EXPECT_EQ(p.neighbours, 0);  // the default: docs/strategies.md says n = N - 1
  EXPECT_EQ(strombom::neighbour_count(p, 30), 29);
  EXPECT_EQ(strombom::neighbour_count(p, 2), 1);
  p.neighbours = 10;
  EXPECT_EQ(strombom::neighbour_count(p, 30), 10);
  // Herders at (+-5, 0): R_s cancels, but the nearest herder is within r_s = 65 m.
  const std::vector<Vec3> pair{{5, 0, 0}, {-5, 0, 0}};
  EXPECT_EQ(strombom::herder_repulsion(Vec3::Zero(), pair, 65.0).norm(), 0.0);
  EXPECT_TRUE(strombom::threatened(Vec3::Zero(), pair, 65.0));
  EXPECT_FALSE(strombom::threatened(Vec3::Zero(), pair, 4.9));
}

// One agent at the origin under the Stroembom model with herders held at `herders`, for `ticks` ticks of 1 s
// (20 steps of 0.05 s); returns the agent's displacement of every tick [m].
std::vector<double> lone_agent_steps(const std::vector<Vec3>& herders, int ticks, std::uint64_t seed) {
  Model m;
  m.herd.model = HerdModelKind::kStrombom;
  m.sim.dt = 0.05;
  m.sim.seed = seed;
  State st;
  Workspace ws;  // the steps' scratch
  st.sheep = {Vec3::Zero()};
  st.herders = herders;
  st.rng.reseed(seed);
  std::vector<Vec3> v;
  std::vector<double> out;
  for (int k = 0; k < ticks; ++k) {
    const Vec3 before = st.sheep[0];
    for (int s = 0; s < 20; ++s) {
      herd_model(HerdModelKind::kStrombom).velocities(m, &st, &ws, &v);
      st.sheep[0] += m.sim.dt * v[0];
      st.t += m.sim.dt;
    }
    out.push_back((st.sheep[0] - before).norm());
  }
  return out;
}

TEST(StrombomHerding, ASymmetricThreatMovesTheAgentAtDelta) {
  // Herders at (+-5, 0), both within r_s: threatened, so the agent moves delta = 1 m in every 1 s tick (20 m in
  // 20 s) along unit(h H + e eps), although the repulsion directions cancel.
  for (std::uint64_t seed : {1, 2, 3}) {
    const std::vector<double> steps = lone_agent_steps({{5, 0, 0}, {-5, 0, 0}}, 20, seed);
    double path = 0.0;
    for (double d : steps) {
      EXPECT_NEAR(d, 1.0, 1e-9) << "seed " << seed;
      path += d;
    }
    EXPECT_NEAR(path, 20.0, 1e-8);
  }
  // The same agent with the herders beyond r_s grazes: it moves in about p = 5 % of the ticks.
  std::size_t moved = 0;
  for (std::uint64_t seed : {1, 2, 3})
    for (double d : lone_agent_steps({{100, 0, 0}, {-100, 0, 0}}, 20, seed)) moved += d > 0.5;
  EXPECT_LT(moved, 12u);
}

TEST(StrombomRules, TheShepherdHeadingNoiseTurnsTheStepAndKeepsItsLength) {
  const Vec3 d(0, 0, 0), slot(10, 0, 0), eps(0, 1, 0);
  // unit((1, 0) + 0.3 (0, 1)) * 10
  EXPECT_LT((strombom::noisy_slot(d, slot, 0.3, eps) - Vec3(10, 3, 0) / std::sqrt(1.09)).norm(), 1e-12);
  EXPECT_LT((strombom::noisy_slot(d, slot, 0.0, eps) - slot).norm(), 1e-12);
  EXPECT_EQ(StrombomStrategyParams{}.noise, 0.3);  // the paper's e
}

// A Stroembom model: N agents in a box, one shepherd, goal region of radius `goal_radius` (all agents inside).
Model strombom_model(int dim, std::uint64_t seed, double goal_radius) {
  Model m;
  m.controller.dimension = dim;
  m.controller.strategy = StrategyKind::kStrombom;
  m.herd.model = HerdModelKind::kStrombom;
  m.herders.count = 1;
  m.herders.max_speed = 1.5;  // delta_s per 1 s tick
  m.sim.dt = 0.05;
  m.sim.duration = 4000.0;
  m.sim.goal_tolerance = goal_radius;
  m.sim.success = SuccessRule::kAll;
  m.sim.sample_interval = 5.0;
  m.sim.seed = seed;
  return m;
}

// N agents uniform in a square around (60, 60) m of side 9 sqrt(N) m (the same density for every N), the shepherd
// at (130, 130) m, the goal at the origin.
Outcome run(const Model& m, int n, std::uint64_t seed) {
  Rng rng(seed * 7 + 1);
  const double half = 4.5 * std::sqrt(static_cast<double>(n));
  std::vector<Vec3> sheep;
  for (int i = 0; i < n; ++i) sheep.emplace_back(rng.uniform(60.0 - half, 60.0 + half), rng.uniform(60.0 - half, 60.0 + half), 0.0);
  Mission mission;
  mission.goal = Vec3::Zero();
  const Controller ctrl(m);
  const State st = initial_state(m, ctrl, mission, sheep, {Vec3(130.0, 130.0, 0.0)});
  return simulate(m, ctrl, mission, st);
}

TEST(StrombomHerding, TheShepherdBringsTwentyAndFiftyAgentsHomeAndMoreAgentsTakeLonger) {
  // One goal region for both sizes, that the larger collected herd fits: f(50) + 10 m.
  const double region = strombom::collect_threshold(2.0, 50) + 10.0;
  std::vector<double> medians;
  for (int n : {20, 50}) {
    int reached = 0;
    std::vector<double> times;
    std::size_t collect = 0, drive = 0;
    for (std::uint64_t seed = 1; seed <= 10; ++seed) {
      const Outcome out = run(strombom_model(2, seed, region), n, seed);
      if (out.status == RunStatus::kReachedGoal) {
        ++reached;
        times.push_back(*out.time_to_goal);
      }
      collect += out.collect_steps;
      drive += out.drive_steps;
      EXPECT_TRUE(std::isfinite(out.final_goal_distance));
    }
    EXPECT_GE(reached, 8) << "N = " << n;
    // The shepherd switches between collecting and driving during the runs.
    EXPECT_GT(collect, 0u) << "N = " << n;
    EXPECT_GT(drive, 0u) << "N = " << n;
    ASSERT_FALSE(times.empty());
    std::sort(times.begin(), times.end());
    medians.push_back(times[times.size() / 2]);
    RecordProperty("median_time_to_goal_N" + std::to_string(n), std::to_string(medians.back()));
  }
  // At the same density a larger herd starts more spread out and takes longer to collect and bring home.
  EXPECT_GT(medians[1], medians[0]) << "median time to goal, N = 20: " << medians[0] << " s, N = 50: " << medians[1] << " s";
}

TEST(StrombomHerding, OneShepherdBringsThirtyAgentsFromALooseGroupFortyMetresAwayIntoAnEightMetreRegion) {
  // 30 agents uniform in a disc of radius 10 m centred 40 m from the goal, the shepherd 20 m beyond them; success:
  // every agent within 8 m of the goal (goal.success = all).
  int reached = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    Model m = strombom_model(2, seed, 8.0);
    m.sim.duration = 1500.0;
    Rng rng(seed * 11 + 3);
    std::vector<Vec3> sheep;
    while (sheep.size() < 30) {
      const Vec3 p(rng.uniform(-10.0, 10.0), rng.uniform(-10.0, 10.0), 0.0);
      if (p.norm() <= 10.0) sheep.push_back(p + Vec3(40.0, 0.0, 0.0));
    }
    Mission mission;
    const Controller ctrl(m);
    const Outcome out = simulate(m, ctrl, mission, initial_state(m, ctrl, mission, sheep, {Vec3(70.0, 0.0, 0.0)}));
    reached += out.status == RunStatus::kReachedGoal && out.final_all_in_goal;
  }
  RecordProperty("reached_of_10", std::to_string(reached));
  EXPECT_GE(reached, 8);
}

TEST(StrombomHerding, GrazingAgentsMoveWithTheGrazingProbability) {
  // No herder within r_s and agents far apart: per tick an agent moves with probability p.
  Model m = strombom_model(2, 5, 1.0);
  m.herd.strombom.herder_radius = 1.0;
  m.herd.strombom.graze_probability = 0.2;
  std::vector<Vec3> sheep;
  for (int i = 0; i < 200; ++i) sheep.emplace_back(10.0 * (i % 20), 10.0 * (i / 20), 0.0);
  Mission mission;
  mission.goal = Vec3(1000.0, 0.0, 0.0);
  const Controller ctrl(m);
  State st = initial_state(m, ctrl, mission, sheep, {Vec3(-500.0, -500.0, 0.0)});
  Workspace ws;  // the steps' scratch
  std::size_t moved = 0, total = 0;
  for (int tick = 0; tick < 50; ++tick) {
    const std::vector<Vec3> before = st.sheep;
    for (int k = 0; k < 20; ++k) step(m, ctrl, mission, &st, &ws);  // one tick = 1 s = 20 steps
    st.herders[0] = Vec3(-500.0, -500.0, 0.0);
    for (std::size_t i = 0; i < sheep.size(); ++i) {
      const double d = (st.sheep[i] - before[i]).norm();
      EXPECT_TRUE(d < 1e-12 || std::abs(d - 1.0) < 1e-9) << "a grazing step is delta = 1 m per tick, got " << d;
      moved += d > 0.5;
      ++total;
    }
  }
  const double rate = static_cast<double>(moved) / total;  // 10,000 draws: sd 0.004
  EXPECT_NEAR(rate, 0.2, 0.02);
}

TEST(StrombomHerding, PointOffsetAgainstStrombomAgentsAndStrombomAgainstThePotentialHerd) {
  // Cross pairings run to completion with finite metrics, whatever their outcome.
  Model a = strombom_model(2, 3, 2.0);
  a.controller.strategy = StrategyKind::kPointOffset;
  a.herders.count = 4;
  a.herders.max_speed = std::numeric_limits<double>::infinity();
  a.sim.success = SuccessRule::kCenter;
  a.sim.duration = 300.0;
  Model b = strombom_model(2, 3, 5.0);
  b.herd.model = HerdModelKind::kPotential;
  b.sim.duration = 300.0;
  for (const Model& m : {a, b}) {
    std::vector<Vec3> sheep{{5, 5, 0}, {6, 5, 0}, {5, 6, 0}};
    std::vector<Vec3> dogs;
    for (int j = 0; j < m.herders.count; ++j) dogs.emplace_back(9.0 + j, 9.0, 0.0);
    Mission mission;
    mission.goal = Vec3(-20.0, 0.0, 0.0);
    const Controller ctrl(m);
    const Outcome out = simulate(m, ctrl, mission, initial_state(m, ctrl, mission, sheep, dogs));
    EXPECT_NE(out.status, RunStatus::kDiverged);
    EXPECT_TRUE(std::isfinite(out.final_goal_distance) && std::isfinite(out.max_spread));
    EXPECT_GT(out.steps, 0u);
    for (double d : out.herder_distance) EXPECT_TRUE(std::isfinite(d));
  }
}

// The chain's order: the safety layer sees the vehicle's velocities, the external command overrides both.
TEST(StepChain, SafetyLayerThenExternalCommandThenIntegration) {
  struct Halve : SafetyLayer {
    void filter(const Model&, const State&, std::vector<Vec3>* v) const override {
      for (auto& x : *v) x *= 0.5;
    }
  };
  Model m;
  m.herders.count = 2;
  m.herders.perfect_tracking = false;
  Mission mission;
  mission.goal = Vec3(10.0, 0.0, 0.0);
  const Controller ctrl(m);
  const std::vector<Vec3> sheep{Vec3::Zero()}, dogs{{-3.0, 1.0, 0.0}, {-3.0, -1.0, 0.0}};
  State a = initial_state(m, ctrl, mission, sheep, dogs), b = a;
  Workspace ws;  // the steps' scratch
  step(m, ctrl, mission, &a, &ws);
  const Halve halve;
  step(m, ctrl, mission, &b, &ws, &halve);
  for (int j = 0; j < 2; ++j)  // half the displacement of the plain step
    EXPECT_LT(((b.herders[j] - dogs[j]) - 0.5 * (a.herders[j] - dogs[j])).norm(), 1e-12);
  State c = initial_state(m, ctrl, mission, sheep, dogs);
  c.input.herder_command = {Vec3(1.0, 2.0, 0.0), std::nullopt};
  step(m, ctrl, mission, &c, &ws, &halve);
  EXPECT_LT((c.herders[0] - (dogs[0] + m.sim.dt * Vec3(1.0, 2.0, 0.0))).norm(), 1e-12);  // the command wins
  EXPECT_LT((c.herders[1] - b.herders[1]).norm(), 1e-12);                                 // the other: filtered
}

}  // namespace
}  // namespace herd::control
