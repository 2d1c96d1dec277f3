// Large herds (docs/large-herds.md): the tree repulsion against the exact pairwise sum on random herds (2-D and
// 3-D, uniform and clustered), the attraction through the mean against the pairwise sum, exactness when the cutoff
// covers the herd, results independent of the thread count, small herds on the exact path bit for bit, and the
// spread of a 1,000-sheep run against the exact run.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>

#include "herd/control/flocking.h"
#include "herd/control/formation.h"
#include "herd/control/herd_model.h"
#include "herd/control/parallel.h"
#include "herd/control/random.h"
#include "herd/control/simulation.h"
#include "herd/control/strategy.h"
#include "large_herd_cases.h"

namespace herd::control {
namespace {

TEST(LargeHerd, OpeningAngleMeetsTheBound) {
  // q (rho theta^2 + h(theta)) (1 + q theta^2) <= tau at the angle and above it just past: the group's bound
  // N q (rho theta^2 + h)/R^2 is then at most tau N/(R^2 + B_2/N) at R >= b/theta. rho = 3 is the monopole's worst
  // case (rho theta^2 + h = g), 0 the quadrupole used, 3/4 an isotropic planar group.
  for (double rho : {0.0, 0.75, 3.0}) {
    auto scaled = [&](double th, double q) {
      return q * (rho * th * th + flocking::local_error_bound(th)) * (1 + q * th * th);
    };
    for (double tau : {1e-3, 0.01, 0.1, 0.25, 1.0, 1.5})
      for (double q : {1.0 / 32.0, 0.25, 0.5, 1.0}) {
        const double th = flocking::opening_angle(tau, q, rho);
        EXPECT_GT(th, 0.0);
        EXPECT_LE(scaled(th, q), tau * (1 + 1e-12)) << tau << " " << q;
        if (th < 0.9 - 1e-9) {
          EXPECT_GT(scaled(th + 1e-6, q), tau) << tau << " " << q;
        }
        if (rho < 3.0 && flocking::opening_angle(tau, q, 3.0) < 0.9 - 1e-9) {
          EXPECT_GT(th, flocking::opening_angle(tau, q, 3.0));  // a smaller l = 2 term opens later
        }
        if (rho == 3.0) {  // the worst case is the Salmon-Warren series g
          const double g = flocking::monopole_error_bound(th);
          EXPECT_LE(q * g * (1 + q * th * th), tau * (1 + 1e-9)) << tau << " " << q;
        }
      }
  }
  // theta^2 (3 - 2 theta)/(1 - theta)^2 at 1/2: (1/4)(2)/(1/4) = 2; g - 3 theta^2 = h.
  EXPECT_NEAR(flocking::monopole_error_bound(0.5), 2.0, 1e-15);
  for (double th : {0.1, 0.3, 0.6})
    EXPECT_NEAR(flocking::monopole_error_bound(th) - 3 * th * th, flocking::local_error_bound(th), 1e-14);
}

// The l = 2 field term of a group about its centroid at unit offset e: -Q e + (5/2)(e.Q e) e [m^2 times 1/R^4].
Vec3 quadrupole_term(const std::vector<Vec3>& group, const Vec3& e) {
  Vec3 c = Vec3::Zero();
  for (const Vec3& s : group) c += s;
  c /= static_cast<double>(group.size());
  Vec3 qe = Vec3::Zero();
  double eqe = 0.0;
  for (const Vec3& s : group) {
    const Vec3 u = s - c;
    qe += 3.0 * u * u.dot(e) - u.squaredNorm() * e;
    eqe += 3.0 * u.dot(e) * u.dot(e) - u.squaredNorm();
  }
  return -qe + 2.5 * eqe * e;
}

// Second moments of a group: B_2, sum (u.x^2 - u.y^2), sum u.x u.y and Q's xx, xy, xz, yy, yz, zz.
struct Moments {
  double b2{0.0}, dxx{0.0}, sxy{0.0};
  std::array<double, 6> quad{};
};
Moments moments(const std::vector<Vec3>& group) {
  Vec3 c = Vec3::Zero();
  for (const Vec3& s : group) c += s;
  c /= static_cast<double>(group.size());
  Moments m;
  for (const Vec3& s : group) {
    const Vec3 u = s - c;
    const double u2 = u.squaredNorm();
    m.b2 += u2;
    m.dxx += u.x() * u.x() - u.y() * u.y();
    m.sxy += u.x() * u.y();
    const std::array<double, 6> q{3 * u.x() * u.x() - u2, 3 * u.x() * u.y(), 3 * u.x() * u.z(),
                                  3 * u.y() * u.y() - u2, 3 * u.y() * u.z(), 3 * u.z() * u.z() - u2};
    for (std::size_t k = 0; k < 6; ++k) m.quad[k] += q[k];
  }
  return m;
}

// Groups of every shape: sheep on a line, a ring (isotropic), random (uniform, and stretched 4:1 along a random
// axis); planar ones and, in 3-D, spatial ones.
std::vector<std::vector<Vec3>> shaped_groups(int dim, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<std::vector<Vec3>> out;
  for (int n : {2, 5, 8, 40}) {
    std::vector<Vec3> line, ring, uniform, stretched;
    const double phi = rng.uniform(0.0, 6.283185307179586);
    const Vec3 axis = dim == 3 ? Vec3(rng.gaussian(), rng.gaussian(), rng.gaussian()).normalized()
                               : Vec3(std::cos(phi), std::sin(phi), 0.0);
    for (int k = 0; k < n; ++k) {
      line.push_back(rng.uniform(-1.0, 1.0) * axis);
      const double t = 6.283185307179586 * k / n;
      ring.push_back(Vec3(std::cos(t), std::sin(t), 0.0));
      Vec3 p(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), dim == 3 ? rng.uniform(-1.0, 1.0) : 0.0);
      uniform.push_back(p);
      stretched.push_back(p + 3.0 * p.dot(axis) * axis);
    }
    for (auto* g : {&line, &ring, &uniform, &stretched}) out.push_back(*g);
  }
  return out;
}

TEST(LargeHerd, QuadrupoleBoundsAreTheLargestTermOverDirections) {
  // Brute force over directions: the closed forms bound the l = 2 term everywhere, the planar one is reached (at
  // the major axis), both are at most the Legendre bound 3 B_2, which sheep on a line reach.
  for (int dim : {2, 3}) {
    for (std::uint64_t seed : {1u, 2u, 3u}) {
      for (const auto& group : shaped_groups(dim, seed)) {
        const Moments m = moments(group);
        if (!(m.b2 > 0.0)) continue;
        const double bound = dim == 2 ? flocking::planar_quadrupole_bound(m.b2, m.dxx, m.sxy)
                                      : flocking::spatial_quadrupole_bound(m.quad);
        double worst = 0.0;
        const int steps = dim == 2 ? 3600 : 200;
        for (int i = 0; i < steps; ++i)
          for (int j = 0; j < (dim == 2 ? 1 : steps); ++j) {
            const double t = 6.283185307179586 * i / steps, p = dim == 2 ? 0.0 : 3.141592653589793 * (j + 0.5) / steps;
            const Vec3 e(std::cos(t) * std::cos(p), std::sin(t) * std::cos(p), std::sin(p));
            worst = std::max(worst, quadrupole_term(group, e).norm());
          }
        EXPECT_LE(worst, bound * (1 + 1e-9)) << dim << " n " << group.size();
        EXPECT_LE(bound, 3.0 * m.b2 * (1 + 1e-9));
        if (dim == 2) {
          EXPECT_GE(worst, bound * (1 - 1e-5)) << "n " << group.size();  // reached
        }
      }
    }
    const std::vector<Vec3> line{Vec3(-1, 0, 0), Vec3(1, 0, 0)};
    const Moments m = moments(line);
    const double bound = dim == 2 ? flocking::planar_quadrupole_bound(m.b2, m.dxx, m.sxy)
                                  : flocking::spatial_quadrupole_bound(m.quad);
    EXPECT_NEAR(bound, 3.0 * m.b2, 1e-12);
    EXPECT_NEAR(quadrupole_term(line, Vec3(1, 0, 0)).norm(), 3.0 * m.b2, 1e-12);
  }
  // An isotropic planar ring: 3/4 B_2 in the plane; its 3-D Q is not zero (the plane's normal), a shell's is.
  std::vector<Vec3> ring;
  for (int k = 0; k < 12; ++k) ring.push_back(Vec3(std::cos(0.5235987755982988 * k), std::sin(0.5235987755982988 * k), 0.0));
  const Moments m = moments(ring);
  EXPECT_NEAR(flocking::planar_quadrupole_bound(m.b2, m.dxx, m.sxy), 0.75 * m.b2, 1e-9);
  const std::vector<Vec3> octahedron{Vec3(1, 0, 0), Vec3(-1, 0, 0), Vec3(0, 1, 0),
                                     Vec3(0, -1, 0), Vec3(0, 0, 1), Vec3(0, 0, -1)};
  EXPECT_NEAR(flocking::spatial_quadrupole_bound(moments(octahedron).quad), 0.0, 1e-12);
}

TEST(LargeHerd, MonopoleErrorMeetsTheMomentBoundAgainstTheExactSum) {
  // A group's exact field sum_k K(r - u_k) against its monopole N K(r) at points from 1.05 b to 20 b in many
  // directions: |error| <= N q (rho theta^2 + h(theta))/R^2, rho B_2 the closed form above (in the plane in 2-D).
  for (int dim : {2, 3}) {
    for (const auto& group : shaped_groups(dim, 9)) {
      const Moments m = moments(group);
      Vec3 c = Vec3::Zero();
      for (const Vec3& s : group) c += s;
      c /= static_cast<double>(group.size());
      double b = 0.0;
      for (const Vec3& s : group) b = std::max(b, (s - c).norm());
      if (!(b > 0.0)) continue;
      const double N = static_cast<double>(group.size()), q = m.b2 / (N * b * b);
      const double rho = (dim == 2 ? flocking::planar_quadrupole_bound(m.b2, m.dxx, m.sxy)
                                   : flocking::spatial_quadrupole_bound(m.quad)) / m.b2;
      double closest = 0.0;  // the largest |error|/bound seen
      for (double ratio : {1.05, 1.3, 2.0, 3.0, 6.0, 20.0})
        for (int i = 0; i < 360; ++i) {
          const double t = 0.01745329 * i, p = dim == 2 ? 0.0 : 0.0087 * ((i * 37) % 360) - 1.5;
          const Vec3 e(std::cos(t) * std::cos(p), std::sin(t) * std::cos(p), std::sin(p));
          const double R = ratio * b, th = 1.0 / ratio;
          Vec3 exact = Vec3::Zero();
          for (const Vec3& s : group) exact += (c + R * e - s) / std::pow((c + R * e - s).norm(), 3);
          const Vec3 mono = N * e / (R * R);
          const double bound = N * q * (rho * th * th + flocking::local_error_bound(th)) / (R * R);
          EXPECT_LE((exact - mono).norm(), bound * (1 + 1e-9)) << dim << " n " << N << " ratio " << ratio;
          closest = std::max(closest, (exact - mono).norm() / bound);
        }
      EXPECT_GT(closest, 0.05) << dim << " n " << N;  // the bound is not vacuous
    }
  }
}

TEST(LargeHerd, LocalErrorBoundIsTheSeriesTail) {
  // h(theta) = sum_{l>=3} (l+1) theta^l: the truncation of a second-order expansion of 1/|x|'s gradient.
  for (double th : {0.05, 0.2, 0.4, 0.7}) {
    double tail = 0.0;
    for (int l = 3; l < 400; ++l) tail += (l + 1) * std::pow(th, l);
    EXPECT_NEAR(flocking::local_error_bound(th), tail, 1e-12 * tail);
  }
  // h(theta)/theta^3 grows with theta, so a group used at theta <= theta_o errs by at most theta^3 h(theta_o)/theta_o^3
  // (the walk's bound at the group's own R, err3/R^5).
  for (double th = 0.01; th < 0.9; th += 0.01) {
    const double next = th + 0.01;
    EXPECT_LT(flocking::local_error_bound(th) / (th * th * th), flocking::local_error_bound(next) / (next * next * next));
  }
}

TEST(LargeHerd, CellExpansionMeetsItsBoundOnAFarCluster) {
  // A tight cluster 20 m from a disc of 1,000 sheep: the disc's cells take the cluster whole through their local
  // expansions (the cutoff is small), and every sheep stays within its bound; with the expansion's second-order
  // term dropped the bound would not hold (the tests of check_tree would fail).
  for (int dim : {2, 3}) {
    auto herd = random_herd(1000, dim, 2.0, 0, 77);
    const auto cluster = random_herd(600, dim, 0.3, 0, 78);
    for (const Vec3& c : cluster) herd.push_back(c + Vec3(20.0, 0.0, 0.0));
    const ErrorStats st = check_tree(herd, dim, 0.01);
    std::printf("far cluster dim %d: worst |err|/(tau A) %.2e, worst |err|/|F| %.2e, worst |err|/bound %.2e\n", dim,
                st.worst_ratio, st.worst_relative, st.worst_of_bound);
    EXPECT_GT(st.worst_ratio, 0.0);
  }
}

TEST(LargeHerd, TreeRepulsionWithinToleranceOnRandomHerds) {
  for (int dim : {2, 3}) {
    for (int clusters : {0, 5}) {
      for (std::size_t n : {10u, 100u, 1000u, 4000u}) {
        const double radius = 0.15 * std::pow(static_cast<double>(n), 1.0 / dim);  // ~equilibrium density
        const auto herd = random_herd(n, dim, radius, clusters, 17 + n + dim);
        const ErrorStats st = check_tree(herd, dim, 0.25);
        std::printf("dim %d clusters %d n %5zu: worst |err|/(tau A) %.2e, worst |err|/|F| %.2e, worst |err|/bound %.2e\n",
                    dim, clusters, n, st.worst_ratio, st.worst_relative, st.worst_of_bound);
      }
    }
  }
}

TEST(LargeHerd, OutliersAHundredMetresOutKeepEverySheepWithinTheBound) {
  // Every 50th sheep of a 1,000/2,000-sheep herd 100 m out: the tree only gets deeper (no grid to stretch), and
  // both the outliers and the herd they leave stay within the bound, 2-D and 3-D.
  for (int dim : {2, 3})
    for (std::size_t n : {1000u, 2000u}) {
      const auto herd = herd_with_outliers(n, dim, 0.15 * std::pow(static_cast<double>(n), 1.0 / dim), 100.0, 41 + n);
      const ErrorStats st = check_tree(herd, dim, 0.25);
      std::printf("outliers dim %d n %zu: worst |err|/(tau A) %.2e, worst |err|/|F| %.2e, worst |err|/bound %.2e\n", dim, n,
                  st.worst_ratio, st.worst_relative, st.worst_of_bound);
    }
}

TEST(LargeHerd, DenseTenThousandNeedsTheFarField) {
  // 10,000 sheep in a 7 m disc (the spacing of the paper's flocking at this size): the tree meets a tight
  // tolerance, a plain cutoff at r_c (no far field) does not at the edge, where the 1/d^2 tail adds up.
  const auto herd = random_herd(10000, 2, 7.0, 0, 5);
  const double tau = 0.05;
  const ErrorStats st = check_tree(herd, 2, tau);
  std::printf("2-D n 10000 tau %.2f: worst |err|/(tau A) %.2e, worst |err|/|F| %.2e, worst |err|/bound %.2e\n", tau,
              st.worst_ratio, st.worst_relative, st.worst_of_bound);
  HerdParams hp;
  hp.flock_tolerance = tau;
  const double rc = flocking::cutoff(hp);
  std::size_t edge = 0;
  for (std::size_t i = 0; i < herd.size(); ++i)
    if (herd[i].norm() > herd[edge].norm()) edge = i;
  Vec3 cut = Vec3::Zero();
  for (std::size_t k = 0; k < herd.size(); ++k) {
    const Vec3 e = herd[edge] - herd[k];
    if (k != edge && e.norm() < rc) cut += e / std::pow(std::max(e.norm(), kMinDistance), 3);
  }
  const Vec3 exact = flocking::exact_repulsion(herd, edge, kMinDistance);
  EXPECT_GT((cut - exact).norm(), tau * flocking::repulsion_scale(herd, edge, kMinDistance));
}

TEST(LargeHerd, DefaultCutoffIsWhereTwoSheepBalanceWhateverTheTolerance) {
  // r_c = s_eq: a pair's repulsion c_rep/r^2 equals the attraction's pull c_att r there (issue 26's twelfth step).
  for (double tau : {0.01, 0.25, 1.0}) {
    HerdParams hp;
    hp.flock_tolerance = tau;
    hp.flock_repulsion = 0.05;
    hp.flock_attraction = 2.0;
    const double r = flocking::cutoff(hp);
    EXPECT_NEAR(hp.flock_repulsion / (r * r), hp.flock_attraction * r, 1e-12) << "tau " << tau;
    hp.flock_cutoff = 0.7;  // given: used as it is
    EXPECT_EQ(flocking::cutoff(hp), 0.7);
  }
}

TEST(LargeHerd, TreeIsExactWhenTheCutoffCoversTheHerd) {
  for (int dim : {2, 3}) {
    const auto herd = random_herd(500, dim, 2.0, 0, 3);
    flocking::RepulsionTree tree;
    tree.build(herd, dim, 0.25, 10.0, kMinDistance);  // 10 m > diameter 4 m
    for (std::size_t i = 0; i < herd.size(); ++i) {
      const Vec3 exact = flocking::exact_repulsion(herd, i, kMinDistance);
      EXPECT_LE((tree.repulsion(i) - exact).norm(), 1e-12 * flocking::repulsion_scale(herd, i, kMinDistance));
      EXPECT_EQ(tree.error_bound(i), 0.0);
    }
  }
}

TEST(LargeHerd, EveryInstructionSetGivesThePortableBits) {
  // The walks in every instruction set this CPU has (SSE2, AVX, AVX-512: 4 or 8 sheep a batch) against the plain
  // doubles: the same repulsion and bound to the bit, on uniform, clustered and outlier herds in 2-D and 3-D.
  using flocking::Simd;
  struct Case {
    std::vector<Vec3> herd;
    int dim;
  };
  std::vector<Case> cases;
  for (int dim : {2, 3}) {
    const double radius = 0.15 * std::pow(4000.0, 1.0 / dim);
    cases.push_back({random_herd(4000, dim, radius, 0, 61 + dim), dim});
    cases.push_back({random_herd(3001, dim, radius, 5, 63 + dim), dim});
    cases.push_back({herd_with_outliers(2000, dim, radius, 100.0, 65 + dim), dim});
  }
  int compared = 0;
  for (const Case& c : cases) {
    flocking::RepulsionTree portable;
    portable.set_simd(Simd::kPortable);
    portable.build(c.herd, c.dim, 0.25, 0.585, kMinDistance);
    ASSERT_EQ(portable.simd(), Simd::kPortable);
    for (Simd simd : {Simd::kSse2, Simd::kAvx, Simd::kAvx512, Simd::kBest}) {
      flocking::RepulsionTree tree;
      tree.set_simd(simd);
      tree.build(c.herd, c.dim, 0.25, 0.585, kMinDistance);
      EXPECT_EQ(tree.simd(), flocking::simd_available(simd) && simd != Simd::kBest ? simd : flocking::simd_best());
      for (std::size_t i = 0; i < c.herd.size(); ++i) {
        const Vec3 f = tree.repulsion(i), g = portable.repulsion(i);
        ASSERT_TRUE(std::memcmp(f.data(), g.data(), sizeof(double) * 3) == 0)
            << flocking::simd_name(tree.simd()) << " dim " << c.dim << " sheep " << i;
        const double b = tree.error_bound(i), e = portable.error_bound(i);
        ASSERT_TRUE(std::memcmp(&b, &e, sizeof b) == 0) << flocking::simd_name(tree.simd()) << " sheep " << i;
      }
      compared += tree.simd() != Simd::kPortable;
    }
  }
  std::printf("instruction sets: best %s, %d comparisons with a vector set\n", flocking::simd_name(flocking::simd_best()),
              compared);
}

TEST(LargeHerd, TreeBuiltOnThreadsGivesTheBitsOfTheTreeBuiltAlone) {
  // On threads the subtrees two levels down are built in parallel and placed in order: the same tree order and
  // the same repulsion and bound to the bit as the tree built on the calling thread alone. The work given to run
  // beside the top of the build runs once, on a worker when there are threads, and does not change the tree.
  ThreadPool pool;
  const std::thread::id caller = std::this_thread::get_id();
  for (int dim : {2, 3}) {
    const double radius = 0.15 * std::pow(4000.0, 1.0 / dim);
    for (const auto& herd : {random_herd(4000, dim, radius, 0, 71 + dim), random_herd(3001, dim, radius, 5, 73 + dim),
                             herd_with_outliers(2000, dim, radius, 100.0, 75 + dim)}) {
      flocking::RepulsionTree alone;
      alone.build(herd, dim, 0.25, 0.585, kMinDistance);
      for (int threads : {1, 2, 3}) {
        flocking::RepulsionTree tree;
        int runs = 0;
        std::thread::id ran_on;
        tree.build(herd, dim, 0.25, 0.585, kMinDistance, &pool, threads, [&] {
          ++runs;
          ran_on = std::this_thread::get_id();
        });
        ASSERT_EQ(runs, 1) << "dim " << dim << " threads " << threads;
        ASSERT_EQ(ran_on == caller, threads == 1) << "dim " << dim << " threads " << threads;
        ASSERT_EQ(tree.order(), alone.order()) << "dim " << dim << " threads " << threads;
        for (std::size_t i = 0; i < herd.size(); ++i) {
          const Vec3 f = tree.repulsion(i), g = alone.repulsion(i);
          ASSERT_TRUE(std::memcmp(f.data(), g.data(), sizeof(double) * 3) == 0) << "dim " << dim << " sheep " << i;
          const double b = tree.error_bound(i), e = alone.error_bound(i);
          ASSERT_TRUE(std::memcmp(&b, &e, sizeof b) == 0) << "dim " << dim << " sheep " << i;
        }
      }
    }
  }
}

TEST(LargeHerd, HerderRepulsionInEveryInstructionSetGivesTheScalarBits) {
  // Eq. 2 for sheep in lanes against repulsion_velocity sheep by sheep: a sheep on a herder and one within d_min
  // of it (the clamp), counts that leave lanes empty, 2-D and 3-D, every set.
  using flocking::Simd;
  for (int dim : {2, 3}) {
    auto sheep = random_herd(203, dim, 6.0, 3, 81 + dim);
    std::vector<Vec3> herders;
    for (int j = 0; j < 10; ++j)
      herders.push_back(Vec3(7.0 * std::cos(0.7 * j), 7.0 * std::sin(0.7 * j), dim == 3 ? 0.5 * j - 2.0 : 0.0));
    sheep[5] = herders[2];
    sheep[6] = herders[3] + Vec3(1e-4, 0.0, 0.0);
    std::vector<int> index(sheep.size());
    for (std::size_t k = 0; k < index.size(); ++k) index[k] = static_cast<int>((k * 37) % index.size());
    for (Simd simd : {Simd::kPortable, Simd::kSse2, Simd::kAvx, Simd::kAvx512, Simd::kBest}) {
      for (std::size_t count : {index.size(), std::size_t{5}, std::size_t{1}}) {
        const int* in_order = nullptr;  // the sheep in index order
        for (const int* at : {static_cast<const int*>(index.data()), in_order}) {
          std::vector<Vec3> out(count, Vec3::Constant(-1.0));
          flocking::herder_repulsion(sheep, at, count, herders, 2.5, kMinDistance, out.data(), simd);
          for (std::size_t k = 0; k < count; ++k) {
            const std::size_t i = at != nullptr ? static_cast<std::size_t>(at[k]) : k;
            const Vec3 ref = repulsion_velocity(sheep[i], herders, 2.5, kMinDistance);
            ASSERT_TRUE(std::memcmp(out[k].data(), ref.data(), sizeof(double) * 3) == 0)
                << flocking::simd_name(simd) << " dim " << dim << " sheep " << i << ": " << out[k].transpose()
                << " vs " << ref.transpose();
          }
        }
      }
    }
  }
}

TEST(LargeHerd, AttractionThroughTheMeanEqualsThePairwiseSum) {
  const auto herd = random_herd(3000, 3, 5.0, 4, 11);
  const double c_att = 2.0, n = static_cast<double>(herd.size());
  const Vec3 mean = herd_mean(herd);
  for (std::size_t i = 0; i < herd.size(); i += 7) {
    Vec3 pairwise = Vec3::Zero();
    for (std::size_t k = 0; k < herd.size(); ++k)
      if (k != i) pairwise -= (c_att / n) * (herd[i] - herd[k]);
    EXPECT_LE((flocking::attraction(herd[i], mean, c_att) - pairwise).norm(), 1e-12 * (1.0 + pairwise.norm()));
  }
}

Model large_model(int dim) {
  Model m;
  m.controller.dimension = dim;
  m.herders.count = dim == 2 ? 6 : 8;
  m.herd.motion_noise.magnitude = 0.01;
  m.sim.seed = 3;
  return m;
}

// `steps` steps of a herd of n with `threads` threads; the final sheep positions.
std::vector<Vec3> run_steps(Model m, std::size_t n, int threads, int steps) {
  m.sim.threads = threads;
  const Controller ctrl(m);
  Mission mission;
  mission.goal = Vec3(30.0, 0.0, 0.0);
  const int dim = m.controller.dimension;
  auto herd = random_herd(n, dim, 0.15 * std::pow(static_cast<double>(n), 1.0 / dim), 0, 9);
  std::vector<Vec3> herders;
  for (int j = 0; j < m.herders.count; ++j) herders.push_back(Vec3(-6.0, 2.0 * j - 6.0, 0.0));
  State st = initial_state(m, ctrl, mission, herd, herders);
  Workspace ws;  // the steps' scratch
  for (int k = 0; k < steps; ++k) step(m, ctrl, mission, &st, &ws);
  return st.sheep;
}

TEST(LargeHerd, ResultsDoNotDependOnTheThreadCount) {
  for (int dim : {2, 3}) {
    Model fast = large_model(dim);
    Model exact = large_model(dim);
    exact.herd.flock_exact_below = 1000000;
    for (const Model* m : {&fast, &exact}) {
      const auto one = run_steps(*m, 1500, 1, 20);
      for (int t : {2, 3}) {
        const auto many = run_steps(*m, 1500, t, 20);
        ASSERT_EQ(one.size(), many.size());
        for (std::size_t i = 0; i < one.size(); ++i)
          for (int a = 0; a < 3; ++a) ASSERT_EQ(one[i][a], many[i][a]) << "threads " << t << " sheep " << i;
      }
    }
  }
}

// Smallest distance of two points moving linearly over a step from (a0, b0) to (a1, b1): the quadratic
// |d0 + u dd|^2 minimised over u in [0, 1] by its vertex [m].
double closest_over_step(const Vec3& a0, const Vec3& a1, const Vec3& b0, const Vec3& b1) {
  const Vec3 d0 = b0 - a0, dd = (b1 - b0) - (a1 - a0);
  const double a = dd.dot(dd), b = 2.0 * d0.dot(dd);
  const double u = a > 0.0 ? std::min(1.0, std::max(0.0, -b / (2.0 * a))) : 0.0;
  return std::sqrt(std::max(0.0, d0.dot(d0) + u * b + u * u * a));
}

TEST(LargeHerd, ContactsOfALargeHerdMatchABruteForceOnEveryThreadCount) {
  // 1,500 sheep with the herders among them: the contact count runs in chunks on the threads; a pair counts when
  // it comes within the bodies' reach during a step after a step apart.
  std::vector<std::size_t> counts;
  for (int threads : {1, 2, 3}) {
    Model m = large_model(2);
    m.sim.threads = threads;
    m.herd.body_radius = 0.2;
    m.herders.body_radius = 0.3;
    const Controller ctrl(m);
    Mission mission;
    mission.goal = Vec3(30.0, 0.0, 0.0);
    const std::size_t n = 1500;
    const auto herd = random_herd(n, 2, 0.15 * std::sqrt(static_cast<double>(n)), 0, 9);
    std::vector<Vec3> herders;
    for (int j = 0; j < m.herders.count; ++j) herders.push_back(3.0 * Vec3(std::cos(j), std::sin(j), 0.0));
    State st = initial_state(m, ctrl, mission, herd, herders);
    Workspace ws;  // the steps' scratch
    const double reach = m.herd.body_radius + m.herders.body_radius;
    std::vector<char> was(n * herders.size(), 0);
    std::size_t brute = 0;
    for (int k = 0; k < 30; ++k) {
      const std::vector<Vec3> s0 = st.sheep, h0 = st.herders;
      step(m, ctrl, mission, &st, &ws);
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t a = 0; a < herders.size(); ++a) {
          const bool touch = closest_over_step(h0[a], st.herders[a], s0[i], st.sheep[i]) < reach;
          brute += touch && !was[i * herders.size() + a];
          was[i * herders.size() + a] = touch;
        }
      ASSERT_EQ(st.report.sheep_contacts, brute) << "threads " << threads << " step " << k;
    }
    EXPECT_GT(brute, 20u);
    counts.push_back(brute);
  }
  EXPECT_EQ(counts[1], counts[0]);
  EXPECT_EQ(counts[2], counts[0]);
}

