// Fast flocking for large herds (docs/large-herds.md): the paper's inter-sheep repulsion c_rep (s_i - s_k)/|.|^3
// through a Barnes-Hut tree with a rigorous per-sheep error bound, the attraction through the herd mean.
#pragma once

#include <array>
#include <atomic>
#include <functional>
#include <memory>
#include <new>
#include <utility>
#include <cstddef>
#include <vector>

#include "herd/control/params.h"
#include "herd/control/parallel.h"
#include "herd/control/vec.h"

namespace herd::control::flocking {

//! Salmon-Warren bound of a group's monopole (about its centroid) error relative to N/R^2, theta = b/R < 1:
//! sum_{l>=2} (l+1) theta^l = theta^2 (3 - 2 theta)/(1 - theta)^2 (with B_2: times B_2/(N b^2)).
double monopole_error_bound(double theta);
//! Bound of a point source's field Taylor-expanded to second order about a point at R, relative to 1/R^2, with
//! theta = a/R < 1 (a: the largest offset): sum_{l>=3} (l+1) theta^l = theta^3 (4 - 3 theta)/(1 - theta)^2.
double local_error_bound(double theta);
//! The l = 2 term of a planar group's monopole error at an in-plane point at R from its centroid is at most
//! (3/4 B_2 + 9/2 delta)/R^4, delta = |sum_k (u_k.x + i u_k.y)^2|/2 (u_k = s_k - c); returns 3/4 B_2 + 9/2 delta
//! [m^2] from B_2 = sum |u_k|^2, dxx = sum (u_k.x^2 - u_k.y^2) and sxy = sum u_k.x u_k.y (at most 3 B_2, the Legendre
//! bound, reached by sheep on a line; 3/4 B_2 for an isotropic group).
double planar_quadrupole_bound(double b2sum, double dxx, double sxy);
//! The l = 2 term of a group's monopole error at any point at R from its centroid is -Q e/R^4 + (5/2)(e.Q e) e/R^4
//! (e the unit offset, Q = sum_k 3 u_k u_k^T - |u_k|^2 I, traceless), of norm sqrt(|Q e|^2 + (5/4)(e.Q e)^2)
//! <= (3/2) |Q|_2 <= sqrt(3/2) |Q|_F: returns sqrt(3/2) |Q|_F [m^2] from Q's xx, xy, xz, yy, yz, zz (at most 3 B_2,
//! reached by sheep on a line; 0 for an isotropic group).
double spatial_quadrupole_bound(const std::array<double, 6>& quadrupole);
//! The largest opening ratio theta < 0.9 with q (rho theta^2 + h(theta)) (1 + q theta^2) <= tau, h =
//! local_error_bound, for a group with B_2 = q N b^2 whose l = 2 error term is at most rho B_2/R^4 (3: the monopole's
//! worst case, rho theta^2 + h = g; 0: the quadrupole is used) (bisection): its error bound at R >= b/theta is at most
//! tau N/(R^2 + B_2/N), which is at most tau times its sum of 1/d^2 (AM-HM).
double opening_angle(double tolerance, double q, double rho = 3.0);
//! s_eq = (c_rep / c_att)^(1/3): two sheep at s_eq balance c_rep/s^2 = c_att s [m] (1 m when c_att = 0).
double equilibrium_spacing(const HerdParams& hp);
//! r_c: herd.flocking.cutoff, or s_eq when negative (every pair term above c_rep/s_eq^2 = c_att s_eq exact) [m].
double cutoff(const HerdParams& hp);

//! Exact sum_k (s_i - s_k)/max(|s_i - s_k|, d_min)^3 over k != i [1/m^2] (the reference; times c_rep = m/s).
Vec3 exact_repulsion(const std::vector<Vec3>& sheep, std::size_t i, double min_distance);
//! A_i = sum_k 1/max(|s_i - s_k|, d_min)^2 over k != i [1/m^2]: the scale of the tolerance.
double repulsion_scale(const std::vector<Vec3>& sheep, std::size_t i, double min_distance);
//! Exact -(c_att/n) sum_k (s_i - s_k) evaluated as -c_att (s_i - s_bar) [m/s] (equal up to rounding).
inline Vec3 attraction(const Vec3& s, const Vec3& mean, double c_att) { return -c_att * (s - mean); }

//! The instruction sets the tree's walks can run on. Each does the same IEEE operations on each sheep in the same
//! order (no fused multiply-adds), so every set gives the same bits; only the speed differs (docs/large-herds.md).
enum class Simd {
  kBest,      //!< the widest this CPU has
  kPortable,  //!< plain doubles, four sheep at a time
  kSse2,      //!< x86 SSE2, four sheep in two registers
  kAvx,       //!< x86 AVX, four sheep in one register
  kAvx512,    //!< x86 AVX-512 F and DQ, eight sheep in one register
};
//! Whether this build and CPU can run `simd` (kBest and kPortable always).
bool simd_available(Simd simd);
//! The set kBest stands for on this CPU (never kBest).
Simd simd_best();
//! "best", "portable", "sse2", "avx" or "avx512".
const char* simd_name(Simd simd);

//! The herders' repulsion (eq. 2, repulsion_velocity in formation.h) on sheep[index[k]] (index null: sheep[k]) into
//! out[k], k < count, in `simd`'s lanes: each lane does repulsion_velocity's operations in its order, so the values
//! are its bits [m/s].
void herder_repulsion(const std::vector<Vec3>& sheep, const int* index, std::size_t count,
                      const std::vector<Vec3>& herders, double gain, double min_distance, Vec3* out,
                      Simd simd = Simd::kBest);

//! The contact count's axis test (simulation.cc) of sheep k < count, moving from s0[k] to s1[k] over a step, against
//! the herders moving from h0[a] to h1[a], in `simd`'s lanes: out[k m + a] = 0 when the pair stays apart along one
//! axis j for the whole step, |d0_j| > 1.5 (reach + |dd_j|) (d0 = s0 - h0, dd = (s1 - h1) - d0, 1.5: a margin over
//! rounding), else 1. Each lane does the scalar test's operations, so every set gives the same answers.
void within_reach(const Vec3* s0, const Vec3* s1, std::size_t count, const std::vector<Vec3>& h0,
                  const std::vector<Vec3>& h1, double reach, char* out, Simd simd = Simd::kBest);
//! within_reach's answers of sheep k < count against every herder at once: out[k] = 1 when the test keeps some pair
//! of sheep k (its row of within_reach has a 1), else 0.
void any_within_reach(const Vec3* s0, const Vec3* s1, std::size_t count, const std::vector<Vec3>& h0,
                      const std::vector<Vec3>& h1, double reach, char* out, Simd simd = Simd::kBest);

//! Barnes-Hut tree over the sheep (quadtree in 2-D, octree in 3-D) with one shared walk per cell (the largest
//! nodes of at most 256 sheep in 2-D, 512 in 3-D): groups far from the whole cell go into a second-order local
//! expansion about its centroid, the rest into each sheep's own walk. Built and evaluated once per step; read
//! concurrently.
class RepulsionTree {
 public:
  //! Builds over `sheep` and evaluates every sheep's repulsion (on `threads` threads of `pool` when given: the
  //! values do not depend on the thread count). A group of N sheep, centroid c, radius b, B_2 = sum |s_k - c|^2
  //! is used whole by a sheep at R = |s_i - c| when R - b >= max(cutoff, d_min) and q s(b/R) (1 + q b^2/R^2) <= tau_l,
  //! q = B_2/(N b^2), s(theta) = rho theta^2 + h(theta) (h = local_error_bound; rho B_2/R^4 bounds the l = 2 term:
  //! planar_quadrupole_bound in 2-D, 0 in 3-D where the quadrupole is added); by a whole cell (centroid z, radius a)
  //! at R = |z - c| when R - a - b >= max(cutoff, d_min) and (q s(b/(R-a))/(R-a)^2 + h(a/R)/R^2) ((R + a)^2 + B_2/N)
  //! <= tau_l (rho from spatial_quadrupole_bound in 3-D). tau_l is 2 tau; each group's bound is taken at its own R,
  //! and a sheep whose summed bound exceeds tau times a lower bound of its A_i is summed again with tau_l = tau, group
  //! by group within tau (docs/large-herds.md).
  //! `beside` (optional) runs on a worker while the caller splits the top of the tree (on one thread: before it);
  //! it must not touch the tree.
  void build(const std::vector<Vec3>& sheep, int dim, double tolerance, double cutoff, double min_distance,
             ThreadPool* pool = nullptr, int threads = 1, const std::function<void()>& beside = {});
  //! The instruction set of the walks from the next build on (kBest by default; one not available here: kBest).
  void set_simd(Simd simd) { simd_ = simd; }
  //! The set the last build ran on (never kBest).
  Simd simd() const { return simd_used_; }
  //! Approximate sum_k (s_i - s_k)/|.|^3 on sheep i [1/m^2]; |error| <= error_bound(i) <= tau A_i.
  Vec3 repulsion(std::size_t i) const { return field_[i]; }
  //! The sheep indices in tree order (neighbours next to each other).
  const std::vector<int>& order() const { return order_; }
  //! The bound on |repulsion(i) - exact| of the groups used whole, by the cell and by the sheep [1/m^2].
  double error_bound(std::size_t i) const { return bound_[i]; }

