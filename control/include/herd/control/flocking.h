// Fast flocking for large herds (docs/large-herds.md): the paper's inter-sheep repulsion c_rep (s_i - s_k)/|.|^3
// through a Barnes-Hut tree with a rigorous per-sheep error bound, the attraction through the herd mean.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "herd/control/vec.h"
#include "herd/control/params.h"

namespace herd::control::flocking {

//! Salmon-Warren bound of a group's monopole (about its centroid) error relative to N/R^2, theta = b/R < 1:
//! sum_{l>=2} (l+1) theta^l = theta^2 (3 - 2 theta)/(1 - theta)^2 (with B_2: times B_2/(N b^2)).
double monopole_error_bound(double theta);
//! The largest opening ratio theta < 0.9 with monopole_error_bound(theta) (1 + theta)^2 <= tau (bisection).
double opening_angle(double tolerance);
//! s_eq = (c_rep / c_att)^(1/3): two sheep at s_eq balance c_rep/s^2 = c_att s [m] (1 m when c_att = 0).
double equilibrium_spacing(const HerdParams& hp);
//! r_c: herd.flocking.cutoff, or s_eq / sqrt(tau) when negative (every pair term above tau c_rep/s_eq^2) [m].
double cutoff(const HerdParams& hp);

//! Exact sum_k (s_i - s_k)/max(|s_i - s_k|, d_min)^3 over k != i [1/m^2] (the reference; times c_rep = m/s).
Vec3 exact_repulsion(const std::vector<Vec3>& sheep, std::size_t i, double min_distance);
//! A_i = sum_k 1/max(|s_i - s_k|, d_min)^2 over k != i [1/m^2]: the scale of the tolerance.
double repulsion_scale(const std::vector<Vec3>& sheep, std::size_t i, double min_distance);
//! Exact -(c_att/n) sum_k (s_i - s_k) evaluated as -c_att (s_i - s_bar) [m/s] (equal up to rounding).
inline Vec3 attraction(const Vec3& s, const Vec3& mean, double c_att) { return -c_att * (s - mean); }

//! Barnes-Hut tree over the sheep (quadtree in 2-D, octree in 3-D), built once per step, read concurrently.
class RepulsionTree {
 public:
  //! Builds over `sheep`. A group of N sheep, centroid c, radius b and second moment B_2 = sum |s_k - c|^2 is
  //! used whole (monopole) for a sheep at R = |s_i - c| when R - b >= max(cutoff, d_min) and
  //! q g(b/R) (1 + b/R)^2 <= tau with q = B_2/(N b^2): its error is then <= tau times its sum of 1/d^2.
  void build(const std::vector<Vec3>& sheep, int dim, double tolerance, double cutoff, double min_distance);
  //! Approximate sum_k (s_i - s_k)/|.|^3 on sheep i [1/m^2]; |error| <= error_bound(i) <= tau A_i.
  Vec3 repulsion(std::size_t i) const;
  //! The sheep indices in tree order (neighbours next to each other): walking sheep in this order reuses cache.
  const std::vector<int>& order() const { return order_; }
  //! The Salmon-Warren bound on |repulsion(i) - exact| from the groups used whole [1/m^2].
  double error_bound(std::size_t i) const;

 private:
  struct Node {
    Vec3 centroid{Vec3::Zero()};  //!< mean of the node's sheep [m]
    double b{0.0};      //!< largest distance of a sheep from the centroid [m]
    double b2sum{0.0};  //!< B_2 = sum |s_k - c|^2 [m^2]
    double open2{0.0};  //!< used whole for R^2 >= open2 [m^2]
    double count{0.0};  //!< N
    int begin{0}, end{0};            //!< range in order_
    int first_child{-1}, children{0};  //!< contiguous children, none for a leaf
  };
  int split(int node, const Vec3& centre, double half, int depth);
  void finish(Node* node) const;
  template <class Far, class Near>
  void walk(std::size_t i, Far far, Near near) const;

  const std::vector<Vec3>* sheep_{nullptr};
  int dim_{2};
  double tolerance_{0.0}, far_{0.0}, min_distance_{0.0};
  std::array<double, 32> angles_{};  //!< opening angle for q in ((k)/32, (k+1)/32]
  std::vector<Node> nodes_;
  std::vector<int> order_, scratch_;
};

}  // namespace herd::control::flocking
