#include "herd/planning/planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <utility>

#include "herd/core/error.h"
#include "planning/internal/clearance_grid.h"
#include "planning/internal/ompl_backend.h"
#include "planning/internal/route.h"
#include "planning/internal/shortest.h"

namespace herd::planning {

namespace {

constexpr std::size_t kMaxExact = 2000;  // FCL checks of one route's verification, at most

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

namespace {

// What the stages of a plan leave: the result is final, no route can exist (no chain fits), or go on.
enum class Stage { kDone, kInfeasible, kOpen };

// One plan() call: the stages (endpoint checks, the near-shortest route, the sampling planner with the grid
// fallback, the failure diagnosis) as methods over its shared state (the grid, the query, the result).
class PlanCall {
 public:
  PlanCall(const maps::World& world, const PlanRequest& request, Clock::time_point t0)
      : world_(world), request_(request), params_(request.params), f_(request.footprint_radius), t0_(t0),
        dim_(world.dimension()), start_(request.start), goal_(request.goal) {
    if (dim_ == 2) start_.z() = goal_.z() = 0.0;
    r_.algorithm = params_.algorithm;
    r_.footprint_radius = f_;
    r_.min_clearance = std::numeric_limits<double>::quiet_NaN();
  }

  PlanResult run() {
    if (outside()) return finish();
    r_.start_clearance = world_.clearance(start_);
    r_.goal_clearance = world_.clearance(goal_);
    grid_.emplace(world_, analysis_cell(world_, f_));
    if (blocked()) return finish();
    set_query();
    const Stage shortest = params_.shortest ? shortest_route() : Stage::kOpen;
    if (shortest == Stage::kDone) return finish();
    if (shortest == Stage::kOpen && sampling_route() == Stage::kDone) return finish();
    diagnose(shortest == Stage::kInfeasible);
    return finish();
  }

 private:
  PlanResult finish() {
    r_.planning_time = seconds_since(t0_);
    return std::move(r_);
  }

  // Fails when the start or the goal lies outside the map bounds.
  bool outside() {
    const maps::Bounds bounds = world_.bounds();
    const std::string box = " lies outside the map bounds " + point_str(bounds.min, dim_) + " .. " +
                            point_str(bounds.max, dim_);
    if (!inside(bounds, start_, dim_)) {
      fail(r_, "start_outside_map", "start " + point_str(start_, dim_) + box);
      return true;
    }
    if (!inside(bounds, goal_, dim_)) {
      fail(r_, "goal_outside_map", "goal " + point_str(goal_, dim_) + box);
      return true;
    }
    return false;
  }

  // The fast field can be optimistic by its interpolation error: an endpoint that fits by the field but not by
  // the exact geometry cannot start or end a verified route (its vertex check would refuse every one), so it is
  // blocked too, with its exact clearance (*c).
  bool exact_short(const Eigen::Vector3d& p, double fast, double* c) const {
    const double field_error =
        world_.resolution() > 0.0 ? world_.resolution() * std::sqrt(static_cast<double>(dim_)) / 2.0 : 0.0;
    if (fast < f_ || fast - f_ >= field_error || !world_.collides_exact(p, f_)) return false;
    *c = world_.clearance_exact(p);
    return true;
  }

  // Fails when the start or the goal has less room than the footprint, with the largest footprint that fits.
  bool blocked() {
    double start_exact = r_.start_clearance, goal_exact = r_.goal_clearance;
    const bool at_start = r_.start_clearance < f_ || exact_short(start_, r_.start_clearance, &start_exact);
    const bool at_goal =
        !at_start && (r_.goal_clearance < f_ || exact_short(goal_, r_.goal_clearance, &goal_exact));
    if (!at_start && !at_goal) return false;
    const double c = at_start ? std::min(r_.start_clearance, start_exact) : std::min(r_.goal_clearance, goal_exact);
    if (std::min(r_.start_clearance, r_.goal_clearance) > 0.0) {
      analyse(world_, *grid_, r_, start_, goal_);
    } else {
      r_.max_feasible_footprint = 0.0;  // a point inside an obstacle has no route at any footprint
    }
    const std::string where = at_start ? "start " + point_str(start_, dim_) : "goal " + point_str(goal_, dim_);
    const std::string how = c < 0.0 ? format("lies %.2f m inside an obstacle", -c)
                                    : format("has clearance %.2f m", c);
    const std::string feasible = *r_.max_feasible_footprint > 0.0
                                     ? format("the largest footprint with a route is %.2f m", *r_.max_feasible_footprint)
                                     : std::string("no footprint has a route");
    fail(r_, at_start ? "start_blocked" : "goal_blocked",
         where + " " + how + " but the footprint needs " + format("%.2f m (short by %.2f m); ", f_, f_ - c) +
             feasible);
    return true;
  }

