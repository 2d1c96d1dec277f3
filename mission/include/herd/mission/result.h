// The typed result of a mission (plan, start check, approach, closed loop) and its one serialisation, the
// herd.result/1 JSON of docs/cli.md. Built by run_mission (herd/mission/run.h); read back by result_from_json.
#pragma once

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

#include "herd/control/simulation.h"
#include "herd/mission/scenario.h"
#include "herd/planning/planner.h"

namespace herd::mission {

//! The stage of a mission that stopped it (Stage::kNone on success).
enum class Stage {
  kNone,        //!< the mission ran to its end
  kPlan,        //!< no route (plan.status failed or approximate)
  kStart,       //!< a sheep or herder starts inside an obstacle
  kApproach,    //!< a herder cannot reach its slot on the ring
  kSimulation,  //!< the closed loop ran and ended without reaching the goal (timeout, collision, divergence)
};
//! "plan", "start", "approach", "simulation" ("" for kNone).
const char* to_string(Stage stage);

//! Why a mission stopped: the result's `failure` object.
struct Failure {
  Stage stage{Stage::kNone};
  std::string reason;   //!< machine-readable cause (planner reason, "start_blocked", "collision", "timeout", ...)
  std::string message;  //!< one human sentence with the numbers
};

//! Plan status of the result: the planner's three outcomes, or skipped (waypoints given, no map, or simulate).
enum class PlanStatus { kExact, kApproximate, kFailed, kSkipped };
const char* to_string(PlanStatus status);

//! Where the plan's time went [s], wall clock (the result's plan.timing; absent with --no-timing): the parts of
//! planning::plan (planning::PlanTiming: search, improve, solve, verify, analysis) and the map's loading (shared
//! by every mission on that world).
struct PlanTimingReport : planning::PlanTiming {
  double read{0.0};            //!< reading and decoding the map file
  double distance_field{0.0};  //!< the map's distance field
};

//! The result's "plan" object.
struct PlanReport {
  PlanStatus status{PlanStatus::kSkipped};
  std::string reason;                        //!< skipped: why; failed: the planner's machine-readable cause
  std::string message;                       //!< the planner's sentence (planned runs)
  std::string algorithm;                     //!< planner used (planned runs)
  std::optional<double> planning_time;       //!< wall clock [s]; absent with --no-timing
  std::optional<PlanTimingReport> timing;    //!< where planning_time went; absent with --no-timing
  std::optional<double> footprint_radius;    //!< radius the route keeps clear [m] (planned runs)
  std::optional<double> start_clearance;     //!< [m] (planned runs)
  std::optional<double> goal_clearance;      //!< [m] (planned runs)
  std::optional<double> length;              //!< route length [m] (exact/approximate)
  std::optional<double> min_clearance;       //!< on the route resampled finely [m]; NaN = none
  std::vector<control::Vec3> waypoints;      //!< the route, start and goal included (skipped: waypoints + goal)
  std::optional<double> max_feasible_footprint;   //!< widest footprint a route exists for [m] (on failure)
  std::optional<control::Vec3> bottleneck;        //!< where that widest route is tightest [m]
  std::string start_check;                   //!< why the start is blocked (legacy key, see Failure)
  std::string approach_failure;              //!< why a herder cannot reach the ring (legacy key, see Failure)
};

//! Collision figures of a monitored run (on a map).
struct CollisionSummary {
  int herd_collisions{0};                 //!< sheep bodies touching an obstacle at the step that ended the run
  int herder_collisions{0};               //!< herder bodies touching an obstacle at that step
  std::optional<double> herd_clearance;   //!< smallest sheep-body clearance [m]
  std::optional<double> herder_clearance; //!< smallest herder-body clearance [m]
};

//! Distance of the herd centre from the route it follows [m].
struct RouteDeviation {
  double max{0.0};                 //!< [m]
  double mean{0.0};                //!< over the steps [m]
  double corridor_tolerance{0.0};  //!< deviation beyond which the run replans [m]
};

//! One replanning of the herd's route during the closed loop.
struct ReplanEvent {
  double t{0.0};                         //!< [s]
  control::Vec3 position{control::Vec3::Zero()};  //!< herd centre [m]
  double deviation{0.0};                 //!< distance from the route that triggered it [m]
  std::string status;                    //!< "exact", "approximate" or "failed"
  std::optional<double> footprint_radius;  //!< footprint replanned for [m] (absent when no plan was tried)
  std::optional<double> length;          //!< new route length [m] (exact)
  std::string reason;                    //!< why it failed
};

//! One approach route of a herder to its slot on the ring (planned before the loop or on the way).
struct ApproachEvent {
  int herder{0};                //!< herder index j
  double t{0.0};                //!< [s]
  std::string status;           //!< planner status
  std::optional<double> length; //!< route length [m] (exact)
  std::string reason;           //!< why it failed
};

//! Per-sample series of a monitored run, aligned with Outcome::trajectory.t.
struct ClearanceSeries {
  std::vector<double> herd_clearance;    //!< smallest sheep-body clearance [m]
  std::vector<double> herder_clearance;  //!< smallest herder-body clearance [m]
  std::vector<double> route_deviation;   //!< herd centre to route [m]
};

//! Certified route following (simulation.tracking; docs/closed_loop.md "Tracking guarantee").
struct TrackingReport {
  double bound{0.0};               //!< deviation bound the footprint adds for the tracker [m]
  double corridor_clearance{0.0};  //!< field clearance every certified triangle h, p, carrot keeps [m]
  double lookahead{0.0};           //!< L [m]
  double max_deviation{0.0};       //!< largest distance of the herd centre from its last certified triangle [m]
  std::size_t holds{0};            //!< carrot updates where no carrot ahead could be certified
  double lag_bound{0.0};           //!< the budget's bound on a herder's distance from its slot [m]
  double max_lag{0.0};             //!< largest distance of a herder from its slot [m]
};

//! The first contact with a moving obstacle (simulation.moving_obstacles.contact).
struct MovingContact {
  int obstacle{0};        //!< index into moving_obstacles
  std::string body;       //!< "sheep 3" or "herder 1"
  double t{0.0};          //!< time of the closest approach within the step [s]
  double clearance{0.0};  //!< body-obstacle clearance there (< 0) [m]
};

//! Moving obstacles in the closed loop (simulation.moving_obstacles; docs/closed_loop.md "Moving obstacles").
struct MovingReport {
  bool avoid{true};                       //!< the reactive layer was on (moving_avoidance.policy avoid)
  double horizon{0.0};                    //!< prediction horizon used [s]
  double braking_distance{0.0};           //!< route length the herd may still cover once held [m]
  double footprint{0.0};                  //!< radius around the route kept clear of predicted obstacles [m]
  double min_clearance{0.0};              //!< smallest body-obstacle clearance over the run (swept) [m]
  double hold_time{0.0};                  //!< time the herd was held [s]
  int holds{0};                           //!< hold episodes begun
  double hold_travel{0.0};                //!< largest distance the herd centre moved from where a hold began [m]
  std::optional<MovingContact> contact;   //!< the contact that ended the run
  //! positions[k][i]: obstacle i at trajectory sample k (simulation.trajectory.moving_obstacles) [m]
  std::vector<std::vector<control::Vec3>> positions;
};

//! The result's "simulation" object.
struct SimulationReport {
  control::Outcome outcome;          //!< status, metrics and the sampled trajectory
  bool monitored{false};             //!< ran on a map with collision monitoring (the fields below are set)
  bool started{true};                //!< false: the start check failed and the loop never ran
  CollisionSummary collisions;
  RouteDeviation route_deviation;
  std::vector<ReplanEvent> replans;
  std::vector<ApproachEvent> approach;
  std::vector<control::Vec3> route;  //!< the route followed at the end (after replans) [m]
  ClearanceSeries series;            //!< per sample (when the trajectory is recorded)
  std::optional<TrackingReport> tracking;  //!< planned routes followed by the certified carrot
  std::optional<MovingReport> moving;      //!< set when the scenario has moving_obstacles
};

//! Wall-clock figures of a run [s] (left out of the JSON unless asked for).
struct Timing {
  double load{0.0};
  std::optional<double> plan;
  std::optional<double> simulate;
};

//! What a mission produced.
struct Result {
  Scenario scenario;                        //!< as resolved and as run (run sizing applied)
  PlanReport plan;
  std::optional<SimulationReport> simulation;  //!< absent when the loop did not run (plan, approach failures)
  Failure failure;                          //!< stage kNone on success
  std::optional<Timing> timing;             //!< set when RunOptions::timing

  //! The mission succeeded: the herd reached the goal with no collision.
  bool ok() const { return failure.stage == Stage::kNone; }
};

//! The herd.result/1 JSON (keys of docs/cli.md).
nlohmann::json to_json(const Result& result);
//! The "plan" / "simulation" objects alone.
nlohmann::json to_json(const PlanReport& plan, int dimension);
nlohmann::json to_json(const SimulationReport& sim, const Scenario& scenario);
//! Serialises deterministically (sorted keys, one-space indentation, newline at the end).
std::string dump_result(const nlohmann::json& result);

//! Reads a herd.result/1 JSON back (e.g. for rendering). `source` names the file in errors, which name the key:
//! throws InputError. The scenario is re-read with parse_scenario (its map path resolved against the result's
//! scenario_file); the trajectory and the per-sample series must have one entry per sample of `t`.
Result result_from_json(const nlohmann::json& json, const std::string& source);

//! Rounds to 1e-6 (micrometres, microseconds) so that sampled trajectories stay compact.
double round6(double v);
//! A position as a JSON array of `dim` numbers, rounded with round6.
nlohmann::json position_json(const control::Vec3& p, int dim);

}  // namespace herd::mission
