#include "herd/planning/planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <limits>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <utility>

#include "herd/core/error.h"
#include "herd/planning/internal/clearance_grid.h"
#include "herd/planning/internal/ompl_backend.h"
#include "herd/planning/internal/route.h"
#include "herd/planning/internal/shortest.h"

namespace herd::planning {

namespace {

std::mutex& planning_mutex() {
  static std::mutex m;
  return m;
}

std::string format(const char* fmt, ...) {
  char buf[512];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, args);
  va_end(args);
  return buf;
}

std::string point_str(const Eigen::Vector3d& p, int dim) {
  return dim == 3 ? format("(%.2f, %.2f, %.2f)", p.x(), p.y(), p.z()) : format("(%.2f, %.2f)", p.x(), p.y());
}

//! Bad request: InputError naming the request `key` (e.g. "planner.time_limit") and the rule with the value.
void require(bool ok, const char* key, const std::string& rule) {
  if (!ok) throw InputError("", key, rule);
}

bool finite(const Eigen::Vector3d& p) { return p.allFinite(); }

bool inside(const maps::Bounds& b, const Eigen::Vector3d& p, int dim) {
  for (int a = 0; a < dim; ++a) {
    if (!(p[a] >= b.min[a] && p[a] <= b.max[a])) return false;
  }
  return true;
}

double auto_margin(const maps::World& world, double footprint) {
  return world.resolution() > 0.0 ? world.resolution() / 4.0 : footprint / 200.0;
}

// Cell edge of the analysis grid: the map resolution, or a fortieth of the footprint on exact worlds.
double analysis_cell(const maps::World& world, double footprint) {
  return world.resolution() > 0.0 ? world.resolution() : std::max(footprint / 40.0, 1e-3);
}

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The largest footprint whose planner radius (footprint + auto margin, the margin shrunk to the room at start and
// goal) is at most `value`, the widest route's bottleneck: exactly the footprints for which the shortest-route
// search finds a chain of cells (it searches with that radius and the same cells and links).
double largest_footprint(const maps::World& world, double value, double room, const Eigen::Vector3d& start,
                         const Eigen::Vector3d& goal) {
  if (value >= static_cast<double>(static_cast<float>(room))) {
    // The start or goal itself limits: its clearance, by the exact geometry too (which verification applies).
    if (world.resolution() <= 0.0) return room;
    // (Less a hair: the exact check counts touching as a collision.)
    const double c = std::min({room, world.clearance_exact(start), world.clearance_exact(goal)});
    return std::max(0.0, c - 1e-9 * std::max(1.0, c));
  }
  const double f = world.resolution() > 0.0 ? value - world.resolution() / 4.0 : value / (1.0 + 1.0 / 200.0);
  return std::max(0.0, f);
}

// The maximin analysis: fills max_feasible_footprint and bottleneck.
internal::Bottleneck analyse(const maps::World& world, const internal::ClearanceGrid& grid, PlanResult& r,
                             const Eigen::Vector3d& start, const Eigen::Vector3d& goal) {
  const internal::Bottleneck b = internal::widest_route(grid, start, goal, r.start_clearance, r.goal_clearance);
  r.max_feasible_footprint =
      b.connected ? largest_footprint(world, b.value, std::min(r.start_clearance, r.goal_clearance), start, goal)
                  : 0.0;
  r.bottleneck = b.where;
  return b;
}

void fail(PlanResult& r, std::string reason, std::string message) {
  r.status = PlanStatus::kFailed;
  r.reason = std::move(reason);
  r.message = std::move(message);
  r.waypoints.clear();
  r.length = 0.0;
  r.min_clearance = std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

// Shared with benchmark.cc: OMPL's seeding is process-global, so queries run one at a time.
std::mutex& planning_mutex_for_benchmark() { return planning_mutex(); }

double footprint_radius(const FootprintParams& p) {
  auto check = [](double v, const char* name) {
    require(std::isfinite(v) && v >= 0.0, name, format("must be finite and >= 0, got %g m", v));
  };
  check(p.control_radius, "footprint.control_radius");
  check(p.herder_body_radius, "footprint.herder_body_radius");
  check(p.margin, "footprint.margin");
  check(p.offset, "footprint.offset");
  check(p.offset_factor, "footprint.offset_factor");
  check(p.tracking, "footprint.tracking");
  return p.control_radius + p.herder_body_radius + p.margin + p.offset_factor * p.offset + p.tracking;
}

void validate(const PlannerParams& p) {
  bool known = false;
  for (const auto& n : internal::planner_names_list()) known = known || n == p.algorithm;
  if (!known) {
    std::string allowed;
    for (const auto& n : internal::planner_names_list()) allowed += (allowed.empty() ? "" : ", ") + n;
    throw InputError("", "planner.algorithm", "unknown planner \"" + p.algorithm + "\"; allowed: " + allowed);
  }
  require(std::isfinite(p.time_limit) && p.time_limit > 0.0, "planner.time_limit",
          format("must be finite and > 0, got %g s", p.time_limit));
  require(std::isfinite(p.clearance_weight) && p.clearance_weight >= 0.0, "planner.clearance_weight",
          format("must be finite and >= 0, got %g", p.clearance_weight));
  require(std::isfinite(p.waypoint_spacing) && p.waypoint_spacing > 0.0, "planner.waypoint_spacing",
          format("must be finite and > 0, got %g m", p.waypoint_spacing));
  require(std::isfinite(p.check_resolution) && p.check_resolution >= 0.0, "planner.check_resolution",
          format("must be finite and >= 0 (0 = auto), got %g m", p.check_resolution));
  if (p.discretization_margin) {
    require(std::isfinite(*p.discretization_margin) && *p.discretization_margin >= 0.0,
            "planner.discretization_margin", format("must be finite and >= 0, got %g m", *p.discretization_margin));
  }
}

std::string to_string(PlanStatus status) {
  switch (status) {
    case PlanStatus::kExact: return "exact";
    case PlanStatus::kApproximate: return "approximate";
    case PlanStatus::kFailed: return "failed";
  }
  return "failed";
}

std::vector<std::string> planner_names() { return internal::planner_names_list(); }

// One pipeline over shared state (the OMPL setup, the clearance grid, the route verifier and the result being
// filled): endpoint checks, the OMPL solve with smoothing and verification, the grid fallback, the failure
// diagnosis. Its stages are marked by comments; as separate functions they would pass a dozen values around.
PlanResult plan(const maps::World& world, const PlanRequest& request) {
  const auto t0 = Clock::now();
  const PlannerParams& params = request.params;
  validate(params);
  const double f = request.footprint_radius;
  require(std::isfinite(f) && f > 0.0, "footprint_radius", format("must be finite and > 0, got %g m", f));
  require(finite(request.start), "start", "position must be finite");
  require(finite(request.goal), "goal", "position must be finite");

  const int dim = world.dimension();
  Eigen::Vector3d start = request.start, goal = request.goal;
  if (dim == 2) start.z() = goal.z() = 0.0;

  PlanResult r;
  r.algorithm = params.algorithm;
  r.footprint_radius = f;
  r.min_clearance = std::numeric_limits<double>::quiet_NaN();

  std::lock_guard<std::mutex> lock(planning_mutex());
  auto finish = [&](PlanResult& res) -> PlanResult {
    res.planning_time = seconds_since(t0);
    return std::move(res);
  };

  const maps::Bounds bounds = world.bounds();
  if (!inside(bounds, start, dim)) {
    fail(r, "start_outside_map",
         "start " + point_str(start, dim) + " lies outside the map bounds " + point_str(bounds.min, dim) + " .. " +
             point_str(bounds.max, dim));
    return finish(r);
  }
  if (!inside(bounds, goal, dim)) {
    fail(r, "goal_outside_map",
         "goal " + point_str(goal, dim) + " lies outside the map bounds " + point_str(bounds.min, dim) + " .. " +
             point_str(bounds.max, dim));
    return finish(r);
  }
  r.start_clearance = world.clearance(start);
  r.goal_clearance = world.clearance(goal);

  internal::ClearanceGrid grid(world, analysis_cell(world, f));
  auto feasible_str = [&] {
    return *r.max_feasible_footprint > 0.0
               ? format("the largest footprint with a route is %.2f m", *r.max_feasible_footprint)
               : std::string("no footprint has a route");
  };
  // The fast field can be optimistic by its interpolation error: an endpoint that fits by the field but not by
  // the exact geometry cannot start or end a verified route (its vertex check would refuse every one), so it is
  // blocked too, with its exact clearance.
  const double field_error =
      world.resolution() > 0.0 ? world.resolution() * std::sqrt(static_cast<double>(dim)) / 2.0 : 0.0;
  auto exact_short = [&](const Eigen::Vector3d& p, double fast, double* c) {
    if (fast < f || fast - f >= field_error || !world.collides_exact(p, f)) return false;
    *c = world.clearance_exact(p);
    return true;
  };
  double start_exact = r.start_clearance, goal_exact = r.goal_clearance;
  const bool start_short = r.start_clearance < f || exact_short(start, r.start_clearance, &start_exact);
  const bool goal_short = !start_short && (r.goal_clearance < f || exact_short(goal, r.goal_clearance, &goal_exact));
  if (start_short || goal_short) {
    const bool at_start = start_short;
    const double c = at_start ? std::min(r.start_clearance, start_exact) : std::min(r.goal_clearance, goal_exact);
    if (std::min(r.start_clearance, r.goal_clearance) > 0.0) {
      analyse(world, grid, r, start, goal);
    } else {
      r.max_feasible_footprint = 0.0;  // a point inside an obstacle has no route at any footprint
    }
    const std::string where = at_start ? "start " + point_str(start, dim) : "goal " + point_str(goal, dim);
    const std::string how = c < 0.0 ? format("lies %.2f m inside an obstacle", -c)
                                    : format("has clearance %.2f m", c);
    fail(r, at_start ? "start_blocked" : "goal_blocked",
         where + " " + how + " but the footprint needs " + format("%.2f m (short by %.2f m); ", f, f - c) +
             feasible_str());
    return finish(r);
  }

  // The radius the planner keeps: the footprint plus a margin for the field's discretisation, shrunk if the
  // start or goal themselves have less room than that.
  double pad = params.discretization_margin.value_or(auto_margin(world, f));
  pad = std::clamp(pad, 0.0, std::min(r.start_clearance, r.goal_clearance) - f);
  internal::OmplQuery query;  // also the checkers' radius and step for the shortest-route search
  query.world = &world;
  query.dimension = dim;
  query.radius = f + pad;
  query.step = params.check_resolution > 0.0 ? params.check_resolution
                                             : (world.resolution() > 0.0 ? world.resolution() / 2.0 : f / 20.0);
  query.lipschitz = std::sqrt(static_cast<double>(dim));
  query.clearance_weight = params.clearance_weight;
  query.algorithm = params.algorithm;
  query.seed = params.seed;
  query.time_limit = params.time_limit;
  query.iterations = params.iterations;
  query.simplify = params.simplify;
  query.start = start;
  query.goal = goal;
  query.cancel = request.cancel;
  const double verify_step = world.resolution() > 0.0 ? world.resolution() / 4.0 : query.step / 2.0;
  const double band = world.resolution() > 0.0 ? 2.0 * world.resolution() : 0.05 * f;
  constexpr std::size_t kMaxExact = 2000;

  // Verifies a route and, when it is clear, makes it the result.
  auto accept = [&](std::vector<Eigen::Vector3d> route, PlanStatus st) {
    const auto t_verify = Clock::now();
    route = internal::dedupe(route, 1e-9);
    if (route.size() < 2) route = {start, goal};
    const internal::RouteCheck check = internal::verify_route(world, route, f, verify_step, band, kMaxExact);
    r.timing.verify += seconds_since(t_verify);
    if (!check.clear) return false;
    r.status = st;
    r.waypoints = internal::emit_waypoints(route, params.waypoint_spacing);
    r.length = internal::polyline_length(route);
    r.min_clearance = check.min_clearance;
    return true;
  };
  // The bottleneck analysis, run at most once per call.
  std::optional<internal::Bottleneck> bottleneck;
  auto analysis = [&]() -> const internal::Bottleneck& {
    if (!bottleneck) {
      const auto t_analysis = Clock::now();
      bottleneck = analyse(world, grid, r, start, goal);
      r.timing.analysis += seconds_since(t_analysis);
    }
    return *bottleneck;
  };
  auto succeed = [&]() -> PlanResult {
    if (params.analyze_on_success) {
      analysis();
      // The route just verified has this footprint, whatever the grid's sampling says.
      r.max_feasible_footprint = std::max(*r.max_feasible_footprint, f);
    }
    return finish(r);
  };

  // Near-shortest route: the HerdShortest planner (internal/herd_shortest.h) on the same OMPL problem, with the
  // route verification above as its check on each candidate and this call's grid. When no chain fits, the
  // bottleneck analysis below decides whether any route can exist before another planner spends its time limit.
  bool infeasible = false;
  if (params.shortest) {
    internal::OmplQuery hs = query;
    hs.algorithm = "HerdShortest";
    hs.footprint = f;
    hs.timed = false;  // bounded by its grid; the cancel flag still ends it
    hs.grid = &grid;
    hs.route_check = [&](const std::vector<Eigen::Vector3d>& route) { return accept(route, PlanStatus::kExact); };
    const double verify_before = r.timing.verify;
    const auto t_hs = Clock::now();
    const internal::OmplSolution sol = internal::ompl_backend().session(hs)->solve();
    r.cells_expanded = sol.cells_expanded;
    r.timing.search = sol.search_time;
    r.timing.improve = seconds_since(t_hs) - sol.search_time - (r.timing.verify - verify_before);
    if (sol.cancelled) {  // an interrupted plan is no plan, whatever the planner had found by then
      fail(r, "cancelled", "planning was cancelled (interrupt)");
      return finish(r);
    }
    if (sol.exact) {
      r.algorithm = "HerdShortest";  // the OMPL planner that found it (planning/internal/herd_shortest.h)
      return succeed();
    }
    // No chain of cells fits (the search's goal-side flood or its exhaustion proved it): the widest route has
    // a smaller bottleneck, so no OMPL solve can find a route either.
    infeasible = !sol.chain;
  }

  std::vector<Eigen::Vector3d> partial;  // OMPL's approximate route, if verified later
  if (!infeasible) {
    const auto t_ompl = Clock::now();
    const double verify_before = r.timing.verify;
    const std::unique_ptr<internal::OmplSession> session = internal::ompl_backend().session(query);
    const internal::OmplSolution sol = session->solve();
    r.solve_time = sol.solve_time;
    r.ompl_solves = 1;
    r.validity_checks = sol.checks;
    auto ompl_time = [&] { r.timing.solve = seconds_since(t_ompl) - (r.timing.verify - verify_before); };
    if (sol.cancelled) {  // an interrupted plan is no plan, whatever the planner had found by then
      ompl_time();
      fail(r, "cancelled", params.algorithm + " was cancelled (interrupt)");
      return finish(r);
    }
    // Smoothing can graze an obstacle between its checks: then the unsmoothed route.
    const bool done = sol.exact && ((!sol.smooth.empty() && accept(sol.smooth, PlanStatus::kExact)) ||
                                    accept(sol.raw, PlanStatus::kExact));
    if (sol.have_path && !sol.exact) partial = sol.raw;
    if (done) {
      ompl_time();
      return succeed();
    }

    // No verified exact route from OMPL: ask the distance field whether one exists at all.
    const internal::Bottleneck& b = analysis();
    if (b.connected && b.value >= query.radius && params.grid_fallback) {
      if (auto route = internal::grid_route(grid, start, goal, query.radius)) {
        std::vector<Eigen::Vector3d> pts = params.simplify ? session->simplify(*route) : *route;
        pts.front() = start;
        pts.back() = goal;
        if (accept(pts, PlanStatus::kExact) || accept(*route, PlanStatus::kExact)) {
          r.algorithm = params.algorithm + "+grid";
          ompl_time();
          return finish(r);
        }
      }
    }
    ompl_time();
  }

  const internal::Bottleneck& b = analysis();
  if (!b.connected) {
    fail(r, "no_route",
         "start " + point_str(start, dim) + " and goal " + point_str(goal, dim) +
             " are not connected through free space at any footprint");
  } else if (infeasible || b.value < f + pad) {
    fail(r, "narrow_passage",
         std::string("the narrowest passage between start and goal, at ") + point_str(b.where, dim) +
             format(", leaves room for a footprint of at most %.2f m but %.2f m is needed: use a smaller ring or "
                    "fewer herders",
                    *r.max_feasible_footprint, f));
  } else {
    fail(r, "timeout",
         format("%s found no verified route in %.2f s although the distance field shows one for footprints up "
                "to %.2f m; raise planner.time_limit",
                params.algorithm.c_str(), r.solve_time, *r.max_feasible_footprint));
    if (!partial.empty() && accept(partial, PlanStatus::kApproximate)) {
      r.message += format("; returning a partial route that ends %.2f m from the goal",
                          (r.waypoints.back() - goal).norm());
    }
  }
  return finish(r);
}

}  // namespace herd::planning