 private:
  //! What a lane reads to test and take a group comes first, in one 64-byte line (the children in the second).
  //! No member initializers: the tree's storage grows without writing what the build overwrites (Storage).
  struct alignas(64) Node {
    Vec3 centroid;       //!< mean of the node's sheep [m]
    double open2;        //!< used whole by one sheep for R^2 >= open2 (loose tolerance) [m^2]
    double count;        //!< N
    double err2;         //!< rho B_2, rho of the walk (0 in 3-D): the l = 2 part of the bound, times R^4 [m^2]
    double err3;         //!< B_2 b h(theta_o)/theta_o^3, theta_o = b/r_open: the rest of the bound, times R^5 [m^3]
    double b2sum;        //!< B_2 = sum |s_k - c|^2 [m^2]
    int first_child, children;  //!< contiguous children, none for a leaf
    int begin, end;             //!< range in order_
    double open2_strict, err3_strict;  //!< the same with the tolerance itself
    double b;            //!< largest distance of a sheep from the centroid [m]
    double open;         //!< sqrt(open2) [m]
    double rho;          //!< l = 2 coefficient of the monopole's error, at most rho B_2/R^4 (planar_quadrupole_bound)
    double q;            //!< B_2/(N b^2), 0 for b = 0
    //! A node of the sheep at [begin, end) of order_, no children yet (finish() sets the rest).
    static Node over(int begin, int end) {
      Node nd{};
      nd.first_child = -1;
      nd.begin = begin;
      nd.end = end;
      return nd;
    }
  };
  //! An allocator whose resize() leaves new elements default-initialized (unwritten): the parts' placement writes
  //! every node once, and a first write here would also have to take each cache line from the other core.
  template <class T>
  struct Storage : std::allocator<T> {
    template <class U>
    struct rebind {
      using other = Storage<U>;
    };
    Storage() = default;
    template <class U>
    Storage(const Storage<U>&) noexcept {}
    template <class U>
    void construct(U* p) noexcept {
      ::new (static_cast<void*>(p)) U;
    }
    template <class U, class... A>
    void construct(U* p, A&&... a) {
      ::new (static_cast<void*>(p)) U(std::forward<A>(a)...);
    }
  };
  struct Local;
  template <Simd kSet>
  struct Walk;  //!< the per-sheep walks in instruction set kSet (control/internal/walk.h)
  template <class F>
  static void with_walk(Simd simd, F f);
  friend void within_reach(const Vec3*, const Vec3*, std::size_t, const std::vector<Vec3>&, const std::vector<Vec3>&,
                           double, char*, Simd);
  friend void any_within_reach(const Vec3*, const Vec3*, std::size_t, const std::vector<Vec3>&,
                               const std::vector<Vec3>&, double, char*, Simd);
  friend void herder_repulsion(const std::vector<Vec3>&, const int*, std::size_t, const std::vector<Vec3>&, double,
                               double, Vec3*, Simd);
  using Nodes = std::vector<Node, Storage<Node>>;
  using Quads = std::vector<std::array<double, 6>, Storage<std::array<double, 6>>>;
  //! A subtree of the build left to the threads: nodes_[node], its box and its sheep's sum; built in nodes.
  struct Part {
    int node{0}, depth{0}, offset{0};  // offset: its node m > 0 is nodes_[offset + m]
    int begin{0}, end{0};              // its range in order_
    Vec3 centre{Vec3::Zero()}, sum{Vec3::Zero()};
    double half{0.0};
    Nodes nodes;
    Quads quads;
  };
  //! The parts handed to the threads as the top split leaves them: how many it left (its thread's), how many are
  //! ready, those taken from each end (take_end in flocking.cc) and whether it is done.
  struct Handout {
    std::size_t count{0};
    std::atomic<std::size_t> ready{0};
    std::atomic<std::uint64_t> ends{std::uint64_t{0xffffffffu} << 32};  // taken from the front and the back
    std::atomic<bool> done{false};
  };
  int split(Nodes& nodes, Quads& quads, int node, const Vec3& centre, double half, int depth, const Vec3& sum,
            Handout* handout);
  void build_handed(Handout& handout, bool back);
  void place_parts(std::size_t parts, ThreadPool* pool, int threads);
  template <int kDim>
  void finish(Node* node, std::array<double, 6>* quad, const Vec3& sum, const Vec3& centre, bool coded, int* counts);
  void bounds(Node* node, const std::array<double, 6>& quad, double b2, double sum, double dxx, double sxy) const;
  void warm() const;
  void evaluate(const Node& cell);
  template <int kDim>
  void evaluate_in(const Node& cell);

