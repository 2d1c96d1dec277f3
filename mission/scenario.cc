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
  if constexpr (A::kReading) sc.duration_given = a.given("duration");  // else `herd run` sizes it to the route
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

// herd, after its positions or generator (visit_herd_source).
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

// herders, before their placement (visit_herder_placement); vehicle keys docs/vehicles.md, limits absent = none.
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

// controller, but radius and the initial orientation (visit_controller_start).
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

// The keys whose values other keys decide (herd positions or generators, herder placement, the footprint radius,
// the initial orientation, the map, waypoints): read as given (an absent optional stays empty), checked by the named
// checks of their section, resolved by parse_scenario's draws, and echoed from the resolved scenario (echo_keys()).
struct Box {
  std::optional<Vec3> min, max;  // [m]
};
struct HerdKeys {
  std::optional<std::vector<Vec3>> positions;
  std::optional<long long> count;
  std::optional<Vec3> center;
  double spread{0.0};  // [m]
  std::string placement{"random"};
  std::optional<Box> box;
};
struct HerderKeys {
  std::optional<std::vector<Vec3>> positions;
  std::optional<std::string> placement;  // absent: "formation" on a map (random would land in walls), else "random"
  double spread{10.0};                   // [m]
  double min_start_distance{0.5};        // [m]
};
struct ControllerKeys {
  std::optional<double> radius;  // absent: the paper's rule [m]
  std::optional<Vec3> initial_orientation;
  std::optional<double> initial_heading;  // [rad]
};
struct MapKeys {
  std::string file;
  bool unknown_is_free{false};
  std::optional<Box> bounds;
};
struct Keys {
  HerdKeys herd;
  HerderKeys herders;
  ControllerKeys controller;
  std::optional<MapKeys> map;
  std::optional<std::vector<Vec3>> waypoints;
  bool moving_random{false};  // the moving_random section was given
};

const Choices<bool> kUnknown{{"obstacle", false}, {"free", true}};
const Choices<bool> kRepeat{{"none", false}, {"loop", true}};

template <class A> void visit_top(A& a, Scenario& sc) {
  a.text("name", sc.name, {}, any().shown_as("file stem"));
  std::string tag = "herd.scenario/1";
  a.text("schema", tag, {"herd.scenario/1"}, any().never());
  a.integer("dimension", sc.model.controller.dimension, 2, 3, any().needed());  // positions are read with it
}

template <class A> void visit_box(A& a, Box& b, const char* shown) {
  a.point("min", b.min, any("m").shown_as(shown));
  a.point("max", b.max, any("m").shown_as(shown));
}

// Check: a box's min and max are given and max exceeds min on every axis (key names the box, as `k.max` if `at_max`).
template <class R> void check_box(R& r, const std::string& k, const Box& b, int dim, bool at_max, const std::string& rule) {
  if (!b.min) r.fail(k + ".min", "is required");
  if (!b.max) r.fail(k + ".max", "is required");
  for (int c = 0; c < dim; ++c)
    if (!((*b.max)[c] > (*b.min)[c])) r.fail(at_max ? k + ".max" : k, rule);
}

// herd: positions, or a generator (count with center, spread and placement, or count with box); the echo holds the
// drawn positions.
template <class A> void visit_herd_source(A& a, HerdKeys& h) {
  a.points("positions", h.positions, 1, kMaxHerdSize, any("m").shown_as("—"));
  a.integer("count", h.count, 1, kMaxHerdSize, any().never().shown_as("—"));  // large herds: docs/large-herds.md
  a.optional_section("box", h.box, any().never(), [](auto& b, Box& box) { visit_box(b, box, "—"); });
  a.point("center", h.center, any("m").never().shown_as("—"));
  a.number("spread", h.spread, non_negative("m").never());
  a.text("placement", h.placement, {"random", "lattice"}, any().never());
}

