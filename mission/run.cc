#include "herd/mission/run.h"

#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "herd/control/corridor.h"
#include "herd/control/strategy.h"
#include "herd/core/error.h"
#include "herd/maps/map_file.h"
#include "herd/maps/octomap_file.h"
#include "mission/internal/closed_loop.h"
#include "herd/planning/planner.h"

namespace herd::mission {
using control::Vec3;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The scenario's waypoints, then the goal (once: a last waypoint at the goal is the goal).
std::vector<Vec3> given_route(const Scenario& sc) {
  return control::route_points(sc.mission.waypoints, sc.mission.goal);
}

PlanReport skipped_plan(const Scenario& sc, const std::string& reason) {
  PlanReport p;
  p.status = PlanStatus::kSkipped;
  p.reason = reason;
  p.waypoints = given_route(sc);
  return p;
}

PlanReport plan_report(const planning::PlanResult& r, bool timing) {
  PlanReport p;
  p.status = r.status == planning::PlanStatus::kExact         ? PlanStatus::kExact
             : r.status == planning::PlanStatus::kApproximate ? PlanStatus::kApproximate
                                                              : PlanStatus::kFailed;
  p.reason = r.reason;
  p.message = r.message;
  p.algorithm = r.algorithm;
  if (timing) p.planning_time = r.planning_time;
  p.footprint_radius = r.footprint_radius;
  p.start_clearance = r.start_clearance;
  p.goal_clearance = r.goal_clearance;
  if (r.status != planning::PlanStatus::kFailed) {
    p.length = r.length;
    p.min_clearance = r.min_clearance;
    p.waypoints = r.waypoints;
  }
  p.max_feasible_footprint = r.max_feasible_footprint;
  p.bottleneck = r.bottleneck;
  return p;
}

// Fraction of L by which the herd centre leaves the certified triangle (the multi-sheep herd and the lagging
// herders realise the commanded unicycle only approximately): the largest measured over the stress worlds
// (tests/apps/stress_test.cc) with a factor of 2 (docs/closed_loop.md).
constexpr double kResponseFraction2d = 0.02;
constexpr double kResponseFraction3d = 0.1;  // eight herders on a sphere realise the 3-D vehicle less closely

// The herd centre trails the offset point by l and cuts inside a bend: at most 0.52 l at one corner of any angle,
// 0.64 l over chains of corners, for an offset point on the route (docs/planning.md); 0.7 l keeps a little over.
constexpr double kCutFactor = 0.7;

// The carrot's nominal distance along the route (control::default_lookahead).
double default_lookahead(const control::Model& m) {
  return control::default_lookahead(m, control::Controller(m).speed_map().max_speed());
}

// Sizes the run to the route before it starts (so that the echoed scenario shows what ran): a planned route is
// followed with a lookahead carrot (simulation.lookahead = l + 3 r unless given); without a given
// simulation.duration the time limit becomes max(duration, 150 s + 4 x length / (k (L - l))).
void size_run(Scenario* sc, const std::vector<Vec3>& route, bool planned_route) {
  control::Model& model = sc->model;
  if (planned_route && model.sim.lookahead == 0.0) model.sim.lookahead = default_lookahead(model);
  if (!sc->duration_given && model.sim.lookahead > 0.0) {
    // Cruise speed along a route with a carrot L ahead is about k (L - l); allow four times that time (the certified
// carrot holds back at bends) plus settling.
    const bool shepherd = model.controller.strategy == control::StrategyKind::kStrombom;
    const double cruise = shepherd ? 0.5 * model.herd.strombom.step * model.herd.strombom.length_scale / model.herd.strombom.tick
                                   : model.controller.gain * std::max(0.1, model.sim.lookahead - model.controller.offset);
    model.sim.duration = std::max(model.sim.duration, 150.0 + 4.0 * planning::polyline_length(route) / cruise);
    for (const control::MovingObstacle& o : sc->moving.obstacles)  // a held herd waits at most until it has passed
      if (!o.loop) model.sim.duration += std::max(0.0, o.t.back());
    sc->duration_given = true;
  }
}

// Plans the herd's route; false (and result->failure set) when there is none.
bool plan_route(const maps::World& world, const RunOptions& opt, Result* result, std::vector<Vec3>* route) {
  const Scenario& sc = result->scenario;
  const auto t0 = std::chrono::steady_clock::now();
  planning::PlanRequest first = herd_plan_request(sc, world.resolution());
  first.cancel = opt.cancel;  // Ctrl-C ends the solve through its termination condition
  planning::PlanResult res = planning::plan(world, first);
  if (res.status != planning::PlanStatus::kExact && res.reason != "cancelled") {
    // The bend allowance does not fit: the largest footprint that does, down to the certificate's own minimum
    // (safety still holds; the herd may stall at a bend too tight for its trailing centre, docs/closed_loop.md).
    const double full = res.footprint_radius, least = scenario_footprint(sc, world.resolution(), 0.0);
    double fit = std::min(res.start_clearance, res.goal_clearance);
    if (res.max_feasible_footprint) fit = std::min(fit, *res.max_feasible_footprint);
    // Below `least` the route no longer keeps the whole tracking allowance (the warning says so); never below the ring.
    const double ring = tracking_budget(sc, world.resolution()).ring;
    const double cell = world.resolution() > 0.0 ? world.resolution() : fit / 40.0;
    for (double f : {fit - 0.25 * cell, fit - cell, least}) {
      if (!(f >= ring && f < full)) continue;
      planning::PlanRequest req = herd_plan_request(sc, world.resolution());
      req.footprint_radius = f;
      req.preferred_radius = full;  // bends moved out to where the bend allowance fits, passages crossed mid-way
      req.cancel = opt.cancel;
      planning::PlanResult retry = planning::plan(world, req);
      if (retry.status != planning::PlanStatus::kExact) continue;
      retry.planning_time += res.planning_time;
      const std::string kept = f >= least ? ": the route is safe to follow but the herd may stall at a tight bend"
                                          : ", below the tracking allowance (" + std::to_string(least) +
                                                " m): no tracking guarantee";
      result->scenario.warnings.push_back("planner: the footprint with the bend allowance (" + std::to_string(full) +
                                          " m) has no route; planned for " + std::to_string(f) +
                                          " m, moved out to keep up to " + std::to_string(full) +
                                          " m where the space allows" + kept);
      res = std::move(retry);
      break;
    }
  }
  result->plan = plan_report(res, opt.timing);
  if (opt.timing) {
    const maps::LoadTimes load = world.load_times();
    PlanTimingReport t;
    static_cast<planning::PlanTiming&>(t) = res.timing;
    t.read = load.read;
    t.distance_field = load.distance_field;
    result->plan.timing = t;
  }
  if (result->timing) result->timing->plan = seconds_since(t0);
  if (res.status != planning::PlanStatus::kExact) {
    result->failure = {Stage::kPlan, res.reason.empty() ? "approximate" : res.reason, "no route: " + res.message};
    return false;
  }
  *route = res.waypoints;
  return true;
}

// The start check and the herders' approach routes; false (and result->failure set) when either fails.
bool prepare_start(const maps::World& world, Result* result, std::vector<std::vector<Vec3>>* approach) {
  const Scenario& sc = result->scenario;
  const std::string why = check_start(sc, world);
  if (!why.empty()) {
    result->plan.start_check = why;
    SimulationReport sim;
    sim.started = false;
    sim.outcome.status = control::RunStatus::kCollision;
    sim.outcome.reason = why;
    result->simulation = std::move(sim);
    result->failure = {Stage::kStart, "start_blocked", why};
    return false;
  }
  const std::string no_way = internal::plan_approach(sc, world, approach);
  if (!no_way.empty()) {
    result->plan.approach_failure = no_way;
    result->failure = {Stage::kApproach, "approach_blocked", no_way};
    return false;
  }
  return true;
}

// The failure of a closed loop that ran (kNone when the herd reached the goal with no collision).
Failure loop_failure(const SimulationReport& sim) {
  const control::Outcome& o = sim.outcome;
  const bool hit = sim.collisions.herd_collisions > 0 || sim.collisions.herder_collisions > 0;
  if (o.status == control::RunStatus::kReachedGoal && !hit) return {};
  return {Stage::kSimulation, control::to_string(o.status), o.reason};
}

// True if the map is an OctoMap whose box exceeds the dense limit (its tree walked, no grid made).
bool large_octomap(const std::string& path) {
  if (maps::map_format(path) != maps::MapFormat::kOctomap) return false;
  const maps::OctomapInfo o = maps::read_octomap_info(path);
  return static_cast<double>(o.size[0]) * o.size[1] * o.size[2] > static_cast<double>(maps::kMaxVoxels);
}

std::string region_text(const maps::Bounds& b) {
  std::ostringstream s;
  s.precision(17);
  s << b.min.transpose() << " " << b.max.transpose();
  return s.str();
}

std::unique_ptr<maps::World> load_region(const Scenario& sc, bool large) {
  maps::LoadOptions opt;
  opt.unknown = sc.map->unknown_is_free ? maps::UnknownPolicy::kFree : maps::UnknownPolicy::kObstacle;
  if (sc.map->bounds) {
    opt.region.bounds = maps::Bounds{sc.map->bounds->first, sc.map->bounds->second};
    if (sc.model.controller.dimension == 2) {
      opt.region.bounds->min.z() = -1e9;
      opt.region.bounds->max.z() = 1e9;
    }
  } else if (large) {
    opt.region.interest = region_of_interest(sc);
  }
  std::unique_ptr<maps::World> world;
  try {
    world = maps::World::load(sc.map->resolved_path, opt);
  } catch (const maps::MapError& e) {
    if (!sc.map->bounds) throw;
    throw InputError(sc.file, "map.bounds", e.what());  // the crop asked for: name the scenario's key
  }
  if (world->dimension() != sc.model.controller.dimension)
    throw InputError(sc.file, "map.file",
                     sc.map->file + " is a " + std::to_string(world->dimension()) +
                         "-D map but the scenario has dimension " + std::to_string(sc.model.controller.dimension));
  return world;
}

}  // namespace

