#include "herd/mission/scenario.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <set>
#include <sstream>

#include "herd/mission/io.h"
#include "herd/control/random.h"

namespace herd::mission {
namespace fs = std::filesystem;
using control::Vec3;
using nlohmann::json;

namespace {

std::string brief(const json& v) {
  std::string s = v.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

// A JSON object read strictly: typed getters with defaults, and every key not read is an error.
class Obj {
 public:
  Obj(const json& j, std::string path, const std::string& file) : j_(j), path_(std::move(path)), file_(file) {
    if (!j_.is_object()) fail(path_.empty() ? "the scenario" : path_, "must be a JSON object", j_);
  }

  [[noreturn]] void fail(const std::string& key, const std::string& rule, const json& got) const {
    throw InputError(file_, key, rule + ", got " + brief(got));
  }
  [[noreturn]] void fail_msg(const std::string& key, const std::string& msg) const {
    throw InputError(file_, key, msg);
  }
  std::string key(const std::string& k) const { return path_.empty() ? k : path_ + "." + k; }
  bool has(const std::string& k) const { return j_.contains(k) && !j_.at(k).is_null(); }
  const json& raw(const std::string& k) {
    used_.insert(k);
    return j_.at(k);
  }

  double number(const std::string& k, double def) { return has(k) ? number(k) : (used_.insert(k), def); }
  double number(const std::string& k) {
    if (!j_.contains(k)) fail_msg(key(k), "is required");
    const json& v = raw(k);
    if (!v.is_number()) fail(key(k), "must be a number", v);
    const double d = v.get<double>();
    if (!std::isfinite(d)) fail(key(k), "must be finite", v);
    return d;
  }
  double positive(const std::string& k, double def) {
    const double d = number(k, def);
    if (!(d > 0.0)) fail(key(k), "must be > 0", json(d));
    return d;
  }
  double non_negative(const std::string& k, double def) {
    const double d = number(k, def);
    if (!(d >= 0.0)) fail(key(k), "must be >= 0", json(d));
    return d;
  }
  long long integer(const std::string& k, long long def, long long lo, long long hi) {
    if (!has(k)) {
      used_.insert(k);
      return def;
    }
    return integer(k, lo, hi);
  }
  long long integer(const std::string& k, long long lo, long long hi) {
    if (!j_.contains(k)) fail_msg(key(k), "is required");
    const json& v = raw(k);
    if (!v.is_number_integer() && !(v.is_number_float() && std::floor(v.get<double>()) == v.get<double>()))
      fail(key(k), "must be an integer", v);
    const double d = v.get<double>();
    if (d < static_cast<double>(lo) || d > static_cast<double>(hi))
      fail(key(k), "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]", v);
    return static_cast<long long>(d);
  }
  bool boolean(const std::string& k, bool def) {
    if (!has(k)) {
      used_.insert(k);
      return def;
    }
    const json& v = raw(k);
    if (!v.is_boolean()) fail(key(k), "must be true or false", v);
    return v.get<bool>();
  }
  std::string string(const std::string& k, const std::string& def, const std::vector<std::string>& allowed = {}) {
    if (!has(k)) {
      used_.insert(k);
      return def;
    }
    const json& v = raw(k);
    if (!v.is_string()) fail(key(k), "must be a string", v);
    const std::string s = v.get<std::string>();
    if (!allowed.empty()) {
      bool ok = false;
      std::string list;
      for (const auto& a : allowed) {
        ok = ok || a == s;
        list += (list.empty() ? "" : ", ") + a;
      }
      if (!ok) fail(key(k), "must be one of " + list, v);
    }
    return s;
  }
  Vec3 point_value(const json& v, const std::string& k, int dim) const {
    if (!v.is_array() || static_cast<int>(v.size()) != dim)
      fail(k, "must be an array of " + std::to_string(dim) + " numbers (dimension " + std::to_string(dim) + ")", v);
    Vec3 p = Vec3::Zero();
    for (int c = 0; c < dim; ++c) {
      if (!v[c].is_number() || !std::isfinite(v[c].get<double>())) fail(k, "must hold finite numbers", v);
      p[c] = v[c].get<double>();
    }
    return p;
  }
  Vec3 point(const std::string& k, int dim) {
    if (!j_.contains(k)) fail_msg(key(k), "is required");
    return point_value(raw(k), key(k), dim);
  }
  std::vector<Vec3> points(const std::string& k, int dim, std::size_t min_count, long long max_count) {
    const json& v = raw(k);
    if (!v.is_array()) fail(key(k), "must be an array of positions", v);
    if (v.size() < min_count) fail(key(k), "must hold at least " + std::to_string(min_count) + " positions", v);
    if (v.size() > static_cast<std::size_t>(max_count))
      fail_msg(key(k), "must hold at most " + std::to_string(max_count) + " positions, got " + std::to_string(v.size()));
    std::vector<Vec3> out;
    for (std::size_t i = 0; i < v.size(); ++i) out.push_back(point_value(v[i], key(k) + "[" + std::to_string(i) + "]", dim));
    return out;
  }
  Obj object(const std::string& k) {
    if (!j_.contains(k)) fail_msg(key(k), "is required");
    return Obj(raw(k), key(k), file_);
  }
  std::optional<Obj> optional_object(const std::string& k) {
    if (!has(k)) {
      used_.insert(k);
      return std::nullopt;
    }
    return Obj(raw(k), key(k), file_);
  }
  void done() const {
    for (auto it = j_.begin(); it != j_.end(); ++it)
      if (!used_.count(it.key())) fail_msg(key(it.key()), "unknown key (misspelt? see docs/scenario.md)");
  }
  const std::string& file() const { return file_; }

 private:
  const json& j_;
  std::string path_;
  const std::string& file_;
  std::set<std::string> used_;
};

control::NoiseDistribution noise_distribution(const std::string& s) {
  if (s == "uniform01") return control::NoiseDistribution::kUniformPositive;
  if (s == "gaussian") return control::NoiseDistribution::kGaussian;
  return control::NoiseDistribution::kUniformSymmetric;
}
const char* noise_distribution_name(control::NoiseDistribution d) {
  switch (d) {
    case control::NoiseDistribution::kUniformPositive: return "uniform01";
    case control::NoiseDistribution::kGaussian: return "gaussian";
    default: return "uniform";
  }
}
const std::vector<std::string> kDistributions{"uniform", "uniform01", "gaussian"};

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

// simulation (first: the seed drives random initial conditions).
void read_simulation(Obj& root, Scenario& sc) {
  control::Model& m = sc.model;
  if (auto s = root.optional_object("simulation")) {
    m.sim.dt = s->positive("dt", m.sim.dt);
    sc.duration_given = s->has("duration");
    m.sim.duration = s->positive("duration", m.sim.duration);
    m.sim.seed = static_cast<std::uint64_t>(s->integer("seed", 1, 0, 9007199254740991LL));
    m.sim.goal_tolerance = s->positive("goal_tolerance", m.sim.goal_tolerance);
    m.sim.stop_at_goal = s->boolean("stop_at_goal", m.sim.stop_at_goal);
    m.sim.waypoint_tolerance = s->positive("waypoint_tolerance", m.sim.waypoint_tolerance);
    m.sim.lookahead = s->non_negative("lookahead", m.sim.lookahead);
    m.sim.sample_interval = s->positive("sample_interval", m.sim.sample_interval);
    m.sim.record_trajectory = s->boolean("record_trajectory", m.sim.record_trajectory);
    m.sim.divergence_distance = s->non_negative("divergence_distance", m.sim.divergence_distance);
    m.sim.threads = static_cast<int>(s->integer("threads", 0, 1, control::kMaxThreads));
    sc.herd_sampling = s->string("herd_sampling", "auto", {"auto", "all", "subset"});
    sc.herd_sample_size = static_cast<int>(s->integer("herd_sample_size", kHerdSampleSize, 1, 100000));
    s->done();
  }
}

// herd.strombom: Stroembom's agent model (docs/strategies.md); every key optional.
void read_strombom_herd(Obj& o, control::StrombomHerdParams* p) {
  p->agent_radius = o.positive("agent_radius", p->agent_radius);
  p->herder_radius = o.positive("herder_radius", p->herder_radius);
  p->agent_repulsion = o.non_negative("agent_repulsion", p->agent_repulsion);
  p->herder_repulsion = o.non_negative("herder_repulsion", p->herder_repulsion);
  p->attraction = o.non_negative("attraction", p->attraction);
  p->inertia = o.non_negative("inertia", p->inertia);
  p->noise = o.non_negative("noise", p->noise);
  p->step = o.positive("step", p->step);
  p->graze_probability = o.non_negative("graze_probability", p->graze_probability);
  p->neighbours = static_cast<int>(o.integer("neighbours", p->neighbours, 0, 100000));
  p->tick = o.positive("tick", p->tick);
  p->length_scale = o.positive("length_scale", p->length_scale);
  o.done();
}

// controller.strombom: Stroembom's shepherd (docs/strategies.md); every key optional.
void read_strombom_strategy(Obj& o, control::StrombomStrategyParams* p) {
  p->agent_radius = o.positive("agent_radius", p->agent_radius);
  p->speed = o.positive("speed", p->speed);
  p->stop_factor = o.non_negative("stop_factor", p->stop_factor);
  p->drive_arc = o.non_negative("drive_arc", p->drive_arc);
  p->noise = o.non_negative("noise", p->noise);
  o.done();
}

// goal.
void read_goal(Obj& root, Scenario& sc, int dim) {
  control::Model& m = sc.model;
  Obj g = root.object("goal");
  sc.mission.goal = g.point("position", dim);
  if (g.has("tolerance")) m.sim.goal_tolerance = g.positive("tolerance", m.sim.goal_tolerance);
  else g.number("tolerance", 0.0);
  m.sim.success = g.string("success", "center", {"center", "all"}) == "all" ? control::SuccessRule::kAll
                                                                           : control::SuccessRule::kCenter;
  g.done();
}

// herd: positions or a generator, repulsion, flocking, motion noise.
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
  m.herd.repulsion_gain = h.positive("repulsion_gain", m.herd.repulsion_gain);
  m.herd.min_distance = h.positive("min_distance", m.herd.min_distance);
  m.herd.body_radius = h.non_negative("body_radius", m.herd.body_radius);
  m.herd.model = h.string("model", "potential", {"potential", "strombom"}) == "strombom"
                     ? control::HerdModelKind::kStrombom
                     : control::HerdModelKind::kPotential;
  if (auto st = h.optional_object("strombom")) read_strombom_herd(*st, &m.herd.strombom);
  if (auto f = h.optional_object("flocking")) {
    m.herd.flocking = f->boolean("enabled", m.herd.flocking);
    m.herd.flock_repulsion = f->non_negative("repulsion", m.herd.flock_repulsion);
    m.herd.flock_attraction = f->non_negative("attraction", m.herd.flock_attraction);
    m.herd.flock_exact_below = static_cast<int>(f->integer("exact_below", m.herd.flock_exact_below, 0, 1000000000));
    m.herd.flock_tolerance = f->positive("tolerance", m.herd.flock_tolerance);
    if (f->has("cutoff")) m.herd.flock_cutoff = f->non_negative("cutoff", 0.0);
    else f->number("cutoff", 0.0);
    f->done();
  }
  if (auto w = h.optional_object("walls")) {  // docs/large-herds.md
    m.herd.walls.response = w->string("response", "none", {"none", "slide"}) == "slide" ? control::WallResponse::kSlide
                                                                                      : control::WallResponse::kNone;
    m.herd.walls.range = w->positive("range", m.herd.walls.range);
    w->done();
  }
  if (auto nz = h.optional_object("noise")) {
    m.herd.motion_noise.magnitude = nz->non_negative("motion", 0.0);
    m.herd.motion_noise.distribution = noise_distribution(nz->string("distribution", "uniform", kDistributions));
    m.herd.motion_noise.hold = nz->non_negative("hold", 0.0);
    nz->done();
  }
  h.done();
}

// herders.vehicle and the realism keys (docs/vehicles.md); every key optional, limits absent = none.
const std::vector<std::string> kVehicles{"integrator", "double_integrator", "unicycle"};
control::VehicleKind vehicle_kind(const std::string& s) {
  if (s == "double_integrator") return control::VehicleKind::kDoubleIntegrator;
  if (s == "unicycle") return control::VehicleKind::kUnicycle;
  return control::VehicleKind::kIntegrator;
}
const char* vehicle_name(control::VehicleKind k) {
  switch (k) {
    case control::VehicleKind::kDoubleIntegrator: return "double_integrator";
    case control::VehicleKind::kUnicycle: return "unicycle";
    default: return "integrator";
  }
}
void read_vehicle(Obj& d, control::HerderParams* p) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  p->vehicle = vehicle_kind(d.string("vehicle", "integrator", kVehicles));
  p->max_acceleration = d.has("max_acceleration") ? d.positive("max_acceleration", 1.0) : (d.number("max_acceleration", 0.0), kInf);
  p->max_turn_rate = d.has("max_turn_rate") ? d.positive("max_turn_rate", 1.0) : (d.number("max_turn_rate", 0.0), kInf);
  p->unicycle_offset = d.positive("unicycle_offset", p->unicycle_offset);
  p->control_period = d.non_negative("control_period", p->control_period);
  p->measurement_delay = d.non_negative("measurement_delay", p->measurement_delay);
  p->actuation_noise = d.non_negative("actuation_noise", p->actuation_noise);
  if (auto a = d.optional_object("avoidance")) {
    control::AvoidanceParams& av = p->avoidance;
    av.enabled = a->boolean("enabled", true);
    av.time_horizon = a->positive("time_horizon", av.time_horizon);
    av.margin = a->non_negative("margin", av.margin);
    av.obstacle_range = a->positive("obstacle_range", av.obstacle_range);
    av.obstacle_push = a->non_negative("obstacle_push", av.obstacle_push);
    a->done();
  }
}

// herders: count, tracking, noise, placement (formation placement is resolved in place_on_formation).
void read_herders(Obj& root, Scenario& sc, int dim, control::Rng& herder_rng) {
  control::Model& m = sc.model;
  Obj d = root.object("herders");
  const int count = static_cast<int>(d.integer("count", 1, kMaxHerders));
  m.herders.count = count;
  m.herders.tracking_gain = d.positive("tracking_gain", m.herders.tracking_gain);
  m.herders.body_radius = d.non_negative("body_radius", m.herders.body_radius);
  m.herders.max_speed = d.has("max_speed") ? d.positive("max_speed", 1.0) : (d.number("max_speed", 0.0), std::numeric_limits<double>::infinity());
  m.herders.measurement_noise.magnitude = d.non_negative("measurement_noise", 0.0);
  m.herders.measurement_noise.distribution =
      noise_distribution(d.string("measurement_noise_distribution", "uniform", kDistributions));
  m.herders.measurement_noise.hold = d.non_negative("measurement_noise_hold", 0.0);
  m.herders.perfect_tracking = d.boolean("perfect_tracking", false);
  read_vehicle(d, &m.herders);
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
  m.controller.strategy = cc.string("strategy", "point_offset", {"point_offset", "strombom"}) == "strombom"
                              ? control::StrategyKind::kStrombom
                              : control::StrategyKind::kPointOffset;
  if (auto st = cc.optional_object("strombom")) read_strombom_strategy(*st, &m.controller.strombom);
  m.controller.gain = cc.positive("gain", m.controller.gain);
  m.controller.offset = cc.positive("offset", m.controller.offset);
  if (cc.has("radius")) {
    m.controller.radius = cc.positive("radius", 1.0);
  } else {
    cc.number("radius", 0.0);
    const double rs = control::herd_spread(sc.sheep) + m.herd.body_radius;
    m.controller.radius = control::control_radius_for_footprint(rs, std::max(2, m.herders.count));
    sc.radius_from_footprint = true;
  }
  const std::string branch = cc.string("branch", "full", {"full", "paper"});
  m.controller.branch = branch == "paper" ? control::SpeedBranch::kPaper : control::SpeedBranch::kFullMonotone;
  m.controller.spread_beta = cc.positive("spread_beta", m.controller.spread_beta);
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
  if (auto pl = root.optional_object("planner")) {
    PlannerSpec& ps = sc.planner;
    ps.shortest = pl->boolean("shortest", ps.shortest);
    ps.algorithm = pl->string("algorithm", ps.algorithm);
    ps.time_limit = pl->positive("time_limit", ps.time_limit);
    if (ps.time_limit > 3600.0) pl->fail(pl->key("time_limit"), "must be at most 3600 s (docs/cli.md)", json(ps.time_limit));
    ps.margin = pl->non_negative("margin", ps.margin);
    ps.clearance_weight = pl->non_negative("clearance_weight", ps.clearance_weight);
    ps.waypoint_spacing = pl->positive("waypoint_spacing", ps.waypoint_spacing);
    ps.max_replans = static_cast<int>(pl->integer("max_replans", ps.max_replans, 0, 100));
    ps.corridor_tolerance = pl->non_negative("corridor_tolerance", ps.corridor_tolerance);
    pl->done();
  }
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
void randomise_moving(Obj& o, Scenario& sc) {
  const double shift = o.non_negative("time_shift", 0.0);  // [s]
  const double spread = o.non_negative("speed_spread", 0.0);
  if (spread >= 1.0) o.fail(o.key("speed_spread"), "must be < 1 (speeds are scaled by 1 +- it)", json(spread));
  o.done();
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
  if (auto rnd = root.optional_object("moving_random")) randomise_moving(*rnd, sc);
  if (auto a = root.optional_object("moving_avoidance")) {
    sc.moving.given = true;
    sc.moving.avoid = a->string("policy", "avoid", {"avoid", "ignore"}) == "avoid";
    sc.moving.horizon = a->non_negative("horizon", 0.0);
    sc.moving.margin = a->non_negative("margin", 0.0);
    a->done();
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

Scenario load_scenario(const std::string& file) { return parse_scenario(read_scenario_file(file), file); }

namespace {

const char* distribution_name(const control::NoiseParams& n) { return noise_distribution_name(n.distribution); }

json herd_json(const Scenario& s, int dim) {
  const control::HerdParams& h = s.model.herd;
  return {{"positions", points_json(s.sheep, dim)},
          {"repulsion_gain", h.repulsion_gain},
          {"min_distance", h.min_distance},
          {"body_radius", h.body_radius},
          {"flocking", {{"enabled", h.flocking}, {"repulsion", h.flock_repulsion}, {"attraction", h.flock_attraction}}},
          {"noise", {{"motion", h.motion_noise.magnitude}, {"distribution", distribution_name(h.motion_noise)},
                     {"hold", h.motion_noise.hold}}}};
}

// herd.model and herd.strombom, written only when the model is Stroembom's (older results stay as they were).
void add_strombom_herd_json(const control::HerdParams& h, json* herd) {
  if (h.model != control::HerdModelKind::kStrombom) return;
  const control::StrombomHerdParams& p = h.strombom;
  (*herd)["model"] = "strombom";
  (*herd)["strombom"] = {{"agent_radius", p.agent_radius},   {"herder_radius", p.herder_radius},
                         {"agent_repulsion", p.agent_repulsion}, {"herder_repulsion", p.herder_repulsion},
                         {"attraction", p.attraction},       {"inertia", p.inertia},
                         {"noise", p.noise},                 {"step", p.step},
                         {"graze_probability", p.graze_probability}, {"neighbours", p.neighbours},
                         {"tick", p.tick},                   {"length_scale", p.length_scale}};
}

// Vehicle keys (docs/vehicles.md), written only when not the default so older results stay as they were.
void add_vehicle_json(const control::HerderParams& d, json* j) {
  const control::HerderParams def;
  if (d.vehicle != def.vehicle) (*j)["vehicle"] = vehicle_name(d.vehicle);
  if (std::isfinite(d.max_acceleration)) (*j)["max_acceleration"] = d.max_acceleration;
  if (std::isfinite(d.max_turn_rate)) (*j)["max_turn_rate"] = d.max_turn_rate;
  if (d.unicycle_offset != def.unicycle_offset) (*j)["unicycle_offset"] = d.unicycle_offset;
  if (d.control_period != def.control_period) (*j)["control_period"] = d.control_period;
  if (d.measurement_delay != def.measurement_delay) (*j)["measurement_delay"] = d.measurement_delay;
  if (d.actuation_noise != def.actuation_noise) (*j)["actuation_noise"] = d.actuation_noise;
  const control::AvoidanceParams& a = d.avoidance;
  if (a.enabled)
    (*j)["avoidance"] = {{"enabled", true},
                         {"time_horizon", a.time_horizon},
                         {"margin", a.margin},
                         {"obstacle_range", a.obstacle_range},
                         {"obstacle_push", a.obstacle_push}};
}

json herders_json(const Scenario& s, int dim) {
  const control::HerderParams& d = s.model.herders;
  json j = {{"count", d.count},
            {"positions", points_json(s.herders, dim)},
            {"tracking_gain", d.tracking_gain},
            {"body_radius", d.body_radius},
            {"measurement_noise", d.measurement_noise.magnitude},
            {"measurement_noise_distribution", distribution_name(d.measurement_noise)},
            {"measurement_noise_hold", d.measurement_noise.hold},
            {"perfect_tracking", d.perfect_tracking}};
  if (std::isfinite(d.max_speed)) j["max_speed"] = d.max_speed;
  add_vehicle_json(d, &j);
  return j;
}

json controller_json(const Scenario& s, int dim) {
  const control::ControllerParams& c = s.model.controller;
  json j = {{"gain", c.gain},
            {"offset", c.offset},
            {"radius", c.radius},
            {"branch", c.branch == control::SpeedBranch::kPaper ? "paper" : "full"}};
  if (dim == 3) j["spread_beta"] = c.spread_beta;
  if (s.initial_orientation) j["initial_orientation"] = point_json(*s.initial_orientation, 3);
  if (c.strategy == control::StrategyKind::kStrombom) {  // written only when chosen: older results stay as they were
    j["strategy"] = "strombom";
    j["strombom"] = {{"agent_radius", c.strombom.agent_radius}, {"speed", c.strombom.speed},
                     {"stop_factor", c.strombom.stop_factor}, {"drive_arc", c.strombom.drive_arc},
                     {"noise", c.strombom.noise}};
  }
  return j;
}

json planner_json(const PlannerSpec& p) {
  json j = {{"algorithm", p.algorithm},         {"time_limit", p.time_limit},
            {"margin", p.margin},               {"clearance_weight", p.clearance_weight},
            {"waypoint_spacing", p.waypoint_spacing}, {"max_replans", p.max_replans},
            {"corridor_tolerance", p.corridor_tolerance}};
  if (!p.shortest) j["shortest"] = false;  // echoed only when not the default: older results stay byte-identical
  return j;
}

// Large-herd keys (docs/large-herds.md), written only when not the default so older results stay as they were.
void add_large_herd_json(const Scenario& s, json* j) {
  const control::HerdParams& h = s.model.herd;
  const control::HerdParams def;
  json& f = (*j)["herd"]["flocking"];
  if (h.flock_exact_below != def.flock_exact_below) f["exact_below"] = h.flock_exact_below;
  if (h.flock_tolerance != def.flock_tolerance) f["tolerance"] = h.flock_tolerance;
  if (h.flock_cutoff >= 0.0) f["cutoff"] = h.flock_cutoff;
  if (h.walls.response != def.walls.response || h.walls.range != def.walls.range)
    (*j)["herd"]["walls"] = {{"response", h.walls.response == control::WallResponse::kSlide ? "slide" : "none"},
                             {"range", h.walls.range}};
  json& sim = (*j)["simulation"];
  if (s.model.sim.threads > 0) sim["threads"] = s.model.sim.threads;
  if (s.herd_sampling != "auto") sim["herd_sampling"] = s.herd_sampling;
  if (s.herd_sample_size != kHerdSampleSize) sim["herd_sample_size"] = s.herd_sample_size;
}

// moving_obstacles and moving_avoidance, written only when given so that older results stay as they were.
void add_moving_json(const Scenario& s, json* j) {
  const MovingSpec& mv = s.moving;
  const int dim = s.model.controller.dimension;
  if (!mv.obstacles.empty()) {
    json list = json::array();
    for (const control::MovingObstacle& o : mv.obstacles) {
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
    (*j)["moving_obstacles"] = list;
  }
  if (!mv.obstacles.empty() || mv.given)
    (*j)["moving_avoidance"] = {{"policy", mv.avoid ? "avoid" : "ignore"}, {"horizon", mv.horizon}, {"margin", mv.margin}};
}

json simulation_json(const control::SimParams& m) {
  return {{"dt", m.dt},
          {"duration", m.duration},
          {"seed", m.seed},
          {"stop_at_goal", m.stop_at_goal},
          {"waypoint_tolerance", m.waypoint_tolerance},
          {"lookahead", m.lookahead},
          {"sample_interval", m.sample_interval},
          {"record_trajectory", m.record_trajectory},
          {"divergence_distance", m.divergence_distance}};
}

}  // namespace

json to_json(const Scenario& s) {
  const int dim = s.model.controller.dimension;
  json j;
  j["name"] = s.name;
  j["dimension"] = dim;
  j["goal"] = {{"position", point_json(s.mission.goal, dim)}, {"tolerance", s.model.sim.goal_tolerance}};
  if (s.model.sim.success == control::SuccessRule::kAll) j["goal"]["success"] = "all";
  j["herd"] = herd_json(s, dim);
  add_strombom_herd_json(s.model.herd, &j["herd"]);
  j["herders"] = herders_json(s, dim);
  j["controller"] = controller_json(s, dim);
  if (s.map) j["map"] = {{"file", s.map->file}, {"unknown", s.map->unknown_is_free ? "free" : "obstacle"}};
  if (s.map && s.map->bounds) {
    const int d = s.model.controller.dimension;
    auto arr = [d](const control::Vec3& v) {
      json a = json::array();
      for (int i = 0; i < d; ++i) a.push_back(v[i]);
      return a;
    };
    j["map"]["bounds"] = {{"min", arr(s.map->bounds->first)}, {"max", arr(s.map->bounds->second)}};
  }
  j["planner"] = planner_json(s.planner);
  if (s.waypoints_given) j["waypoints"] = points_json(s.mission.waypoints, dim);
  j["simulation"] = simulation_json(s.model.sim);
  add_large_herd_json(s, &j);
  add_moving_json(s, &j);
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