// Check: the herd's positions or one generator, complete.
template <class R> void check_herd_source(R& r, const HerdKeys& h, int dim) {
  const bool generator =
      r.given("count") || r.given("center") || r.given("spread") || r.given("box") || r.given("placement");
  if (h.positions) {
    if (generator) r.fail("positions", "give either positions or a generator (count with center/spread or box), not both");
    return;
  }
  if (!h.count) r.fail("count", "is required");
  if (h.box) {
    for (const char* k : {"center", "spread", "placement"})
      if (r.given(k)) r.fail(k, "belongs to the center generator, not to herd.box");
    return check_box(r, "box", *h.box, dim, false, "max must exceed min in every coordinate");
  }
  if (!h.center) r.fail("positions", "is required (or a generator: count with center and spread, or count with box)");
  if (h.placement == "lattice" && !(h.spread > 0.0))
    r.fail("spread", "must be > 0 with herd.placement lattice, got " + brief(json(h.spread)));
}

// herders' start: positions, or a placement drawn from the seed; the echo holds the positions.
template <class A> void visit_herder_placement(A& a, HerderKeys& d) {
  a.text("placement", d.placement, {"random", "formation"},
         any().never().shown_as("`\"random\"`; `\"formation\"` with a map"));
  a.number("spread", d.spread, positive("m").never());
  a.number("min_start_distance", d.min_start_distance, non_negative("m").never());
  a.points("positions", d.positions, 0, kMaxHerders, any("m").shown_as("placed from the seed"));
}

// Check: herders.positions holds herders.count positions.
template <class R> void check_herder_count(R& r, const HerderKeys& d, int count) {
  if (d.positions && static_cast<int>(d.positions->size()) != count)
    r.fail("positions", "must hold herders.count = " + std::to_string(count) + " positions, got " +
                            std::to_string(d.positions->size()));
}

// controller: radius (the paper's rule when absent) and the initial orientation (initial_heading wins in 2-D).
template <class A> void visit_controller_start(A& a, ControllerKeys& c) {
  a.number("radius", c.radius, positive("m").shown_as("from the footprint"));
  a.point("initial_orientation", c.initial_orientation, any("rad").sized(3).shown_as("towards the first target"));
  a.number("initial_heading", c.initial_heading, any("rad").never().shown_as("towards the first target"));
}

template <class A> void visit_map(A& a, MapKeys& m) {
  a.text("file", m.file, {}, any().shown_as("no map (free space)"));
  a.choice("unknown", m.unknown_is_free, kUnknown, any());
  a.optional_section("bounds", m.bounds, any(), [](auto& b, Box& box) {
    visit_box(b, box, "the whole map (an OctoMap above 2^25 voxels: the mission's region of interest)");
  });
}

// Check: a given map names its file; its bounds are a box.
template <class R> void check_map(R& r, const MapKeys& m, int dim) {
  if (m.file.empty()) r.fail("file", "is required when map is given");
  if (m.bounds) check_box(r, "bounds", *m.bounds, dim, true, "must exceed map.bounds.min on every axis");
}

// moving_obstacles[i]: {"radius": R, "path": [[t, x, y(, z)], ...], "repeat": "none" | "loop"}.
template <class A> void visit_moving_obstacle(A& a, control::MovingObstacle& m) {
  a.number("radius", m.radius, positive("m").needed());
  a.path("path", m.t, m.p, kMaxMovingKnots, any().needed());
  a.choice("repeat", m.loop, kRepeat, any().changed());
  a.check("closed loop", [&](auto& r) {
    if (m.loop && (m.t.size() < 2 || (m.p.back() - m.p.front()).norm() > 1e-9))
      r.fail("repeat", "\"loop\" needs a closed path of at least 2 points (the last point equal to the first)");
  });
}

template <class A> void simulation_section(A& a, Scenario& sc) {
  a.section("simulation", any(), [&](auto& s) { visit_simulation(s, sc); });
}

// What parse_scenario resolves after a part of the schema is read.
enum class Stage { kSimulation, kHerd, kHerders, kController, kAll };