TEST(LargeHerd, AxisTestOfTheContactsKeepsEveryPairWithinReachInEverySet) {
  // Sheep moving up to 0.4 m in a step (every tenth up to 6 m), herders passing through some of them: the axis
  // test answers the same in every set, and never keeps apart a pair whose closest distance over the step is
  // within reach.
  using flocking::Simd;
  for (int dim : {2, 3}) {
    const auto s0 = random_herd(301, dim, 12.0, 0, 91 + dim), moves = random_herd(301, dim, 4.0, 0, 93 + dim);
    std::vector<Vec3> s1 = s0;
    for (std::size_t k = 0; k < s1.size(); ++k) s1[k] += (k % 10 == 3 ? 1.5 : 0.1) * moves[k];
    std::vector<Vec3> h0, h1;
    for (int a = 0; a < 7; ++a) {
      h0.push_back(s0[static_cast<std::size_t>(10 * a)] + Vec3(0.3, -0.2, dim == 3 ? 0.1 : 0.0));
      h1.push_back(s1[static_cast<std::size_t>(10 * a)] - Vec3(0.2, 0.4, 0.0));
    }
    const double reach = 0.5;
    std::vector<char> portable(s0.size() * h0.size(), 2);
    flocking::within_reach(s0.data(), s1.data(), s0.size(), h0, h1, reach, portable.data(), Simd::kPortable);
    int kept = 0, close = 0;
    for (std::size_t k = 0; k < s0.size(); ++k)
      for (std::size_t a = 0; a < h0.size(); ++a) {
        const char r = portable[k * h0.size() + a];
        ASSERT_TRUE(r == 0 || r == 1);
        const bool near = closest_over_step(h0[a], h1[a], s0[k], s1[k]) < reach;
        ASSERT_TRUE(r == 1 || !near) << "dim " << dim << " sheep " << k << " herder " << a;
        kept += r;
        close += near;
      }
    EXPECT_GT(close, 6);                  // the pairs placed together, and others
    EXPECT_LT(kept, 0.3 * portable.size());  // most pairs are kept apart by the test
    for (Simd simd : {Simd::kSse2, Simd::kAvx, Simd::kAvx512, Simd::kBest})
      for (std::size_t count : {s0.size(), std::size_t{9}, std::size_t{1}}) {
        std::vector<char> out(count * h0.size(), 2);
        flocking::within_reach(s0.data(), s1.data(), count, h0, h1, reach, out.data(), simd);
        ASSERT_TRUE(std::equal(out.begin(), out.end(), portable.begin())) << flocking::simd_name(simd) << " " << count;
      }
    // Every herder at once: sheep k is kept exactly when its row of pairs has a kept pair, in every set.
    int rows = 0;
    for (Simd simd : {Simd::kPortable, Simd::kSse2, Simd::kAvx, Simd::kAvx512, Simd::kBest})
      for (std::size_t count : {s0.size(), std::size_t{9}, std::size_t{1}}) {
        std::vector<char> any(count + 1, 2);  // one past the count: not written
        flocking::any_within_reach(s0.data(), s1.data(), count, h0, h1, reach, any.data(), simd);
        for (std::size_t k = 0; k < count; ++k) {
          const auto row = portable.begin() + static_cast<std::ptrdiff_t>(k * h0.size());
          const char kept =
              std::any_of(row, row + static_cast<std::ptrdiff_t>(h0.size()), [](char r) { return r == 1; });
          ASSERT_EQ(any[k], kept) << flocking::simd_name(simd) << " sheep " << k;
          rows += kept;
        }
        EXPECT_EQ(any[count], 2) << flocking::simd_name(simd) << " " << count;
      }
    EXPECT_GT(rows, 0);
  }
}

