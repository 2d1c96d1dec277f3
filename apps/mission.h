// Missions on maps: the route (planned or given) and the closed loop along it with collision monitoring and
// replanning. The glue between herd::control (which knows nothing of maps) and herd::maps/herd::planning.
#pragma once

#include <nlohmann/json.hpp>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "apps/batch_runner.h"
#include "apps/result.h"
#include "apps/scenario.h"
#include "maps/world.h"
#include "planning/planner.h"

namespace herd::app {

//! Loads the scenario's map (InputError/MapError on bad files; dimension must match the scenario's).
std::unique_ptr<maps::World> load_world(const Scenario& scenario);

//! Footprint radius of the scenario: planning::footprint_radius of controller.radius (plus the herd body when
//! the herd's own spread is larger), herders.body_radius, planner.margin and controller.offset.
double scenario_footprint(const Scenario& scenario);

//! The planning request from `start` to the goal with the scenario's planner settings and seed.
planning::PlanRequest plan_request(const Scenario& scenario, const control::Vec3& start, double footprint);
//! The same between any two points (herder approach routes).
planning::PlanRequest plan_request(const Scenario& scenario, const control::Vec3& start, const control::Vec3& goal,
                                   double footprint);

//! The result's "plan" object for a planning result.
nlohmann::json plan_json(const Scenario& scenario, const planning::PlanResult& result);

//! Settings of the closed loop on a map.
struct ClosedLoopOptions {
  bool planned_route{false};         //!< the route came from the planner (follow it with a lookahead carrot)
  double footprint{0.0};             //!< footprint radius the route was planned for [m]
  bool show_progress{true};          //!< progress bar on stderr (only in a terminal)
  //! Per-herder approach routes to the ring (plan_approach); an empty route = straight to the slot.
  std::vector<std::vector<control::Vec3>> approach;
};

//! What the closed loop measured beyond control::Outcome.
struct ClosedLoopReport {
  control::Outcome outcome;
  CollisionSummary collisions;
  nlohmann::json extra;              //!< route deviation, replans, clearance series (merged into "simulation")
};

//! Sizes the run to the route before it starts (so the echoed scenario shows what ran): a planned route is
//! followed with a lookahead carrot (simulation.lookahead = l + 1.5 m unless given); without a given
//! simulation.duration the time limit becomes max(duration, 150 s + 2 x length / (k (L - l))).
void size_run(Scenario* scenario, const std::vector<control::Vec3>& route, bool planned_route);

//! Runs the closed loop along `route` (herd-centre waypoints, the goal last) on `world` (nullptr = free space).
//! A StepMonitor checks every sheep and herder body against the world at every step (fast distance field, with
//! exact FCL checks whenever a body is within two cells of an obstacle), stops at the first collision, measures
//! the herd's deviation from the route and replans from the herd's position when it leaves the corridor.
ClosedLoopReport run_closed_loop(const Scenario& scenario, const maps::World* world, const std::vector<control::Vec3>& route,
                                 const ClosedLoopOptions& options);

//! One batch trial of a map scenario (plan unless waypoints are given, then the monitored closed loop); worlds
//! are loaded once per map file and shared between trials. Registered with set_map_trial_runner (batch_runner.h).
MapTrialResult run_map_trial(const Scenario& scenario);

//! The result's "simulation" object of a closed-loop run (simulation_json plus the map metrics).
nlohmann::json closed_loop_json(const Scenario& scenario, const ClosedLoopReport& report);

//! Checks the start of a mission on a map: every sheep and herder body free. Returns an empty string when fine,
//! otherwise a reason.
std::string check_start(const Scenario& scenario, const maps::World& world);

//! Routes each herder to its first formation slot: straight when that segment is clear for its body, otherwise a
//! route planned for the herder's body (docs/closed_loop.md). Fills `routes` (empty = straight) and `report`
//! (one entry per planned approach); returns an empty string, or the reason a herder cannot reach the ring.
std::string plan_approach(const Scenario& scenario, const maps::World& world,
                          std::vector<std::vector<control::Vec3>>* routes, nlohmann::json* report);

}  // namespace herd::app