// The whole schema, in the order the parser reads it; `after(stage)` runs the parser's draws (a no-op for the echo
// and the key list).
template <class A, class After> void visit_scenario(A& a, Scenario& sc, Keys& k, After&& after) {
  const int& dim = sc.model.controller.dimension;
  visit_top(a, sc);
  simulation_section(a, sc);
  after(Stage::kSimulation);
  a.section("goal", any().needed(), [&](auto& s) { visit_goal(s, sc); });
  a.section("herd", any().needed(), [&](auto& s) {
    visit_herd_source(s, k.herd);
    visit_herd(s, sc.model.herd);
    s.check("positions or a generator", [&](auto& r) { check_herd_source(r, k.herd, dim); });
  });
  after(Stage::kHerd);
  a.section("herders", any().needed(), [&](auto& s) {
    visit_herders(s, sc.model.herders);
    visit_herder_placement(s, k.herders);
    s.check("positions count", [&](auto& r) { check_herder_count(r, k.herders, sc.model.herders.count); });
  });
  after(Stage::kHerders);
  a.section("controller", any(), [&](auto& s) {
    visit_controller(s, sc.model.controller);
    visit_controller_start(s, k.controller);
  });
  after(Stage::kController);
  a.optional_section("map", k.map, any(), [&](auto& s, MapKeys& m) {
    visit_map(s, m);
    s.check("map file and bounds", [&](auto& r) { check_map(r, m, dim); });
  });
  a.section("planner", any(), [&](auto& s) { visit_planner(s, sc.planner); });
  a.points("waypoints", k.waypoints, 0, kMaxWaypoints, any("m").shown_as("absent"));
  a.list("moving_obstacles", sc.moving.obstacles, kMaxMovingObstacles, "{radius, path} objects", "obstacles",
         any().changed().shown_as("none"), [](auto& o, control::MovingObstacle& m) { visit_moving_obstacle(o, m); });
  a.section("moving_random", any().never(), [&](auto& s) {
    if constexpr (std::decay_t<decltype(s)>::kReading) k.moving_random = true;
    visit_moving_random(s, sc.moving);
  });
  MovingSpec& mv = sc.moving;
  a.section("moving_avoidance", any().echo_if(mv.given || !mv.obstacles.empty()), [&](auto& s) {
    if constexpr (std::decay_t<decltype(s)>::kReading) mv.given = true;  // echoed then even with no obstacles
    visit_moving_avoidance(s, mv);
  });
  after(Stage::kAll);
}

