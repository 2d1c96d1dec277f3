// The OMPL plugin (libherd_ompl.so): OmplBackend over ompl_problem.{h,cc}. Built as a CMake MODULE and loaded by
// ompl_loader.cc the first time a plan falls back to OMPL or a benchmark runs.
#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <mutex>
#include <stdexcept>

#include <ompl/tools/benchmark/Benchmark.h>

#include "planning/internal/herd_shortest.h"
#include "herd/core/error.h"
#include "planning/internal/ompl_backend.h"
#include "planning/internal/ompl_problem.h"

namespace herd::planning::internal {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

std::shared_ptr<Clearance> clearance_of(const OmplQuery& q) {
  auto c = std::make_shared<Clearance>();
  c->world = q.world;
  c->dimension = q.dimension;
  c->radius = q.radius;
  c->step = q.step;
  c->lipschitz = q.lipschitz;
  c->footprint = q.footprint;
  return c;
}

bool is_herd_shortest(const std::string& name) { return name == "HerdShortest"; }

// OMPL's seed generator is process-wide (ompl::RNG::setSeed): from a session's seeding until its last RNG is made
// no other session may seed or draw from it. So seeding with setup, and the sampling planners' solve, run one at
// a time under this lock; HerdShortest's solve makes no RNG (a grid search) and runs without it.
std::mutex& seed_mutex() {
  static std::mutex m;
  return m;
}

class Session final : public OmplSession {
 public:
  explicit Session(const OmplQuery& q) : q_(q), c_(clearance_of(q)) {
    const std::lock_guard<std::mutex> lock(seed_mutex());
    seed_ompl(q.seed);
    ss_ = make_setup(c_, weighs_clearance(q.algorithm) ? q.clearance_weight : 0.0, q.start, q.goal);
    ob::PlannerPtr planner = make_planner(q.algorithm, ss_->getSpaceInformation());
    if (auto* hs = dynamic_cast<HerdShortest*>(planner.get())) {
      hs->set_grid(q.grid);
      if (q.route_check) hs->set_route_check(q.route_check);
    }
    ss_->setPlanner(planner);
    ss_->setup();
  }

  OmplSolution solve() override {
    if (is_herd_shortest(q_.algorithm)) return solve_unlocked();
    const std::lock_guard<std::mutex> lock(seed_mutex());
    OmplSolution out = solve_unlocked();
    // The simplifier of a later simplify() call (the grid fallback), made now: no RNG is made in between, so it
    // draws the seed it drew when made at that call, and the call needs no lock.
    later_ = make_simplifier(ss_->getSpaceInformation(), ss_->getProblemDefinition());
    return out;
  }

  std::vector<Eigen::Vector3d> simplify(const std::vector<Eigen::Vector3d>& points) override {
    std::unique_ptr<og::PathSimplifier> ps = std::move(later_);  // one use: a second call makes a fresh one
    if (!ps) {
      const std::lock_guard<std::mutex> lock(seed_mutex());
      ps = make_simplifier(ss_->getSpaceInformation(), ss_->getProblemDefinition());
    }
    return simplify_with(*ps, points);
  }

 private:
  OmplSolution solve_unlocked() {
    // Without a time limit: a condition that never fires by itself (the cancel flag below can still end it).
    ob::PlannerTerminationCondition ptc =
        q_.timed ? ob::timedPlannerTerminationCondition(q_.time_limit) : ob::PlannerTerminationCondition([] { return false; });
    if (q_.cancel != nullptr) {
      const std::atomic<bool>* flag = q_.cancel;
      ptc = ob::plannerOrTerminationCondition(ptc, ob::PlannerTerminationCondition([flag] { return flag->load(); }));
    }
    if (q_.iterations > 0) {
      auto count = std::make_shared<std::atomic<std::uint64_t>>(0);
      const std::uint64_t n = q_.iterations;
      ptc = ob::plannerOrTerminationCondition(
          ptc, ob::PlannerTerminationCondition([count, n] { return count->fetch_add(1) + 1 > n; }));
    }
    OmplSolution out;
    const auto t0 = std::chrono::steady_clock::now();
    const ob::PlannerStatus status = ss_->solve(ptc);
    out.solve_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    out.checks = c_->checks.load();
    out.status = status.asString();
    out.cancelled = q_.cancel != nullptr && q_.cancel->load();
    if (const auto* hs = dynamic_cast<const HerdShortest*>(ss_->getPlanner().get())) {
      out.cells_expanded = hs->stats().expanded;
      out.proven_none = hs->stats().proven_none;
      out.chain = hs->stats().chain;
      out.search_time = hs->stats().search;
      out.improve_time = hs->stats().improve;
    }
    out.exact = status == ob::PlannerStatus::EXACT_SOLUTION && ss_->haveExactSolutionPath();
    out.have_path = ss_->haveSolutionPath();
    if (!out.have_path) return out;
    out.raw = to_points(ss_->getSolutionPath(), q_.dimension);
    out.raw.front() = q_.start;
    if (!out.exact) return out;
    out.raw.back() = q_.goal;
    if (q_.simplify && !is_herd_shortest(q_.algorithm)) {
      out.smooth = simplify_with(*make_simplifier(ss_->getSpaceInformation(), ss_->getProblemDefinition()), out.raw);
    }
    return out;
  }

