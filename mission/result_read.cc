// result_from_json: a herd.result/1 JSON read back into the typed Result, strictly, every error naming the key.
// The inverse of to_json(const Result&) (result.cc): keys it leaves out read back as their defaults, so older and
// hand-written results with fewer keys are read too. Unknown keys outside "scenario" are ignored.
#include <cmath>
#include <limits>
#include <utility>

#include "herd/core/error.h"
#include "herd/mission/result.h"
#include "mission/internal/outcome_fields.h"

namespace herd::mission {
using control::Vec3;
using nlohmann::json;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

//! Reads values of one result file; every failure is InputError(file, key, rule).
class Reader {
 public:
  Reader(std::string file, int dim) : file_(std::move(file)), dim_(dim) {}

  [[noreturn]] void fail(const std::string& key, const std::string& rule) const { throw InputError(file_, key, rule); }

  static const json* child(const json& obj, const char* key) {
    if (!obj.is_object()) return nullptr;
    const auto it = obj.find(key);
    return it == obj.end() ? nullptr : &*it;
  }
  //! The child, or null when absent or JSON null.
  static const json* present(const json& obj, const char* key) {
    const json* c = child(obj, key);
    return c && !c->is_null() ? c : nullptr;
  }
  const json& need(const json& obj, const char* key, const std::string& path) const {
    const json* c = child(obj, key);
    if (!c) fail(path, "is required");
    return *c;
  }
  //! Optional object: absent or null gives nullptr.
  const json* object(const json& obj, const char* key, const std::string& path) const {
    const json* c = present(obj, key);
    if (c && !c->is_object()) fail(path, std::string("expected an object, got ") + c->type_name());
    return c;
  }
  const json* array(const json& obj, const char* key, const std::string& path, const char* what) const {
    const json* c = present(obj, key);
    if (c && !c->is_array()) fail(path, std::string("expected an array of ") + what + ", got " + c->type_name());
    return c;
  }

  double number(const json& j, const std::string& path) const {
    if (!j.is_number()) fail(path, std::string("expected a number, got ") + j.type_name());
    const double v = j.get<double>();
    if (!std::isfinite(v)) fail(path, "expected a finite number");
    return v;
  }
  //! Absent or null: nullopt.
  std::optional<double> opt_number(const json& obj, const char* key, const std::string& path) const {
    const json* c = present(obj, key);
    if (!c) return std::nullopt;
    return number(*c, path);
  }
  //! A metric of the outcome: absent = `def`; null = not finite (NaN), as the JSON writes NaN and infinities.
  double metric(const json& obj, const char* key, const std::string& path, double def = 0.0) const {
    const json* c = child(obj, key);
    if (!c) return def;
    return c->is_null() ? kNaN : number(*c, path);
  }
  long long integer(const json& j, const std::string& path, long long lo) const {
    if (!j.is_number_integer() || j.get<long long>() < lo)
      fail(path, "expected an integer >= " + std::to_string(lo) + ", got " + j.dump());
    return j.get<long long>();
  }
  long long opt_integer(const json& obj, const char* key, const std::string& path, long long lo, long long def) const {
    const json* c = present(obj, key);
    return c ? integer(*c, path, lo) : def;
  }
  std::string string(const json& obj, const char* key, const std::string& path) const {
    const json* c = present(obj, key);
    if (!c) return "";
    if (!c->is_string()) fail(path, std::string("expected a string, got ") + c->type_name());
    return c->get<std::string>();
  }

