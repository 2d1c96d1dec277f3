// Scenario JSON (input) into a resolved, validated description; and back to JSON with defaults filled in.
// The schema is documented in docs/scenario.md; unknown keys are errors.
#pragma once

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

#include "herd/control/moving.h"
#include "herd/control/params.h"
#include "herd/control/simulation.h"

namespace herd::mission {

// Caps on what a scenario may ask for, so that no input makes herd allocate without bound (docs/reliability.md).
constexpr long long kMaxHerdSize = 100000;       //!< herd.count and herd.positions [sheep]
constexpr long long kMaxHerders = 1000;          //!< herders.count [herders]
constexpr long long kMaxWaypoints = 100000;      //!< waypoints [positions]
constexpr long long kMaxMovingObstacles = 1000;  //!< moving_obstacles [obstacles]
constexpr long long kMaxMovingKnots = 100000;    //!< points of one moving_obstacles[i].path [points]
constexpr double kMaxTrajectoryValues = 5e6;     //!< recorded samples x (recorded sheep + herders + 2) x dimension [numbers]

//! The map section: a file (relative to the scenario's folder) and how unknown space counts.
struct MapSpec {
  std::string file;            //!< as written in the scenario
  std::string resolved_path;   //!< file resolved against the scenario's folder
  bool unknown_is_free{false}; //!< map.unknown == "free"
  //! map.bounds {min, max} [m]: load only this part of the map (default: all of it, or for an OctoMap above the
  //! dense limit the region of interest around the mission, docs/maps.md)
  std::optional<std::pair<control::Vec3, control::Vec3>> bounds;
};

//! The planner section (used by `herd plan` and `herd run`).
struct PlannerSpec {
  bool shortest{true};                   //!< near-shortest grid route first (OMPL the fallback); false: OMPL only
  std::string algorithm{"RRTConnect"};   //!< OMPL planner name
  double time_limit{1.0};                //!< [s]
  double margin{0.2};                    //!< added to the footprint radius [m]
  double clearance_weight{0.1};          //!< weight of the clearance objective for optimizing planners
  double waypoint_spacing{2.0};          //!< spacing of emitted waypoints [m]
  int max_replans{3};                    //!< closed loop: replans allowed when the herd leaves the corridor
  double corridor_tolerance{0.0};        //!< closed loop: allowed deviation from the route before replanning [m]; 0 = auto
};

//! Moving obstacles and the reactive layer that avoids them (docs/scenario.md, docs/closed_loop.md "Moving
//! obstacles").
struct MovingSpec {
  std::vector<control::MovingObstacle> obstacles;  //!< moving_obstacles
  bool avoid{true};       //!< moving_avoidance.policy: "avoid" (hold the herd) or "ignore" (follow the static route)
  double horizon{0.0};    //!< moving_avoidance.horizon: prediction horizon [s]; 0 = auto
  double margin{0.0};     //!< moving_avoidance.margin: clearance kept beyond the footprint [m]
  bool given{false};      //!< moving_avoidance was given (echoed then even with no obstacles)
  double time_shift{0.0};   //!< moving_random.time_shift: paths shifted in time by U(-S, S) [s]
  double speed_spread{0.0}; //!< moving_random.speed_spread: speeds scaled by U(1 - s, 1 + s)
};

//! A scenario with every default resolved and every random initial condition drawn.
//! simulation.herd_sampling auto records every sheep up to this herd size, a subset of this many above it.
constexpr int kHerdSampleSize = 1000;

struct Scenario {
  std::string name;
  std::string file;                          //!< path it was read from
  control::Model model;
  control::Mission mission;
  std::vector<control::Vec3> sheep;          //!< initial herd positions [m]
  std::vector<control::Vec3> herders;        //!< initial herder positions [m]
  std::optional<control::Vec3> initial_orientation;  //!< [roll, pitch, yaw] [rad]
  bool radius_from_footprint{false};         //!< controller.radius was chosen by the paper's rule
  bool waypoints_given{false};
  bool duration_given{false};                //!< simulation.duration was given (else `herd run` sizes it to the route)
  bool herders_on_formation{false};          //!< herders were placed on the formation at rest (not given)
  std::optional<MapSpec> map;
  PlannerSpec planner;
  std::vector<std::string> warnings;
  std::string herd_sampling{"auto"};         //!< simulation.herd_sampling: auto, all or subset
  int herd_sample_size{kHerdSampleSize};     //!< simulation.herd_sample_size: sheep recorded by a subset
  MovingSpec moving;                         //!< moving_obstacles, moving_avoidance
};

//! Parses and validates; throws InputError ("FILE: key 'a.b': rule, got X").
Scenario parse_scenario(const nlohmann::json& j, const std::string& file);
//! simulation.seed of a scenario JSON, validated with its section as parse_scenario() does (nothing else is read).
std::uint64_t scenario_seed(const nlohmann::json& j, const std::string& file);
//! Reads FILE and parses it.
Scenario load_scenario(const std::string& file);
//! Places the herders on the formation at rest facing the first leg of `route` (herd-centre waypoints, the goal
//! last): a run re-places herders the scenario placed on the formation once its route is planned.
void place_on_formation(Scenario* scenario, const std::vector<control::Vec3>& route);
//! The resolved scenario as JSON (what the result echoes under "scenario"); parse_scenario() accepts it.
nlohmann::json to_json(const Scenario& s);

//! One key of the scenario schema (docs/scenario.md, "The schema"): what its table row must say.
struct KeyInfo {
  std::string key;               //!< dotted, e.g. "herd.flocking.cutoff"
  std::string type;              //!< number, integer, boolean, string or position
  nlohmann::json default_value;  //!< the value when absent (null when required)
  std::string shown;             //!< the default as the table writes it when a sentinel ("auto"), else empty
  std::string unit;              //!< e.g. "m", "1/s"; empty when none
  std::vector<std::string> choices;  //!< the allowed strings, empty = any
  bool required{false};
};
//! The schema's keys, in the order the parser reads them.
std::vector<KeyInfo> scenario_keys();

//! Sets a dotted key (e.g. "herd.noise.motion") in a scenario JSON; throws InputError if the path is not an
//! object path. Used by `herd batch --sweep`.
void set_dotted(nlohmann::json* j, const std::string& dotted_key, const nlohmann::json& value);

}  // namespace herd::mission