  std::vector<Eigen::Vector3d> simplify_with(og::PathSimplifier& ps, const std::vector<Eigen::Vector3d>& points) {
    og::PathGeometric path = to_path(ss_->getSpaceInformation(), points);
    internal::simplify(ps, path);
    std::vector<Eigen::Vector3d> pts = to_points(path, q_.dimension);
    pts.front() = q_.start;
    pts.back() = q_.goal;
    return pts;
  }

  OmplQuery q_;
  std::shared_ptr<Clearance> c_;
  std::unique_ptr<og::SimpleSetup> ss_;
  std::unique_ptr<og::PathSimplifier> later_;  // for simplify() after solve() [sampling planners]
};

class Backend final : public OmplBackend {
 public:
  std::unique_ptr<OmplSession> session(const OmplQuery& q) const override { return std::make_unique<Session>(q); }
  std::vector<std::string> planners() const override { return known_planners(); }
  void benchmark(const OmplBenchmark& b) const override;
};

void Backend::benchmark(const OmplBenchmark& b) const {
  const OmplQuery& q = b.query;
  const std::lock_guard<std::mutex> lock(seed_mutex());
  auto c = clearance_of(q);
  seed_ompl(q.seed);
  auto ss = make_setup(c, q.clearance_weight, q.start, q.goal);
  const ob::SpaceInformationPtr si = ss->getSpaceInformation();
  ompl::tools::Benchmark bench(*ss, "herd");
  bench.addExperimentParameter("footprint_radius", "REAL", std::to_string(b.footprint));
  bench.addExperimentParameter("clearance_weight", "REAL", std::to_string(q.clearance_weight));
  bench.addExperimentParameter("map_resolution", "REAL", std::to_string(q.world->resolution()));
  for (const auto& p : b.planners) bench.addPlanner(make_planner(p, si));
  // One objective for every planner: BIT* (OMPL name kBITstar) gets it without the clearance term, as in plan()
  // (weighs_clearance()). ABIT* keeps it: with length only, OMPL 1.5.2's ABIT* crashed (SIGSEGV) on a second
  // run after clear() in the benchmark; with it, it finds no solution (docs/planning.md).
  auto* objective = dynamic_cast<LengthClearanceObjective*>(ss->getOptimizationObjective().get());
  bench.setPreRunEvent([objective, w = q.clearance_weight](const ob::PlannerPtr& planner) {
    if (objective) objective->set_weight(planner->getName() == "kBITstar" ? 0.0 : w);
  });
  bench.setPostRunEvent([&](const ob::PlannerPtr&, ompl::tools::Benchmark::RunProperties& run) {
    const auto& pdef = ss->getProblemDefinition();
    double min_clearance = std::nan("");
    if (pdef->hasSolution()) {
      auto path = std::dynamic_pointer_cast<og::PathGeometric>(pdef->getSolutionPath());
      if (path) min_clearance = b.route_min_clearance(to_points(*path, q.dimension));
    }
    run["route min clearance REAL"] = std::to_string(min_clearance);
  });
  ompl::tools::Benchmark::Request req(q.time_limit, 4096.0, static_cast<unsigned int>(b.runs), 0.05,
                                      /*displayProgress=*/false, /*saveConsoleOutput=*/false, /*simplify=*/true);
  bench.benchmark(req);
  if (!bench.saveResultsToFile(b.log_path.c_str())) throw EnvironmentError(b.log_path, "cannot write the benchmark log");
}

}  // namespace
}  // namespace herd::planning::internal

extern "C" const herd::planning::internal::OmplBackend* herd_ompl_backend() {
  static const herd::planning::internal::Backend backend;
  return &backend;
}