  Vec3 position(const json& j, const std::string& path) const {
    const std::string shape = dim_ == 2 ? "[x, y]" : "[x, y, z]";
    if (!j.is_array() || static_cast<int>(j.size()) != dim_)
      fail(path, "expected a position " + shape + " (" + std::to_string(dim_) + " numbers)");
    Vec3 p = Vec3::Zero();
    for (int k = 0; k < dim_; ++k) {
      if (!j[k].is_number() || !std::isfinite(j[k].get<double>()))
        fail(path, "expected a position " + shape + " of finite numbers");
      p[k] = j[k].get<double>();
    }
    return p;
  }
  std::vector<Vec3> positions(const json& j, const std::string& path) const {
    if (!j.is_array()) fail(path, std::string("expected an array of positions, got ") + j.type_name());
    std::vector<Vec3> out;
    out.reserve(j.size());
    for (std::size_t i = 0; i < j.size(); ++i) {
      if (!j[i].is_array()) fail(path, "expected an array of positions");
      out.push_back(position(j[i], path + "[" + std::to_string(i) + "]"));
    }
    return out;
  }
  //! `allow_null`: null entries read as NaN (per-sample series where a value was not finite).
  std::vector<double> numbers(const json& j, const std::string& path, bool allow_null) const {
    if (!j.is_array()) fail(path, std::string("expected an array of numbers, got ") + j.type_name());
    std::vector<double> out;
    out.reserve(j.size());
    for (std::size_t i = 0; i < j.size(); ++i)
      out.push_back(allow_null && j[i].is_null() ? kNaN : number(j[i], path + "[" + std::to_string(i) + "]"));
    return out;
  }

  int dim() const { return dim_; }
  const std::string& file() const { return file_; }

