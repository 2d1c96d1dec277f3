// What a run is about and where it stands: the Mission, the State that step() advances, the inputs a caller or a
// StepMonitor sets before a step (StepInput) and what the steps report (StepReport). The parameters are Model and
// Controller (params.h, controller.h); the scratch buffers of a step are a Workspace (workspace.h).
#pragma once

#include <cstddef>
#include <optional>
#include <utility>
#include <vector>

#include "herd/control/controller.h"
#include "herd/control/corridor.h"
#include "herd/control/random.h"
#include "herd/control/vec.h"

namespace herd::control {

//! Where the herd must go: intermediate waypoints (herd-centre targets), then the goal.
struct Mission {
  Vec3 goal{Vec3::Zero()};          //!< goal point g [m]
  std::vector<Vec3> waypoints;      //!< targets before the goal, in order [m]
};

//! What the caller (or a StepMonitor) asks of the next steps; step() reads it and never writes it.
struct StepInput {
  //! Optional per-herder guidance: when herder_override[j] is set, herder j tracks that point instead of its
  //! formation slot (a StepMonitor uses this to route a herder around obstacles on its way to the ring).
  std::vector<std::optional<Vec3>> herder_override;
  //! Optional external command: when herder_command[j] is set, herder j moves at that velocity [m/s] this step,
  //! whatever its strategy and vehicle ask (the last link of the step chain, e.g. a Python controller).
  std::vector<std::optional<Vec3>> herder_command;
  //! Set by a StepMonitor (the moving-obstacle layer): the herd is held, the offset point is its own target (herd
  //! speed command 0, herders keep the ring) and the route target does not advance.
  bool hold{false};
};

//! What the steps produced: the last step's target, controller output and slots (the strategy reads its own last
//! output back: spread rate limit, heading integration, slot feed-forward) and the run's counters.
struct StepReport {
  Vec3 current_target{Vec3::Zero()};   //!< point the offset point was driven to [m]
  ControlOutput last_control;          //!< controller output of the last step
  std::vector<Vec3> desired;           //!< d_j* of the last step [m]
  std::size_t wall_corrections{0};     //!< sheep-steps moved out of a wall so far (herd.walls slide)
  std::size_t safety_interventions{0}; //!< herder-steps whose command the safety layer changed
  std::size_t herder_contacts{0};      //!< herder-herder contacts begun (bodies overlapping)
  std::size_t sheep_contacts{0};       //!< herder-sheep contacts begun (bodies overlapping)
};

//! Mutable state of one run, with the step's inputs and report beside it.
struct State {
  double t{0.0};                       //!< time [s]
  std::vector<Vec3> sheep;             //!< s_i [m]
  std::vector<Vec3> herders;           //!< d_j [m]
  ControlState control;                //!< heading / orientation
  std::size_t target{0};               //!< index into waypoints; == waypoints.size() means the goal
  double route_progress{0.0};          //!< arc length of the herd's projection on the route (lookahead mode) [m]
  Rng rng{1};                          //!< every random draw of the run
  std::vector<Vec3> motion_x;          //!< held motion-noise draws X per sheep
  std::vector<Vec3> measurement_x;     //!< held measurement-noise draws X_j per herder
  double motion_redraw_at{0.0};        //!< next redraw time of motion noise [s]
  double measurement_redraw_at{0.0};   //!< next redraw time of measurement noise [s]
  // Herd-model state (Stroembom): heading and held velocity per sheep, next tick time.
  std::vector<Vec3> sheep_heading;     //!< unit heading H_i
  std::vector<Vec3> sheep_velocity;    //!< velocity held until the next tick [m/s]
  double herd_tick_at{0.0};            //!< next tick of the herd model [s]
  //! Strategy state: what each herder does (0 = drive / formation, 1 = collect).
  std::vector<int> herder_mode;
  //! Stroembom shepherd's heading noise: a unit vector eps_j per herder, held for one herd.strombom.tick, drawn
  //! from its own stream (seeded from simulation.seed): the herd's draws do not depend on controller.strombom.noise.
  std::vector<Vec3> herder_noise;
  double shepherd_tick_at{0.0};        //!< next redraw of herder_noise [s]
  Rng shepherd_rng{1};                 //!< the shepherd's noise draws
  // Herder vehicles and realism (docs/vehicles.md; herd/control/vehicle.h).
  std::vector<Vec3> herder_velocity;   //!< each herder's velocity over the last step [m/s]
  std::vector<double> herder_heading;  //!< psi_j [rad] (unicycle)
  std::vector<double> herder_speed;    //!< |v_j| or the unicycle's signed forward speed [m/s]
  std::vector<Vec3> held_command;      //!< command u_j held between controller instants (control_period)
  double control_at{0.0};              //!< next herder-controller instant [s]
  std::vector<std::pair<double, Vec3>> herd_history;  //!< (t, herd centre) kept for measurement_delay
  std::size_t history_head{0};         //!< first live entry of herd_history
  std::vector<char> herder_touching;   //!< per herder pair: overlapping at the last step
  std::vector<char> sheep_touching;    //!< per sheep-herder pair (sheep i, herder a at i m + a): overlapping at the last step
  CorridorState corridor;              //!< certified route following (herd/control/corridor.h)
  StepInput input;                     //!< set before a step by the caller or a StepMonitor
  StepReport report;                   //!< written by the steps
};

//! Herd mean s_bar [m].
Vec3 herd_mean(const std::vector<Vec3>& sheep);
//! Largest distance of a sheep from the herd mean [m].
double herd_spread(const std::vector<Vec3>& sheep);

}  // namespace herd::control
