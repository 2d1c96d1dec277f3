// Internal to herd::planning (not installed; names OMPL types): herd's near-shortest route as an OMPL planner,
// "HerdShortest". A* over the clearance grid, line-of-sight shortcutting and tightening (internal/shortest.h),
// the same candidates in the same order as plan() used before it ran through OMPL (docs/planning.md).
#pragma once

#include <Eigen/Core>

#include <functional>
#include <memory>
#include <vector>

#include <ompl/base/Planner.h>
#include <ompl/geometric/PathGeometric.h>

#include "planning/internal/clearance_grid.h"
#include "planning/internal/ompl_problem.h"

namespace herd::planning::internal {

//! What one HerdShortest solve did (deterministic counters, wall-clock parts) [s].
struct HerdShortestStats {
  std::uint64_t expanded{0};  //!< grid cells the search expanded
  bool proven_none{false};    //!< no chain of cells fits the radius: no route at this footprint
  bool stopped{false};        //!< the termination condition fired before an answer
  bool chain{false};          //!< a chain of cells was found (then no candidate may have verified)
  double search{0.0};         //!< [s] grid search
  double improve{0.0};        //!< [s] shortcutting and tightening
};

//! An ompl::base::Planner over a bounded RealVectorStateSpace (2-D or 3-D) whose validity checker is herd's
//! ValidityChecker (it reads the clearance field from it). One solve() is one search: it returns
//! EXACT_SOLUTION with the first candidate route that the route check accepts, TIMEOUT when the termination
//! condition fired first (no path), ABORT when no chain fits (OMPL 1.5.2 has no INFEASIBLE) or no candidate was
//! accepted. Repeated solve() calls search again (same answer); clear() forgets the statistics.
class HerdShortest : public ompl::base::Planner {
 public:
  using RouteCheck = std::function<bool(const std::vector<Eigen::Vector3d>&)>;
  explicit HerdShortest(const ompl::base::SpaceInformationPtr& si);

  ompl::base::PlannerStatus solve(const ompl::base::PlannerTerminationCondition& ptc) override;
  void clear() override;
  void setup() override;
  void getPlannerData(ompl::base::PlannerData& data) const override;

  //! Replaces the default route check (every segment through the space information's motion validator).
  void set_route_check(RouteCheck check) { route_check_ = std::move(check); }
  //! A clearance grid to search (its cache is shared with the caller's bottleneck analysis); else one per solve.
  void set_grid(const ClearanceGrid* grid) { grid_ = grid; }
  const HerdShortestStats& stats() const { return stats_; }

 private:
  bool accept(const std::vector<Eigen::Vector3d>& route);
  std::vector<Eigen::Vector3d> route_;  // the last solution [m]
  std::shared_ptr<ompl::geometric::PathGeometric> path_;  // the same as OMPL states (planner data points at them)
  std::shared_ptr<const Clearance> field_;
  RouteCheck route_check_;
  const ClearanceGrid* grid_{nullptr};
  HerdShortestStats stats_;
};

}  // namespace herd::planning::internal
