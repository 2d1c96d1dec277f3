// benchmark_planners(): OMPL's own benchmark tooling over the planning problem of plan(), run by the OMPL plugin.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <stdexcept>
#include <string>

#include "herd/core/error.h"
#include "planning/internal/ompl_backend.h"
#include "planning/internal/route.h"
#include "herd/planning/planner.h"

namespace herd::planning {

void benchmark_planners(const maps::World& world, const PlanRequest& request, const std::vector<std::string>& planners,
                        int runs, double time_limit, const std::string& log_path) {
  validate(request.params);
  if (planners.empty()) throw InputError("", "planners", "the list of planners is empty");
  for (const auto& p : planners) {
    PlannerParams check = request.params;
    check.algorithm = p;
    validate(check);  // throws naming the allowed planners
  }
  if (runs < 1) throw InputError("", "runs", "must be >= 1, got " + std::to_string(runs));
  if (!(std::isfinite(time_limit) && time_limit > 0.0)) {
    throw InputError("", "time_limit", "must be > 0, got " + std::to_string(time_limit) + " s");
  }
  const double f = request.footprint_radius;
  if (!(std::isfinite(f) && f > 0.0)) throw InputError("", "footprint_radius", "must be > 0");
  {
    std::ofstream probe(log_path, std::ios::app);
    if (!probe) throw EnvironmentError(log_path, "cannot write the benchmark log");
  }

  const int dim = world.dimension();
  Eigen::Vector3d start = request.start, goal = request.goal;
  if (dim == 2) start.z() = goal.z() = 0.0;

  internal::OmplBenchmark b;
  internal::OmplQuery& q = b.query;
  q.world = &world;
  q.dimension = dim;
  // The margin plan() keeps, shrunk (as there) to the room at start and goal, so that both stay valid states.
  const double pad = request.params.discretization_margin.value_or(
      world.resolution() > 0.0 ? world.resolution() / 4.0 : f / 200.0);
  const double room = std::min(world.clearance(start), world.clearance(goal)) - f;
  q.radius = f + std::max(0.0, std::min(pad, room));
  q.step = request.params.check_resolution > 0.0
               ? request.params.check_resolution
               : (world.resolution() > 0.0 ? world.resolution() / 2.0 : f / 20.0);
  q.lipschitz = std::sqrt(static_cast<double>(dim));
  q.clearance_weight = request.params.clearance_weight;
  q.seed = request.params.seed;
  q.time_limit = time_limit;
  q.start = start;
  q.goal = goal;
  q.footprint = f;  // HerdShortest's bend spacing, as in plan()
  b.planners = planners;
  b.runs = runs;
  b.footprint = f;
  b.log_path = log_path;
  // Per run: the clearance of the solution as the facade measures it (fast field, every resolution / 4).
  const double step = world.resolution() > 0.0 ? world.resolution() / 4.0 : q.step / 2.0;
  b.route_min_clearance = [&world, f, step](const std::vector<Eigen::Vector3d>& route) {
    return internal::verify_route(world, route, f, step, 0.0, 0).min_fast;
  };
  internal::ompl_backend().benchmark(b);
}

}  // namespace herd::planning