maps::Bounds region_of_interest(const Scenario& sc) {
  const int d = sc.model.controller.dimension;
  Eigen::Vector3d lo = sc.mission.goal, hi = sc.mission.goal;
  auto add = [&](const control::Vec3& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  };
  for (const auto& p : sc.sheep) add(p);
  for (const auto& p : sc.herders) add(p);
  for (const auto& p : sc.mission.waypoints) add(p);
  const double margin = 20.0 + 2.0 * scenario_footprint(sc);  // [m]
  maps::Bounds b{lo.array() - margin, hi.array() + margin};
  if (d == 2) {
    b.min.z() = -1e9;
    b.max.z() = 1e9;
  }
  return b;
}

std::unique_ptr<maps::World> load_world(const Scenario& sc) {
  if (!sc.map) return nullptr;
  return load_region(sc, !sc.map->bounds && large_octomap(sc.map->resolved_path));
}

std::shared_ptr<const maps::World> WorldCache::get(const Scenario& sc) {
  if (!sc.map) return nullptr;
  const std::lock_guard<std::mutex> lock(mutex_);
  const std::string& path = sc.map->resolved_path;
  if (!sc.map->bounds && !large_.count(path)) large_[path] = large_octomap(path);
  const bool large = !sc.map->bounds && large_[path];
  const std::string part = sc.map->bounds ? "bounds " + region_text({sc.map->bounds->first, sc.map->bounds->second})
                           : large        ? "interest " + region_text(region_of_interest(sc))
                                          : "";
  auto& slot = worlds_[{path, sc.map->unknown_is_free, part}];
  if (!slot) slot = load_region(sc, large);
  if (slot->dimension() != sc.model.controller.dimension) return load_region(sc, large);  // throws the dimension error
  return slot;
}

