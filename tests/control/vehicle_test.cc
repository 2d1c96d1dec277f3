// Herder vehicles and realism (herd/control/vehicle.h, herd/control/avoidance.h, docs/vehicles.md): the closed forms of each
// model, the zero-order hold, the measurement delay, the actuation noise, the safety layer, and unicycle teams
// herding in free space with their limits checked on the sampled trajectory.
#include <gtest/gtest.h>

#include <cmath>

#include "herd/control/avoidance.h"
#include "herd/control/simulation.h"
#include "herd/control/vehicle.h"

namespace herd::control {
namespace {

constexpr double kPi = 3.14159265358979323846;

double wrap(double a) { return std::remainder(a, 2.0 * kPi); }

TEST(Vehicle, UnicycleAtConstantSpeedAndTurnRateDrawsACircleOfRadiusVOverOmega) {
  const double v = 0.3, omega = 1.5, dt = 0.01, psi0 = 0.4;
  const Vec3 start(1.0, -2.0, 0.0);
  const Vec3 centre = start + (v / omega) * Vec3(-std::sin(psi0), std::cos(psi0), 0.0);
  Vec3 p = start;
  double psi = psi0;
  for (int k = 1; k <= 2000; ++k) {  // 30 s: more than seven turns
    unicycle_step(v, omega, dt, &p, &psi);
    ASSERT_NEAR((p - centre).norm(), v / omega, 1e-10) << "step " << k;
    ASSERT_NEAR(wrap(psi - (psi0 + omega * k * dt)), 0.0, 1e-9) << "step " << k;
    // On the circle at the angle the heading says: p = centre + R (sin psi, -cos psi).
    ASSERT_NEAR((p - (centre + (v / omega) * Vec3(std::sin(psi), -std::cos(psi), 0.0))).norm(), 0.0, 1e-10);
  }
  // omega = 0: a straight segment of length v t along the heading.
  Vec3 q = start;
  double h = psi0;
  for (int k = 0; k < 100; ++k) unicycle_step(v, 0.0, dt, &q, &h);
  EXPECT_NEAR((q - (start + v * 1.0 * Vec3(std::cos(psi0), std::sin(psi0), 0.0))).norm(), 0.0, 1e-12);
  EXPECT_EQ(h, psi0);
}

TEST(Vehicle, UnicycleModelClipsToItsLimitsAndItsOffsetPointTracksTheCommand) {
  HerderParams p;
  p.vehicle = VehicleKind::kUnicycle;
  p.unicycle_offset = 0.1;
  const HerderVehicle& uni = herder_vehicle(VehicleKind::kUnicycle);
  ASSERT_TRUE(uni.has_heading());
  // Unclipped: the point e ahead of the axle moves at u, to first order in dt.
  VehicleState s;
  s.heading = 0.3;
  const Vec3 u(0.2, 0.1, 0.0);
  const double dt = 1e-4;
  auto offset_point = [&](const VehicleState& x) {
    return Vec3(x.position + p.unicycle_offset * Vec3(std::cos(x.heading), std::sin(x.heading), 0.0));
  };
  const Vec3 before = offset_point(s);
  uni.advance(p, dt, u, &s);
  EXPECT_LT(((offset_point(s) - before) / dt - u).norm(), 1e-3);
  // Clipped: a command sideways and fast saturates the turn rate and the speed.
  p.max_speed = 0.3;
  p.max_turn_rate = 2.0;
  VehicleState c;
  c.heading = 0.0;
  uni.advance(p, 0.01, Vec3(5.0, 5.0, 0.0), &c);
  EXPECT_DOUBLE_EQ(c.speed, 0.3);
  EXPECT_NEAR(c.heading, 2.0 * 0.01, 1e-15);
  // The acceleration limit holds the forward speed's change per step.
  p.max_acceleration = 1.0;
  VehicleState a;
  uni.advance(p, 0.01, Vec3(5.0, 0.0, 0.0), &a);
  EXPECT_NEAR(a.speed, 0.01, 1e-15);
}

TEST(Vehicle, DoubleIntegratorUnderALimitReachesItsSpeedInVOverA) {
  for (int dim : {2, 3}) {
    HerderParams p;
    p.vehicle = VehicleKind::kDoubleIntegrator;
    p.max_acceleration = 0.8;
    const Vec3 dir = dim == 2 ? Vec3(0.6, 0.8, 0.0) : Vec3(1.0, 2.0, 2.0) / 3.0;
    const double V = 1.2, dt = 0.01;
    const Vec3 u = V * dir;  // constant command from rest
    const HerderVehicle& di = herder_vehicle(VehicleKind::kDoubleIntegrator);
    VehicleState s;
    const int k_reach = static_cast<int>(std::llround(V / p.max_acceleration / dt));  // v / a = 1.5 s
    double x = 0.0;  // closed form of the semi-implicit step: x_k = a dt^2 k (k + 1) / 2 while accelerating
    for (int k = 1; k <= k_reach + 50; ++k) {
      di.advance(p, dt, u, &s);
      const double expect_speed = std::min(V, p.max_acceleration * k * dt);
      ASSERT_NEAR(s.speed, expect_speed, 1e-12) << "dim " << dim << " step " << k;
      ASSERT_NEAR((s.velocity - s.speed * dir).norm(), 0.0, 1e-12);  // along the command
      x += dt * expect_speed;
      ASSERT_NEAR((s.position - x * dir).norm(), 0.0, 1e-10);
      if (k < k_reach) {
        ASSERT_LT(s.speed, V - 1e-9) << "reached before v / a";
      }
    }
    EXPECT_NEAR(s.speed, V, 1e-12);
    // A speed limit below the command caps it.
    p.max_speed = 0.5;
    VehicleState c;
    for (int k = 0; k < 300; ++k) di.advance(p, dt, u, &c);
    EXPECT_NEAR(c.speed, 0.5, 1e-12);
  }
}

TEST(Vehicle, IntegratorIsTheCommandedVelocity) {
  VehicleState s;
  s.position = Vec3(1, 2, 3);
  herder_vehicle(VehicleKind::kIntegrator).advance(HerderParams{}, 0.01, Vec3(0.5, -1.0, 2.0), &s);
  EXPECT_EQ(s.position, Vec3(1, 2, 3) + 0.01 * Vec3(0.5, -1.0, 2.0));
  EXPECT_EQ(s.velocity, Vec3(0.5, -1.0, 2.0));
}

// One sheep and three herders on the formation of the paper's single-sheep set-up, goal at the origin.
struct Herding {
  Model model;
  Mission mission;
  std::vector<Vec3> sheep{Vec3(4.0, 3.0, 0.0)};
  std::vector<Vec3> herders{Vec3(5.5, 3.0, 0.0), Vec3(4.0, 4.5, 0.0), Vec3(5.0, 1.8, 0.0)};
};
Herding herding_setup() {
  Herding s;
  s.model.herders.count = 3;
  s.model.controller.radius = 1.0;
  s.model.sim.duration = 150.0;
  s.model.sim.sample_interval = 0.1;
  return s;
}

TEST(Realism, ControlPeriodHoldsTheCommandBetweenControllerInstants) {
  Herding s = herding_setup();
  s.model.herders.control_period = 0.05;  // five steps of 0.01 s
  const Controller ctrl(s.model);
  State st = initial_state(s.model, ctrl, s.mission, s.sheep, s.herders);
  Workspace ws;  // the steps' scratch
  std::vector<Vec3> last;
  int changes = 0;
  for (int k = 0; k < 200; ++k) {
    step(s.model, ctrl, s.mission, &st, &ws);
    if (k > 0 && st.herder_velocity != last) {
      ++changes;
      EXPECT_EQ(k % 5, 0) << "the command changed between controller instants at step " << k;
    }
    last = st.herder_velocity;
  }
  EXPECT_GT(changes, 30);  // and it does change at the instants
}

TEST(Realism, DelayedHerdCentreIsTheCentreOfDelayAgo) {
  State st;
  const double dt = 0.01, delay = 0.25;
  for (int k = 0; k < 300; ++k) {
    st.t = k * dt;
    const Vec3 got = delayed_herd_centre(delay, Vec3(st.t, 0.0, 0.0), &st);
    const double expect = std::max(0.0, st.t - delay);
    ASSERT_NEAR(got.x(), expect, 1e-12) << "t = " << st.t;
  }
}

TEST(Realism, ActuationNoiseIsBoundedAndPresent) {
  Herding s = herding_setup();
  s.model.herders.actuation_noise = 0.05;
  const Controller ctrl(s.model);
  State st = initial_state(s.model, ctrl, s.mission, s.sheep, s.herders);
  Workspace ws;  // the steps' scratch
  st.input.herder_command.assign(3, Vec3::Zero());  // the command is zero: what moves the herders is the noise
  double largest = 0.0;
  for (int k = 0; k < 500; ++k) {
    const std::vector<Vec3> before = st.herders;
    step(s.model, ctrl, s.mission, &st, &ws);
    for (std::size_t j = 0; j < 3; ++j) {
      const Vec3 v = (st.herders[j] - before[j]) / s.model.sim.dt;
      ASSERT_LE(v.cwiseAbs().maxCoeff(), 0.05 + 1e-12);
      ASSERT_EQ(v.z(), 0.0);
      largest = std::max(largest, v.cwiseAbs().maxCoeff());
    }
  }
  EXPECT_GT(largest, 0.045);  // U[-1, 1] reaches near its bounds in 3000 draws
}

TEST(Safety, OrcaKeepsHeadOnHerdersApartAndOffItCollides) {
  // Two herders commanded straight through each other (external goal points swapped), in free space.
  for (bool avoid : {false, true}) {
    Model model;
    model.herders.count = 2;
    model.herders.body_radius = 0.05;
    model.herders.max_speed = 0.3;
    model.herders.avoidance.enabled = avoid;
    // Contacts are counted with vehicle features on: a double integrator without a limit is the integrator.
    model.herders.vehicle = VehicleKind::kDoubleIntegrator;
    const Controller ctrl(model);
    Mission mission;
    mission.goal = Vec3(50, 50, 0);
    State st = initial_state(model, ctrl, mission, {Vec3(50, 0, 0)}, {Vec3(-1, 0.001, 0), Vec3(1, -0.001, 0)});
    Workspace ws;  // the steps' scratch
    st.input.herder_override = {Vec3(1, 0, 0), Vec3(-1, 0, 0)};
    double closest = 1e9;
    for (int k = 0; k < 1500; ++k) {
      step(model, ctrl, mission, &st, &ws);
      closest = std::min(closest, (st.herders[0] - st.herders[1]).norm());
    }
    if (avoid) {
      EXPECT_GT(closest, 2.0 * 0.05) << "bodies overlapped";
      EXPECT_EQ(st.report.herder_contacts, 0u);
      EXPECT_GT(st.report.safety_interventions, 0u);
      EXPECT_LT((st.herders[0] - Vec3(1, 0, 0)).norm(), 0.1);  // and they still get past each other
      EXPECT_LT((st.herders[1] - Vec3(-1, 0, 0)).norm(), 0.1);
    } else {
      EXPECT_LT(closest, 0.01);
      EXPECT_EQ(st.report.herder_contacts, 1u);
    }
  }
}

//! Obstacle = the half-space x >= 0.5: clearance 0.5 - x.
class Wall final : public ObstacleField {
 public:
  double clearance(const Vec3& p) const override { return 0.5 - p.x(); }
  int dimension() const override { return 2; }
};

TEST(Safety, ObstaclePushKeepsAUnicycleOutOfAWall) {
  Model model;
  model.herders.count = 2;
  model.herders.body_radius = 0.05;
  model.herders.max_speed = 0.3;
  model.herders.max_turn_rate = 3.0;
  model.herders.vehicle = VehicleKind::kUnicycle;
  model.herders.avoidance.enabled = true;
  const Controller ctrl(model);
  Mission mission;
  mission.goal = Vec3(-50, 0, 0);
  const Wall wall;
  State st = initial_state(model, ctrl, mission, {Vec3(-50, 5, 0)}, {Vec3(0, 0, 0), Vec3(0, 1, 0)});
  Workspace ws;  // the steps' scratch
  st.input.herder_override = {Vec3(2, 0.3, 0), Vec3(2, 1.5, 0)};  // slots beyond the wall
  double worst = 1e9;
  for (int k = 0; k < 2000; ++k) {
    step(model, ctrl, mission, &st, &ws, nullptr, &wall);
    for (const Vec3& d : st.herders) worst = std::min(worst, wall.clearance(d) - 0.05);
  }
  EXPECT_GT(worst, 0.0) << "a herder body entered the wall";
  EXPECT_LT(worst, 0.2);  // it did press toward the wall
  // Without the obstacle field the same commands drive through it.
  State free = initial_state(model, ctrl, mission, {Vec3(-50, 5, 0)}, {Vec3(0, 0, 0), Vec3(0, 1, 0)});
  free.input.herder_override = st.input.herder_override;
  for (int k = 0; k < 2000; ++k) step(model, ctrl, mission, &free, &ws);
  EXPECT_LT(wall.clearance(free.herders[0]), 0.0);
}

// Limits seen on the sampled trajectory: speed, turn rate (heading change per sample) and displacement.
void expect_limits(const Model& model, const Trajectory& tr) {
  const HerderParams& p = model.herders;
  ASSERT_EQ(tr.herder_heading.size(), tr.t.size());
  ASSERT_EQ(tr.herder_speed.size(), tr.t.size());
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    for (std::size_t j = 0; j < tr.herders[k].size(); ++j) {
      ASSERT_LE(std::abs(tr.herder_speed[k][j]), p.max_speed + 1e-12);
      if (k == 0) continue;
      const double span = tr.t[k] - tr.t[k - 1];
      ASSERT_LE(std::abs(wrap(tr.herder_heading[k][j] - tr.herder_heading[k - 1][j])),
                std::min(kPi, p.max_turn_rate * span) + 1e-9)
          << "herder " << j << " sample " << k;
      ASSERT_LE((tr.herders[k][j] - tr.herders[k - 1][j]).norm(), p.max_speed * span + 1e-9);
      if (std::isfinite(p.max_acceleration)) {
        ASSERT_LE(std::abs(tr.herder_speed[k][j] - tr.herder_speed[k - 1][j]), p.max_acceleration * span + 1e-9);
      }
    }
  }
}

TEST(Unicycle, TeamHerdsASheepToTheGoalWithinItsLimitsAndWithoutContact) {
  Herding s = herding_setup();
  HerderParams& p = s.model.herders;
  p.vehicle = VehicleKind::kUnicycle;
  p.max_speed = 0.5;
  p.max_turn_rate = 4.0;
  p.max_acceleration = 2.0;
  p.unicycle_offset = 0.05;
  p.tracking_gain = 5.0;
  p.avoidance.enabled = true;
  p.control_period = 0.05;
  p.measurement_delay = 0.1;
  p.actuation_noise = 0.02;
  s.model.herd.body_radius = 0.05;
  s.model.herd.repulsion_gain = 0.05;  // herd speeds well below the herders' 0.5 m/s
  ASSERT_NO_THROW(validate(s.model));
  for (const auto& w : validate(s.model)) ADD_FAILURE() << w;
  const Controller ctrl(s.model);
  const Outcome out = simulate(s.model, ctrl, s.mission, initial_state(s.model, ctrl, s.mission, s.sheep, s.herders));
  ASSERT_EQ(out.status, RunStatus::kReachedGoal) << out.reason;
  EXPECT_EQ(out.herder_contacts, 0u);
  EXPECT_EQ(out.sheep_contacts, 0u);
  EXPECT_GT(out.min_herder_separation, 2.0 * p.body_radius);
  expect_limits(s.model, out.trajectory);
}

TEST(Realism, EveryOptionAtItsDefaultLeavesTheRunAsItWas) {
  // The defaults are off: vehicle_features_on is false and the run equals one with the options spelled out.
  Herding s = herding_setup();
  EXPECT_FALSE(vehicle_features_on(s.model.herders));
  Model spelled = s.model;
  spelled.herders.vehicle = VehicleKind::kIntegrator;
  spelled.herders.control_period = 0.0;
  spelled.herders.measurement_delay = 0.0;
  spelled.herders.actuation_noise = 0.0;
  spelled.herders.avoidance.enabled = false;
  EXPECT_FALSE(vehicle_features_on(spelled.herders));
  Model on = s.model;
  on.herders.vehicle = VehicleKind::kDoubleIntegrator;
  EXPECT_TRUE(vehicle_features_on(on.herders));
  // A double integrator without an acceleration limit follows the command exactly: the same run, bit for bit.
  const Controller ctrl(s.model);
  const Outcome a = simulate(s.model, ctrl, s.mission, initial_state(s.model, ctrl, s.mission, s.sheep, s.herders));
  const Outcome b = simulate(on, ctrl, s.mission, initial_state(on, ctrl, s.mission, s.sheep, s.herders));
  ASSERT_EQ(a.trajectory.herders.size(), b.trajectory.herders.size());
  EXPECT_EQ(a.trajectory.herders, b.trajectory.herders);
  EXPECT_EQ(a.trajectory.herd, b.trajectory.herd);
}

// The unicycle warning's boundary is the ring where a body e off its slot moves the herd (2 G e / r^3) by twice the
// controller's speed scale k (L + l): r* = cbrt(G e / (k (L + l))), checked just inside and outside it.
TEST(Unicycle, SmallRingWarningSitsWhereTheSwingOutpacesTheController) {
  Model m;
  m.herders.vehicle = VehicleKind::kUnicycle;
  m.herders.unicycle_offset = 0.05;
  m.herders.tracking_gain = 500.0;  // Assumption 1 out of the way (K_d dt < 2 kept)
  m.sim.dt = 0.001;
  m.sim.lookahead = 2.0;
  auto warned = [&](double r) {
    m.controller.radius = r;
    for (const auto& w : validate(m))
      if (w.find("herders.unicycle_offset") != std::string::npos) return true;
    return false;
  };
  const Model& c = m;
  const double r_star = std::cbrt(c.herd.repulsion_gain * 0.05 / (c.controller.gain * (2.0 + c.controller.offset)));
  EXPECT_TRUE(warned(0.99 * r_star)) << r_star;
  EXPECT_FALSE(warned(1.01 * r_star)) << r_star;
  m.herders.vehicle = VehicleKind::kIntegrator;  // a holonomic herder does not swing
  EXPECT_FALSE(warned(0.5 * r_star));
}

TEST(Realism, ValidationNamesTheKey) {
  auto key_of = [](Model m) {
    try {
      validate(m);
    } catch (const ConfigError& e) {
      return e.key();
    }
    return std::string("none");
  };
  Model m;
  m.herders.max_acceleration = -1.0;
  EXPECT_EQ(key_of(m), "herders.max_acceleration");
  m = Model{};
  m.herders.max_turn_rate = std::nan("");
  EXPECT_EQ(key_of(m), "herders.max_turn_rate");
  m = Model{};
  m.herders.unicycle_offset = 0.0;
  EXPECT_EQ(key_of(m), "herders.unicycle_offset");
  m = Model{};
  m.herders.control_period = 0.001;  // below dt
  EXPECT_EQ(key_of(m), "herders.control_period");
  m = Model{};
  m.herders.control_period = 0.2;  // K_d T = 4
  EXPECT_EQ(key_of(m), "herders.control_period");
  m = Model{};
  m.herders.measurement_delay = std::numeric_limits<double>::infinity();
  EXPECT_EQ(key_of(m), "herders.measurement_delay");
  m = Model{};
  m.herders.actuation_noise = -0.1;
  EXPECT_EQ(key_of(m), "herders.actuation_noise");
  m = Model{};
  m.herders.avoidance.time_horizon = 0.0;
  EXPECT_EQ(key_of(m), "herders.avoidance.time_horizon");
  m = Model{};
  m.controller.dimension = 3;
  m.herders.count = 6;
  m.herders.vehicle = VehicleKind::kUnicycle;
  EXPECT_EQ(key_of(m), "herders.vehicle");
  m.herders.vehicle = VehicleKind::kDoubleIntegrator;
  EXPECT_EQ(key_of(m), "none");
  m = Model{};
  m.herders.perfect_tracking = true;
  m.herders.vehicle = VehicleKind::kUnicycle;
  EXPECT_EQ(key_of(m), "herders.perfect_tracking");
}

}  // namespace
}  // namespace herd::control
