// Routes for the herd centre that keep the whole herder ring clear of obstacles: the planning facade.
// Public surface of herd::planning. No OMPL, FCL or OctoMap type appears here; OMPL is linked privately.
// See docs/planning.md for the footprint rule, the pipeline and the failure reasons.
#pragma once

#include <Eigen/Core>

#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "herd/core/polyline.h"
#include "herd/maps/world.h"

namespace herd::planning {

//! What the route must keep clear: the herd, its herder ring and the corner cutting of the point offset.
struct FootprintParams {
  double control_radius{1.0};      //!< r, radius of the herder ring around the herd centre [m]
  double herder_body_radius{0.1};  //!< radius of one herder's body [m]
  double margin{0.2};              //!< extra clearance the user asks for [m]
  double offset{1.0};              //!< l, distance of the offset point ahead of the herd centre [m]
  //! Fraction of l by which the trailing herd centre can leave the route polyline while the offset point
  //! follows it (ideal tracking: 0.52 l at a single corner of any angle, <= 0.64 l over chains of corners;
  //! never more than 1.0 l). See docs/planning.md.
  double offset_factor{0.7};
  //! Deviation bound of the route follower beyond the ring (herd's certified tracking, docs/closed_loop.md) [m].
  double tracking{0.0};
};

//! Footprint radius [m] = control_radius + herder_body_radius + margin + offset_factor * offset + tracking.
//! Throws InputError (key "footprint.FIELD") if a field is negative or not finite.
double footprint_radius(const FootprintParams& params);

//! How to plan. Every field has a default; validate() names the field and the rule it breaks.
struct PlannerParams {
  //! Near-shortest route (the default): the OMPL planner HerdShortest, A* over the clearance grid picks the way
  //! around the obstacles, then line-of-sight shortcutting and tightening make the route taut for the footprint
  //! (docs/planning.md). No sampling planner runs unless that route fails verification; when no chain of grid
  //! cells fits the footprint the bottleneck analysis answers at once (narrow_passage / no_route). false: the
  //! route of `algorithm` (OMPL), simplified, as before.
  bool shortest{true};
  std::string algorithm{"RRTConnect"};  //!< one of planner_names(): the OMPL planner (fallback when `shortest`)
  double time_limit{1.0};               //!< wall-clock budget of the OMPL solve [s]
  std::uint64_t seed{1};                //!< fixes OMPL's random numbers (same seed, same route; docs/planning.md)
  //! > 0: stop the solve after this many planner iterations (termination-condition checks) instead of at the
  //! time limit (which still applies as a safety net); makes optimizing planners reproducible too. 0 = time only.
  std::uint64_t iterations{0};
  //! w in the objective cost = integral of (1 + w / (slack + 0.1 m)) ds, slack = clearance - footprint [m]
  //! (0 = shortest path). Used by the optimizing OMPL planners and by the simplifier of OMPL routes; the
  //! `shortest` route minimises length.
  double clearance_weight{0.1};
  double waypoint_spacing{2.0};         //!< largest gap between emitted waypoints [m]
  bool simplify{true};                  //!< shortcut and smooth the raw OMPL path (then re-verify it)
  //! Step of motion validation near obstacles [m]; 0 = auto: half the map resolution, or footprint / 20 on
  //! exact (resolution 0) worlds. Far from obstacles motions advance by the free clearance (sphere tracing).
  double check_resolution{0.0};
  //! Extra radius [m] the planner keeps beyond the footprint so that the distance field's interpolation error
  //! never eats into it; empty = auto: resolution * sqrt(dimension) / 2 (the field's documented error bound).
  std::optional<double> discretization_margin;
  //! When OMPL finds no exact route although the distance field says one exists, search the clearance grid
  //! (A* over cells whose clearance fits the footprint) and shortcut that route instead.
  bool grid_fallback{true};
  //! Also compute max_feasible_footprint when a route is found (costs one sweep of the clearance grid).
  bool analyze_on_success{false};
};

//! Throws InputError naming the field as key (e.g. "planner.time_limit"), the value and the rule.
void validate(const PlannerParams& params);

//! One planning query. Points are [x, y, z] [m]; z is ignored on 2-D worlds.
struct PlanRequest {
  Eigen::Vector3d start{Eigen::Vector3d::Zero()};  //!< herd centre at the start [m]
  Eigen::Vector3d goal{Eigen::Vector3d::Zero()};   //!< herd centre at the goal [m]
  double footprint_radius{1.3};                     //!< radius kept clear around the herd centre [m]
  //! When larger than footprint_radius: the route found is moved out to keep this much where the space allows
  //! (bends out into the open, narrow passages crossed along their middle), still keeping footprint_radius [m].
  double preferred_radius{0.0};
  PlannerParams params;                             //!< how to plan
  //! When set and true, the planner stops (every OMPL solve polls it through its termination condition, the
  //! grid search every 256 cells) and plan() fails with reason "cancelled". Ctrl-C's flag in the command line.
  const std::atomic<bool>* cancel{nullptr};
};

enum class PlanStatus {
  kExact,        //!< the route reaches the goal and every point of it keeps the footprint clear
  kApproximate,  //!< a clear route that ends short of the goal (closest point OMPL reached)
  kFailed,       //!< no route; PlanResult::reason says why
};

//! "exact", "approximate" or "failed" (the result JSON's plan.status).
std::string to_string(PlanStatus status);

//! Where the time of one plan() call went [s] (wall clock); the parts sum to about planning_time.
struct PlanTiming {
  double search{0.0};    //!< shortest-route search on the clearance grid (with the straight-line test)
  double improve{0.0};   //!< shortcutting and tightening of the route
  double solve{0.0};     //!< OMPL: setup, solve and simplification
  double verify{0.0};    //!< verification of the emitted route (fast field and FCL, exact geometry made lazily)
  double analysis{0.0};  //!< bottleneck (widest-route) analysis
};

struct PlanResult {
  PlanStatus status{PlanStatus::kFailed};  //!< outcome
  //! Machine-readable cause, empty when exact: start_outside_map, goal_outside_map, start_blocked,
  //! goal_blocked, narrow_passage (footprint wider than the narrowest passage), no_route (start and goal not
  //! connected at any footprint), timeout (a route should exist but none was found in time), cancelled
  //! (PlanRequest::cancel was set during the solve).
  std::string reason;
  std::string message;                      //!< one human sentence with the numbers
  std::string algorithm;                    //!< planner used ("RRTConnect", or "RRTConnect+grid" for the fallback)
  double footprint_radius{0.0};             //!< radius the route keeps clear [m]
  std::vector<Eigen::Vector3d> waypoints;   //!< start, polyline vertices and interpolated points, goal [m]
  double length{0.0};                       //!< length of the waypoint polyline [m]
  //! Smallest distance from the route to an obstacle [m], resampled every resolution / 4 (fast field) and
  //! refined with exact clearance at the tightest samples; NaN when there is no route.
  double min_clearance{0.0};
  double planning_time{0.0};                //!< wall-clock time of the whole call [s]
  double solve_time{0.0};                   //!< wall-clock time spent in OMPL's solve [s]
  //! Largest footprint radius [m] for which a route between start and goal exists, from a maximin
  //! (bottleneck) search over the cells the shortest-route search uses: exactly the footprints for which that
  //! search finds a route (within one cell of the true width, docs/planning.md); 0 if start and goal are not
  //! connected at all. Set on failure (below the footprint asked for) and on success when
  //! params.analyze_on_success (then at least the footprint of the route returned).
  std::optional<double> max_feasible_footprint;
  //! Centre of the tightest point of the widest route (the bottleneck) [m], with max_feasible_footprint.
  std::optional<Eigen::Vector3d> bottleneck;
  double start_clearance{0.0};              //!< clearance at the start [m]
  double goal_clearance{0.0};               //!< clearance at the goal [m]
  std::uint64_t validity_checks{0};         //!< state validity checks during the solve
  //! Solves of the sampling planner `algorithm`: 0 when HerdShortest gave the route or the bottleneck analysis
  //! proved that none exists at this footprint.
  std::uint32_t ompl_solves{0};
  std::uint64_t cells_expanded{0};          //!< cells the shortest-route search expanded (0: straight line)
  PlanTiming timing;                        //!< wall-clock split
};

//! Plans a route for the herd centre from request.start to request.goal on `world`.
//! Expected outcomes (blocked, no route, timeout) come back as a value; bad input (unknown algorithm, non-finite
//! points, footprint <= 0, invalid params) throws InputError naming the field as key.
//! Thread-safe: calls run in parallel but for OMPL's seeding and the sampling planners' solve, which are
//! serialised (OMPL's seed generator is process-global; docs/planning.md "Planning from several threads").
PlanResult plan(const maps::World& world, const PlanRequest& request);

//! Runs each planner `runs` times for `time_limit` [s] on one request through ompl::tools::Benchmark and writes
//! OMPL's benchmark log to `log_path` (readable by ompl_benchmark_statistics.py and Planner Arena).
//! Throws InputError for unknown planners or bad values (key: the argument), EnvironmentError if the log can't be
//! written.
void benchmark_planners(const maps::World& world, const PlanRequest& request, const std::vector<std::string>& planners,
                        int runs, double time_limit, const std::string& log_path);

//! The planner names that PlannerParams::algorithm accepts.
std::vector<std::string> planner_names();

//! Length of a polyline (a route: PlanResult::length of its waypoints) [m]: herd/core/polyline.h.
using herd::polyline_length;

}  // namespace herd::planning
