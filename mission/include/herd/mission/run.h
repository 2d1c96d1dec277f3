// The product's main job as one library call: load the world, plan the route (unless waypoints are given),
// check the start, route the herders' approach to the ring, run the closed loop along the route with collision
// monitoring and replanning, and report a typed Result. `herd run`, `herd simulate`, `herd plan`, batches and
// the Python module all call run_mission.
//
// Planning uses OMPL, whose random seed is process-global: herd serialises plan() calls behind one lock so that
// the same scenario and seed give the same route, whichever thread asks (docs/planning.md).
#pragma once

#include <limits>
#include <atomic>
#include <functional>
#include <map>
#include <tuple>
#include <memory>
#include <mutex>
#include <string>
#include <utility>

#include "herd/maps/world.h"
#include "herd/mission/result.h"
#include "herd/mission/scenario.h"
#include "herd/planning/planner.h"

namespace herd::mission {

//! Worlds loaded once per (map file, unknown policy) and shared between missions; owned by the caller.
//! Thread-safe. Worlds are immutable and thread-safe for queries (herd/maps/world.h).
class WorldCache {
 public:
  //! The scenario's world (nullptr in free space): loaded on first use. Throws InputError/MapError on bad files
  //! or when the map's dimension is not the scenario's.
  std::shared_ptr<const maps::World> get(const Scenario& scenario);
  //! Number of worlds held.
  std::size_t size() const;