TEST(LargeHerd, StrombomTicksDoNotDependOnTheThreadCount) {
  // The k-d tree sights are computed on threads, the random draws after them in agent order.
  Model m = large_model(2);
  m.herd.model = HerdModelKind::kStrombom;
  m.controller.strategy = StrategyKind::kStrombom;
  m.herd.strombom.neighbours = 20;
  m.sim.dt = 0.25;  // a tick every 4 steps
  const auto one = run_steps(m, 1200, 1, 12);
  for (int t : {2, 3}) {
    const auto many = run_steps(m, 1200, t, 12);
    for (std::size_t i = 0; i < one.size(); ++i)
      for (int a = 0; a < 3; ++a) ASSERT_EQ(one[i][a], many[i][a]) << "threads " << t << " agent " << i;
  }
  EXPECT_GT((one[0] - random_herd(1200, 2, 0.15 * std::sqrt(1200.0), 0, 9)[0]).norm(), 0.0);  // they moved
}

TEST(LargeHerd, SmallHerdsKeepTheExactPairwiseSumBitForBit) {
  // Below herd.flocking.exact_below the velocities are the pairwise formula, in its order, bit for bit.
  Model m = large_model(2);
  State st;
  Workspace ws;  // the steps' scratch
  st.sheep = random_herd(300, 2, 3.0, 0, 21);
  st.herders = {Vec3(-5, 0, 0), Vec3(0, -5, 0)};
  std::vector<Vec3> v;
  herd_model(HerdModelKind::kPotential).velocities(m, &st, &ws, &v);
  const HerdParams& hp = m.herd;
  const std::size_t n = st.sheep.size();
  for (std::size_t i = 0; i < n; ++i) {
    Vec3 ref = repulsion_velocity(st.sheep[i], st.herders, hp.repulsion_gain, hp.min_distance);
    for (std::size_t k = 0; k < n; ++k) {
      if (k == i) continue;
      const Vec3 e = st.sheep[i] - st.sheep[k];
      const double d = std::max(e.norm(), hp.min_distance);
      ref += hp.flock_repulsion * e / (d * d * d) - (hp.flock_attraction / n) * e;
    }
    for (int a = 0; a < 3; ++a) ASSERT_EQ(v[i][a], ref[a]);
  }
}