 private:
  std::string file_;
  int dim_;
};

std::string idx(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }

// ---------------------------------------------------------------------------------------------------------------
// scenario

Scenario read_scenario(const json& root, const std::string& source) {
  const Reader top(source, 2);
  const json& sc = top.need(root, "scenario", "scenario");
  if (!sc.is_object()) top.fail("scenario", std::string("expected an object, got ") + sc.type_name());
  std::string file = source;
  if (const json* f = Reader::present(root, "scenario_file")) {
    if (!f->is_string()) top.fail("scenario_file", std::string("expected a string, got ") + f->type_name());
    if (!f->get<std::string>().empty()) file = f->get<std::string>();
  }
  Scenario s;
  try {
    s = parse_scenario(sc, file);
  } catch (const Error& e) {
    // The scenario's own key, inside the result (the file is the result's).
    throw InputError(source, e.key().empty() ? "scenario" : "scenario." + e.key(), e.rule());
  }
  // The warnings as the run recorded them.
  if (const json* w = top.array(root, "warnings", "warnings", "strings")) {
    s.warnings.clear();
    for (std::size_t i = 0; i < w->size(); ++i) {
      if (!(*w)[i].is_string())
        top.fail(idx("warnings", i), std::string("expected a string, got ") + (*w)[i].type_name());
      s.warnings.push_back((*w)[i].get<std::string>());
    }
  }
  return s;
}

// ---------------------------------------------------------------------------------------------------------------
// plan

PlanStatus plan_status(const Reader& rd, const json& plan) {
  const std::string s = rd.string(plan, "status", "plan.status");
  for (PlanStatus v : {PlanStatus::kExact, PlanStatus::kApproximate, PlanStatus::kFailed, PlanStatus::kSkipped})
    if (s == to_string(v)) return v;
  if (!Reader::present(plan, "status")) rd.fail("plan.status", "is required");
  rd.fail("plan.status", "expected one of exact, approximate, failed, skipped, got \"" + s + "\"");
}

PlanReport read_plan(const Reader& rd, const json& root) {
  PlanReport p;
  const json* plan = rd.object(root, "plan", "plan");
  if (!plan) return p;
  p.status = plan_status(rd, *plan);
  p.reason = rd.string(*plan, "reason", "plan.reason");
  p.message = rd.string(*plan, "message", "plan.message");
  p.algorithm = rd.string(*plan, "algorithm", "plan.algorithm");
  p.planning_time = rd.opt_number(*plan, "planning_time", "plan.planning_time");
  if (const json* t = rd.object(*plan, "timing", "plan.timing")) {
    PlanTimingReport pt;
    auto part = [&](const char* key, double* v) {
      *v = rd.opt_number(*t, key, std::string("plan.timing.") + key).value_or(0.0);
    };
    part("read", &pt.read);
    part("distance_field", &pt.distance_field);
    part("search", &pt.search);
    part("improve", &pt.improve);
    part("solve", &pt.solve);
    part("verify", &pt.verify);
    part("analysis", &pt.analysis);
    p.timing = pt;
  }
  p.footprint_radius = rd.opt_number(*plan, "footprint_radius", "plan.footprint_radius");
  p.start_clearance = rd.opt_number(*plan, "start_clearance", "plan.start_clearance");
  p.goal_clearance = rd.opt_number(*plan, "goal_clearance", "plan.goal_clearance");
  p.length = rd.opt_number(*plan, "length", "plan.length");
  p.min_clearance = rd.opt_number(*plan, "min_clearance", "plan.min_clearance");
  if (const json* w = Reader::present(*plan, "waypoints")) p.waypoints = rd.positions(*w, "plan.waypoints");
  p.max_feasible_footprint = rd.opt_number(*plan, "max_feasible_footprint", "plan.max_feasible_footprint");
  if (const json* b = Reader::present(*plan, "bottleneck")) p.bottleneck = rd.position(*b, "plan.bottleneck");
  p.start_check = rd.string(*plan, "start_check", "plan.start_check");
  p.approach_failure = rd.string(*plan, "approach_failure", "plan.approach_failure");
  return p;
}

// ---------------------------------------------------------------------------------------------------------------
// simulation

control::RunStatus run_status(const Reader& rd, const json& sim) {
  using control::RunStatus;
  if (!Reader::present(sim, "status")) rd.fail("simulation.status", "is required");
  const std::string s = rd.string(sim, "status", "simulation.status");
  for (RunStatus v : {RunStatus::kRunning, RunStatus::kReachedGoal, RunStatus::kTimeout, RunStatus::kCollision,
                      RunStatus::kDiverged, RunStatus::kStalled, RunStatus::kCancelled})
    if (s == control::to_string(v)) return v;
  rd.fail("simulation.status",
          "expected one of reached_goal, timeout, collision, diverged, stalled, cancelled, running, got \"" + s + "\"");
}

//! A per-sample array of the trajectory: absent = empty; else exactly n entries.
const json* sampled(const Reader& rd, const json& tr, const char* key, const std::string& path, std::size_t n) {
  const json* c = Reader::present(tr, key);
  if (!c) return nullptr;
  if (!c->is_array())
    rd.fail(path, std::string("expected an array (one entry per sample of 't'), got ") + c->type_name());
  if (c->size() != n)
    rd.fail(path,
            "expected " + std::to_string(n) + " entries (one per sample of 't'), got " + std::to_string(c->size()));
  return c;
}

//! Positions of the bodies (`name`, e.g. "herders") at each sample; `need_one`: at least one body per sample;
//! `same_count`: every sample holds as many as the first.
std::vector<std::vector<Vec3>> bodies(const Reader& rd, const json& j, const std::string& path, const std::string& name,
                                      bool need_one, bool same_count) {
  std::vector<std::vector<Vec3>> out;
  out.reserve(j.size());
  for (std::size_t k = 0; k < j.size(); ++k) {
    const std::string p = idx(path, k);
    if (need_one && (!j[k].is_array() || j[k].empty())) rd.fail(p, "expected an array of positions");
    out.push_back(rd.positions(j[k], p));
    if (same_count && k > 0 && out[k].size() != out[0].size())
      rd.fail(p, "expected " + std::to_string(out[0].size()) + " " + name + " as in " + name + "[0], got " +
                     std::to_string(out[k].size()));
  }
  return out;
}

void read_trajectory(const Reader& rd, const json& tr, SimulationReport* s) {
  const std::string base = "simulation.trajectory";
  control::Trajectory& out = s->outcome.trajectory;
  out.t = rd.numbers(rd.need(tr, "t", base + ".t"), base + ".t", false);
  const std::size_t n = out.t.size();
  for (std::size_t k = 1; k < n; ++k)
    if (out.t[k] < out.t[k - 1]) rd.fail(idx(base + ".t", k), "times must not decrease");
  const json* herd = sampled(rd, tr, "herd", base + ".herd", n);
  if (!herd) rd.fail(base + ".herd", "is required");
  out.herd = bodies(rd, *herd, base + ".herd", "herd", true, false);
  if (const json* h = sampled(rd, tr, "herders", base + ".herders", n))
    out.herders = bodies(rd, *h, base + ".herders", "herders", false, true);
  if (const json* op = sampled(rd, tr, "offset_point", base + ".offset_point", n))
    out.offset_point = rd.positions(*op, base + ".offset_point");
  if (const json* od = sampled(rd, tr, "offset_distance", base + ".offset_distance", n))
    out.offset_distance = rd.numbers(*od, base + ".offset_distance", true);
  if (const json* sp = sampled(rd, tr, "spread", base + ".spread", n))
    out.spread = rd.numbers(*sp, base + ".spread", true);
  if (const json* tg = sampled(rd, tr, "target", base + ".target", n))
    for (std::size_t k = 0; k < n; ++k)
      out.target.push_back(static_cast<std::size_t>(rd.integer((*tg)[k], idx(base + ".target", k), 0)));
  for (const char* key : {"herder_heading", "herder_speed"}) {  // per sample, one number per herder
    const json* a = sampled(rd, tr, key, base + "." + key, n);
    if (!a) continue;
    auto& rows = std::string(key) == "herder_heading" ? out.herder_heading : out.herder_speed;
    for (std::size_t k = 0; k < n; ++k) rows.push_back(rd.numbers((*a)[k], idx(base + "." + key, k), true));
  }
  if (const json* c = sampled(rd, tr, "herd_clearance", base + ".herd_clearance", n))
    s->series.herd_clearance = rd.numbers(*c, base + ".herd_clearance", true);
  if (const json* c = sampled(rd, tr, "herder_clearance", base + ".herder_clearance", n))
    s->series.herder_clearance = rd.numbers(*c, base + ".herder_clearance", true);
  if (const json* c = sampled(rd, tr, "route_deviation", base + ".route_deviation", n))
    s->series.route_deviation = rd.numbers(*c, base + ".route_deviation", true);
}

ReplanEvent read_replan(const Reader& rd, const json& e, const std::string& path) {
  if (!e.is_object()) rd.fail(path, std::string("expected an object, got ") + e.type_name());
  ReplanEvent ev;
  ev.t = rd.opt_number(e, "t", path + ".t").value_or(0.0);
  ev.position = rd.position(rd.need(e, "position", path + ".position"), path + ".position");
  ev.deviation = rd.opt_number(e, "deviation", path + ".deviation").value_or(0.0);
  ev.status = rd.string(e, "status", path + ".status");
  ev.footprint_radius = rd.opt_number(e, "footprint_radius", path + ".footprint_radius");
  ev.length = rd.opt_number(e, "length", path + ".length");
  ev.reason = rd.string(e, "reason", path + ".reason");
  return ev;
}

ApproachEvent read_approach(const Reader& rd, const json& e, const std::string& path) {
  if (!e.is_object()) rd.fail(path, std::string("expected an object, got ") + e.type_name());
  ApproachEvent ev;
  ev.herder = static_cast<int>(rd.opt_integer(e, "herder", path + ".herder", 0, 0));
  ev.t = rd.opt_number(e, "t", path + ".t").value_or(0.0);
  ev.status = rd.string(e, "status", path + ".status");
  ev.length = rd.opt_number(e, "length", path + ".length");
  ev.reason = rd.string(e, "reason", path + ".reason");
  return ev;
}

//! The map metrics of a monitored run: route deviation, replans, approach routes, the route followed.
void read_monitor(const Reader& rd, const json& sim, SimulationReport* s) {
  for (const char* key : {"route_deviation", "replans", "approach", "route"})
    if (Reader::child(sim, key)) s->monitored = true;
  if (const json* rd_obj = rd.object(sim, "route_deviation", "simulation.route_deviation")) {
    s->route_deviation.max = rd.opt_number(*rd_obj, "max", "simulation.route_deviation.max").value_or(0.0);
    s->route_deviation.mean = rd.opt_number(*rd_obj, "mean", "simulation.route_deviation.mean").value_or(0.0);
    s->route_deviation.corridor_tolerance =
        rd.opt_number(*rd_obj, "corridor_tolerance", "simulation.route_deviation.corridor_tolerance").value_or(0.0);
  }
  if (const json* rp = rd.array(sim, "replans", "simulation.replans", "events"))
    for (std::size_t i = 0; i < rp->size(); ++i)
      s->replans.push_back(read_replan(rd, (*rp)[i], idx("simulation.replans", i)));
  if (const json* ap = rd.array(sim, "approach", "simulation.approach", "events"))
    for (std::size_t i = 0; i < ap->size(); ++i)
      s->approach.push_back(read_approach(rd, (*ap)[i], idx("simulation.approach", i)));
  if (const json* r = Reader::present(sim, "route")) s->route = rd.positions(*r, "simulation.route");
  if (const json* t = rd.object(sim, "tracking", "simulation.tracking")) {
    TrackingReport tr;
    tr.bound = rd.opt_number(*t, "bound", "simulation.tracking.bound").value_or(0.0);
    tr.corridor_clearance =
        rd.opt_number(*t, "corridor_clearance", "simulation.tracking.corridor_clearance").value_or(0.0);
    tr.lookahead = rd.opt_number(*t, "lookahead", "simulation.tracking.lookahead").value_or(0.0);
    tr.max_deviation = rd.opt_number(*t, "max_deviation", "simulation.tracking.max_deviation").value_or(0.0);
    tr.holds = static_cast<std::size_t>(rd.opt_integer(*t, "holds", "simulation.tracking.holds", 0, 0));
    tr.lag_bound = rd.opt_number(*t, "lag_bound", "simulation.tracking.lag_bound").value_or(0.0);
    tr.max_lag = rd.opt_number(*t, "max_lag", "simulation.tracking.max_lag").value_or(0.0);
    s->tracking = tr;
  }
}

//! simulation.moving_obstacles and simulation.trajectory.moving_obstacles (one entry per sample).
void read_moving(const Reader& rd, const json& sim, SimulationReport* s) {
  const std::string base = "simulation.moving_obstacles";
  const json* m = rd.object(sim, "moving_obstacles", base);
  if (!m) return;
  MovingReport r;
  r.avoid = rd.string(*m, "policy", base + ".policy") != "ignore";
  r.horizon = rd.opt_number(*m, "horizon", base + ".horizon").value_or(0.0);
  r.braking_distance = rd.opt_number(*m, "braking_distance", base + ".braking_distance").value_or(0.0);
  r.footprint = rd.opt_number(*m, "footprint", base + ".footprint").value_or(0.0);
  r.min_clearance = rd.opt_number(*m, "min_clearance", base + ".min_clearance").value_or(0.0);
  r.hold_time = rd.opt_number(*m, "hold_time", base + ".hold_time").value_or(0.0);
  r.holds = static_cast<int>(rd.opt_integer(*m, "holds", base + ".holds", 0, 0));
  r.hold_travel = rd.opt_number(*m, "hold_travel", base + ".hold_travel").value_or(0.0);
  if (const json* c = rd.object(*m, "contact", base + ".contact")) {
    MovingContact mc;
    mc.obstacle = static_cast<int>(rd.opt_integer(*c, "obstacle", base + ".contact.obstacle", 0, 0));
    mc.body = rd.string(*c, "body", base + ".contact.body");
    mc.t = rd.opt_number(*c, "t", base + ".contact.t").value_or(0.0);
    mc.clearance = rd.opt_number(*c, "clearance", base + ".contact.clearance").value_or(0.0);
    r.contact = mc;
  }
  const json* tr = rd.object(sim, "trajectory", "simulation.trajectory");
  const json* t = tr ? Reader::present(*tr, "t") : nullptr;
  if (t && t->is_array())
    if (const json* p = sampled(rd, *tr, "moving_obstacles", "simulation.trajectory.moving_obstacles", t->size()))
      r.positions = bodies(rd, *p, "simulation.trajectory.moving_obstacles", "moving_obstacles", false, true);
  s->moving = std::move(r);
}

//! Collision counts and smallest clearances.
void read_collisions(const Reader& rd, const json& sim, CollisionSummary* c) {
  if (const json* co = rd.object(sim, "collisions", "simulation.collisions")) {
    c->herd_collisions = static_cast<int>(rd.opt_integer(*co, "herd", "simulation.collisions.herd", 0, 0));
    c->herder_collisions = static_cast<int>(rd.opt_integer(*co, "herders", "simulation.collisions.herders", 0, 0));
  }
  if (const json* mc = rd.object(sim, "min_clearance", "simulation.min_clearance")) {
    c->herd_clearance = rd.opt_number(*mc, "herd", "simulation.min_clearance.herd");
    c->herder_clearance = rd.opt_number(*mc, "herders", "simulation.min_clearance.herders");
  }
}

//! The outcome figures of mission/internal/outcome_fields.h (the list result.cc writes).
void read_outcome_figures(const Reader& rd, const json& sim, control::Outcome* o) {
  for (const auto& n : outcome_fields::kNumbers) o->*n.member = rd.metric(sim, n.key, std::string("simulation.") + n.key);
  for (const auto& c : outcome_fields::kCounts) {
    const json* holder = c.parent ? Reader::child(sim, c.parent) : &sim;
    if (!holder || !holder->is_object()) continue;
    const std::string path = std::string("simulation.") + (c.parent ? std::string(c.parent) + "." : "") + c.key;
    o->*c.member = static_cast<std::size_t>(rd.opt_integer(*holder, c.key, path, 0, 0));
  }
}

std::optional<SimulationReport> read_simulation(const Reader& rd, const json& root) {
  const json* sim = rd.object(root, "simulation", "simulation");
  if (!sim) return std::nullopt;
  SimulationReport s;
  control::Outcome& o = s.outcome;
  o.status = run_status(rd, *sim);
  o.reason = rd.string(*sim, "reason", "simulation.reason");
  // A start check that failed leaves only status and reason: the loop never ran.
  s.started = false;
  for (const auto& kv : sim->items())
    if (kv.key() != "status" && kv.key() != "reason") s.started = true;
  o.time_to_goal = rd.opt_number(*sim, "time_to_goal", "simulation.time_to_goal");
  read_outcome_figures(rd, *sim, &o);
  if (const json* hd = Reader::present(*sim, "herder_distance"))
    o.herder_distance = rd.numbers(*hd, "simulation.herder_distance", true);
  read_collisions(rd, *sim, &s.collisions);
  read_monitor(rd, *sim, &s);
  read_moving(rd, *sim, &s);
  if (const json* tr = rd.object(*sim, "trajectory", "simulation.trajectory")) read_trajectory(rd, *tr, &s);
  return s;
}

// ---------------------------------------------------------------------------------------------------------------
// failure, timing

Failure read_failure(const Reader& rd, const json& root) {
  Failure f;
  const json* fj = rd.object(root, "failure", "failure");
  if (!fj) return f;
  const std::string stage = rd.string(*fj, "stage", "failure.stage");
  bool known = false;
  for (Stage s : {Stage::kNone, Stage::kPlan, Stage::kStart, Stage::kApproach, Stage::kSimulation})
    if (stage == to_string(s)) {
      f.stage = s;
      known = true;
    }
  if (!known) rd.fail("failure.stage", "expected one of plan, start, approach, simulation, got \"" + stage + "\"");
  f.reason = rd.string(*fj, "reason", "failure.reason");
  f.message = rd.string(*fj, "message", "failure.message");
  return f;
}

std::optional<Timing> read_timing(const Reader& rd, const json& root) {
  const json* tj = rd.object(root, "timing", "timing");
  if (!tj) return std::nullopt;
  Timing t;
  t.load = rd.opt_number(*tj, "load", "timing.load").value_or(0.0);
  t.plan = rd.opt_number(*tj, "plan", "timing.plan");
  t.simulate = rd.opt_number(*tj, "simulate", "timing.simulate");
  return t;
}

}  // namespace

Result result_from_json(const json& j, const std::string& source) {
  const Reader top(source, 2);
  if (!j.is_object()) top.fail("schema", std::string("expected a result object (herd.result/1), got ") + j.type_name());
  const json* schema = Reader::child(j, "schema");
  if (!schema) top.fail("schema", "is required (\"herd.result/1\")");
  if (!schema->is_string() || schema->get<std::string>().rfind("herd.result/1", 0) != 0)
    top.fail("schema", "expected \"herd.result/1\", got " + schema->dump());
  Result r;
  r.scenario = read_scenario(j, source);
  const Reader rd(source, r.scenario.model.controller.dimension);
  r.plan = read_plan(rd, j);
  r.simulation = read_simulation(rd, j);
  r.failure = read_failure(rd, j);
  r.timing = read_timing(rd, j);
  return r;
}

}  // namespace herd::mission