 private:
  mutable std::mutex mutex_;
  // Keyed by file, unknown policy and the part loaded (map.bounds, or the region of interest of a large OctoMap).
  std::map<std::tuple<std::string, bool, std::string>, std::shared_ptr<const maps::World>> worlds_;
  std::map<std::string, bool> large_;  // file -> an OctoMap above the dense limit (cropped to each mission's region)
};

//! The part of a map a mission needs when the whole is too large: the box of the herd, the herders, the goal and
//! the waypoints, grown by 20 m plus twice the footprint radius on every side [m] (docs/maps.md).
maps::Bounds region_of_interest(const Scenario& scenario);

//! Loads the scenario's map without caching (nullptr when the scenario has none). Throws like WorldCache::get.
std::unique_ptr<maps::World> load_world(const Scenario& scenario);

//! What a mission does and reports.
struct RunOptions {
  //! Plan a route on the map when the scenario gives no waypoints (false: `herd simulate`, straight to the goal
  //! or along the waypoints, plan.status = skipped).
  bool plan{true};
  //! Stop after planning (`herd plan`): the result has no simulation.
  bool plan_only{false};
  bool timing{false};  //!< record wall-clock figures (plan.planning_time, timing); reruns then differ
  //! Called now and then with the simulated time [s] and the time limit [s] (from the simulating thread).
  std::function<void(double t, double duration)> progress;
  //! When it becomes true the closed loop stops at the next step; the result says so (status timeout, reason
  //! "cancelled") with what was simulated so far.
  const std::atomic<bool>* cancel{nullptr};
  //! false: a planned route is followed with the plain lookahead carrot, without the tracking certificate
  //! (docs/closed_loop.md); only the benchmarks' baseline uses it.
  bool certify{true};
};

namespace internal { class ClosedLoop; }

//! One mission stepped by the caller (Python's herd.Simulator, agents, learning loops): the constructor does
//! what run_mission does before the closed loop (plan unless waypoints are given, start check, approach routes,
//! run sizing), advance() steps the loop, finish() returns the Result. Running it to the end gives run_mission's
//! Result exactly. `world` (and what `options` points to) must outlive it; it may be moved.
class MissionRun {
 public:
  //! Throws like run_mission.
  MissionRun(const Scenario& scenario, const maps::World* world, const RunOptions& options = {});
  ~MissionRun();
  MissionRun(MissionRun&&) noexcept;
  MissionRun& operator=(MissionRun&&) noexcept;
  //! The closed loop runs (false: the mission stopped before it, or plan_only, or finish() was called).
  bool looping() const;
  //! The loop has ended (or never ran): finish() is all that is left.
  bool done() const;
  //! Steps the loop up to `steps` steps; returns the steps run (0 when done()).
  std::size_t advance(std::size_t steps);
  //! The running loop (nullptr unless looping()): its state, and State::input.herder_command for the next steps.
  control::Simulation* simulation();
  //! The scenario as run (run sizing applied: simulation.duration, lookahead).
  const Scenario& scenario() const;
  //! Ends the mission (a running loop ends now) and returns its Result; call once (again: InternalError).
  Result finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

//! Runs one mission. `world` is the scenario's map (nullptr = free space; required when the scenario has a
//! map). Expected failures (no route, blocked start, unreachable ring, timeout, collision) are values in the
//! Result (failure.stage); bad input throws InputError.
Result run_mission(const Scenario& scenario, const maps::World* world, const RunOptions& options = {});

//! The same, loading the world through `cache`.
Result run_mission(const Scenario& scenario, WorldCache& cache, const RunOptions& options = {});

//! What the certified route following needs beyond the ring (docs/closed_loop.md, "Tracking guarantee") [m].
struct TrackingBudget {
  double ring{0.0};        //!< R = max(r, herd spread + sheep body) + herder body: the herd centre's needed clearance
  double lookahead{0.0};   //!< L: the carrot's nominal distance along the route (simulation.lookahead)
  double lag{0.0};         //!< herders behind their slots: slot speed bound / K_d (+ vehicle terms)
  double response{0.0};    //!< herd's departure from the ideal unicycle: measured bound, a fraction of L
  double grid{0.0};        //!< field error and sampling of the certificate: 2 e_f + step / 2
  double step{0.0};        //!< sampling step of the certificate (half a cell) [m]
  double field_error{0.0}; //!< e_f, bound of the interpolated distance field's error [m]
  //! The formation spread's rate limit [rad/s]: r |d spread/dt| <= k (L + l)(1 + r / l), the sliding half of the
  //! lag bound's slot speed (a carrot re-chosen farther on would otherwise make the slots jump).
  double spread_rate{std::numeric_limits<double>::infinity()};
  //! The formation's turn-rate limit [rad/s] for herders with an acceleration limit: a / v_max, the spread rate's
  //! saddle rule for the slots' speed r |omega| from turning (control::Corridor::max_turn_rate); infinity otherwise.
  double turn_rate{std::numeric_limits<double>::infinity()};
  //! Climb-back slope of the certificate [m/m]: a herd centre below rho follows only rollouts that regain clearance
  //! by this much per metre travelled (control::Corridor::climb), so that re-choices cannot ratchet it down.
  double climb{0.2};
  double tracking() const { return lag + response; }  //!< the tracker's deviation bound [m]
  //! Field clearance the triangle herd-offset-carrot keeps: R + tracking + e_f + step / 2 [m].
  double corridor_level() const { return ring + tracking() + field_error + 0.5 * step; }
};

//! The budget of `scenario` on a map of cell edge `resolution` [m] (0: exact geometry).
TrackingBudget tracking_budget(const Scenario& scenario, double resolution);

//! Footprint radius of the scenario [m]: R + planner.margin + tracking + grid (TrackingBudget) + cut_factor l
//! (the bend allowance; < 0: the default 0.7) for the point offset; the Stroembom shepherd's collected herd and
//! driving distance for strombom.
double scenario_footprint(const Scenario& scenario, double resolution = 0.0, double cut_factor = -1.0);

//! The planning request of the herd's route: from the herd's mean to the goal, for scenario_footprint, with the
//! scenario's planner settings and seed. Throws InputError naming the planner key when the settings are invalid.
planning::PlanRequest herd_plan_request(const Scenario& scenario, double resolution = 0.0);

//! Why the start is blocked ("" when every sheep and herder body is clear of obstacles).
std::string check_start(const Scenario& scenario, const maps::World& world);

}  // namespace herd::mission
