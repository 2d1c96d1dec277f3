// Parameters of the herding system (immutable description; state lives in herd/control/simulation.h).
// Field names follow the scenario JSON keys (docs/scenario.md) so that errors can name them.
#pragma once

#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "herd/core/error.h"

namespace herd::control {

//! Invalid parameters: the message names the scenario key, the value and the rule.
class ConfigError : public herd::Error {
 public:
  //! `key` is the scenario key (e.g. "herders.count"), `rule` the rule with the value ("must be >= 2, got 1").
  ConfigError(std::string key, std::string rule) : herd::Error(Kind::kInput, "", std::move(key), std::move(rule)) {}
};

//! Distribution of the unit noise X in K_n X (Section V-C, eq. 26; ERRATA row 15).
enum class NoiseDistribution {
  kUniformSymmetric,  //!< each component U[-1, 1] (zero mean)
  kUniformPositive,   //!< each component U[0, 1] (MATLAB rand, mean 0.5)
  kGaussian,          //!< each component N(0, 1)
};

//! Which monotone branch of the 3-D speed map (eq. 22) the inverse uses (ERRATA row 12).
enum class SpeedBranch {
  kFullMonotone,  //!< Delta_alpha on [0, first stationary point], reaches v < 0 (default)
  kPaper,         //!< Delta_alpha on [0, 3 pi] as printed, v >= 0 only
};

//! A noise source K_n X.
struct NoiseParams {
  double magnitude{0.0};                                     //!< K_n [m/s] (motion) or [m] (measurement)
  NoiseDistribution distribution{NoiseDistribution::kUniformSymmetric};  //!< law of each component of X
  double hold{0.0};                                          //!< redraw interval [s]; 0 = every step
};

//! How sheep meet obstacles (`herd.walls.response`, docs/large-herds.md). Needs an ObstacleField (a map).
enum class WallResponse {
  kNone,   //!< sheep ignore obstacles (the paper's model; its scenarios have no walls near the herd)
  kSlide,  //!< near a wall the velocity component into it is removed; a sheep never ends a step inside one
};

//! The wall response of the herd model (`herd.walls`).
struct WallParams {
  WallResponse response{WallResponse::kNone};
  double range{0.5};  //!< reach beyond the body radius over which the inward velocity is faded out [m]
};

//! Which model moves the sheep (`herd.model`).
enum class HerdModelKind {
  kPotential,  //!< the paper's: inverse-square repulsion from the herders (eq. 2), flocking, motion noise
  kStrombom,   //!< Stroembom et al. 2014: unit-step agents with inertia, local attraction, repulsion, grazing
};

//! Stroembom et al. 2014 (J. R. Soc. Interface 11: 20140719) agent model, the paper's values as defaults. The
//! paper's unit length is read as `length_scale` metres (default 1 m) and its time step as `tick` seconds.
struct StrombomHerdParams {
  double agent_radius{2.0};       //!< r_a: agents repel each other within this distance [paper units]
  double herder_radius{65.0};     //!< r_s: an agent reacts to a herder within this distance [paper units]
  double agent_repulsion{2.0};    //!< rho_a: weight of the repulsion from agents within r_a
  double herder_repulsion{1.0};   //!< rho_s: weight of the repulsion from herders within r_s
  double attraction{1.05};        //!< c: weight of the attraction to the centre of the n nearest neighbours
  double inertia{0.5};            //!< h: weight of the previous heading
  double noise{0.3};              //!< e: weight of a random unit vector
  double step{1.0};               //!< delta: displacement per tick when moving [paper units]
  double graze_probability{0.05}; //!< p: chance per tick that an undisturbed agent takes a random grazing step
  //! n nearest neighbours for the local centre of mass (capped at N - 1); 0 = all the others, N - 1
  int neighbours{0};
  double tick{1.0};               //!< [s] per paper time step: headings and grazing draws update once per tick
  double length_scale{1.0};       //!< [m] per paper unit of length (r_a, r_s, delta)
};

//! The herd ("sheep"): potential-field repulsion (eq. 2), flocking, motion noise.
struct HerdParams {
  HerdModelKind model{HerdModelKind::kPotential};  //!< herd.model
  StrombomHerdParams strombom;                     //!< herd.strombom (model strombom)
  double repulsion_gain{1.0};    //!< G in s_dot = G sum (s - d)/|s - d|^3 [m^3/s]
  double min_distance{1e-3};     //!< distances below this are clamped (singularity guard) [m]
  bool flocking{true};           //!< inter-sheep forces when n > 1
  double flock_repulsion{0.05};  //!< c_rep: short-range repulsion c_rep (s_i - s_k)/|.|^3 [m^3/s]
  double flock_attraction{2.0};  //!< c_att: long-range attraction -(c_att/n)(s_i - s_k) [1/s]
  //! Herds of at least this many sheep use the fast flocking (attraction via the mean, repulsion via a
  //! Barnes-Hut tree, docs/large-herds.md); smaller herds the exact pairwise sum, bit for bit as before.
  int flock_exact_below{500};
  //! tau: per sheep |fast - exact repulsion| <= tau sum_k c_rep/|s_i - s_k|^2 (rigorous bound, docs/large-herds.md)
  double flock_tolerance{0.25};
  //! r_c: pairs closer than this are always summed exactly [m]; < 0 = derived, s_eq = (c_rep/c_att)^(1/3)
  double flock_cutoff{-1.0};
  NoiseParams motion_noise;      //!< K_n X added to s_dot (Section V-C) [m/s]
  double body_radius{0.0};       //!< radius of one sheep's body, for footprints and collisions [m]
  WallParams walls;              //!< herd.walls: sheep and obstacles (off by default)
};

//! Which vehicle model moves each herder (`herders.vehicle`, docs/vehicles.md).
enum class VehicleKind {
  kIntegrator,        //!< d_dot = u: the commanded velocity is the velocity (the paper's, the default)
  kDoubleIntegrator,  //!< v_dot = a, |a| <= max_acceleration, |v| <= max_speed (drones; 2-D and 3-D)
  kUnicycle,          //!< differential drive (2-D): forward speed v and turn rate omega, point-offset tracking
};

//! The herders' collision-avoidance layer (`herders.avoidance`, docs/vehicles.md); off by default.
struct AvoidanceParams {
  bool enabled{false};          //!< ORCA between herders and a clearance push from obstacles
  double time_horizon{1.0};     //!< tau: ORCA avoids herder-herder contact within this time [s]
  double margin{0.02};          //!< added to the sum of the two body radii in ORCA [m]
  double obstacle_range{0.2};   //!< body clearance below which the obstacle push acts [m]
  double obstacle_push{0.2};    //!< outward speed added at zero body clearance (faded to 0 at the range) [m/s]
};

//! The robot herders ("dogs"): tracking law (corrected eqs. 13/25), limits, measurement noise (eq. 26).
struct HerderParams {
  int count{4};                                                 //!< m
  double tracking_gain{20.0};                                   //!< K_d [1/s]
  double max_speed{std::numeric_limits<double>::infinity()};    //!< speed limit [m/s]
  double body_radius{0.1};                                      //!< radius of a herder's body [m]
  NoiseParams measurement_noise;                                //!< K_n X_j on each herder's herd estimate [m]
  bool perfect_tracking{false};                                 //!< Assumption 1: herders sit exactly on d_j*
  // Vehicles and realism (docs/vehicles.md); the defaults reproduce the integrator herders bit for bit.
  VehicleKind vehicle{VehicleKind::kIntegrator};                //!< herders.vehicle
  double max_acceleration{std::numeric_limits<double>::infinity()};  //!< [m/s^2] (double_integrator, unicycle)
  double max_turn_rate{std::numeric_limits<double>::infinity()};     //!< omega limit [rad/s] (unicycle)
  double unicycle_offset{0.05};                                 //!< e: tracked point ahead of the axle [m]
  double control_period{0.0};                                   //!< herder controller period, zero-order hold [s]; 0 = every step
  double measurement_delay{0.0};                                //!< age of the herd-centre measurement [s]
  double actuation_noise{0.0};                                  //!< K_a: K_a U[-1,1] per component on the command [m/s]
  AvoidanceParams avoidance;                                    //!< herders.avoidance
};

//! True when any vehicle or realism option (vehicle, limits but max_speed, control period, delay, actuation
//! noise, avoidance) differs from the default: the result then carries the vehicle keys (docs/vehicles.md).
bool vehicle_features_on(const HerderParams& herders);

//! Which herder strategy places the herders (`controller.strategy`).
enum class StrategyKind {
  kPointOffset,  //!< the paper's point-offset controller on the arc / sphere formation
  kStrombom,     //!< Stroembom et al. 2014: collect the farthest agent or drive the herd from behind
};

//! The Stroembom shepherd heuristic (collect / drive). Lengths in the paper's units times the herd model's
//! length_scale; r_a is the agents' repulsion radius, f(N) = r_a N^(2/3).
struct StrombomStrategyParams {
  double agent_radius{2.0};   //!< r_a used for f(N), the collecting and the driving distances [paper units]
  double speed{1.5};          //!< delta_s: herder displacement per tick [paper units] (herders.max_speed default)
  double stop_factor{3.0};    //!< a herder stops when an agent is within stop_factor r_a
  double drive_arc{1.5707963267948966};  //!< several herders drive from points spread over this arc [rad]
  double noise{0.3};          //!< e: weight of a random unit vector added to the heading to the slot, per tick
};

//! The point-offset controller (eqs. 10/12 in 2-D, 18/23 in 3-D) and the formation (eqs. 11/24).
struct ControllerParams {
  StrategyKind strategy{StrategyKind::kPointOffset};  //!< controller.strategy
  StrombomStrategyParams strombom;                    //!< controller.strombom (strategy strombom)
  int dimension{2};                                   //!< 2 or 3
  double gain{0.1};                                   //!< k [1/s]
  double offset{1.0};                                 //!< l, distance of the offset point ahead of the herd [m]
  double radius{1.0};                                 //!< r, control radius [m]
  SpeedBranch branch{SpeedBranch::kFullMonotone};     //!< inverse branch of eq. 22 (3-D only)
  double spread_beta{3.14159265358979323846};         //!< Delta_beta, polar spread (3-D only) [rad]
};

//! When the goal counts as reached (`goal.success`).
enum class SuccessRule {
  kCenter,  //!< the strategy's tracked point (point offset: the offset point; Stroembom: the herd centre)
  kAll,     //!< every sheep within goal.tolerance of the goal (Stroembom's criterion)
};

//! Closed-loop simulation settings.
struct SimParams {
  SuccessRule success{SuccessRule::kCenter};  //!< goal.success
  double dt{0.01};                   //!< fixed explicit-Euler step [s]
  double duration{300.0};            //!< time limit [s]
  double goal_tolerance{0.1};        //!< reached when |p - g| <= this (offset point to goal) [m]
  bool stop_at_goal{true};           //!< stop at the first time the goal is reached; else run the full duration
  double waypoint_tolerance{1.0};    //!< switch waypoint when the offset point is this close [m]
  double lookahead{0.0};             //!< > 0: follow a carrot this far ahead along the route polyline [m]
  double sample_interval{0.1};       //!< trajectory sampling interval [s]
  bool record_trajectory{true};      //!< keep the sampled trajectory
  double divergence_distance{0.0};   //!< diverged when |herd - goal| exceeds this; 0 = 100 + 10 x initial [m]
  std::uint64_t seed{1};             //!< seed of every random draw of the run
  //! Threads for the per-sheep work (fixed partition: results do not depend on it); 0 = auto, all cores
  //! for herds of at least kParallelHerd sheep, else 1.
  int threads{0};
  //! Sheep recorded in the trajectory (indices, ascending); empty = every sheep.
  std::vector<std::size_t> herd_sample;
};

//! Herds of at least this many sheep use every core when simulation.threads is auto.
constexpr std::size_t kParallelHerd = 1000;
//! Largest simulation.threads accepted.
constexpr int kMaxThreads = 256;

//! Everything that describes a run, immutable while it runs.
struct Model {
  ControllerParams controller;
  HerdParams herd;
  HerderParams herders;
  SimParams sim;
};

//! Checks every rule of the model; throws ConfigError naming the key. Returns warnings (non-fatal).
std::vector<std::string> validate(const Model& model);

//! L = l + min(3 r, v_max / (2 k)) [m]: the carrot's nominal distance along a route when simulation.lookahead is
//! not given; cruise speed about k (L - l), at most half the formation's largest speed v_max (eq. 9 / 22 at zero
//! spread). `v_max`: that speed [m/s].
double default_lookahead(const Model& model, double v_max);

//! Control radius from the herd's footprint r_s and m by the paper's rule r cos(pi/m) - r_s < C/2,
//! C = 2 r sin(pi/(m-1)) the herder spacing at Delta = 2 pi (Sec. II-D). See docs/controller.md.
double control_radius_for_footprint(double footprint_radius, int herders);

}  // namespace herd::control