TEST(LargeHerd, ThousandSheepSpreadStaysWithinOnePercentOfTheExactRun) {
  Model fast = large_model(2);
  fast.sim.dt = 0.01;
  fast.sim.duration = 20.0;
  fast.sim.threads = 2;
  fast.herd.motion_noise.magnitude = 0.0;
  Model exact = fast;
  exact.herd.flock_exact_below = 1000000;
  const int steps = static_cast<int>(std::lround(fast.sim.duration / fast.sim.dt));
  const double s_fast = herd_spread(run_steps(fast, 1000, 2, steps));
  const double s_exact = herd_spread(run_steps(exact, 1000, 2, steps));
  std::printf("1000 sheep, 20 s: spread %.6f m (tree) vs %.6f m (exact)\n", s_fast, s_exact);
  EXPECT_LE(std::abs(s_fast - s_exact), 0.01 * s_exact);
}

// Runs that use every Workspace buffer, two of a kind so that a buffer shared between them would mix them up:
// potential herds of 700 and 600 sheep on 2 threads (far field through the RepulsionTree), Stroembom herds of 150
// and 100 agents (the NeighbourIndex), and a 3-D point-offset run with measurement noise (formation polar
// angles, per-herder estimates).
struct WorkspaceRun {
  std::string name;
  Model model;
  Mission mission;
  std::vector<Vec3> sheep, herders;
};
std::vector<WorkspaceRun> workspace_runs() {
  std::vector<WorkspaceRun> runs;
  for (std::size_t n : {700u, 600u}) {
    WorkspaceRun r{"far field, " + std::to_string(n) + " sheep", large_model(2), {}, {}, {}};
    r.model.sim.threads = 2;
    r.sheep = random_herd(n, 2, 0.15 * std::sqrt(static_cast<double>(n)), 0, n);
    runs.push_back(r);
  }
  for (std::size_t n : {150u, 100u}) {
    WorkspaceRun r{"Stroembom, " + std::to_string(n) + " agents", large_model(2), {}, {}, {}};
    r.model.herd.model = HerdModelKind::kStrombom;
    r.model.controller.strategy = StrategyKind::kStrombom;
    r.model.sim.dt = 0.05;  // a tick (1 s) every 20 steps
    r.sheep = random_herd(n, 2, 12.0, 3, n);
    runs.push_back(r);
  }
  WorkspaceRun r3{"3-D point offset", large_model(3), {}, {}, {}};
  r3.model.herders.measurement_noise.magnitude = 0.05;
  r3.sheep = random_herd(20, 3, 1.0, 0, 7);
  runs.push_back(r3);
  for (WorkspaceRun& r : runs) {
    r.mission.goal = Vec3(30.0, 0.0, 0.0);
    for (int j = 0; j < r.model.herders.count; ++j) r.herders.push_back(Vec3(-8.0, 2.0 * j - 6.0, 0.3 * j));
    if (r.model.controller.dimension == 2)
      for (Vec3& d : r.herders) d.z() = 0.0;
  }
  return runs;
}

