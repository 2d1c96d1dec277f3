// Memory that stays flat over long runs (docs/reliability.md): planning hundreds of times in one process, with
// every planner herd offers, must not grow the resident memory beyond a small bound. (Under AddressSanitizer the
// resident size means nothing; LeakSanitizer checks the same at exit there.) Calibration: with OMPL 1.5.2's leaks
// in SORRT* and LazyPRM* (planning/internal/ompl_problem.cc) 330 plans grew it by 4.1 MB; without, < 0.1 MB.
#include <gtest/gtest.h>

#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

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
  ::mallopt(M_ARENA_MAX, 1);  // one malloc arena: a solve's thread that overlaps the next cannot open another
  const auto world = maps::World::load(std::string(HERD_DATA_DIR) + "/maps/depot.yaml");
  const std::vector<std::string> planners = planning::planner_names();
  std::uint64_t seed = 1;
  for (int warm = 0; warm < 3; ++warm)  // caches, OMPL's singletons, the allocator's arenas
    for (const auto& p : planners) (void)planning::plan(*world, depot_request(p, seed++));
  // Three blocks of 10 rounds: a leak grows every block (OMPL 1.5.2's SORRT* / LazyPRM* leaks: about 1.4 MB a
  // block); growth that does not repeat (4 MB over one or two blocks, seen in full-suite runs only) does not.
  std::vector<double> marks{resident_bytes()};
  int plans = 0;
  for (int block = 0; block < 3; ++block) {
    for (int round = 0; round < 10; ++round)
      for (const auto& p : planners) {
        const planning::PlanResult r = planning::plan(*world, depot_request(p, seed++));
        ASSERT_NE(r.status, planning::PlanStatus::kFailed) << p << ": " << r.message;
        ++plans;
      }
    marks.push_back(resident_bytes());
  }
  std::vector<double> grown;
  for (std::size_t k = 1; k < marks.size(); ++k) grown.push_back(marks[k] - marks[k - 1]);
  std::sort(grown.begin(), grown.end());
  RecordProperty("plans", plans);
  RecordProperty("resident_growth_kB", static_cast<int>((marks.back() - marks.front()) / 1024));
  // A leak grows every block, so the smallest block must stay flat (one-time growth measured in full-suite runs
  // on a clean clone: -12, 876 and 3,228 kB; a 12 kB-per-plan leak: about 1,550 kB in each block).
  EXPECT_LT(grown[0], 512.0 * 1024.0) << plans << " plans: the blocks grew the resident memory by " << grown[0] / 1024
                                      << ", " << grown[1] / 1024 << " and " << grown[2] / 1024 << " kB";
}

}  // namespace
}  // namespace herd::reliability_test