std::size_t WorldCache::size() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return worlds_.size();
}

double scenario_footprint(const Scenario& sc, double resolution, double cut_factor) {
  planning::FootprintParams fp;
  if (sc.model.controller.strategy == control::StrategyKind::kStrombom) {
    // Stroembom: the herder circles at the collected herd (f(N)) plus the driving distance r_a sqrt(N) behind
    // it; no offset point and no ring tracking.
    const double r_a = sc.model.controller.strombom.agent_radius * sc.model.herd.strombom.length_scale;
    const std::size_t n = sc.sheep.size();
    fp.control_radius = control::strombom::collect_threshold(r_a, n) + r_a * std::sqrt(static_cast<double>(n));
    fp.herder_body_radius = sc.model.herders.body_radius;
    fp.margin = sc.planner.margin;
    fp.offset = 0.0;
    fp.tracking = 0.0;
    return planning::footprint_radius(fp);
  }
  const TrackingBudget b = tracking_budget(sc, resolution);
  fp.control_radius = b.ring - sc.model.herders.body_radius;
  fp.herder_body_radius = sc.model.herders.body_radius;
  fp.margin = sc.planner.margin;
  fp.offset = sc.model.controller.offset;
  // Safety is the certificate's (rho); the trailing herd centre's cut inside a bend (<= 0.64 l behind an offset
  // point on the route) is slack the route keeps so that a carrot ahead always certifies (progress).
  fp.offset_factor = cut_factor >= 0.0 ? cut_factor : kCutFactor;
  fp.tracking = b.tracking() + b.grid;
  return planning::footprint_radius(fp);
}

