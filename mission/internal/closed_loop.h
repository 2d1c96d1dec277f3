// Internal: the monitored closed loop on a map (collision checks, route deviation, replanning, herder approach
// routes). Not installed; mission/run.cc is its only caller.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "herd/maps/world.h"
#include "herd/mission/result.h"
#include "herd/mission/scenario.h"
#include "herd/planning/planner.h"

namespace herd::mission::internal {

//! Distance at which a herder following an approach route moves on to the route's next vertex [m].
constexpr double kApproachSwitch = 0.2;

//! Body clearance [m]: the distance field, refined by exact geometry within two cells of an obstacle.
double body_clearance(const maps::World& world, const control::Vec3& p, double body);

//! The planning request between two points with the scenario's planner settings and seed. Throws InputError
//! naming the scenario's planner key when the settings are invalid.
planning::PlanRequest plan_request(const Scenario& scenario, const control::Vec3& start, const control::Vec3& goal,
                                   double footprint);

//! Routes each herder to its first formation slot: straight when that segment is clear for its body, otherwise a
//! route planned for the herder's body. Fills `routes` (empty = straight); returns "" or why a herder cannot
//! reach the ring.
std::string plan_approach(const Scenario& scenario, const maps::World& world,
                          std::vector<std::vector<control::Vec3>>* routes);

//! Settings of one closed loop.
struct LoopOptions {
  bool planned_route{false};  //!< the route came from the planner: replan when the herd leaves its corridor
  bool certify{true};         //!< certified carrot on a planned route (false: the plain lookahead carrot)
  double footprint{0.0};      //!< footprint radius the route was planned for [m]
  std::vector<std::vector<control::Vec3>> approach;  //!< per-herder approach routes (empty = straight)
  std::function<void(double t)> progress;            //!< simulated time [s]
  const std::atomic<bool>* cancel{nullptr};
};

class ObstacleMonitor;
class MovingMonitor;
class WorldField;

//! The closed loop of run_closed_loop, stepped by the caller: simulation() advances it, finish() reports.
//! `scenario`, `world` and `options` must outlive it.
class ClosedLoop {
 public:
  ClosedLoop(const Scenario& scenario, const maps::World* world, const std::vector<control::Vec3>& route,
             const LoopOptions& options);
  ~ClosedLoop();
  ClosedLoop(const ClosedLoop&) = delete;
  ClosedLoop& operator=(const ClosedLoop&) = delete;
  control::Simulation& simulation() { return *sim_; }
  //! Ends the loop and reports it; call once.
  SimulationReport finish();

 private:
  control::Controller controller_;
  control::SimulateOptions opts_;
  std::unique_ptr<WorldField> field_;  // the world as the herd's wall response sees it
  std::unique_ptr<ObstacleMonitor> monitor_;
  std::unique_ptr<MovingMonitor> moving_;  // moving obstacles (wraps monitor_); null without moving_obstacles
  std::unique_ptr<control::Simulation> sim_;
  double h0_{0.0}, d0_{0.0}, dev0_{0.0};  // clearances [m] and route deviation [m] at the start
};

//! Runs the closed loop along `route` (herd-centre waypoints, the goal last) on `world` (nullptr = free space):
//! every sheep and herder body is checked at every step, the run stops at the first collision, and the herd
//! replans from where it is when it leaves the corridor (docs/closed_loop.md).
SimulationReport run_closed_loop(const Scenario& scenario, const maps::World* world,
                                 const std::vector<control::Vec3>& route, const LoopOptions& options);

}  // namespace herd::mission::internal
