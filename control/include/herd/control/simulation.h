// The closed-loop simulator: herd, herders and controller stepped together with a fixed explicit-Euler step.
// Model and Controller (parameters), State (herd/control/state.h) and Workspace (scratch, herd/control/workspace.h) are
// apart; step() advances a State through a Workspace; simulate() runs to termination and can be driven by a
// StepMonitor (collision checks, replanning) from libraries that know about maps.
#pragma once

#include <atomic>
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "herd/control/avoidance.h"
#include "herd/control/controller.h"
#include "herd/control/corridor.h"
#include "herd/control/obstacles.h"
#include "herd/control/params.h"
#include "herd/control/state.h"
#include "herd/control/workspace.h"

namespace herd::control {

//! herders.measurement_delay: records (state->t, now) and returns the newest recorded herd centre at least `delay`
//! old (the oldest one while the delay has not elapsed yet) [m].
Vec3 delayed_herd_centre(double delay, const Vec3& now, State* state);

//! Initial state; orientation faces the first target unless given (2-D: psi = euler[2]; 3-D roll, pitch, yaw).
State initial_state(const Model& model, const Controller& controller, const Mission& mission,
                    std::vector<Vec3> sheep, std::vector<Vec3> herders,
                    const std::optional<Vec3>& euler = std::nullopt);

//! One explicit-Euler step of length model.sim.dt through the step chain (docs/strategies.md, docs/vehicles.md):
//! herd estimates (eq. 26, delayed by herders.measurement_delay) -> route target -> herder strategy (slots) ->
//! tracking law u_j (held over herders.control_period) -> safety layer (the one given, else HerderAvoidance when
//! herders.avoidance.enabled) -> external command -> actuation noise -> herd model (sheep velocities) ->
//! integration (sheep: Euler; herders: their vehicle model, herd/control/vehicle.h).
//! `obstacles` (when given and herd.walls.response is slide): the herd model's wall response
//! (slide_along_walls on the sheep velocities, keep_out_of_walls after the integration; herd/control/obstacles.h).
//! `ws`: the step's scratch (any Workspace, fresh or used: the result is the same), used by one thread at a time.
void step(const Model& model, const Controller& controller, const Mission& mission, State* state, Workspace* ws,
          const SafetyLayer* safety = nullptr, const ObstacleField* obstacles = nullptr,
          const Corridor* corridor = nullptr);

//! The point whose distance to the goal decides success under goal.success = center: the strategy's tracked
//! point for herd position `herd` (point offset: herd + l b_x; Stroembom: the herd itself) [m].
Vec3 tracked_point(const Model& model, const Controller& controller, const State& state, const Vec3& herd);

//! True when the goal counts as reached under model.sim.success (after the last waypoint).
bool at_goal(const Model& model, const Controller& controller, const Mission& mission, const State& state);

//! |Mean over the sheep of eq. 2 minus the point model's v b_x| for the point-offset formation standing still (the
//! spread at which the paper's point model of the herd stops, v = 0, or its slowest) around the herd's mean with the
//! state's heading [m/s]. 0 for one sheep; for several it is what keeps the herd moving where the point model stops
//! (docs/closed_loop.md). 0 for other strategies.
double standstill_push(const Model& model, const Controller& controller, const State& state);

//! Why a run that did not settle on its goal may not have: "" or, when the standstill push exceeds
//! k x goal.tolerance (the point-offset law settles where k |p - g| balances it), a clause naming both.
std::string standstill_note(const Model& model, const Controller& controller, const Mission& mission,
                            const State& state);

//! How a run ends; to_string gives the result's simulation.status ("cancelled" when SimulateOptions::cancel).
//! kStalled: no progress along the route for the stall time (a StepMonitor decides; docs/closed_loop.md).
enum class RunStatus { kRunning, kReachedGoal, kTimeout, kCollision, kDiverged, kCancelled, kStalled };
const char* to_string(RunStatus status);

//! Sampled trajectory (every sim.sample_interval, plus the first and last instant).
struct Trajectory {
  std::vector<double> t;                           //!< [s]
  std::vector<std::vector<Vec3>> herd;             //!< herd[k][i] [m]
  std::vector<std::vector<Vec3>> herders;          //!< herders[k][j] [m]
  std::vector<Vec3> offset_point;                  //!< h + l b_x [m]
  std::vector<double> offset_distance;             //!< |offset point - goal| [m]
  std::vector<double> spread;                      //!< herd spread [m]
  std::vector<std::size_t> target;                 //!< waypoint index
  std::vector<std::vector<double>> herder_heading; //!< [k][j] psi [rad] (vehicles with a heading)
  std::vector<std::vector<double>> herder_speed;   //!< [k][j] speed [m/s] (vehicle models other than integrator)
};

//! How a run ended and what it measured.
struct Outcome {
  RunStatus status{RunStatus::kRunning};
  std::string reason;                       //!< one sentence for non-success
  double time{0.0};                         //!< simulated time at the end [s]
  std::size_t steps{0};
  std::optional<double> time_to_goal;       //!< first time the goal was reached [s]
  double final_goal_distance{0.0};          //!< |herd mean - goal| at the end [m]
  double final_offset_distance{0.0};        //!< |offset point - goal| at the end [m]
  double min_offset_distance{0.0};          //!< smallest |offset point - goal| seen [m]
  double max_spread{0.0};                   //!< largest herd spread [m]
  double min_herder_separation{0.0};        //!< smallest centre distance between two herders [m]
  std::vector<double> herder_distance;      //!< path length of each herder [m]
  bool final_all_in_goal{false};           //!< every sheep within goal_tolerance of the goal at the end
  std::size_t collect_steps{0};             //!< herder-steps spent collecting (Stroembom strategy)
  std::size_t drive_steps{0};               //!< herder-steps spent driving (Stroembom strategy)
  std::size_t wall_corrections{0};          //!< sheep-steps a sheep was moved out of a wall (herd.walls slide)
  std::size_t safety_interventions{0};      //!< herder-steps whose command the safety layer changed
  std::size_t herder_contacts{0};           //!< herder-herder contacts begun (counted with vehicle features on)
  std::size_t sheep_contacts{0};            //!< herder-sheep contacts begun (counted with vehicle features on)
  Trajectory trajectory;
};

//! Hook called after every step (e.g. collision monitoring, replanning). It may change the mission
//! (new waypoints) and state.target; returning a status other than kRunning ends the run with it.
class StepMonitor {
 public:
  virtual ~StepMonitor() = default;
  virtual RunStatus after_step(const Model& model, Mission* mission, State* state, std::string* reason) = 0;
};

struct SimulateOptions {
  StepMonitor* monitor{nullptr};
  std::function<void(double t)> progress;   //!< called now and then with the simulated time
  const SafetyLayer* safety{nullptr};       //!< the chain's safety link (none by default)
  const ObstacleField* obstacles{nullptr};  //!< the world's obstacles, for the herd's wall response (herd.walls)
  //! When set and true, the run stops within 256 steps with status kCancelled (what was simulated is kept).
  const std::atomic<bool>* cancel{nullptr};
  //! When corridor.field is set: the lookahead carrot is certified against it (herd/control/corridor.h).
  Corridor corridor;
};

//! A resumable closed loop: the loop of simulate() one call of advance() at a time (Python's Simulator, agents
//! and learning loops). Stepping it in any chunks gives the Outcome of one simulate() call, bit for bit.
//! The model, controller and options (and what they point to) must outlive it.
class Simulation {
 public:
  Simulation(const Model& model, const Controller& controller, Mission mission, State state,
             const SimulateOptions& options = {});
  //! Runs up to `steps` steps (fewer when the run ends); returns the steps run.
  std::size_t advance(std::size_t steps);
  //! Runs to the end.
  void run() { advance(static_cast<std::size_t>(-1)); }
  //! The run has ended (goal, duration, divergence, monitor, cancel); finish() may be called.
  bool done() const { return done_; }
  //! kRunning until the run has ended; then how it ended.
  RunStatus status() const { return status_; }
  const State& state() const { return st_; }
  //! The state, to set per-step inputs (State::input, e.g. herder_command) before advance().
  State& mutable_state() { return st_; }
  const Mission& mission() const { return mission_; }
  const Model& model() const { return model_; }
  const Controller& controller() const { return controller_; }
  //! Steps run so far and the step limit (sim.duration / sim.dt).
  std::size_t steps() const { return k_; }
  std::size_t total_steps() const { return total_steps_; }
  //! Ends the run (a running one counts as ended now: reached goal when it holds, else timeout) and returns
  //! its Outcome; call once.
  Outcome finish();

 private:
  void sample();
  void step_once();
  double offset_distance() const;

  const Model& model_;
  const Controller& controller_;
  Mission mission_;
  State st_;
  Workspace ws_;  //!< this simulation's scratch and worker threads (never shared with another simulation)
  SimulateOptions options_;
  Outcome out_;
  std::size_t total_steps_{0}, stride_{1}, k_{0};
  double diverge_at_{0.0};
  RunStatus status_{RunStatus::kRunning};
  std::string reason_;
  bool done_{false};
  std::vector<Vec3> prev_herders_;
};

//! Runs until the goal (sim.stop_at_goal), the duration, divergence or the monitor stops it.
Outcome simulate(const Model& model, const Controller& controller, Mission mission, State state,
                 const SimulateOptions& options = {});

}  // namespace herd::control