  // The query both planners solve: the radius the planner keeps is the footprint plus a margin for the field's
  // discretisation, shrunk if the start or goal themselves have less room than that.
  void set_query() {
    pad_ = params_.discretization_margin.value_or(auto_margin(world_, f_));
    pad_ = std::clamp(pad_, 0.0, std::min(r_.start_clearance, r_.goal_clearance) - f_);
    query_.world = &world_;
    query_.dimension = dim_;
    query_.radius = f_ + pad_;
    query_.step = params_.check_resolution > 0.0 ? params_.check_resolution
                                                 : (world_.resolution() > 0.0 ? world_.resolution() / 2.0 : f_ / 20.0);
    query_.lipschitz = std::sqrt(static_cast<double>(dim_));
    query_.clearance_weight = params_.clearance_weight;
    query_.algorithm = params_.algorithm;
    query_.seed = params_.seed;
    query_.time_limit = params_.time_limit;
    query_.iterations = params_.iterations;
    query_.simplify = params_.simplify;
    query_.start = start_;
    query_.goal = goal_;
    query_.cancel = request_.cancel;
    verify_step_ = world_.resolution() > 0.0 ? world_.resolution() / 4.0 : query_.step / 2.0;
    band_ = world_.resolution() > 0.0 ? 2.0 * world_.resolution() : 0.05 * f_;
  }

  // Verifies a route and, when it is clear, makes it the result.
  bool accept(std::vector<Eigen::Vector3d> route, PlanStatus st) {
    const auto t_verify = Clock::now();
    route = internal::dedupe(route, 1e-9);
    if (route.size() < 2) route = {start_, goal_};
    internal::RouteCheck check = internal::verify_route(world_, route, f_, verify_step_, band_, kMaxExact);
    if (check.clear && request_.preferred_radius > f_) move_out(&route, &check);
    r_.timing.verify += seconds_since(t_verify);
    if (!check.clear) return false;
    r_.status = st;
    r_.waypoints = internal::emit_waypoints(route, params_.waypoint_spacing);
    r_.length = polyline_length(route);
    r_.min_clearance = check.min_clearance;
    return true;
  }

  // A clear route moved out to keep request_.preferred_radius where the space allows (internal::widen), when the
  // moved route verifies too; else it stands.
  void move_out(std::vector<Eigen::Vector3d>* route, internal::RouteCheck* check) const {
    const double step = world_.resolution() > 0.0 ? 0.5 * world_.resolution() : 0.02 * f_;  // [m]
    std::vector<Eigen::Vector3d> wide =
        internal::widen(world_, *route, request_.preferred_radius, std::max(4.0 * step, 0.1 * f_), step);
    const internal::RouteCheck wide_check = internal::verify_route(world_, wide, f_, verify_step_, band_, kMaxExact);
    if (!wide_check.clear) return;
    *route = std::move(wide);
    *check = wide_check;
  }

  // The bottleneck analysis, run at most once per call.
  const internal::Bottleneck& analysis() {
    if (!bottleneck_) {
      const auto t_analysis = Clock::now();
      bottleneck_ = analyse(world_, *grid_, r_, start_, goal_);
      r_.timing.analysis += seconds_since(t_analysis);
    }
    return *bottleneck_;
  }

  void succeed() {
    if (!params_.analyze_on_success) return;
    analysis();
    // The route just verified has this footprint, whatever the grid's sampling says.
    r_.max_feasible_footprint = std::max(*r_.max_feasible_footprint, f_);
  }

  // Near-shortest route: the HerdShortest planner (internal/herd_shortest.h) on the same OMPL problem, with the
  // route verification above as its check on each candidate and this call's grid. No chain of cells fits
  // (the search's goal-side flood or its exhaustion proved it): the widest route has a smaller bottleneck, so
  // no OMPL solve can find a route either (kInfeasible).
  Stage shortest_route() {
    internal::OmplQuery hs = query_;
    hs.algorithm = "HerdShortest";
    hs.footprint = f_;
    hs.timed = false;  // bounded by its grid; the cancel flag still ends it
    hs.grid = &*grid_;
    hs.route_check = [this](const std::vector<Eigen::Vector3d>& route) { return accept(route, PlanStatus::kExact); };
    const double verify_before = r_.timing.verify;
    const auto t_hs = Clock::now();
    const internal::OmplSolution sol = internal::ompl_backend().session(hs)->solve();
    r_.cells_expanded = sol.cells_expanded;
    r_.timing.search = sol.search_time;
    r_.timing.improve = seconds_since(t_hs) - sol.search_time - (r_.timing.verify - verify_before);
    if (sol.cancelled) {  // an interrupted plan is no plan, whatever the planner had found by then
      fail(r_, "cancelled", "planning was cancelled (interrupt)");
      return Stage::kDone;
    }
    if (sol.exact) {
      r_.algorithm = "HerdShortest";  // the OMPL planner that found it (planning/internal/herd_shortest.h)
      succeed();
      return Stage::kDone;
    }
    return sol.chain ? Stage::kOpen : Stage::kInfeasible;
  }