  const std::vector<Vec3>* sheep_{nullptr};
  int dim_{2};
  Simd simd_{Simd::kBest};           //!< the instruction set asked for
  Simd simd_used_{Simd::kPortable};  //!< the one the last build ran on
  double tolerance_{0.0}, loose_{0.0}, far_{0.0}, min_distance_{0.0};  //!< tau, the walk's tau_l, r_c, d_min
  using Table = std::array<std::array<double, 32>, 16>;  //!< [rho's sixteenth][q in (k/32, (k+1)/32]]
  Table angles_{}, loose_angles_{};  //!< opening angles for tau and tau_l (docs/large-herds.md)
  double table_tolerance_{-1.0};     //!< the tau and dimension the tables are for
  int table_dim_{0};
  Nodes nodes_;
  Quads quads_;  //!< per node: Q = sum 3 u u^T - |u|^2 I, u = s_k - c: xx, xy, xz, yy, yz, zz [m^2]
  std::vector<int> order_, scratch_, cells_;  //!< cells_: the target cells, in tree order
  std::vector<Part> parts_;                   //!< the last build's parts (their storage kept for the next)
  std::vector<unsigned char> codes_;          //!< per tree position: the sheep's child in the node being split
  std::vector<int> ranks_;                    //!< per tree position: the sheep's place among its child's
  std::vector<double> xs_, ys_, zs_;          //!< sheep positions in tree order [m]
  std::vector<Vec3> field_;                   //!< repulsion per sheep index [1/m^2]
  std::vector<double> bound_;                 //!< error bound per sheep index [1/m^2]
};

}  // namespace herd::control::flocking