// Every step's positions, sheep then herders [m].
using Track = std::vector<std::vector<Vec3>>;
void record(const State& st, Track* track) {
  std::vector<Vec3> at = st.sheep;
  at.insert(at.end(), st.herders.begin(), st.herders.end());
  track->push_back(std::move(at));
}

void expect_bitwise(const Track& alone, const Track& together, const char* what) {
  ASSERT_EQ(alone.size(), together.size()) << what;
  for (std::size_t k = 0; k < alone.size(); ++k)
    for (std::size_t i = 0; i < alone[k].size(); ++i)
      for (int a = 0; a < 3; ++a)
        ASSERT_EQ(alone[k][i][a], together[k][i][a]) << what << ": step " << k << " body " << i << " axis " << a;
}

TEST(StepWorkspace, SimulationsSteppedAlternatelyOnOneThreadMatchEachSteppedAlone) {
  // A buffer shared between simulations (a thread_local, a static) shows as a difference here.
  const std::vector<WorkspaceRun> runs = workspace_runs();
  std::vector<Controller> ctrl;
  for (const WorkspaceRun& r : runs) ctrl.emplace_back(r.model);
  const int steps = 120;
  auto start = [&](std::size_t i) {
    const WorkspaceRun& r = runs[i];
    return std::make_unique<Simulation>(r.model, ctrl[i], r.mission,
                                        initial_state(r.model, ctrl[i], r.mission, r.sheep, r.herders));
  };
  std::vector<Track> alone(runs.size()), together(runs.size()), shared(runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) {
    auto sim = start(i);
    for (int k = 0; k < steps; ++k) {
      ASSERT_EQ(sim->advance(1), 1u);
      record(sim->state(), &alone[i]);
    }
  }
  std::vector<std::unique_ptr<Simulation>> sims;
  for (std::size_t i = 0; i < runs.size(); ++i) sims.push_back(start(i));
  for (int k = 0; k < steps; ++k)
    for (std::size_t i = 0; i < runs.size(); ++i) {
      ASSERT_EQ(sims[i]->advance(1), 1u);
      record(sims[i]->state(), &together[i]);
    }
  // One Workspace for all three runs, stepped in turn: it carries nothing from one step to the next.
  Workspace ws;
  std::vector<State> states;
  for (std::size_t i = 0; i < runs.size(); ++i)
    states.push_back(initial_state(runs[i].model, ctrl[i], runs[i].mission, runs[i].sheep, runs[i].herders));
  for (int k = 0; k < steps; ++k)
    for (std::size_t i = 0; i < runs.size(); ++i) {
      step(runs[i].model, ctrl[i], runs[i].mission, &states[i], &ws);
      record(states[i], &shared[i]);
    }
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const char* name = runs[i].name.c_str();
    expect_bitwise(alone[i], together[i], name);
    expect_bitwise(alone[i], shared[i], name);
    EXPECT_NE(alone[i].front(), alone[i].back()) << name << ": the herd moved";
  }
}

