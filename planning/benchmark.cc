// benchmark_planners(): OMPL's own benchmark tooling over the planning problem of plan().
#include <cmath>
#include <fstream>
#include <mutex>
#include <stdexcept>
#include <string>

#include <ompl/tools/benchmark/Benchmark.h>

#include "herd/planning/internal/ompl_problem.h"
#include "herd/planning/internal/route.h"
#include "herd/planning/planner.h"

namespace herd::planning {

namespace ob = ompl::base;
namespace og = ompl::geometric;

std::mutex& planning_mutex_for_benchmark();

void benchmark_planners(const maps::World& world, const PlanRequest& request, const std::vector<std::string>& planners,
                        int runs, double time_limit, const std::string& log_path) {
  validate(request.params);
  if (planners.empty()) throw std::invalid_argument("benchmark: the list of planners is empty");
  for (const auto& p : planners) {
    PlannerParams check = request.params;
    check.algorithm = p;
    validate(check);  // throws naming the allowed planners
  }
  if (runs < 1) throw std::invalid_argument("benchmark: runs = " + std::to_string(runs) + " must be >= 1");
  if (!(std::isfinite(time_limit) && time_limit > 0.0)) {
    throw std::invalid_argument("benchmark: time_limit = " + std::to_string(time_limit) + " s must be > 0");
  }
  const double f = request.footprint_radius;
  if (!(std::isfinite(f) && f > 0.0)) throw std::invalid_argument("benchmark: footprint_radius must be > 0");
  {
    std::ofstream probe(log_path, std::ios::app);
    if (!probe) throw std::runtime_error("benchmark: cannot write " + log_path);
  }

  std::lock_guard<std::mutex> lock(planning_mutex_for_benchmark());
  const int dim = world.dimension();
  Eigen::Vector3d start = request.start, goal = request.goal;
  if (dim == 2) start.z() = goal.z() = 0.0;

  auto c = std::make_shared<internal::Clearance>();
  c->world = &world;
  c->dimension = dim;
  const double pad = request.params.discretization_margin.value_or(
      world.resolution() > 0.0 ? world.resolution() / 4.0 : f / 200.0);
  c->radius = f + std::max(0.0, pad);
  c->step = request.params.check_resolution > 0.0
                ? request.params.check_resolution
                : (world.resolution() > 0.0 ? world.resolution() / 2.0 : f / 20.0);
  c->lipschitz = std::sqrt(static_cast<double>(dim));

  internal::seed_ompl(request.params.seed);
  auto ss = internal::make_setup(c, request.params.clearance_weight, start, goal);
  const ob::SpaceInformationPtr si = ss->getSpaceInformation();
  ompl::tools::Benchmark bench(*ss, "herd");
  bench.addExperimentParameter("footprint_radius", "REAL", std::to_string(f));
  bench.addExperimentParameter("clearance_weight", "REAL", std::to_string(request.params.clearance_weight));
  bench.addExperimentParameter("map_resolution", "REAL", std::to_string(world.resolution()));
  for (const auto& p : planners) bench.addPlanner(internal::make_planner(p, si));
  // Per run: the clearance of the solution as the facade measures it (fast field, every resolution / 4).
  const double step = world.resolution() > 0.0 ? world.resolution() / 4.0 : c->step / 2.0;
  bench.setPostRunEvent([&](const ob::PlannerPtr&, ompl::tools::Benchmark::RunProperties& run) {
    const auto& pdef = ss->getProblemDefinition();
    double min_clearance = std::nan("");
    if (pdef->hasSolution()) {
      auto path = std::dynamic_pointer_cast<og::PathGeometric>(pdef->getSolutionPath());
      if (path) {
        min_clearance = internal::verify_route(world, internal::to_points(*path, dim), f, step, 0.0, 0).min_fast;
      }
    }
    run["route min clearance REAL"] = std::to_string(min_clearance);
  });
  ompl::tools::Benchmark::Request req(time_limit, 4096.0, static_cast<unsigned int>(runs), 0.05,
                                      /*displayProgress=*/false, /*saveConsoleOutput=*/false, /*simplify=*/true);
  bench.benchmark(req);
  if (!bench.saveResultsToFile(log_path.c_str())) throw std::runtime_error("benchmark: cannot write " + log_path);
}

}  // namespace herd::planning
