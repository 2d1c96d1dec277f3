// Finite-difference checks of the identities the controller rests on (ERRATA "formulas" column).
#include <gtest/gtest.h>

#include <cmath>

#include "herd/control/controller.h"
#include "herd/control/formation.h"
#include "herd/control/random.h"
#include "herd/control/simulation.h"
#include "herd/control/speed_map.h"

namespace herd::control {
namespace {
constexpr double kPi = 3.14159265358979323846;

Vec3 euler_of(const Mat3& R) {  // [roll, pitch, yaw] of a ZYX rotation
  return Vec3(std::atan2(R(2, 1), R(2, 2)), -std::asin(R(2, 0)), std::atan2(R(1, 0), R(0, 0)));
}
Mat3 expm_hat(const Vec3& w) {
  const double a = w.norm();
  return a < 1e-300 ? Mat3::Identity() : Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

TEST(Formulas, Eq2SignIsRepulsion) {
  // s_dot = -dW/ds with W = sum 1/|d - s| (ERRATA row 1): the finite-difference gradient of W.
  Rng rng(1);
  for (int t = 0; t < 50; ++t) {
    std::vector<Vec3> dogs;
    for (int j = 0; j < 5; ++j) dogs.emplace_back(rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-3, 3));
    const Vec3 s(rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-3, 3));
    auto W = [&](const Vec3& x) {
      double w = 0;
      for (const auto& d : dogs) w += 1.0 / (d - x).norm();
      return w;
    };
    Vec3 grad;
    for (int k = 0; k < 3; ++k) {
      Vec3 e = Vec3::Zero();
      e[k] = 1e-6;
      grad[k] = (W(s + e) - W(s - e)) / 2e-6;
    }
    const Vec3 v = repulsion_velocity(s, dogs, 1.0, 1e-12);
    EXPECT_LE((v + grad).norm(), 1e-6 * std::max(1.0, v.norm()));
    // Each herder pushes the sheep away from itself.
    const Vec3 one = repulsion_velocity(s, {dogs[0]}, 1.0, 1e-12);
    EXPECT_GT(one.dot(s - dogs[0]), 0.0);
  }
}

TEST(Formulas, RotationIsStandardZYX) {
  Rng rng(2);
  for (int t = 0; t < 100; ++t) {
    const double f = rng.uniform(-kPi, kPi), th = rng.uniform(-1.5, 1.5), p = rng.uniform(-kPi, kPi);
    const Mat3 ref = (Eigen::AngleAxisd(p, Vec3::UnitZ()) * Eigen::AngleAxisd(th, Vec3::UnitY()) *
                      Eigen::AngleAxisd(f, Vec3::UnitX())).toRotationMatrix();
    EXPECT_LE((rotation_zyx(f, th, p) - ref).norm(), 1e-14);
    EXPECT_LE((euler_of(ref) - Vec3(f, th, p)).norm(), 1e-9);
  }
}

TEST(Formulas, Eq14EulerRatesMatchRdotEqualsRHatOmega) {
  Rng rng(3);
  for (int t = 0; t < 100; ++t) {
    const Vec3 e(rng.uniform(-1, 1), rng.uniform(-1.2, 1.2), rng.uniform(-3, 3));
    const Vec3 w(rng.gaussian(), rng.gaussian(), rng.gaussian());
    const Mat3 R = rotation_zyx(e[0], e[1], e[2]);
    const double h = 1e-6;
    const Vec3 fd = (euler_of(R * expm_hat(w * h)) - euler_of(R * expm_hat(-w * h))) / (2 * h);
    EXPECT_LE((fd - euler_rates(e[0], e[1], w)).norm(), 1e-6);
  }
}

TEST(Formulas, Lemma1PointOffsetLawGivesPdotEqualsMinusKp) {
  // Eq. 17: R^T p_dot = [v, l w_z, -l w_y]; with eq. 18 this is -k p. Integrate the controller over a short step.
  Model model;
  model.controller.dimension = 3;
  model.herders.count = 7;
  model.controller.gain = 0.3;
  model.controller.offset = 1.7;
  const Controller ctrl(model);
  Rng rng(4);
  for (int t = 0; t < 100; ++t) {
    ControlState st;
    st.q = Eigen::Quaterniond(rng.gaussian(), rng.gaussian(), rng.gaussian(), rng.gaussian()).normalized();
    const Vec3 s(rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-5, 5)), g = Vec3::Zero();
    const ControlOutput out = ctrl.compute(st, s, g);
    const Vec3 pdot = out.R * Vec3(out.v, model.controller.offset * out.omega.z(), -model.controller.offset * out.omega.y());
    EXPECT_LE((pdot + model.controller.gain * out.p).norm(), 1e-12 * std::max(1.0, out.p.norm()));
    // The same by integration: move the vehicle along b_x at v and rotate by omega for h.
    const double h = 1e-6;
    ControlState next = st;
    ctrl.integrate(&next, out, h);
    const Vec3 s2 = s + h * out.v * out.R.col(0);
    const Vec3 p2 = s2 - g + model.controller.offset * ctrl.rotation(next).col(0);
    EXPECT_LE(((p2 - out.p) / h + model.controller.gain * out.p).norm(), 1e-4 * std::max(1.0, out.p.norm()));
    // A flipped omega_y breaks it (ERRATA row 9).
    const Vec3 bad = out.R * Vec3(out.v, model.controller.offset * out.omega.z(), model.controller.offset * out.omega.y());
    if (std::abs(out.omega.y()) > 1e-3) {
      EXPECT_GT((bad + model.controller.gain * out.p).norm(), 1e-4);
    }
  }
}