TrackingBudget tracking_budget(const Scenario& sc, double resolution) {
  const control::Model& m = sc.model;
  const double k = m.controller.gain, l = m.controller.offset;
  TrackingBudget b;
  b.ring = std::max(m.controller.radius, control::herd_spread(sc.sheep) + m.herd.body_radius) + m.herders.body_radius;
  const double r = b.ring - m.herders.body_radius;
  b.lookahead = m.sim.lookahead > 0.0 ? m.sim.lookahead : default_lookahead(m);
  // Offset point speed <= k |p - c| <= k (L + l); heading rate <= that / l; a slot on the ring moves at most
  // v + r omega; a first-order herder (eq. 13) lags a slot moving at speed u by u / K_d.
  const double v_p = k * (b.lookahead + l);
  // x2: the spread changes with the speed too (slots slide along the ring) and the heading rate peaks at bends.
  const double slot_speed = 2.0 * v_p * (1.0 + r / l);
  b.lag = slot_speed / m.herders.tracking_gain;
  b.spread_rate = 0.5 * slot_speed / r;
  const control::HerderParams& hd = m.herders;
  if (hd.vehicle != control::VehicleKind::kIntegrator && std::isfinite(hd.max_acceleration) && hd.max_acceleration > 0.0) {
    const double a = hd.max_acceleration;
    b.lag += slot_speed * slot_speed / (2.0 * a);  // braking distance at the slot's speed
    // The herd's rest inside its formation is a saddle (eq. 2's 1 / d^2 push is harmonic in 3-D: Earnshaw), left at
    // the rate v_max / r; a slot that starts sliding at u leaves the herder u^2 / (2 a) behind, which it makes up
    // only while (v_max / r)^2 u^2 / (2 a) <= a / 2: u = r |d spread/dt| / 2 <= a r / v_max.
    const double v_max = control::Controller(m).speed_map().max_speed();
    b.spread_rate = std::min(b.spread_rate, 2.0 * a / v_max);
    b.turn_rate = a / v_max;  // the same rule for the slots' speed r |omega| from turning: u = r |omega| <= a r / v_max
  }
  if (hd.vehicle == control::VehicleKind::kUnicycle) b.lag += hd.unicycle_offset;
  if (hd.control_period > 0.0) b.lag += slot_speed * hd.control_period;
  b.response = (m.controller.dimension == 3 ? kResponseFraction3d : kResponseFraction2d) * b.lookahead;
  const int dim = m.controller.dimension;
  b.step = resolution > 0.0 ? 0.5 * resolution : 0.01 * r;
  b.field_error = resolution > 0.0 ? 0.5 * resolution * std::sqrt(static_cast<double>(dim)) : 0.0;
  b.grid = 2.0 * b.field_error + 0.5 * b.step;
  return b;
}

planning::PlanRequest herd_plan_request(const Scenario& sc, double resolution) {
  return internal::plan_request(sc, control::herd_mean(sc.sheep), sc.mission.goal, scenario_footprint(sc, resolution));
}

std::string check_start(const Scenario& sc, const maps::World& world) {
  const control::Model& m = sc.model;
  auto blocked = [&](const char* what, const std::vector<Vec3>& bodies, double radius) -> std::string {
    for (std::size_t i = 0; i < bodies.size(); ++i) {
      const double c = internal::body_clearance(world, bodies[i], radius);
      if (c < 0.0) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.3f", c);
        return std::string(what) + " " + std::to_string(i) + " starts inside an obstacle (clearance " + buf + " m)";
      }
    }
    return "";
  };
  const std::string sheep = blocked("sheep", sc.sheep, m.herd.body_radius);
  return sheep.empty() ? blocked("herder", sc.herders, m.herders.body_radius) : sheep;
}

