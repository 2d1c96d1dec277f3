// Internal: what a result picture shows, taken from the typed mission result once (positions as plain arrays,
// the route to draw, the series aligned with the samples), and the geometry helpers of a run.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "herd/mission/result.h"

namespace herd::render::detail {

using P = std::array<double, 3>;

//! One replanning event, as drawn (a diamond labelled with time and status).
struct ReplanMark {
  double t{0.0};                      //!< [s]
  P position{};                       //!< herd centre [m]
  std::string status;                 //!< planner status
  std::optional<double> footprint;    //!< footprint radius replanned for [m]
};

//! Everything a result picture draws. Trajectory arrays have one entry per sample of `t` (or none).
struct RunView {
  int dim{2};
  std::string name;
  P goal{};
  double tolerance{0.0};       //!< goal tolerance [m]
  double offset{0.0};          //!< controller offset l [m]
  double control_radius{0.0};  //!< controller radius r [m]
  double herd_body{0.0};       //!< sheep body radius [m]
  double herder_body{0.0};     //!< herder body radius [m]
  std::vector<P> herd0, herders0;
  std::string map_file;        //!< scenario's map.file as written ("" = free space)
  bool map_unknown_free{false};
  std::string scenario_file;   //!< the scenario's file (anchors map_file)
  // plan
  std::string plan_status, plan_reason, plan_message;
  std::vector<P> route;        //!< plan waypoints, or the scenario's waypoints and the goal
  std::optional<P> bottleneck;
  std::optional<double> footprint, plan_length, plan_clearance;
  // simulation
  bool has_sim{false};
  std::string sim_status, sim_reason;
  std::optional<double> time_to_goal, final_goal_distance;
  std::optional<double> collisions_herd, collisions_herders, clear_herd, clear_herders;
  // trajectory
  std::vector<double> t;
  std::vector<std::vector<P>> herd, herders;  //!< herders empty when not recorded
  std::vector<P> offset_point;
  std::vector<double> offset_distance;
  std::vector<std::pair<std::string, std::vector<double>>> clearance;  //!< per-sample series of the result
  std::vector<double> route_deviation;                                  //!< per sample [m], when recorded
  std::optional<double> corridor_tolerance;                             //!< [m]
  std::vector<P> final_route;                                           //!< after replanning, if it changed
  std::vector<ReplanMark> replans;
  std::vector<double> moving_radius;          //!< moving obstacles' radii [m] (empty: none)
  std::vector<std::vector<P>> moving;         //!< moving[k][i]: obstacle i at sample k [m], when recorded
};

//! The view of a typed result.
RunView make_run_view(const mission::Result& result);

P to_p(const control::Vec3& v);
P centroid(const std::vector<P>& ps);

//! Sample indices kept for drawing: at most max_points, evenly spaced, always the first and the last.
std::vector<std::size_t> downsample(std::size_t n, std::size_t max_points);
//! Sample indices of the time marks: every "nice" interval (about six per run), first sample excluded.
std::vector<std::size_t> time_marks(const std::vector<double>& t);

//! Axis-aligned bounds of points (with a margin each).
struct Extent {
  P lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
       std::numeric_limits<double>::infinity()};
  P hi{-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
       -std::numeric_limits<double>::infinity()};
  void add(const P& p, double r = 0.0) {
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], p[k] - r);
      hi[k] = std::max(hi[k], p[k] + r);
    }
  }
  bool valid() const { return lo[0] <= hi[0]; }
};

//! Adds the route, the starts and every sampled herd and herder position (not the goal) to e.
void add_run_points(const RunView& r, Extent* e);

}  // namespace herd::render::detail
