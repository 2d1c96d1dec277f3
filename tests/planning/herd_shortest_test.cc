// HerdShortest as an OMPL planner (planning/internal/herd_shortest.h): what OMPL expects of any planner, through
// ompl::geometric::SimpleSetup with herd's validity checker and motion validator: statuses, repeated solve(),
// clear(), a termination condition that fires early, and the same route as plan()'s default.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include <ompl/base/PlannerData.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/util/Exception.h>

#include "planning/internal/herd_shortest.h"
#include "planning/internal/ompl_problem.h"
#include "herd/planning/planner.h"
#include "tests/planning/analytic_world.h"

namespace herd::planning {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;
using internal::Clearance;
using internal::HerdShortest;
using testing::AnalyticWorld;
using V = Eigen::Vector3d;

constexpr double kFootprint = 1.0;  // [m]

// A 20 x 10 m room with a disc (radius 2 m) in the middle; start and goal on either side of it.
AnalyticWorld disc_room() {
  AnalyticWorld w(2, V(0, 0, 0), V(20, 10, 0));
  w.ball(V(10, 5, 0), 2.0);
  return w;
}

// A room cut in two by a wall: no route at any footprint.
AnalyticWorld walled_room() {
  AnalyticWorld w(2, V(0, 0, 0), V(20, 10, 0));
  w.box(V(9.5, 0, 0), V(10.5, 10, 0));
  return w;
}

// The checkers plan() sets up on an exact world: footprint plus f / 200, motion step f / 20.
std::shared_ptr<Clearance> field(const maps::World& w) {
  auto c = std::make_shared<Clearance>();
  c->world = &w;
  c->dimension = w.dimension();
  c->radius = kFootprint * (1.0 + 1.0 / 200.0);
  c->step = kFootprint / 20.0;
  c->lipschitz = std::sqrt(2.0);
  c->footprint = kFootprint;
  return c;
}

struct Problem {
  std::unique_ptr<og::SimpleSetup> ss;
  std::shared_ptr<HerdShortest> planner;
};

Problem make(const maps::World& w, const V& start = V(2, 5, 0), const V& goal = V(18, 5, 0)) {
  Problem s;
  s.ss = internal::make_setup(field(w), 0.0, start, goal);
  s.planner = std::make_shared<HerdShortest>(s.ss->getSpaceInformation());
  s.ss->setPlanner(s.planner);
  return s;
}

double path_length(const og::SimpleSetup& ss) { return ss.getSolutionPath().length(); }

TEST(HerdShortestPlanner, ExactSolutionThroughSimpleSetup) {
  const AnalyticWorld w = disc_room();
  Problem s = make(w);
  const ob::PlannerStatus st = s.ss->solve(1.0);
  EXPECT_EQ(st, ob::PlannerStatus::EXACT_SOLUTION) << st.asString();
  ASSERT_TRUE(s.ss->haveExactSolutionPath());
  EXPECT_EQ(s.planner->getName(), "HerdShortest");
  EXPECT_EQ(s.ss->getProblemDefinition()->getSolutionPath() != nullptr, true);
  og::PathGeometric path = s.ss->getSolutionPath();
  EXPECT_TRUE(path.check()) << "every state and motion passes herd's checkers";
  EXPECT_GT(path.length(), 16.0) << "goes round the disc";
  // The default route of plan() is this planner's route (plan() only verifies it against the exact geometry).
  PlanRequest req;
  req.start = V(2, 5, 0);
  req.goal = V(18, 5, 0);
  req.footprint_radius = kFootprint;
  const PlanResult r = plan(w, req);
  ASSERT_EQ(r.status, PlanStatus::kExact) << r.message;
  // plan() checks each candidate against the footprint, the planner's own check against the radius kept
  // (footprint + f / 200): plan()'s route is the same or an earlier, tauter candidate.
  EXPECT_LE(r.length, path.length() + 1e-9);
  EXPECT_LE(path.length(), 1.01 * r.length);
  EXPECT_GT(s.planner->stats().expanded, 0u);
}

TEST(HerdShortestPlanner, RepeatedSolveAndClear) {
  const AnalyticWorld w = disc_room();
  Problem s = make(w);
  ASSERT_EQ(s.ss->solve(1.0), ob::PlannerStatus::EXACT_SOLUTION);
  const double first = path_length(*s.ss);
  // A second solve() on the same problem: the same answer, not an error.
  ASSERT_EQ(s.ss->solve(1.0), ob::PlannerStatus::EXACT_SOLUTION);
  EXPECT_NEAR(path_length(*s.ss), first, 1e-12);
  // clear() forgets the solution and the counters; the planner solves again afterwards.
  s.planner->clear();
  EXPECT_EQ(s.planner->stats().expanded, 0u);
  ob::PlannerData data(s.ss->getSpaceInformation());
  s.planner->getPlannerData(data);
  EXPECT_EQ(data.numVertices(), 0u);
  s.ss->clear();
  EXPECT_FALSE(s.ss->haveSolutionPath());
  ASSERT_EQ(s.ss->solve(1.0), ob::PlannerStatus::EXACT_SOLUTION);
  EXPECT_NEAR(path_length(*s.ss), first, 1e-12);
  // Its planner data is the route, start to goal.
  ob::PlannerData after(s.ss->getSpaceInformation());
  s.ss->getPlannerData(after);
  EXPECT_GE(after.numVertices(), 2u);
  EXPECT_EQ(after.numStartVertices(), 1u);
  EXPECT_EQ(after.numGoalVertices(), 1u);
}

TEST(HerdShortestPlanner, EarlyTerminationGivesNoSolutionAtOnce) {
  const AnalyticWorld w = disc_room();
  Problem s = make(w);
  // Fired before the first expansion: the search gives up at its first poll.
  const ob::PlannerStatus st = s.ss->solve(ob::PlannerTerminationCondition([] { return true; }));
  EXPECT_EQ(st, ob::PlannerStatus::TIMEOUT) << st.asString();
  EXPECT_FALSE(s.ss->haveSolutionPath());
  EXPECT_TRUE(s.planner->stats().stopped);
  EXPECT_LE(s.planner->stats().expanded, 1u);
  // Fired after some polls: still no partial route claimed as exact.
  int polls = 0;
  s.ss->clear();
  const ob::PlannerStatus later = s.ss->solve(ob::PlannerTerminationCondition([&polls] { return ++polls > 1; }));
  EXPECT_TRUE(later == ob::PlannerStatus::TIMEOUT || later == ob::PlannerStatus::EXACT_SOLUTION) << later.asString();
  if (later == ob::PlannerStatus::EXACT_SOLUTION) {
    EXPECT_TRUE(s.ss->getSolutionPath().check());
  }
}

TEST(HerdShortestPlanner, NoRouteIsAbortWithoutPath) {
  const AnalyticWorld w = walled_room();
  Problem s = make(w);
  const ob::PlannerStatus st = s.ss->solve(1.0);
  EXPECT_EQ(st, ob::PlannerStatus::ABORT) << st.asString();
  EXPECT_FALSE(st);  // PlannerStatus converts to false: no solution
  EXPECT_FALSE(s.ss->haveSolutionPath());
  EXPECT_FALSE(s.planner->stats().chain);
}

TEST(HerdShortestPlanner, InvalidStartIsReported) {
  const AnalyticWorld w = disc_room();
  Problem s = make(w, V(10, 5, 0), V(18, 5, 0));  // the start lies inside the disc
  const ob::PlannerStatus st = s.ss->solve(1.0);
  EXPECT_EQ(st, ob::PlannerStatus::INVALID_START) << st.asString();
  EXPECT_FALSE(s.ss->haveSolutionPath());
}

TEST(HerdShortestPlanner, RouteCheckDecides) {
  const AnalyticWorld w = disc_room();
  Problem s = make(w);
  int asked = 0;
  s.planner->set_route_check([&asked](const std::vector<Eigen::Vector3d>&) { return ++asked < 0; });
  EXPECT_EQ(s.ss->solve(1.0), ob::PlannerStatus::ABORT);
  EXPECT_GE(asked, 3) << "taut routes, the shortcut chain and the chain itself were offered";
  EXPECT_TRUE(s.planner->stats().chain);
}

TEST(HerdShortestPlanner, NeedsHerdsValidityChecker) {
  auto space = std::make_shared<ob::RealVectorStateSpace>(2);
  space->setBounds(0.0, 10.0);
  og::SimpleSetup ss(space);
  ss.setStateValidityChecker([](const ob::State*) { return true; });
  ob::ScopedState<> a(space), b(space);
  a[0] = a[1] = 1.0;
  b[0] = b[1] = 9.0;
  ss.setStartAndGoalStates(a, b);
  ss.setPlanner(std::make_shared<HerdShortest>(ss.getSpaceInformation()));
  EXPECT_THROW(ss.setup(), ompl::Exception);
}

TEST(HerdShortestPlanner, SelectableByName) {
  const AnalyticWorld w = disc_room();
  PlanRequest req;
  req.start = V(2, 5, 0);
  req.goal = V(18, 5, 0);
  req.footprint_radius = kFootprint;
  req.params.shortest = false;
  req.params.algorithm = "HerdShortest";
  const PlanResult r = plan(w, req);
  ASSERT_EQ(r.status, PlanStatus::kExact) << r.message;
  EXPECT_EQ(r.algorithm, "HerdShortest");
  EXPECT_EQ(r.ompl_solves, 1u);
}

TEST(HerdShortestPlanner, CancelFlagStopsThePlan) {
  const AnalyticWorld w = disc_room();
  const std::atomic<bool> cancel{true};
  PlanRequest req;
  req.start = V(2, 5, 0);
  req.goal = V(18, 5, 0);
  req.footprint_radius = kFootprint;
  req.cancel = &cancel;
  EXPECT_EQ(plan(w, req).reason, "cancelled");
  req.params.shortest = false;
  req.params.algorithm = "RRTstar";
  req.params.time_limit = 1000.0;  // would run for ever without the flag
  const PlanResult r = plan(w, req);
  EXPECT_EQ(r.status, PlanStatus::kFailed);
  EXPECT_EQ(r.reason, "cancelled") << r.message;
}

}  // namespace
}  // namespace herd::planning
