#include "herd/mission/scenario.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <set>
#include <sstream>

#include "mission/internal/schema.h"
#include "herd/mission/io.h"
#include "herd/control/random.h"

namespace herd::mission {
namespace fs = std::filesystem;
using control::Vec3;
using nlohmann::json;

namespace {
using namespace schema;  // NOLINT: the archives and specs of the schema

const Choices<control::NoiseDistribution> kDistributions{{"uniform", control::NoiseDistribution::kUniformSymmetric},
                                                         {"uniform01", control::NoiseDistribution::kUniformPositive},
                                                         {"gaussian", control::NoiseDistribution::kGaussian}};
const Choices<control::SuccessRule> kSuccess{{"center", control::SuccessRule::kCenter}, {"all", control::SuccessRule::kAll}};
const Choices<control::HerdModelKind> kHerdModels{{"potential", control::HerdModelKind::kPotential},
                                                  {"strombom", control::HerdModelKind::kStrombom}};
const Choices<control::WallResponse> kWalls{{"none", control::WallResponse::kNone}, {"slide", control::WallResponse::kSlide}};
const Choices<control::VehicleKind> kVehicles{{"integrator", control::VehicleKind::kIntegrator},
                                              {"double_integrator", control::VehicleKind::kDoubleIntegrator},
                                              {"unicycle", control::VehicleKind::kUnicycle}};
const Choices<control::StrategyKind> kStrategies{{"point_offset", control::StrategyKind::kPointOffset},
                                                 {"strombom", control::StrategyKind::kStrombom}};
const Choices<control::SpeedBranch> kBranches{{"full", control::SpeedBranch::kFullMonotone},
                                              {"paper", control::SpeedBranch::kPaper}};
const Choices<bool> kPolicies{{"avoid", true}, {"ignore", false}};

// simulation (read first: the seed drives random initial conditions). goal_tolerance is echoed as goal.tolerance.
template <class A> void visit_simulation(A& a, Scenario& sc) {
  control::SimParams& s = sc.model.sim;
  a.number("dt", s.dt, positive("s"));
  a.number("duration", s.duration, positive("s"));
  a.integer("seed", s.seed, 0, 9007199254740991LL, any());
  a.number("goal_tolerance", s.goal_tolerance, positive("m").never());
  a.boolean("stop_at_goal", s.stop_at_goal, any());
  a.number("waypoint_tolerance", s.waypoint_tolerance, positive("m"));
  a.number("lookahead", s.lookahead, non_negative("m"));
  a.number("sample_interval", s.sample_interval, positive("s"));
  a.boolean("record_trajectory", s.record_trajectory, any());
  a.number("divergence_distance", s.divergence_distance, non_negative("m").shown_as("0 (auto)"));
  a.integer("threads", s.threads, 1, control::kMaxThreads, any().changed().shown_as("auto"));
  a.text("herd_sampling", sc.herd_sampling, {"auto", "all", "subset"}, any().changed());
  a.integer("herd_sample_size", sc.herd_sample_size, 1, 100000, any().changed());
}

template <class A> void visit_goal(A& a, Scenario& sc) {
  a.point("position", sc.mission.goal, any("m").needed());
  a.number("tolerance", sc.model.sim.goal_tolerance, positive("m"));
  a.choice("success", sc.model.sim.success, kSuccess, any().changed());
}

// herd.strombom: Stroembom's agent model (docs/strategies.md), lengths in paper units.
template <class A> void visit_strombom_herd(A& a, control::StrombomHerdParams& p) {
  a.number("agent_radius", p.agent_radius, positive());
  a.number("herder_radius", p.herder_radius, positive());
  a.number("agent_repulsion", p.agent_repulsion, non_negative());
  a.number("herder_repulsion", p.herder_repulsion, non_negative());
  a.number("attraction", p.attraction, non_negative());
  a.number("inertia", p.inertia, non_negative());
  a.number("noise", p.noise, non_negative());
  a.number("step", p.step, positive());
  a.number("graze_probability", p.graze_probability, non_negative());
  a.integer("neighbours", p.neighbours, 0, 100000, any());
  a.number("tick", p.tick, positive("s"));
  a.number("length_scale", p.length_scale, positive("m"));
}

// herd, after its positions or generator (read_herd).
template <class A> void visit_herd(A& a, control::HerdParams& h) {
  a.number("repulsion_gain", h.repulsion_gain, positive("m^3/s"));
  a.number("min_distance", h.min_distance, positive("m"));
  a.number("body_radius", h.body_radius, non_negative("m"));
  a.choice("model", h.model, kHerdModels, any().changed());
  const bool strombom = h.model == control::HerdModelKind::kStrombom;
  a.section("strombom", any().echo_if(strombom), [&](auto& s) { visit_strombom_herd(s, h.strombom); });
  a.section("flocking", any(), [&](auto& f) {
    f.boolean("enabled", h.flocking, any());
    f.number("repulsion", h.flock_repulsion, non_negative("m^3/s"));
    f.number("attraction", h.flock_attraction, non_negative("1/s"));
    f.integer("exact_below", h.flock_exact_below, 0, 1000000000, any().changed());  // docs/large-herds.md
    f.number("tolerance", h.flock_tolerance, positive().changed());
    f.number("cutoff", h.flock_cutoff, non_negative("m").changed().shown_as("derived"));
  });
  a.section("walls", any().changed(), [&](auto& w) {
    w.choice("response", h.walls.response, kWalls, any());
    w.number("range", h.walls.range, positive("m"));
  });
  a.section("noise", any(), [&](auto& n) {
    n.number("motion", h.motion_noise.magnitude, non_negative("m/s"));
    n.choice("distribution", h.motion_noise.distribution, kDistributions, any());
    n.number("hold", h.motion_noise.hold, non_negative("s"));
  });
}

// herders, before their placement (read_herders); vehicle keys docs/vehicles.md, limits absent = none.
template <class A> void visit_herders(A& a, control::HerderParams& d) {
  a.integer("count", d.count, 1, kMaxHerders, any().needed());
  a.number("tracking_gain", d.tracking_gain, positive("1/s"));
  a.number("body_radius", d.body_radius, non_negative("m"));
  a.number("max_speed", d.max_speed, positive("m/s").changed().shown_as("none"));
  a.number("measurement_noise", d.measurement_noise.magnitude, non_negative("m"));
  a.choice("measurement_noise_distribution", d.measurement_noise.distribution, kDistributions, any());
  a.number("measurement_noise_hold", d.measurement_noise.hold, non_negative("s"));
  a.boolean("perfect_tracking", d.perfect_tracking, any());
  a.choice("vehicle", d.vehicle, kVehicles, any().changed());
  a.number("max_acceleration", d.max_acceleration, positive("m/s^2").changed().shown_as("none"));
  a.number("max_turn_rate", d.max_turn_rate, positive("rad/s").changed().shown_as("none"));
  a.number("unicycle_offset", d.unicycle_offset, positive("m").changed());
  a.number("control_period", d.control_period, non_negative("s").changed());
  a.number("measurement_delay", d.measurement_delay, non_negative("s").changed());
  a.number("actuation_noise", d.actuation_noise, non_negative("m/s").changed());
  control::AvoidanceParams& av = d.avoidance;
  a.section("avoidance", any().echo_if(av.enabled), [&](auto& s) {
    if constexpr (std::decay_t<decltype(s)>::kReading) av.enabled = true;  // the object given turns it on
    s.boolean("enabled", av.enabled, any());
    s.number("time_horizon", av.time_horizon, positive("s"));
    s.number("margin", av.margin, non_negative("m"));
    s.number("obstacle_range", av.obstacle_range, positive("m"));
    s.number("obstacle_push", av.obstacle_push, non_negative("m/s"));
  });
}

// controller.strombom: Stroembom's shepherd (docs/strategies.md).
template <class A> void visit_strombom_strategy(A& a, control::StrombomStrategyParams& p) {
  a.number("agent_radius", p.agent_radius, positive());
  a.number("speed", p.speed, positive());
  a.number("stop_factor", p.stop_factor, non_negative());
  a.number("drive_arc", p.drive_arc, non_negative("rad"));
  a.number("noise", p.noise, non_negative());
}

// controller, but radius and the initial orientation (read_controller).
template <class A> void visit_controller(A& a, control::ControllerParams& c) {
  a.choice("strategy", c.strategy, kStrategies, any().changed());
  const bool strombom = c.strategy == control::StrategyKind::kStrombom;
  a.section("strombom", any().echo_if(strombom), [&](auto& s) { visit_strombom_strategy(s, c.strombom); });
  a.number("gain", c.gain, positive("1/s"));
  a.number("offset", c.offset, positive("m"));
  a.choice("branch", c.branch, kBranches, any());
  a.number("spread_beta", c.spread_beta, positive("rad").echo_if(c.dimension == 3).shown_as("pi"));
}

template <class A> void visit_planner(A& a, PlannerSpec& p) {
  a.boolean("shortest", p.shortest, any().changed());
  a.text("algorithm", p.algorithm, {}, any());
  a.number("time_limit", p.time_limit, positive("s").at_most(3600.0, "must be at most 3600 s (docs/cli.md)"));
  a.number("margin", p.margin, non_negative("m"));
  a.number("clearance_weight", p.clearance_weight, non_negative());
  a.number("waypoint_spacing", p.waypoint_spacing, positive("m"));
  a.integer("max_replans", p.max_replans, 0, 100, any());
  a.number("corridor_tolerance", p.corridor_tolerance, non_negative("m").shown_as("0 (auto)"));
}

template <class A> void visit_moving_avoidance(A& a, MovingSpec& mv) {
  a.choice("policy", mv.avoid, kPolicies, any());
  a.number("horizon", mv.horizon, non_negative("s").shown_as("0 (auto)"));
  a.number("margin", mv.margin, non_negative("m"));
}

// moving_random: never echoed (the echo holds the drawn paths).
template <class A> void visit_moving_random(A& a, MovingSpec& mv) {
  a.number("time_shift", mv.time_shift, non_negative("s"));
  a.number("speed_spread", mv.speed_spread, non_negative().below(1.0, "must be < 1 (speeds are scaled by 1 +- it)"));
}

// The schema's sections as the echo writes them (positions, radius, map, waypoints and obstacles are added by
// to_json).
template <class A> void visit_scenario(A& a, Scenario& sc) {
  a.section("simulation", any(), [&](auto& s) { visit_simulation(s, sc); });
  a.section("goal", any().needed(), [&](auto& s) { visit_goal(s, sc); });
  a.section("herd", any().needed(), [&](auto& s) { visit_herd(s, sc.model.herd); });
  a.section("herders", any().needed(), [&](auto& s) { visit_herders(s, sc.model.herders); });
  a.section("controller", any(), [&](auto& s) { visit_controller(s, sc.model.controller); });
  a.section("planner", any(), [&](auto& s) { visit_planner(s, sc.planner); });
  const MovingSpec& mv = sc.moving;
  a.section("moving_avoidance", any().echo_if(mv.given || !mv.obstacles.empty()),
            [&](auto& s) { visit_moving_avoidance(s, sc.moving); });
  a.section("moving_random", any().never(), [&](auto& s) { visit_moving_random(s, sc.moving); });
}

// Uniform in the disc/ball of the given radius around c.
Vec3 uniform_in_ball(control::Rng& rng, const Vec3& c, double radius, int dim) {
  for (;;) {
    Vec3 u = Vec3::Zero();
    for (int k = 0; k < dim; ++k) u[k] = rng.uniform(-1.0, 1.0);
    if (u.squaredNorm() <= 1.0) return c + radius * u;
  }
}
// `count` points of a square (2-D) / cubic (3-D) lattice inside the disc/ball of `radius` around c, nearest to c
// first: an even start without the close pairs of a random draw (whose c_rep/d^2 kicks a dense herd apart).
std::vector<Vec3> lattice_in_ball(const Vec3& c, double radius, std::size_t count, int dim) {
  const double pi = 3.14159265358979323846, n = static_cast<double>(count);
  const double a = dim == 2 ? radius * std::sqrt(pi / n) : radius * std::cbrt(4.0 * pi / (3.0 * n));
  const int k = static_cast<int>(std::ceil(radius / std::max(a, 1e-300))) + 2;
  std::vector<Vec3> pts;
  for (int x = -k; x <= k; ++x)
    for (int y = -k; y <= k; ++y)
      for (int z = dim == 3 ? -k : 0; z <= (dim == 3 ? k : 0); ++z) pts.push_back(Vec3(x, y, z) * a);
  std::stable_sort(pts.begin(), pts.end(), [](const Vec3& p, const Vec3& q) { return p.squaredNorm() < q.squaredNorm(); });
  pts.resize(std::min(pts.size(), count));
  for (Vec3& p : pts) p += c;
  return pts;
}

Vec3 uniform_in_box(control::Rng& rng, const Vec3& lo, const Vec3& hi, int dim) {
  Vec3 p = Vec3::Zero();
  for (int k = 0; k < dim; ++k) p[k] = rng.uniform(lo[k], hi[k]);
  return p;
}

json point_json(const Vec3& p, int dim) {
  json a = json::array();
  for (int k = 0; k < dim; ++k) a.push_back(p[k]);
  return a;
}
json points_json(const std::vector<Vec3>& ps, int dim) {
  json a = json::array();
  for (const auto& p : ps) a.push_back(point_json(p, dim));
  return a;
}

// Reads a section of the schema from an object; every key not read is an error.
template <class F> void read_section(Obj& o, int dim, F&& visit) {
  Reader r(o, dim);
  visit(r);
  o.done();
}

void read_simulation(Obj& root, Scenario& sc) {
  if (auto s = root.optional_object("simulation")) {
    sc.duration_given = s->has("duration");
    read_section(*s, sc.model.controller.dimension, [&](Reader& r) { visit_simulation(r, sc); });
  }
}

void read_goal(Obj& root, Scenario& sc, int dim) {
  Obj g = root.object("goal");
  read_section(g, dim, [&](Reader& r) { visit_goal(r, sc); });
}

// herd: positions or a generator, then the schema's keys.
void read_herd(Obj& root, Scenario& sc, int dim, control::Rng& herd_rng) {
  control::Model& m = sc.model;
  Obj h = root.object("herd");
  if (h.has("positions")) {
    sc.sheep = h.points("positions", dim, 1, kMaxHerdSize);
    if (h.has("count") || h.has("center") || h.has("spread") || h.has("box"))
      h.fail_msg("herd.positions", "give either positions or a generator (count with center/spread or box), not both");
  } else {
    const auto count = h.integer("count", 1, kMaxHerdSize);  // large herds: docs/large-herds.md
    if (h.has("box")) {
      Obj b = h.object("box");
      const Vec3 lo = b.point("min", dim), hi = b.point("max", dim);
      b.done();
      for (int k = 0; k < dim; ++k)
        if (!(hi[k] > lo[k])) h.fail_msg("herd.box", "max must exceed min in every coordinate");
      for (long long i = 0; i < count; ++i) sc.sheep.push_back(uniform_in_box(herd_rng, lo, hi, dim));
    } else {
      if (!h.has("center")) h.fail_msg("herd.positions", "is required (or a generator: count with center and spread, or count with box)");
      const Vec3 c = h.point("center", dim);
      const double spread = h.non_negative("spread", 0.0);
      if (h.string("placement", "random", {"random", "lattice"}) == "lattice") {
        if (!(spread > 0.0)) h.fail_msg("herd.spread", "must be > 0 with herd.placement lattice, got " + brief(json(spread)));
        sc.sheep = lattice_in_ball(c, spread, static_cast<std::size_t>(count), dim);
      } else {
        for (long long i = 0; i < count; ++i) sc.sheep.push_back(uniform_in_ball(herd_rng, c, spread, dim));
      }
    }
  }
  Reader r(h, dim);
  visit_herd(r, m.herd);
  h.done();
}

// herders: count, tracking, noise, placement (formation placement is resolved in place_on_formation).
void read_herders(Obj& root, Scenario& sc, int dim, control::Rng& herder_rng) {
  control::Model& m = sc.model;
  Obj d = root.object("herders");
  Reader r(d, dim);
  visit_herders(r, m.herders);
  const int count = m.herders.count;
  // On a map, random placement would land herders in walls: they start on the ring unless told otherwise.
  const std::string placement = d.string("placement", root.has("map") ? "formation" : "random", {"random", "formation"});
  const double box = d.positive("spread", 10.0);
  const double min_start = d.non_negative("min_start_distance", 0.5);
  if (d.has("positions")) {
    sc.herders = d.points("positions", dim, 0, kMaxHerders);
    (void)placement;
    if (static_cast<int>(sc.herders.size()) != count)
      d.fail_msg("herders.positions", "must hold herders.count = " + std::to_string(count) + " positions, got " +
                                          std::to_string(sc.herders.size()));
  } else if (placement == "random") {
    // Uniform in the box of half-width `spread` around the herd mean, at least min_start_distance from sheep.
    const Vec3 c = control::herd_mean(sc.sheep);
    const Vec3 half = Vec3::Constant(box);
    for (int j = 0; j < count; ++j) {
      Vec3 p;
      int tries = 0;
      bool ok = false;
      do {
        p = uniform_in_box(herder_rng, c - half, c + half, dim);
        ok = true;
        for (const Vec3& s : sc.sheep) ok = ok && (p - s).norm() >= min_start;
      } while (!ok && ++tries < 10000);
      if (!ok) d.fail_msg("herders.spread", "no start position at least herders.min_start_distance from every sheep");
      sc.herders.push_back(p);
    }
  }
  d.done();
  // Placement "formation" (herders.positions absent) is resolved once the controller is known (below).
}

// controller: gains, radius (the paper's rule when absent), branch, initial orientation.
void read_controller(Obj& root, Scenario& sc, const std::string& file) {
  control::Model& m = sc.model;
  auto c = root.optional_object("controller");
  json empty = json::object();
  Obj cc = c ? *c : Obj(empty, "controller", file);
  Reader r(cc, m.controller.dimension);
  visit_controller(r, m.controller);
  if (cc.has("radius")) {
    m.controller.radius = cc.positive("radius", 1.0);
  } else {
    cc.number("radius", 0.0);
    const double rs = control::herd_spread(sc.sheep) + m.herd.body_radius;
    m.controller.radius = control::control_radius_for_footprint(rs, std::max(2, m.herders.count));
    sc.radius_from_footprint = true;
  }
  if (cc.has("initial_orientation")) {
    const Vec3 e = cc.point("initial_orientation", 3);
    sc.initial_orientation = e;
  } else {
    cc.number("initial_orientation", 0.0);
  }
  if (cc.has("initial_heading")) {
    sc.initial_orientation = Vec3(0.0, 0.0, cc.number("initial_heading"));
  } else {
    cc.number("initial_heading", 0.0);
  }
  cc.done();
}

// map and planner.
void read_map_and_planner(Obj& root, Scenario& sc, const std::string& file) {
  if (auto mp = root.optional_object("map")) {
    MapSpec spec;
    spec.file = mp->string("file", "");
    if (spec.file.empty()) mp->fail_msg("map.file", "is required when map is given");
    spec.unknown_is_free = mp->string("unknown", "obstacle", {"obstacle", "free"}) == "free";
    if (auto b = mp->optional_object("bounds")) {
      const int dim = sc.model.controller.dimension;
      spec.bounds = std::make_pair(b->point("min", dim), b->point("max", dim));
      for (int a = 0; a < dim; ++a)
        if (!(spec.bounds->second[a] > spec.bounds->first[a]))
          b->fail_msg("map.bounds.max", "must exceed map.bounds.min on every axis");
      b->done();
    }
    const fs::path p(spec.file);
    spec.resolved_path = p.is_absolute() ? p.string() : (fs::path(file).parent_path() / p).lexically_normal().string();
    mp->done();
    sc.map = spec;
  }
  if (auto pl = root.optional_object("planner"))
    read_section(*pl, sc.model.controller.dimension, [&](Reader& r) { visit_planner(r, sc.planner); });
}

// moving_obstacles[i].path: [[t, x, y(, z)], ...] with strictly increasing finite times.
void read_moving_path(Obj& o, const std::string& k, int dim, control::MovingObstacle* m) {
  const json& v = o.raw("path");
  if (!v.is_array() || v.empty()) o.fail(k, "must be a non-empty array of [t, x, y" + std::string(dim == 3 ? ", z" : "") + "] points", v);
  if (v.size() > static_cast<std::size_t>(kMaxMovingKnots))
    o.fail_msg(k, "must hold at most " + std::to_string(kMaxMovingKnots) + " points, got " + std::to_string(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::string ki = k + "[" + std::to_string(i) + "]";
    const json& e = v[i];
    if (!e.is_array() || static_cast<int>(e.size()) != dim + 1)
      o.fail(ki, "must be [t, x, y" + std::string(dim == 3 ? ", z" : "") + "] (" + std::to_string(dim + 1) +
                     " numbers, dimension " + std::to_string(dim) + ")", e);
    for (const json& x : e)
      if (!x.is_number() || !std::isfinite(x.get<double>())) o.fail(ki, "must hold finite numbers", e);
    const double t = e[0].get<double>();
    if (!m->t.empty() && !(t > m->t.back())) o.fail(ki, "times must be strictly increasing along the path", e);
    Vec3 p = Vec3::Zero();
    for (int c = 0; c < dim; ++c) p[c] = e[c + 1].get<double>();
    m->t.push_back(t);
    m->p.push_back(p);
  }
}

// One moving_obstacles[i]: {"radius": R, "path": [...], "repeat": "none" | "loop"}.
control::MovingObstacle read_moving_obstacle(const json& v, const std::string& k, const std::string& file, int dim) {
  Obj o(v, k, file);
  control::MovingObstacle m;
  if (!o.has("radius")) o.fail_msg(o.key("radius"), "is required");
  m.radius = o.positive("radius", 0.0);
  if (!o.has("path")) o.fail_msg(o.key("path"), "is required");
  read_moving_path(o, o.key("path"), dim, &m);
  m.loop = o.string("repeat", "none", {"none", "loop"}) == "loop";
  if (m.loop && (m.t.size() < 2 || (m.p.back() - m.p.front()).norm() > 1e-9))
    o.fail_msg(o.key("repeat"), "\"loop\" needs a closed path of at least 2 points (the last point equal to the first)");
  o.done();
  return m;
}

// moving_random {time_shift, speed_spread}: each obstacle's path shifted in time by U(-S, S) and its speed scaled
// by U(1 - s, 1 + s) about its first point, drawn from simulation.seed (batch trials draw anew); the echo holds the
// drawn paths.
void randomise_moving(Scenario& sc) {
  const double shift = sc.moving.time_shift, spread = sc.moving.speed_spread;
  control::Rng rng = control::Rng::substream(sc.model.sim.seed, 29);
  for (control::MovingObstacle& m : sc.moving.obstacles) {
    const double dt = rng.uniform(-shift, shift), factor = rng.uniform(1.0 - spread, 1.0 + spread);
    const double t0 = m.t.front();
    for (double& t : m.t) t = t0 + dt + (t - t0) / factor;
  }
}

// moving_obstacles (a list), moving_random and moving_avoidance {policy, horizon, margin}.
void read_moving(Obj& root, Scenario& sc, const std::string& file, int dim) {
  if (root.has("moving_obstacles")) {
    const json& v = root.raw("moving_obstacles");
    if (!v.is_array()) root.fail("moving_obstacles", "must be an array of {radius, path} objects", v);
    if (v.size() > static_cast<std::size_t>(kMaxMovingObstacles))
      root.fail_msg("moving_obstacles", "must hold at most " + std::to_string(kMaxMovingObstacles) + " obstacles");
    for (std::size_t i = 0; i < v.size(); ++i)
      sc.moving.obstacles.push_back(read_moving_obstacle(v[i], "moving_obstacles[" + std::to_string(i) + "]", file, dim));
  } else {
    root.number("moving_obstacles", 0.0);
  }
  if (auto rnd = root.optional_object("moving_random")) {
    read_section(*rnd, dim, [&](Reader& r) { visit_moving_random(r, sc.moving); });
    randomise_moving(sc);
  }
  if (auto a = root.optional_object("moving_avoidance")) {
    sc.moving.given = true;
    read_section(*a, dim, [&](Reader& r) { visit_moving_avoidance(r, sc.moving); });
  }
}

// placement "formation": start on the formation at rest (the spread of v* = 0).
void place_on_formation(Scenario& sc, int dim, const control::Mission& mission) {
  const control::Model& m = sc.model;
  const control::Controller ctrl(m);
  sc.herders_on_formation = true;
  const control::State st = control::initial_state(m, ctrl, mission, sc.sheep,
                                                    std::vector<Vec3>(m.herders.count, Vec3::Zero()),
                                                    sc.initial_orientation);
  control::ControlOutput out;
  out.R = ctrl.rotation(st.control);
  out.spread = ctrl.speed_map().spread(0.0);
  ctrl.desired_positions(out, {control::herd_mean(sc.sheep)}, &sc.herders);
  if (dim == 2)
    for (auto& p : sc.herders) p.z() = 0.0;
}

}  // namespace

void place_on_formation(Scenario* sc, const std::vector<Vec3>& route) {
  control::Mission mission = sc->mission;
  mission.waypoints = route;
  if (!mission.waypoints.empty() && (mission.waypoints.back() - mission.goal).norm() < 1e-9) mission.waypoints.pop_back();
  place_on_formation(*sc, sc->model.controller.dimension, mission);
}

namespace {

// simulation.herd_sampling: the recorded sheep, evenly spread over the herd's indices (empty = all).
void resolve_herd_sampling(Scenario* sc) {
  const std::size_t n = sc->sheep.size(), size = static_cast<std::size_t>(sc->herd_sample_size);
  const bool subset = sc->herd_sampling == "subset" || (sc->herd_sampling == "auto" && n > size);
  sc->model.sim.herd_sample.clear();
  if (!subset || size >= n) return;
  for (std::size_t j = 0; j < size; ++j) sc->model.sim.herd_sample.push_back(j * n / size);
}

}  // namespace

namespace {
// The recorded trajectory (samples x agents x dimension numbers) must fit kMaxTrajectoryValues.
void check_trajectory_size(const Scenario& sc, const std::string& file) {
  const control::SimParams& s = sc.model.sim;
  if (!s.record_trajectory) return;
  const double samples = std::floor(s.duration / std::max(s.sample_interval, s.dt)) + 1.0;
  const std::size_t sheep = sc.model.sim.herd_sample.empty() ? sc.sheep.size() : sc.model.sim.herd_sample.size();
  const double agents = static_cast<double>(sheep + static_cast<std::size_t>(sc.model.herders.count) +
                                            sc.moving.obstacles.size()) + 2.0;  // moving obstacles are recorded too
  const double values = samples * agents * sc.model.controller.dimension;
  if (values > kMaxTrajectoryValues)
    throw InputError(file, "simulation.sample_interval",
                     "the trajectory would hold " + std::to_string(static_cast<long long>(values)) +
                         " numbers (samples x (sheep + herders + moving obstacles + 2) x dimension), more than the limit of " +
                         std::to_string(static_cast<long long>(kMaxTrajectoryValues)) +
                         "; sample less often or set simulation.record_trajectory false");
}
}  // namespace

Scenario parse_scenario(const json& j, const std::string& file) {
  Scenario sc;
  sc.file = file;
  Obj root(j, "", file);
  sc.name = root.string("name", fs::path(file).stem().string());
  root.string("schema", "herd.scenario/1", {"herd.scenario/1"});
  const int dim = static_cast<int>(root.integer("dimension", 2, 3));
  sc.model.controller.dimension = dim;
  read_simulation(root, sc);
  control::Rng herd_rng = control::Rng::substream(sc.model.sim.seed, 1);
  control::Rng herder_rng = control::Rng::substream(sc.model.sim.seed, 2);
  read_goal(root, sc, dim);
  read_herd(root, sc, dim, herd_rng);
  read_herders(root, sc, dim, herder_rng);
  read_controller(root, sc, file);
  read_map_and_planner(root, sc, file);
  if (root.has("waypoints")) {
    sc.mission.waypoints = root.points("waypoints", dim, 0, kMaxWaypoints);
    sc.waypoints_given = true;
  } else {
    root.number("waypoints", 0.0);
  }
  read_moving(root, sc, file, dim);
  root.done();

  // Stroembom's shepherd moves delta_s per tick unless herders.max_speed says otherwise.
  control::Model& model = sc.model;
  if (model.controller.strategy == control::StrategyKind::kStrombom && std::isinf(model.herders.max_speed))
    model.herders.max_speed = model.controller.strombom.speed * model.herd.strombom.length_scale / model.herd.strombom.tick;
  // Model rules (herder counts, radii, gains, step sizes); errors name the key.
  try {
    sc.warnings = control::validate(sc.model);
  } catch (const control::ConfigError& e) {
    throw InputError(file, e.key(), e.rule());
  }
  resolve_herd_sampling(&sc);
  check_trajectory_size(sc, file);
  if (sc.herders.empty()) place_on_formation(sc, dim, sc.mission);
  sc.herders.resize(static_cast<std::size_t>(sc.model.herders.count), sc.herders.empty() ? Vec3::Zero() : sc.herders.back());
  return sc;
}

std::uint64_t scenario_seed(const json& j, const std::string& file) {
  Scenario sc;
  Obj root(j, "", file);
  read_simulation(root, sc);
  return sc.model.sim.seed;
}

Scenario load_scenario(const std::string& file) { return parse_scenario(read_scenario_file(file), file); }

namespace {

// The schema's echo of a default scenario: what Echo::kChanged compares with.
const json& default_echo() {
  static const json d = [] {
    Scenario def;
    json j = json::object();
    Writer w(&j, nullptr, def.model.controller.dimension);
    visit_scenario(w, def);
    return j;
  }();
  return d;
}

json obstacles_json(const std::vector<control::MovingObstacle>& obstacles, int dim) {
  json list = json::array();
  for (const control::MovingObstacle& o : obstacles) {
    json path = json::array();
    for (std::size_t k = 0; k < o.t.size(); ++k) {
      json e = json::array({o.t[k]});
      for (int c = 0; c < dim; ++c) e.push_back(o.p[k][c]);
      path.push_back(e);
    }
    json ob = {{"radius", o.radius}, {"path", path}};
    if (o.loop) ob["repeat"] = "loop";
    list.push_back(ob);
  }
  return list;
}

json map_json(const MapSpec& m, int dim) {
  json j = {{"file", m.file}, {"unknown", m.unknown_is_free ? "free" : "obstacle"}};
  if (m.bounds) j["bounds"] = {{"min", point_json(m.bounds->first, dim)}, {"max", point_json(m.bounds->second, dim)}};
  return j;
}

}  // namespace

std::vector<KeyInfo> scenario_keys() {
  Scenario def;
  std::vector<KeyInfo> keys;
  Describer d(&keys, "");
  visit_scenario(d, def);
  return keys;
}

json to_json(const Scenario& s) {
  const int dim = s.model.controller.dimension;
  json j = json::object();
  Writer w(&j, &default_echo(), dim);
  visit_scenario(w, const_cast<Scenario&>(s));  // NOLINT: the Writer only reads
  j["name"] = s.name;
  j["dimension"] = dim;
  j["herd"]["positions"] = points_json(s.sheep, dim);
  j["herders"]["positions"] = points_json(s.herders, dim);
  j["controller"]["radius"] = s.model.controller.radius;
  if (s.initial_orientation) j["controller"]["initial_orientation"] = point_json(*s.initial_orientation, 3);
  if (s.map) j["map"] = map_json(*s.map, dim);
  if (s.waypoints_given) j["waypoints"] = points_json(s.mission.waypoints, dim);
  if (!s.moving.obstacles.empty()) j["moving_obstacles"] = obstacles_json(s.moving.obstacles, dim);
  return j;
}

void set_dotted(json* j, const std::string& dotted, const json& value) {
  json* cur = j;
  std::stringstream ss(dotted);
  std::string part;
  std::vector<std::string> parts;
  while (std::getline(ss, part, '.')) parts.push_back(part);
  if (parts.empty() || dotted.empty()) throw InputError("", dotted, "must be a dotted path such as herd.noise.motion");
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    if (parts[i].empty()) throw InputError("", dotted, "empty path component");
    if (!cur->contains(parts[i])) (*cur)[parts[i]] = json::object();
    cur = &(*cur)[parts[i]];
    if (!cur->is_object()) throw InputError("", dotted, "'" + parts[i] + "' is not an object in the scenario");
  }
  if (parts.back().empty()) throw InputError("", dotted, "empty path component");
  (*cur)[parts.back()] = value;
}

}  // namespace herd::mission
