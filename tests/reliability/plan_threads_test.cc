// Concurrent plans (docs/planning.md "Planning from several threads"): only OMPL's seeding and the sampling
// planners' solve are serialised, so two threads planning different queries at once must return exactly the
// results they return one after the other. Label "threads": ThreadSanitizer runs this (scripts/test).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "herd/maps/world.h"
#include "herd/planning/planner.h"

namespace herd::reliability_test {
namespace {

using V = Eigen::Vector3d;

struct Query {
  const maps::World* world;
  planning::PlanRequest request;
};

planning::PlanRequest request(const V& start, const V& goal, double footprint) {
  planning::PlanRequest r;
  r.start = start;
  r.goal = goal;
  r.footprint_radius = footprint;
  r.params.time_limit = 60.0;  // a safety net only: the iteration caps below decide (slow sanitized builds too)
  return r;
}

// Sampling planners with fixed seeds and iteration caps (deterministic), the default near-shortest route and a
// refusal (the bottleneck analysis), on two maps.
std::vector<Query> queries(const maps::World& depot, const maps::World& warehouse) {
  std::vector<Query> out;
  const char* planners[] = {"RRTConnect", "RRTstar", "RRT", "BiTRRT"};  // single-threaded (PRM is not reproducible)
  std::uint64_t seed = 7;
  for (const char* p : planners) {
    for (const maps::World* w : {&depot, &warehouse}) {
      planning::PlanRequest r = w == &depot ? request(V(3, 3, 0), V(28, 13, 0), 1.0)
                                            : request(V(-12.4, -20, 0), V(10.4, 14, 0), 1.0);
      r.params.shortest = false;
      r.params.algorithm = p;
      r.params.seed = seed++;
      r.params.iterations = 1500;
      out.push_back({w, r});
    }
  }
  out.push_back({&depot, request(V(2.5, 12.5, 0), V(26.5, 9.0, 0), 1.0)});
  out.push_back({&warehouse, request(V(-5.8, -10.5, 0), V(2.0, 22.0, 0), 1.0)});
  planning::PlanRequest refused = request(V(-12.4, -20, 0), V(10.4, 14, 0), 1.6);  // passages about 2.4 m wide
  out.push_back({&warehouse, refused});
  planning::PlanRequest analysed = request(V(3, 3, 0), V(28, 13, 0), 0.8);
  analysed.params.analyze_on_success = true;
  out.push_back({&depot, analysed});
  return out;
}

bool same_number(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

// Every field of the result but the wall-clock times.
void expect_same(const planning::PlanResult& a, const planning::PlanResult& b, const std::string& what) {
  EXPECT_EQ(a.status, b.status) << what;
  EXPECT_EQ(a.reason, b.reason) << what;
  EXPECT_EQ(a.message, b.message) << what;
  EXPECT_EQ(a.algorithm, b.algorithm) << what;
  EXPECT_EQ(a.waypoints, b.waypoints) << what;
  EXPECT_TRUE(same_number(a.length, b.length)) << what << ": " << a.length << " vs " << b.length;
  EXPECT_TRUE(same_number(a.min_clearance, b.min_clearance)) << what;
  EXPECT_EQ(a.max_feasible_footprint, b.max_feasible_footprint) << what;
  EXPECT_EQ(a.bottleneck.has_value(), b.bottleneck.has_value()) << what;
  if (a.bottleneck && b.bottleneck) {
    EXPECT_EQ(*a.bottleneck, *b.bottleneck) << what;
  }
  EXPECT_EQ(a.start_clearance, b.start_clearance) << what;
  EXPECT_EQ(a.goal_clearance, b.goal_clearance) << what;
  EXPECT_EQ(a.validity_checks, b.validity_checks) << what;
  EXPECT_EQ(a.ompl_solves, b.ompl_solves) << what;
  EXPECT_EQ(a.cells_expanded, b.cells_expanded) << what;
}

TEST(PlanThreads, TwoThreadsPlanningAtOnceGiveTheRoutesOfOneAfterTheOther) {
  maps::LoadOptions obstacle;
  obstacle.unknown = maps::UnknownPolicy::kObstacle;
  const auto depot = maps::World::load(std::string(HERD_DATA_DIR) + "/maps/depot.yaml", obstacle);
  const auto warehouse = maps::World::load(std::string(HERD_DATA_DIR) + "/maps/warehouse.yaml", obstacle);
  const std::vector<Query> qs = queries(*depot, *warehouse);
  std::vector<planning::PlanResult> serial;
  for (const Query& q : qs) serial.push_back(planning::plan(*q.world, q.request));
  ASSERT_EQ(serial[0].status, planning::PlanStatus::kExact) << serial[0].message;
  ASSERT_EQ(serial[qs.size() - 2].reason, "narrow_passage") << serial[qs.size() - 2].message;

  // Thread 0 plans the queries in order, thread 1 in reverse: different queries overlap, sampling planners
  // with the near-shortest route and the analysis included.
  std::vector<planning::PlanResult> got[2];
  auto run = [&](int t) {
    for (std::size_t k = 0; k < qs.size(); ++k) {
      const Query& q = qs[t == 0 ? k : qs.size() - 1 - k];
      got[t].push_back(planning::plan(*q.world, q.request));
    }
  };
  std::thread a(run, 0), b(run, 1);
  a.join();
  b.join();
  for (std::size_t k = 0; k < qs.size(); ++k) {
    const std::string name = "query " + std::to_string(k) + " (" + qs[k].request.params.algorithm +
                             (qs[k].request.params.shortest ? ", shortest)" : ")");
    expect_same(serial[k], got[0][k], name + ", thread 0");
    expect_same(serial[k], got[1][qs.size() - 1 - k], name + ", thread 1");
  }
}

}  // namespace
}  // namespace herd::reliability_test