TEST(Formulas, TwoDPointOffsetLawGivesPdotEqualsMinusKp) {
  Model model;
  model.controller.gain = 0.2;
  model.controller.offset = 0.8;
  const Controller ctrl(model);
  Rng rng(5);
  for (int t = 0; t < 100; ++t) {
    ControlState st;
    st.psi = rng.uniform(-kPi, kPi);
    const Vec3 s(rng.uniform(-5, 5), rng.uniform(-5, 5), 0.0);
    const ControlOutput out = ctrl.compute(st, s, Vec3::Zero());
    const Vec3 pdot = out.R * Vec3(out.v, model.controller.offset * out.omega.z(), 0.0);  // eq. 4
    EXPECT_LE((pdot + model.controller.gain * out.p).norm(), 1e-12 * std::max(1.0, out.p.norm()));
  }
}

TEST(Formulas, Eq21CorrectedHerderVelocity) {
  // d_j* = s + R rho_j(Da); its derivative is s_dot + R hat(w) rho_j + R c_j Da_dot r [sin Da_j cos Db_j,
  // -cos Da_j cos Db_j, 0] (ERRATA row 13).
  Rng rng(6);
  const int m = 7;
  const double r = 1.3;
  for (int t = 0; t < 50; ++t) {
    const Mat3 R0 = Eigen::Quaterniond(rng.gaussian(), rng.gaussian(), rng.gaussian(), rng.gaussian())
                        .normalized()
                        .toRotationMatrix();
    const Vec3 w(rng.gaussian(), rng.gaussian(), rng.gaussian()), sdot(rng.gaussian(), rng.gaussian(), rng.gaussian());
    const double a0 = rng.uniform(0.5, 9.0), adot = rng.gaussian();
    auto desired = [&](double h) {
      std::vector<Vec3> rho;
      formation_offsets(m, r, a0 + adot * h, kPi, &rho);
      const Mat3 R = R0 * expm_hat(w * h);
      for (auto& x : rho) x = h * sdot + R * x;
      return rho;
    };
    const double h = 1e-6;
    const auto plus = desired(h), minus = desired(-h);
    std::vector<Vec3> body;
    formation_offsets(m, r, a0, kPi, &body);
    for (int j = 1; j <= m; ++j) {
      const double c = spread_coefficient(j, m), da = a0 * c, db = kPi * c;
      const Vec3 rho = body[j - 1];
      const Vec3 formula = sdot + R0 * hat(w) * rho +
                           R0 * (c * adot * r * Vec3(std::sin(da) * std::cos(db), -std::cos(da) * std::cos(db), 0.0));
      EXPECT_LE(((plus[j - 1] - minus[j - 1]) / (2 * h) - formula).norm(), 1e-6);
    }
  }
}

TEST(Formulas, CorrectedTrackingLawConverges) {
  // d_dot = K_d (d* - d) (ERRATA row 5): starting 8 m away the herders reach their slots within a second.
  Model model;
  model.herders.count = 4;
  model.sim.dt = 0.01;
  const Controller ctrl(model);
  Mission mission;
  mission.goal = Vec3(30, 0, 0);
  std::vector<Vec3> dogs{Vec3(-8, 8, 0), Vec3(8, 8, 0), Vec3(-8, -8, 0), Vec3(8, -8, 0)};
  State st = initial_state(model, ctrl, mission, {Vec3(0, 0, 0)}, dogs);
  Workspace ws;  // the steps' scratch
  double first_error = 0.0;
  for (int k = 0; k < 300; ++k) {
    step(model, ctrl, mission, &st, &ws);
    double err = 0.0;
    for (int j = 0; j < 4; ++j) err = std::max(err, (st.herders[j] - st.report.desired[j]).norm());
    if (k == 0) first_error = err;
    if (k == 299) {
      EXPECT_LT(err, 0.3) << "tracking error after 3 s (lag ~ v/K_d)";
      EXPECT_LT(err, first_error * 0.05);
    }
  }
}

}  // namespace
}  // namespace herd::control
