#include "planning/internal/herd_shortest.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <utility>

#include <ompl/base/PlannerData.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/util/Exception.h>

#include "planning/internal/route.h"
#include "planning/internal/shortest.h"

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace herd::planning::internal {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Cell edge of the search grid [m]: the map resolution, or a fortieth of the footprint on exact worlds (as plan()).
double search_cell(const maps::World& world, double footprint) {
  return world.resolution() > 0.0 ? world.resolution() : std::max(footprint / 40.0, 1e-3);
}

}  // namespace

HerdShortest::HerdShortest(const ob::SpaceInformationPtr& si) : ob::Planner(si, "HerdShortest") {
  specs_.approximateSolutions = false;
  specs_.optimizingPaths = false;  // near-shortest (taut grid route), not asymptotically optimal
  specs_.directed = true;
}

void HerdShortest::setup() {
  ob::Planner::setup();
  if (!si_->getStateSpace()->isCompound() &&
      dynamic_cast<const ob::RealVectorStateSpace*>(si_->getStateSpace().get()) == nullptr)
    throw ompl::Exception("HerdShortest", "needs a RealVectorStateSpace (2-D or 3-D)");
  const auto* checker = dynamic_cast<const ValidityChecker*>(si_->getStateValidityChecker().get());
  if (checker == nullptr) throw ompl::Exception("HerdShortest", "needs herd's ValidityChecker (the clearance field)");
  field_ = checker->field();
}

void HerdShortest::clear() {
  ob::Planner::clear();
  route_.clear();
  path_.reset();
  stats_ = {};
}

bool HerdShortest::accept(const std::vector<Eigen::Vector3d>& route) {
  if (route_check_) return route_check_(route);
  const std::vector<Eigen::Vector3d> pts = dedupe(route, 1e-9);
  og::PathGeometric path = to_path(si_, pts);
  return path.check();  // every state valid and every motion through the motion validator
}

ob::PlannerStatus HerdShortest::solve(const ob::PlannerTerminationCondition& ptc) {
  checkValidity();
  stats_ = {};
  route_.clear();
  path_.reset();
  // The problem's first start and its goal state, every solve (not the once-only input stream of sampling planners).
  const auto* goal_state = dynamic_cast<const ob::GoalState*>(pdef_->getGoal().get());
  if (goal_state == nullptr) return ob::PlannerStatus::UNRECOGNIZED_GOAL_TYPE;
  if (pdef_->getStartStateCount() == 0) return ob::PlannerStatus::INVALID_START;
  const ob::State* s = pdef_->getStartState(0);
  const ob::State* g = goal_state->getState();
  if (!si_->satisfiesBounds(s) || !si_->isValid(s)) return ob::PlannerStatus::INVALID_START;
  if (!si_->satisfiesBounds(g) || !si_->isValid(g)) return ob::PlannerStatus::INVALID_GOAL;
  const Clearance& c = *field_;
  const maps::World& world = *c.world;
  const Eigen::Vector3d start = c.point(s), goal = c.point(g);
  const double f = c.footprint > 0.0 ? c.footprint : c.radius;
  const int dim = c.dimension;

  std::optional<ClearanceGrid> own;
  if (grid_ == nullptr) own.emplace(world, search_cell(world, f));
  const ClearanceGrid& grid = grid_ ? *grid_ : *own;
  const std::function<bool()> stop = [&ptc] { return ptc(); };

  const auto t_search = Clock::now();
  SearchStats st;
  const SegmentCheck check(world, c.radius, c.step);
  const auto chain = grid_shortest(grid, check, start, goal, &st, stop);
  stats_.expanded = st.expanded;
  stats_.proven_none = st.proven_none;
  stats_.stopped = st.stopped;
  stats_.chain = chain.has_value();
  stats_.search = seconds_since(t_search);
  if (!chain) return st.stopped ? ob::PlannerStatus::TIMEOUT : ob::PlannerStatus::ABORT;

  auto found = [&](std::vector<Eigen::Vector3d> route) {
    route_ = std::move(route);
    path_ = std::make_shared<og::PathGeometric>(to_path(si_, dedupe(route_, 1e-9)));
    pdef_->addSolutionPath(path_, false, 0.0, getName());
    return ob::PlannerStatus::EXACT_SOLUTION;
  };
  // Tightened routes touch the radius at every bend; where the interpolated field is optimistic (by at most
  // resolution * sqrt(dim) / 2) the route check can refuse one: then once more with that error as extra margin.
  const double room = std::min(world.clearance(start), world.clearance(goal));
  const double field_error = world.resolution() > 0.0 ? world.resolution() * std::sqrt(double(dim)) / 2.0 : f / 200.0;
  const double radii[2] = {c.radius, std::min(room, c.radius + field_error)};
  for (int attempt = 0; attempt < 2 && !ptc(); ++attempt) {
    if (attempt == 1 && !(radii[1] > radii[0])) break;
    const auto t_improve = Clock::now();
    const SegmentCheck taut(world, radii[attempt], c.step);
    std::vector<Eigen::Vector3d> route = tighten(shortcut(*chain, taut), taut, f);
    route.front() = start;
    route.back() = goal;
    stats_.improve += seconds_since(t_improve);
    if (accept(route)) return found(std::move(route));
  }
  // Near a bottleneck neither taut route may pass (they touch the radius at every bend) and the chain itself is
  // clear (its moves stay inside squares/cubes of open cells): the chain shortcut by line of sight, then as it is.
  const auto t_improve = Clock::now();
  const SegmentCheck plain(world, c.radius, c.step);
  std::vector<Eigen::Vector3d> route = shortcut(*chain, plain);
  route.front() = start;
  route.back() = goal;
  stats_.improve += seconds_since(t_improve);
  if (accept(route)) return found(std::move(route));
  if (accept(*chain)) return found(*chain);
  return ob::PlannerStatus::ABORT;
}

void HerdShortest::getPlannerData(ob::PlannerData& data) const {
  ob::Planner::getPlannerData(data);
  if (!path_) return;
  const og::PathGeometric& path = *path_;
  for (std::size_t i = 0; i < path.getStateCount(); ++i) {
    const auto v = ob::PlannerDataVertex(path.getState(static_cast<unsigned int>(i)));
    if (i == 0) {
      data.addStartVertex(v);
    } else if (i + 1 == path.getStateCount()) {
      data.addGoalVertex(v);
    } else {
      data.addVertex(v);
    }
    if (i > 0) data.addEdge(ob::PlannerDataVertex(path.getState(static_cast<unsigned int>(i - 1))), v);
  }
}

}  // namespace herd::planning::internal