struct MissionRun::Impl {
  Result result;
  RunOptions opt;
  std::vector<Vec3> route;
  internal::LoopOptions loop;
  std::unique_ptr<internal::ClosedLoop> closed_loop;
  std::chrono::steady_clock::time_point t0;
  bool finished{false};
};

MissionRun::MissionRun(const Scenario& scenario, const maps::World* world, const RunOptions& opt)
    : impl_(std::make_unique<Impl>()) {
  if (scenario.map && !world)
    throw InputError(scenario.file, "map.file", "run_mission needs the scenario's world (load it with a WorldCache)");
  Impl& im = *impl_;
  im.opt = opt;
  Result& result = im.result;
  result.scenario = scenario;
  if (opt.timing) result.timing = Timing{};
  const Scenario& sc = result.scenario;
  im.route = given_route(sc);
  const bool planned = world && (opt.plan_only || (opt.plan && !sc.waypoints_given));
  if (planned) {
    if (!plan_route(*world, opt, &result, &im.route)) return;
  } else {
    result.plan = skipped_plan(sc, sc.waypoints_given ? "waypoints given"
                                   : !world           ? "no map: straight to the goal"
                                                      : "simulate does not plan");
  }
  if (opt.plan_only) return;
  // Herders the scenario put on the formation at rest face the route's first leg, not the straight line to the goal.
  if (planned && result.scenario.herders_on_formation && result.scenario.initial_orientation == std::nullopt)
    place_on_formation(&result.scenario, im.route);
  if (world && !prepare_start(*world, &result, &im.loop.approach)) return;
  size_run(&result.scenario, im.route, planned);
  im.loop.planned_route = planned;
  im.loop.certify = opt.certify;
  im.loop.footprint = planned && result.plan.footprint_radius ? *result.plan.footprint_radius
                                                              : scenario_footprint(sc, world ? world->resolution() : 0.0);
  im.loop.cancel = opt.cancel;
  const double duration = sc.model.sim.duration;
  const auto progress = opt.progress;
  if (progress) im.loop.progress = [progress, duration](double t) { progress(t, duration); };
  im.t0 = std::chrono::steady_clock::now();
  im.closed_loop = std::make_unique<internal::ClosedLoop>(sc, world, im.route, im.loop);
}

MissionRun::~MissionRun() = default;
MissionRun::MissionRun(MissionRun&&) noexcept = default;
MissionRun& MissionRun::operator=(MissionRun&&) noexcept = default;

bool MissionRun::looping() const { return impl_->closed_loop != nullptr; }

bool MissionRun::done() const { return !impl_->closed_loop || impl_->closed_loop->simulation().done(); }

std::size_t MissionRun::advance(std::size_t steps) {
  return impl_->closed_loop ? impl_->closed_loop->simulation().advance(steps) : 0;
}

control::Simulation* MissionRun::simulation() {
  return impl_->closed_loop ? &impl_->closed_loop->simulation() : nullptr;
}

const Scenario& MissionRun::scenario() const { return impl_->result.scenario; }

Result MissionRun::finish() {
  Impl& im = *impl_;
  HERD_DEMAND(!im.finished);  // finish() is called once
  im.finished = true;
  if (im.closed_loop) {
    im.result.simulation = im.closed_loop->finish();
    if (im.result.timing) im.result.timing->simulate = seconds_since(im.t0);
    im.result.failure = loop_failure(*im.result.simulation);
    im.closed_loop.reset();
  }
  return std::move(im.result);
}

Result run_mission(const Scenario& scenario, const maps::World* world, const RunOptions& opt) {
  MissionRun run(scenario, world, opt);
  run.advance(static_cast<std::size_t>(-1));
  return run.finish();
}

Result run_mission(const Scenario& scenario, WorldCache& cache, const RunOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto world = cache.get(scenario);
  const double load = seconds_since(t0);
  Result r = run_mission(scenario, world.get(), options);
  if (r.timing) r.timing->load = load;
  return r;
}

}  // namespace herd::mission