  // The sampling planner (params.algorithm): its smoothed route, else its raw route, else the grid fallback.
  Stage sampling_route() {
    const auto t_ompl = Clock::now();
    const double verify_before = r_.timing.verify;
    auto ompl_time = [&] { r_.timing.solve = seconds_since(t_ompl) - (r_.timing.verify - verify_before); };
    const std::unique_ptr<internal::OmplSession> session = internal::ompl_backend().session(query_);
    const internal::OmplSolution sol = session->solve();
    r_.solve_time = sol.solve_time;
    r_.ompl_solves = 1;
    r_.validity_checks = sol.checks;
    if (sol.cancelled) {  // an interrupted plan is no plan, whatever the planner had found by then
      ompl_time();
      fail(r_, "cancelled", params_.algorithm + " was cancelled (interrupt)");
      return Stage::kDone;
    }
    // Smoothing can graze an obstacle between its checks: then the unsmoothed route.
    const bool done = sol.exact && ((!sol.smooth.empty() && accept(sol.smooth, PlanStatus::kExact)) ||
                                    accept(sol.raw, PlanStatus::kExact));
    if (sol.have_path && !sol.exact) partial_ = sol.raw;
    if (done) {
      ompl_time();
      succeed();
      return Stage::kDone;
    }
    const bool fell_back = grid_fallback(*session);
    ompl_time();
    return fell_back ? Stage::kDone : Stage::kOpen;
  }

  // No verified exact route from OMPL: when the distance field shows one, the grid's route (simplified by the
  // session when asked).
  bool grid_fallback(internal::OmplSession& session) {
    const internal::Bottleneck& b = analysis();
    if (!(b.connected && b.value >= query_.radius && params_.grid_fallback)) return false;
    const auto route = internal::grid_route(*grid_, start_, goal_, query_.radius);
    if (!route) return false;
    std::vector<Eigen::Vector3d> pts = params_.simplify ? session.simplify(*route) : *route;
    pts.front() = start_;
    pts.back() = goal_;
    if (!accept(pts, PlanStatus::kExact) && !accept(*route, PlanStatus::kExact)) return false;
    r_.algorithm = params_.algorithm + "+grid";
    return true;
  }

  // Why there is no route: not connected, a passage too narrow, or the planner's time ran out (with OMPL's
  // approximate route, when it verifies).
  void diagnose(bool infeasible) {
    const internal::Bottleneck& b = analysis();
    if (!b.connected) {
      fail(r_, "no_route",
           "start " + point_str(start_, dim_) + " and goal " + point_str(goal_, dim_) +
               " are not connected through free space at any footprint");
    } else if (infeasible || b.value < f_ + pad_) {
      fail(r_, "narrow_passage",
           std::string("the narrowest passage between start and goal, at ") + point_str(b.where, dim_) +
               format(", leaves room for a footprint of at most %.2f m but %.2f m is needed: use a smaller ring or "
                      "fewer herders",
                      *r_.max_feasible_footprint, f_));
    } else {
      fail(r_, "timeout",
           format("%s found no verified route in %.2f s although the distance field shows one for footprints up "
                  "to %.2f m; raise planner.time_limit",
                  params_.algorithm.c_str(), r_.solve_time, *r_.max_feasible_footprint));
      if (!partial_.empty() && accept(partial_, PlanStatus::kApproximate)) {
        r_.message += format("; returning a partial route that ends %.2f m from the goal",
                             (r_.waypoints.back() - goal_).norm());
      }
    }
  }

  const maps::World& world_;
  const PlanRequest& request_;
  const PlannerParams& params_;
  const double f_;  // footprint radius [m]
  const Clock::time_point t0_;
  const int dim_;
  Eigen::Vector3d start_, goal_;  // z = 0 on 2-D worlds [m]
  PlanResult r_;
  std::optional<internal::ClearanceGrid> grid_;  // the analysis and search grid, made once the endpoints are in
  double pad_{0.0};                              // discretisation margin kept on top of the footprint [m]
  internal::OmplQuery query_;                    // also the checkers' radius and step for the shortest route
  double verify_step_{0.0}, band_{0.0};          // route verification: sampling step, exact-check band [m]
  std::optional<internal::Bottleneck> bottleneck_;
  std::vector<Eigen::Vector3d> partial_;  // OMPL's approximate route, if verified later
};

}  // namespace

PlanResult plan(const maps::World& world, const PlanRequest& request) {
  const auto t0 = Clock::now();
  validate(request.params);
  const double f = request.footprint_radius;
  require(std::isfinite(f) && f > 0.0, "footprint_radius", format("must be finite and > 0, got %g m", f));
  require(finite(request.start), "start", "position must be finite");
  require(finite(request.goal), "goal", "position must be finite");
  return PlanCall(world, request, t0).run();
}

}  // namespace herd::planning