TEST(LargeHerd, ThreadCountResolves) {
  EXPECT_EQ(resolve_threads(3, 10), 3);
  EXPECT_EQ(resolve_threads(0, 10), 1);
  EXPECT_GE(resolve_threads(0, kParallelHerd), 1);
  std::vector<int> hit(1001, 0);
  ThreadPool pool;
  parallel_for(pool, hit.size(), 3, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) ++hit[i];
  });
  EXPECT_EQ(std::count(hit.begin(), hit.end(), 1), 1001);
  // Every chunk is told apart by its first item (per-chunk buffers): chunk c of t starts at floor(c n / t).
  for (std::size_t n : {1u, 2u, 7u, 100u, 1001u})
    for (int threads = 1; threads <= 9; ++threads) {
      const std::size_t t = chunk_count(n, threads);
      EXPECT_EQ(t, std::min<std::size_t>(n, static_cast<std::size_t>(threads)));
      for (std::size_t c = 0; c < t; ++c) EXPECT_EQ(chunk_index(c * n / t, n, threads), c) << n << " " << threads;
    }
}

TEST(LargeHerd, AnErrorOnTheCallingThreadWaitsForTheWorkersAndReachesTheCaller) {
  std::vector<int> hit(3, 0);
  ThreadPool pool;
  EXPECT_THROW(parallel_for(pool, 3, 3,
                            [&](std::size_t b, std::size_t) {
                              if (b == 0) throw std::runtime_error("chunk 0");
                              std::this_thread::sleep_for(std::chrono::milliseconds(20));
                              hit[b] = 1;  // the workers finish before the call returns
                            }),
               std::runtime_error);
  EXPECT_EQ(hit[1] + hit[2], 2);
  parallel_for(pool, 3, 3, [&](std::size_t b, std::size_t) { hit[b] = 2; });  // the pool still works
  EXPECT_EQ(std::count(hit.begin(), hit.end(), 2), 3);
}