// The hand keys of a resolved scenario, as its echo writes them.
Keys echo_keys(const Scenario& s) {
  Keys k;
  k.herd.positions = s.sheep;
  k.herders.positions = s.herders;
  k.controller.radius = s.model.controller.radius;
  k.controller.initial_orientation = s.initial_orientation;
  if (s.map) {
    k.map = MapKeys{s.map->file, s.map->unknown_is_free, std::nullopt};
    if (s.map->bounds) k.map->bounds = Box{s.map->bounds->first, s.map->bounds->second};
  }
  if (s.waypoints_given) k.waypoints = s.mission.waypoints;
  return k;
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

// Draw: the herd's positions, given or from its generator.
void draw_herd(Scenario& sc, const HerdKeys& h, int dim, control::Rng& rng) {
  if (h.positions) {
    sc.sheep = *h.positions;
  } else if (h.box) {
    for (long long i = 0; i < *h.count; ++i) sc.sheep.push_back(uniform_in_box(rng, *h.box->min, *h.box->max, dim));
  } else if (h.placement == "lattice") {
    sc.sheep = lattice_in_ball(*h.center, h.spread, static_cast<std::size_t>(*h.count), dim);
  } else {
    for (long long i = 0; i < *h.count; ++i) sc.sheep.push_back(uniform_in_ball(rng, *h.center, h.spread, dim));
  }
}

// Draw: the herders' start, given or random (placement "formation" is resolved by place_on_formation).
void place_herders(Scenario& sc, const HerderKeys& d, bool on_map, control::Rng& rng, const std::string& file) {
  if (d.positions) {
    sc.herders = *d.positions;
    return;
  }
  if (d.placement.value_or(on_map ? "formation" : "random") != "random") return;
  // Uniform in the box of half-width `spread` around the herd mean, at least min_start_distance from sheep.
  const int dim = sc.model.controller.dimension;
  const Vec3 c = control::herd_mean(sc.sheep);
  const Vec3 half = Vec3::Constant(d.spread);
  for (int j = 0; j < sc.model.herders.count; ++j) {
    Vec3 p;
    int tries = 0;
    bool ok = false;
    do {
      p = uniform_in_box(rng, c - half, c + half, dim);
      ok = true;
      for (const Vec3& s : sc.sheep) ok = ok && (p - s).norm() >= d.min_start_distance;
    } while (!ok && ++tries < 10000);
    if (!ok)
      throw InputError(file, "herders.spread", "no start position at least herders.min_start_distance from every sheep");
    sc.herders.push_back(p);
  }
}

// The controller's radius (the paper's rule when absent) and initial orientation.
void resolve_controller(Scenario& sc, const ControllerKeys& c) {
  control::Model& m = sc.model;
  if (c.radius) {
    m.controller.radius = *c.radius;
  } else {
    const double rs = control::herd_spread(sc.sheep) + m.herd.body_radius;
    m.controller.radius = control::control_radius_for_footprint(rs, std::max(2, m.herders.count));
    sc.radius_from_footprint = true;
  }
  if (c.initial_orientation) sc.initial_orientation = c.initial_orientation;
  if (c.initial_heading) sc.initial_orientation = Vec3(0.0, 0.0, *c.initial_heading);
}

// The map (its file resolved against the scenario's folder) and the waypoints.
void resolve_map_and_waypoints(Scenario& sc, const Keys& k, const std::string& file) {
  if (k.map) {
    MapSpec spec;
    spec.file = k.map->file;
    spec.unknown_is_free = k.map->unknown_is_free;
    if (k.map->bounds) spec.bounds = std::make_pair(*k.map->bounds->min, *k.map->bounds->max);
    const fs::path p(spec.file);
    spec.resolved_path = p.is_absolute() ? p.string() : (fs::path(file).parent_path() / p).lexically_normal().string();
    sc.map = spec;
  }
  if (k.waypoints) {
    sc.mission.waypoints = *k.waypoints;
    sc.waypoints_given = true;
  }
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
  sc.name = fs::path(file).stem().string();
  Obj root(j, "", file);
  Keys k;
  const int& dim = sc.model.controller.dimension;
  Reader r(root, dim);
  control::Rng herd_rng, herder_rng;
  visit_scenario(r, sc, k, [&](Stage stage) {
    switch (stage) {
      case Stage::kSimulation:  // the seed drives the random initial conditions
        herd_rng = control::Rng::substream(sc.model.sim.seed, 1);
        herder_rng = control::Rng::substream(sc.model.sim.seed, 2);
        break;
      case Stage::kHerd: draw_herd(sc, k.herd, dim, herd_rng); break;
      case Stage::kHerders: place_herders(sc, k.herders, root.has("map"), herder_rng, file); break;
      case Stage::kController: resolve_controller(sc, k.controller); break;
      case Stage::kAll:
        resolve_map_and_waypoints(sc, k, file);
        if (k.moving_random) randomise_moving(sc);
        break;
    }
  });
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
  Reader r(root, sc.model.controller.dimension);
  simulation_section(r, sc);
  return sc.model.sim.seed;
}

Scenario load_scenario(const std::string& file) { return parse_scenario(read_scenario_file(file), file); }

namespace {

// The schema's echo of a default scenario: what Echo::kChanged compares with.
const json& default_echo() {
  static const json d = [] {
    Scenario def;
    Keys k = echo_keys(def);
    json j = json::object();
    Writer w(&j, nullptr, def.model.controller.dimension);
    visit_scenario(w, def, k, [](Stage) {});
    return j;
  }();
  return d;
}

}  // namespace

std::vector<KeyInfo> scenario_keys() {
  Scenario def;
  Keys k;
  std::vector<KeyInfo> keys;
  Describer d(&keys, "");
  visit_scenario(d, def, k, [](Stage) {});
  return keys;
}

json to_json(const Scenario& s) {
  Scenario& sc = const_cast<Scenario&>(s);  // NOLINT: the Writer only reads
  Keys k = echo_keys(s);
  json j = json::object();
  Writer w(&j, &default_echo(), s.model.controller.dimension);
  visit_scenario(w, sc, k, [](Stage) {});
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
