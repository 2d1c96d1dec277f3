// Internal: moving obstacles in the closed loop (docs/closed_loop.md "Moving obstacles"). Every sheep and herder
// body is checked against every obstacle over every step (closest approach of the two linear motions, closed
// form); under moving_avoidance.policy "avoid" the herd is held while a predicted obstacle meets the route the
// herd can reach within the horizon. Wraps the map's monitor (or none in free space).
#pragma once

#include <string>
#include <vector>

#include "herd/control/simulation.h"
#include "herd/mission/result.h"
#include "herd/mission/run.h"
#include "herd/mission/scenario.h"

namespace herd::mission::internal {

class MovingMonitor : public control::StepMonitor {
 public:
  //! `footprint`: radius around the route the herd and its herders stay within [m]; `inner`: the map's monitor
  //! (called after the moving checks; may be null). `scenario` and `inner` must outlive it.
  MovingMonitor(const Scenario& scenario, double footprint, double resolution, control::StepMonitor* inner);
  //! Before the first step: where every body starts (the first step's sweep) and the first hold decision.
  void start(const control::Mission& mission, control::State* state);
  control::RunStatus after_step(const control::Model& model, control::Mission* mission, control::State* state,
                                std::string* reason) override;
  //! The report, with the obstacles' positions at the trajectory's sample times.
  MovingReport finish(const control::Trajectory& trajectory) const;

 private:
  bool contact(const control::Model& model, const control::State& st, std::string* reason);
  double size_speeds(const TrackingBudget& budget);
  bool blocked(const control::Mission& mission, const control::State& st);
  double first_conflict(const std::vector<control::Vec3>& route, double t, double v_lo, double v_hi) const;
  void set_hold(bool hold, control::State* st);
  std::vector<control::Vec3> route(const control::Mission& mission) const;
  void check_bodies(const std::vector<control::Vec3>& before, const std::vector<control::Vec3>& after, double body,
                    const char* what, double t0, double t1);

  const Scenario& sc_;
  control::StepMonitor* inner_;
  MovingReport rep_;
  double v_cap_{0.0};  // the herd's speed bound along the route [m/s]
  double v_cruise_{0.0};  // the herd's cruise speed k (L - l) [m/s]
  double s_herd_{0.0}; // the herd centre's progress along the route [m]
  std::vector<control::Vec3> route_key_;  // the route s_herd_ was measured on
  std::vector<control::Vec3> first_route_;  // the mission's route at the start (waypoints, goal)
  control::Vec3 start_{control::Vec3::Zero()};  // herd centre at the start [m]
  std::vector<control::Vec3> prev_sheep_, prev_herders_;
  bool held_{false};
  control::Vec3 hold_from_{control::Vec3::Zero()};  // herd centre where the current hold began [m]
};

}  // namespace herd::mission::internal