TEST(LargeHerd, WorkerThreadsAreKeptAcrossCalls) {
  // The pool: chunk c of every call runs on the same worker thread (none started per step), never on the caller.
  std::vector<std::thread::id> first(3), again(3);
  ThreadPool pool;
  EXPECT_EQ(pool.workers(), 0u);  // started on first use
  for (auto* ids : {&first, &again})
    parallel_for(pool, 3, 3, [&](std::size_t b, std::size_t) { (*ids)[b] = std::this_thread::get_id(); });
  EXPECT_EQ(first[0], std::this_thread::get_id());
  for (std::size_t c = 1; c < 3; ++c) {
    EXPECT_NE(first[c], std::this_thread::get_id());
    EXPECT_EQ(first[c], again[c]) << "chunk " << c;
  }
  EXPECT_NE(first[1], first[2]);
  std::vector<int> hit(7, 0);  // fewer chunks than workers next: the idle worker must not count itself done
  for (int rep = 0; rep < 50; ++rep)
    parallel_for(pool, hit.size(), 1 + rep % 3, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) ++hit[i];
    });
  EXPECT_EQ(std::count(hit.begin(), hit.end(), 50), 7);
  EXPECT_EQ(pool.workers(), 2u);
}

TEST(LargeHerd, CallsBackToBackAndAfterTheWorkersSleptRunEveryChunkOnce) {
  // Workers poll for the next call for 200 us, then sleep: calls made at once and calls made after 2 ms idle both
  // run each chunk exactly once, on its worker.
  ThreadPool pool;
  std::vector<int> hit(3, 0);
  std::vector<std::thread::id> ids(3);
  auto mark = [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) ++hit[i];
    ids[b] = std::this_thread::get_id();
  };
  for (int rep = 0; rep < 1000; ++rep) parallel_for(pool, 3, 3, mark);
  const std::vector<std::thread::id> polled = ids;
  for (int rep = 0; rep < 5; ++rep) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    parallel_for(pool, 3, 3, mark);
    EXPECT_EQ(ids, polled) << "call " << rep << " after the workers slept";
  }
  EXPECT_EQ(std::count(hit.begin(), hit.end(), 1005), 3);
  EXPECT_EQ(pool.workers(), 2u);
}

TEST(LargeHerd, BadParametersNameTheKey) {
  Model m;
  auto msg = [&] {
    try {
      validate(m);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  m.herd.flock_tolerance = std::nan("");
  EXPECT_NE(msg().find("herd.flocking.tolerance"), std::string::npos);
  m.herd.flock_tolerance = 2.0;
  EXPECT_NE(msg().find("must be in (0, 1]"), std::string::npos);
  m = Model{};
  m.sim.threads = -1;
  EXPECT_NE(msg().find("simulation.threads"), std::string::npos);
  m.sim.threads = kMaxThreads + 1;
  EXPECT_NE(msg().find("simulation.threads"), std::string::npos);
  m = Model{};
  m.herd.flock_exact_below = -5;
  EXPECT_NE(msg().find("herd.flocking.exact_below"), std::string::npos);
}

}  // namespace
}  // namespace herd::control
