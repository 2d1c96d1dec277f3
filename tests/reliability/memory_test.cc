// Memory that stays flat over long runs (docs/reliability.md): planning hundreds of times in one process, with
// every planner herd offers, must not grow the resident memory beyond a small bound. (Under AddressSanitizer the
// resident size means nothing; LeakSanitizer checks the same at exit there.) Calibration: with OMPL 1.5.2's leaks
// in SORRT* and LazyPRM* (planning/internal/ompl_problem.cc) these 330 plans grew it by 4.1 MB; without, < 0.1 MB.
#include <gtest/gtest.h>

#include <malloc.h>
#include <unistd.h>

#include <fstream>
#include <memory>
#include <string>

#include "herd/maps/world.h"
#include "herd/planning/planner.h"

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define HERD_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define HERD_SANITIZED 1
#endif
#endif

namespace herd::reliability_test {
namespace {

// Anonymous resident memory [bytes] (RssAnon: the heap and stacks, not the pages of the binary and its libraries,
// which the kernel may drop and fault back in when other processes need memory: a total-RSS version of this test
// saw 4 MB of "growth" in two full-suite runs and none alone), after giving freed heap back to the system.
double resident_bytes() {
  ::malloc_trim(0);
  std::ifstream status("/proc/self/status");
  std::string key;
  double kb = 0.0;
  while (status >> key) {
    if (key == "RssAnon:") {
      status >> kb;
      break;
    }
    status.ignore(1 << 16, '\n');
  }
  return kb * 1024.0;
}

planning::PlanRequest depot_request(const std::string& planner, std::uint64_t seed) {
  planning::PlanRequest r;
  r.start = Eigen::Vector3d(3.0, 3.0, 0.0);
  r.goal = Eigen::Vector3d(27.0, 12.0, 0.0);
  r.footprint_radius = 0.6;
  r.params.shortest = false;  // OMPL every time: the near-shortest route allocates nothing of OMPL's
  r.params.algorithm = planner;
  r.params.seed = seed;
  r.params.iterations = 2000;
  r.params.time_limit = 2.0;
  return r;
}

TEST(Memory, PlanningHundredsOfTimesKeepsResidentMemoryFlat) {
#ifdef HERD_SANITIZED
  GTEST_SKIP() << "resident memory is meaningless under a sanitizer (LeakSanitizer checks leaks there)";
#endif
  const auto world = maps::World::load(std::string(HERD_DATA_DIR) + "/maps/depot.yaml");
  const std::vector<std::string> planners = planning::planner_names();
  std::uint64_t seed = 1;
  for (int warm = 0; warm < 3; ++warm)  // caches, OMPL's singletons, the allocator's arenas
    for (const auto& p : planners) (void)planning::plan(*world, depot_request(p, seed++));
  const double before = resident_bytes();
  int plans = 0;
  for (int round = 0; round < 30; ++round)
    for (const auto& p : planners) {
      const planning::PlanResult r = planning::plan(*world, depot_request(p, seed++));
      ASSERT_NE(r.status, planning::PlanStatus::kFailed) << p << ": " << r.message;
      ++plans;
    }
  const double grown = resident_bytes() - before;
  RecordProperty("plans", plans);
  RecordProperty("resident_growth_kB", static_cast<int>(grown / 1024));
  EXPECT_LT(grown, 1024.0 * 1024.0) << plans << " plans grew the resident memory by " << grown / 1024 << " kB";
}

}  // namespace
}  // namespace herd::reliability_test
