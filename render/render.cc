// `herd render`: results and batches as self-contained SVG. Layout, colours and projections: docs/render.md.
#include "apps/render_svg.h"

#include "apps/batch_runner.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <utility>

#include "apps/common.h"

#if defined(HERD_HAVE_MAPS) && __has_include("maps/grid.h")
#define HERD_RENDER_MAPS 1
#include <Eigen/Core>

#include "maps/grid.h"
#include "maps/world.h"
#endif

namespace herd::app {
namespace {
namespace fs = std::filesystem;
namespace col = render_colors;
using nlohmann::json;
using P = std::array<double, 3>;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// ---------------------------------------------------------------------------------------------------------------
// Text helpers

std::string num(double v, int prec = 1) {
  if (!std::isfinite(v)) return "0";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", prec, v);
  std::string s(buf);
  if (s.find('.') != std::string::npos) {
    while (!s.empty() && s.back() == '0') s.pop_back();
    if (!s.empty() && s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}

std::string fixed(double v, int prec) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", prec, v);
  return buf;
}

std::string xml_escape(const std::string& s) {
  std::string o;
  o.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      case '\'': o += "&apos;"; break;
      default:
        // Control characters are not allowed in XML 1.0.
        if (static_cast<unsigned char>(c) < 0x20 && c != '\n' && c != '\t') o += ' ';
        else o += c;
    }
  }
  return o;
}

//! At most n bytes of s (never cutting a UTF-8 sequence), with "..." when shortened.
std::string shorten(const std::string& s, std::size_t n) {
  if (s.size() <= n) return s;
  std::size_t cut = n > 3 ? n - 3 : 0;
  while (cut > 0 && (static_cast<unsigned char>(s[cut]) & 0xC0) == 0x80) --cut;
  return s.substr(0, cut) + "...";
}

//! The last n bytes of s (never cutting a UTF-8 sequence), with "..." in front when shortened.
std::string shorten_front(const std::string& s, std::size_t n) {
  if (s.size() <= n) return s;
  std::size_t from = s.size() - (n > 3 ? n - 3 : 0);
  while (from < s.size() && (static_cast<unsigned char>(s[from]) & 0xC0) == 0x80) ++from;
  return "..." + s.substr(from);
}

//! A "nice" step (1, 2 or 5 times a power of ten) near range / target_count.
double nice_step(double range, double target_count) {
  if (!(range > 0.0) || !std::isfinite(range)) return 1.0;
  const double raw = range / std::max(1.0, target_count);
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / p;
  const double m = f < 1.5 ? 1.0 : f < 3.5 ? 2.0 : f < 7.5 ? 5.0 : 10.0;
  return m * p;
}

//! Multiples of step in [lo, hi] (at most 200, none for degenerate input), computed without accumulating error.
std::vector<double> ticks(double lo, double hi, double step, double slack = 1e-9) {
  std::vector<double> out;
  if (!(step > 0.0) || !std::isfinite(lo) || !std::isfinite(hi) || !(hi >= lo)) return out;
  const double first = std::ceil(lo / step);
  const double count = std::floor((hi + slack * step) / step) - first + 1.0;
  if (!std::isfinite(first) || !(count >= 1.0) || count > 200.0) return out;
  for (int i = 0; i < static_cast<int>(count); ++i) out.push_back((first + i) * step);
  return out;
}

int decimals_for(double step) {
  if (step >= 1.0) return 0;
  return std::min(6, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
}

// ---------------------------------------------------------------------------------------------------------------
// SVG writer

class Svg {
 public:
  void raw(const std::string& s) { out_ += s; }
  void line(double x1, double y1, double x2, double y2, const std::string& attrs) {
    out_ += "<line x1=\"" + num(x1) + "\" y1=\"" + num(y1) + "\" x2=\"" + num(x2) + "\" y2=\"" + num(y2) + "\" " +
            attrs + "/>\n";
  }
  void rect(double x, double y, double w, double h, const std::string& attrs) {
    out_ += "<rect x=\"" + num(x) + "\" y=\"" + num(y) + "\" width=\"" + num(std::max(0.0, w)) + "\" height=\"" +
            num(std::max(0.0, h)) + "\" " + attrs + "/>\n";
  }
  void circle(double x, double y, double r, const std::string& attrs) {
    out_ += "<circle cx=\"" + num(x) + "\" cy=\"" + num(y) + "\" r=\"" + num(std::max(0.0, r), 2) + "\" " + attrs +
            "/>\n";
  }
  void text(double x, double y, const std::string& s, const std::string& attrs = "") {
    out_ += "<text x=\"" + num(x) + "\" y=\"" + num(y) + "\"" + (attrs.empty() ? "" : " " + attrs) + ">" +
            xml_escape(s) + "</text>\n";
  }
  void polyline(const std::vector<std::array<double, 2>>& pts, const std::string& attrs) {
    if (pts.size() < 2) return;
    std::string d = "M";
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (i == 1) d += "L";
      d += num(pts[i][0]) + " " + num(pts[i][1]) + " ";
    }
    d.pop_back();
    out_ += "<path d=\"" + d + "\" fill=\"none\" " + attrs + "/>\n";
  }
  const std::string& str() const { return out_; }

 private:
  std::string out_;
};

std::string stroke(const RenderColor& c, double width, const std::string& extra = "") {
  return std::string("stroke=\"") + c.hex + "\" stroke-width=\"" + num(width, 2) + "\"" +
         (extra.empty() ? "" : " " + extra);
}
std::string fill(const RenderColor& c, const std::string& extra = "") {
  return std::string("fill=\"") + c.hex + "\"" + (extra.empty() ? "" : " " + extra);
}

// ---------------------------------------------------------------------------------------------------------------
// Input: a result JSON read into plain data, every malformed key reported by name.

class Source {
 public:
  explicit Source(std::string file, std::string prefix = "") : file_(std::move(file)), prefix_(std::move(prefix)) {}
  [[noreturn]] void fail(const std::string& key, const std::string& rule) const {
    throw InputError(file_ + ": " + prefix_ + "key '" + key + "': " + rule);
  }
  const std::string& file() const { return file_; }

 private:
  std::string file_;
  std::string prefix_;
};

std::string type_name(const json& j) { return j.type_name(); }

const json* child(const json& obj, const char* key) {
  if (!obj.is_object()) return nullptr;
  const auto it = obj.find(key);
  return it == obj.end() ? nullptr : &*it;
}

const json& need(const Source& src, const json& obj, const char* key, const std::string& path) {
  const json* c = child(obj, key);
  if (!c) src.fail(path, "is required");
  return *c;
}

const json& need_object(const Source& src, const json& obj, const char* key, const std::string& path) {
  const json& c = need(src, obj, key, path);
  if (!c.is_object()) src.fail(path, "expected an object, got " + type_name(c));
  return c;
}

double as_number(const Source& src, const json& j, const std::string& path) {
  if (!j.is_number()) src.fail(path, "expected a number, got " + type_name(j));
  const double v = j.get<double>();
  if (!std::isfinite(v)) src.fail(path, "expected a finite number");
  return v;
}

//! Optional number: absent or null gives nullopt.
std::optional<double> opt_number(const Source& src, const json& obj, const char* key, const std::string& path) {
  const json* c = child(obj, key);
  if (!c || c->is_null()) return std::nullopt;
  return as_number(src, *c, path);
}

std::string opt_string(const Source& src, const json& obj, const char* key, const std::string& path) {
  const json* c = child(obj, key);
  if (!c || c->is_null()) return "";
  if (!c->is_string()) src.fail(path, "expected a string, got " + type_name(*c));
  return c->get<std::string>();
}

P as_position(const Source& src, const json& j, const std::string& path, int dim) {
  const std::string shape = dim == 2 ? "[x, y]" : "[x, y, z]";
  if (!j.is_array() || static_cast<int>(j.size()) != dim)
    src.fail(path, "expected a position " + shape + " (" + std::to_string(dim) + " numbers)");
  P p{0.0, 0.0, 0.0};
  for (int k = 0; k < dim; ++k) {
    if (!j[k].is_number() || !std::isfinite(j[k].get<double>()))
      src.fail(path, "expected a position " + shape + " of finite numbers");
    p[k] = j[k].get<double>();
  }
  return p;
}

std::vector<P> as_positions(const Source& src, const json& j, const std::string& path, int dim) {
  if (!j.is_array()) src.fail(path, "expected an array of positions, got " + type_name(j));
  std::vector<P> out;
  out.reserve(j.size());
  for (std::size_t i = 0; i < j.size(); ++i) {
    if (!j[i].is_array()) src.fail(path, "expected an array of positions");
    out.push_back(as_position(src, j[i], path + "[" + std::to_string(i) + "]", dim));
  }
  return out;
}

std::vector<double> as_numbers(const Source& src, const json& j, const std::string& path, bool allow_null = false) {
  if (!j.is_array()) src.fail(path, "expected an array of numbers, got " + type_name(j));
  std::vector<double> out;
  out.reserve(j.size());
  for (std::size_t i = 0; i < j.size(); ++i) {
    if (allow_null && j[i].is_null()) {
      out.push_back(kNaN);
      continue;
    }
    out.push_back(as_number(src, j[i], path + "[" + std::to_string(i) + "]"));
  }
  return out;
}

struct Series {
  std::string label;
  RenderColor color;
  std::string dash;  // "" = solid
  std::vector<double> x, y;
  double width{1.5};
  double opacity{1.0};
};

struct RunData {
  int dim{2};
  std::string name;
  P goal{};
  double tolerance{0.0};
  double offset{0.0};
  double control_radius{0.0};
  double herd_body{0.0};
  double herder_body{0.0};
  std::vector<P> herd0, herders0;
  std::string map_file, map_unknown, scenario_file;
  // plan
  std::string plan_status, plan_reason, plan_message;
  std::vector<P> route;
  std::optional<P> bottleneck;
  std::optional<double> footprint, plan_length, plan_clearance;
  // simulation
  bool has_sim{false};
  std::string sim_status, sim_reason;
  std::optional<double> time_to_goal, final_goal_distance;
  std::optional<double> collisions_herd, collisions_herders, clear_herd, clear_herders;
  // trajectory
  std::vector<double> t;
  std::vector<std::vector<P>> herd, herders;
  std::vector<P> offset_point;
  std::vector<double> offset_distance;
  std::vector<std::pair<std::string, std::vector<double>>> clearance;  // per-sample arrays from the result
  std::vector<double> route_deviation;                                  // per sample [m], when recorded
  std::optional<double> corridor_tolerance;                             // [m]
  std::vector<P> final_route;                                           // after replanning, if it changed
  struct Replan {
    double t;
    P position;
    std::string status;
    std::optional<double> footprint;
  };
  std::vector<Replan> replans;
  std::vector<std::string> warnings;
};

void read_sample_arrays(const Source& src, const json& tr, const std::string& base, std::size_t n, RunData& r) {
  // Per-sample clearance, in whichever shape the writer chose: an array, or an object of arrays.
  for (const char* key : {"clearance", "min_clearance", "herd_clearance", "herder_clearance", "herders_clearance"}) {
    const json* c = child(tr, key);
    if (!c || c->is_null()) continue;
    const std::string path = base + "." + key;
    auto check = [&](const std::vector<double>& v, const std::string& p) {
      if (v.size() != n)
        src.fail(p, "expected " + std::to_string(n) + " entries (one per sample of 't'), got " + std::to_string(v.size()));
    };
    if (c->is_object()) {
      for (const auto& [k, v] : c->items()) {
        auto vals = as_numbers(src, v, path + "." + k, true);
        check(vals, path + "." + k);
        r.clearance.emplace_back(k + " clearance", std::move(vals));
      }
    } else {
      auto vals = as_numbers(src, *c, path, true);
      check(vals, path);
      std::string label = key;
      std::replace(label.begin(), label.end(), '_', ' ');
      r.clearance.emplace_back(label, std::move(vals));
    }
  }
}

RunData parse_result(const json& root, const std::string& file) {
  const Source src(file);
  RunData r;
  if (!root.is_object()) src.fail("schema", "expected a result object (herd.result/1), got " + type_name(root));
  const json* schema = child(root, "schema");
  if (!schema) src.fail("schema", "is required (\"herd.result/1\")");
  if (!schema->is_string() || schema->get<std::string>().rfind("herd.result/1", 0) != 0)
    src.fail("schema", "expected \"herd.result/1\", got " + schema->dump());
  const json& sc = need_object(src, root, "scenario", "scenario");
  const json& dim = need(src, sc, "dimension", "scenario.dimension");
  if (!dim.is_number_integer() || (dim.get<int>() != 2 && dim.get<int>() != 3))
    src.fail("scenario.dimension", "expected 2 or 3, got " + dim.dump());
  r.dim = dim.get<int>();
  r.name = opt_string(src, sc, "name", "scenario.name");
  const json& goal = need_object(src, sc, "goal", "scenario.goal");
  r.goal = as_position(src, need(src, goal, "position", "scenario.goal.position"), "scenario.goal.position", r.dim);
  r.tolerance = opt_number(src, goal, "tolerance", "scenario.goal.tolerance").value_or(0.0);
  if (const json* herd = child(sc, "herd")) {
    if (const json* p = child(*herd, "positions")) r.herd0 = as_positions(src, *p, "scenario.herd.positions", r.dim);
    r.herd_body = opt_number(src, *herd, "body_radius", "scenario.herd.body_radius").value_or(0.0);
  }
  if (const json* hs = child(sc, "herders")) {
    if (const json* p = child(*hs, "positions")) r.herders0 = as_positions(src, *p, "scenario.herders.positions", r.dim);
    r.herder_body = opt_number(src, *hs, "body_radius", "scenario.herders.body_radius").value_or(0.0);
  }
  if (const json* c = child(sc, "controller")) {
    r.control_radius = opt_number(src, *c, "radius", "scenario.controller.radius").value_or(0.0);
    r.offset = opt_number(src, *c, "offset", "scenario.controller.offset").value_or(0.0);
  }
  if (const json* m = child(sc, "map"); m && !m->is_null()) {
    if (!m->is_object()) src.fail("scenario.map", "expected an object, got " + type_name(*m));
    r.map_file = opt_string(src, *m, "file", "scenario.map.file");
    r.map_unknown = opt_string(src, *m, "unknown", "scenario.map.unknown");
  }
  r.scenario_file = opt_string(src, root, "scenario_file", "scenario_file");
  if (r.scenario_file.empty()) r.scenario_file = opt_string(src, sc, "file", "scenario.file");

  if (const json* plan = child(root, "plan"); plan && !plan->is_null()) {
    if (!plan->is_object()) src.fail("plan", "expected an object, got " + type_name(*plan));
    r.plan_status = opt_string(src, *plan, "status", "plan.status");
    r.plan_reason = opt_string(src, *plan, "reason", "plan.reason");
    r.plan_message = opt_string(src, *plan, "message", "plan.message");
    if (const json* b = child(*plan, "bottleneck"); b && !b->is_null())
      r.bottleneck = as_position(src, *b, "plan.bottleneck", r.dim);
    if (const json* w = child(*plan, "waypoints"); w && !w->is_null())
      r.route = as_positions(src, *w, "plan.waypoints", r.dim);
    r.footprint = opt_number(src, *plan, "footprint_radius", "plan.footprint_radius");
    r.plan_length = opt_number(src, *plan, "length", "plan.length");
    r.plan_clearance = opt_number(src, *plan, "min_clearance", "plan.min_clearance");
  }
  if (r.route.empty()) {
    if (const json* w = child(sc, "waypoints"); w && !w->is_null())
      r.route = as_positions(src, *w, "scenario.waypoints", r.dim);
    if (!r.route.empty()) r.route.push_back(r.goal);
  }

  if (const json* sim = child(root, "simulation"); sim && !sim->is_null()) {
    if (!sim->is_object()) src.fail("simulation", "expected an object, got " + type_name(*sim));
    r.has_sim = true;
    r.sim_status = opt_string(src, *sim, "status", "simulation.status");
    r.sim_reason = opt_string(src, *sim, "reason", "simulation.reason");
    r.time_to_goal = opt_number(src, *sim, "time_to_goal", "simulation.time_to_goal");
    r.final_goal_distance = opt_number(src, *sim, "final_goal_distance", "simulation.final_goal_distance");
    if (const json* c = child(*sim, "collisions"); c && c->is_object()) {
      r.collisions_herd = opt_number(src, *c, "herd", "simulation.collisions.herd");
      r.collisions_herders = opt_number(src, *c, "herders", "simulation.collisions.herders");
    }
    if (const json* c = child(*sim, "min_clearance"); c && c->is_object()) {
      r.clear_herd = opt_number(src, *c, "herd", "simulation.min_clearance.herd");
      r.clear_herders = opt_number(src, *c, "herders", "simulation.min_clearance.herders");
    }
    if (const json* rd = child(*sim, "route_deviation"); rd && rd->is_object())
      r.corridor_tolerance = opt_number(src, *rd, "corridor_tolerance", "simulation.route_deviation.corridor_tolerance");
    if (const json* fr = child(*sim, "route"); fr && !fr->is_null()) {
      auto route = as_positions(src, *fr, "simulation.route", r.dim);
      if (route != r.route) r.final_route = std::move(route);
    }
    if (const json* rp = child(*sim, "replans"); rp && !rp->is_null()) {
      if (!rp->is_array()) src.fail("simulation.replans", "expected an array of events, got " + type_name(*rp));
      for (std::size_t i = 0; i < rp->size(); ++i) {
        const std::string path = "simulation.replans[" + std::to_string(i) + "]";
        const json& e = (*rp)[i];
        if (!e.is_object()) src.fail(path, "expected an object, got " + type_name(e));
        RunData::Replan ev;
        ev.t = opt_number(src, e, "t", path + ".t").value_or(kNaN);
        ev.position = as_position(src, need(src, e, "position", path + ".position"), path + ".position", r.dim);
        ev.status = opt_string(src, e, "status", path + ".status");
        ev.footprint = opt_number(src, e, "footprint_radius", path + ".footprint_radius");
        r.replans.push_back(ev);
      }
    }
    if (const json* tr = child(*sim, "trajectory"); tr && !tr->is_null()) {
      const std::string base = "simulation.trajectory";
      if (!tr->is_object()) src.fail(base, "expected an object, got " + type_name(*tr));
      r.t = as_numbers(src, need(src, *tr, "t", base + ".t"), base + ".t");
      const std::size_t n = r.t.size();
      for (std::size_t k = 1; k < n; ++k)
        if (r.t[k] < r.t[k - 1]) src.fail(base + ".t[" + std::to_string(k) + "]", "times must not decrease");
      auto sized = [&](const json& j, const std::string& path) -> const json& {
        if (!j.is_array()) src.fail(path, "expected an array (one entry per sample of 't'), got " + type_name(j));
        if (j.size() != n)
          src.fail(path, "expected " + std::to_string(n) + " entries (one per sample of 't'), got " +
                             std::to_string(j.size()));
        return j;
      };
      const json& herd = sized(need(src, *tr, "herd", base + ".herd"), base + ".herd");
      r.herd.reserve(n);
      for (std::size_t k = 0; k < n; ++k) {
        const std::string path = base + ".herd[" + std::to_string(k) + "]";
        if (!herd[k].is_array() || herd[k].empty()) src.fail(path, "expected an array of positions");
        r.herd.push_back(as_positions(src, herd[k], path, r.dim));
      }
      if (const json* hs = child(*tr, "herders")) {
        const json& h = sized(*hs, base + ".herders");
        r.herders.reserve(n);
        for (std::size_t k = 0; k < n; ++k) {
          const std::string path = base + ".herders[" + std::to_string(k) + "]";
          r.herders.push_back(as_positions(src, h[k], path, r.dim));
          if (k > 0 && r.herders[k].size() != r.herders[0].size())
            src.fail(path, "expected " + std::to_string(r.herders[0].size()) + " herders as in herders[0], got " +
                               std::to_string(r.herders[k].size()));
        }
      }
      if (const json* op = child(*tr, "offset_point"))
        r.offset_point = as_positions(src, sized(*op, base + ".offset_point"), base + ".offset_point", r.dim);
      if (const json* od = child(*tr, "offset_distance"))
        r.offset_distance = as_numbers(src, sized(*od, base + ".offset_distance"), base + ".offset_distance");
      read_sample_arrays(src, *tr, base, n, r);
      if (const json* rd = child(*tr, "route_deviation"); rd && !rd->is_null())
        r.route_deviation = as_numbers(src, sized(*rd, base + ".route_deviation"), base + ".route_deviation", true);
    }
  }
  return r;
}

P centroid(const std::vector<P>& ps) {
  P c{0.0, 0.0, 0.0};
  if (ps.empty()) return c;
  for (const auto& p : ps)
    for (int k = 0; k < 3; ++k) c[k] += p[k];
  for (int k = 0; k < 3; ++k) c[k] /= static_cast<double>(ps.size());
  return c;
}

//! Sample indices kept for drawing: at most max_points, evenly spaced, always the first and the last.
std::vector<std::size_t> downsample(std::size_t n, std::size_t max_points) {
  std::vector<std::size_t> idx;
  if (n == 0) return idx;
  max_points = std::max<std::size_t>(max_points, 2);
  if (n <= max_points) {
    for (std::size_t i = 0; i < n; ++i) idx.push_back(i);
    return idx;
  }
  const double step = static_cast<double>(n - 1) / static_cast<double>(max_points - 1);
  for (std::size_t i = 0; i < max_points; ++i) {
    const auto k = static_cast<std::size_t>(std::llround(step * static_cast<double>(i)));
    if (idx.empty() || k != idx.back()) idx.push_back(std::min(k, n - 1));
  }
  if (idx.back() != n - 1) idx.push_back(n - 1);
  return idx;
}

// ---------------------------------------------------------------------------------------------------------------
// Map raster and its projections

//! Cell states of a projected layer: 0 free, 1 occupied, 2 unknown.
struct Layer {
  int nu{0}, nv{0};
  double res{0.0};
  double origin_u{0.0}, origin_v{0.0};  // lower corner of cell (0, 0) [m]
  std::vector<std::uint8_t> cells;      // index u + nu * v, v = 0 at the bottom
  std::size_t occupied{0}, unknown{0};
};

struct MapData {
  bool loaded{false};
  std::string path;
  int dim{2};
  P bmin{}, bmax{};
  std::vector<Layer> layers;  // one per panel: [map] in 2-D, [top, side] in 3-D
  std::array<std::array<double, 2>, 2> slabs{};  // 3-D: projected z range (top), y range (side) [m]
#ifdef HERD_RENDER_MAPS
  std::unique_ptr<maps::World> world;
#endif
};

std::string resolve_map_path(const RunData& r, const std::string& result_file, std::vector<std::string>* tried) {
  const fs::path f(r.map_file);
  if (f.is_absolute()) return r.map_file;
  std::vector<fs::path> candidates;
  if (!r.scenario_file.empty()) candidates.push_back(fs::path(r.scenario_file).parent_path() / f);
  if (!r.scenario_file.empty() && fs::path(r.scenario_file).is_relative())
    candidates.push_back(fs::path(result_file).parent_path() / fs::path(r.scenario_file).parent_path() / f);
  candidates.push_back(fs::path(result_file).parent_path() / f);
  candidates.push_back(f);
  std::error_code ec;
  for (const auto& c : candidates) {
    const std::string cs = c.lexically_normal().string();
    if (std::find(tried->begin(), tried->end(), cs) != tried->end()) continue;
    tried->push_back(cs);
    if (fs::is_regular_file(c, ec)) return c.string();
  }
  return "";
}

#ifdef HERD_RENDER_MAPS
//! `slab`: the range [m] of the collapsed axis whose voxels are projected (3-D only).
Layer project_grid(const maps::Grid& g, int axis_u, int axis_v, const std::array<double, 2>& slab) {
  Layer L;
  L.res = g.resolution;
  const int n[3] = {g.nx, g.ny, g.nz};
  L.nu = n[axis_u];
  L.nv = n[axis_v];
  L.origin_u = g.origin[axis_u];
  L.origin_v = g.origin[axis_v];
  L.cells.assign(static_cast<std::size_t>(L.nu) * static_cast<std::size_t>(L.nv), 0);
  if (g.dimension == 2) {
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const maps::Cell c = g.at(i, j, 0);
        L.cells[static_cast<std::size_t>(i) + static_cast<std::size_t>(L.nu) * j] =
            c == maps::Cell::kOccupied ? 1 : c == maps::Cell::kUnknown ? 2 : 0;
      }
  } else {
    // 3-D: occupied if any voxel along the collapsed axis is occupied; unknown if every one is unknown.
    const int axis_w = 3 - axis_u - axis_v;
    // Layers of the collapsed axis whose centres lie in the slab (at least one).
    const double w0 = g.origin[axis_w], res = g.resolution;
    const double last = static_cast<double>(n[axis_w] - 1);
    const double lo_d = std::ceil((slab[0] - w0) / res - 0.5), hi_d = std::floor((slab[1] - w0) / res - 0.5);
    // Clamped as doubles: an unbounded slab (+-inf) must not reach the integer conversion.
    const int lo = static_cast<int>(std::isnan(lo_d) ? 0.0 : std::clamp(lo_d, 0.0, last));
    const int hi = static_cast<int>(std::isnan(hi_d) ? last : std::clamp(hi_d, static_cast<double>(lo), last));
    const int nw = hi - lo + 1;
    // A slab beside the map projects nothing.
    if (slab[1] < w0 || slab[0] > w0 + res * n[axis_w]) return L;
    std::vector<int> unknown_count(L.cells.size(), 0);
    for (int k = 0; k < g.nz; ++k)
      for (int j = 0; j < g.ny; ++j)
        for (int i = 0; i < g.nx; ++i) {
          const int ijk[3] = {i, j, k};
          if (ijk[axis_w] < lo || ijk[axis_w] > hi) continue;
          const std::size_t idx =
              static_cast<std::size_t>(ijk[axis_u]) + static_cast<std::size_t>(L.nu) * ijk[axis_v];
          const maps::Cell c = g.at(i, j, k);
          if (c == maps::Cell::kOccupied) L.cells[idx] = 1;
          else if (c == maps::Cell::kUnknown) ++unknown_count[idx];
        }
    for (std::size_t idx = 0; idx < L.cells.size(); ++idx)
      if (L.cells[idx] == 0 && unknown_count[idx] == nw) L.cells[idx] = 2;
  }
  for (auto c : L.cells) {
    if (c == 1) ++L.occupied;
    if (c == 2) ++L.unknown;
  }
  return L;
}
#endif

//! slabs[0]: z range projected onto the top view, slabs[1]: y range onto the side view [m].
MapData load_map(const RunData& r, const std::string& result_file, const RenderOptions& opt,
                 const std::array<std::array<double, 2>, 2>& slabs) {
  MapData m;
  std::string path = opt.map_path;
  const bool explicit_map = !path.empty();
  if (!explicit_map) {
    if (r.map_file.empty()) return m;
    std::vector<std::string> tried;
    path = resolve_map_path(r, result_file, &tried);
    if (path.empty()) {
      std::string list;
      for (const auto& t : tried) list += (list.empty() ? "" : ", ") + t;
      throw std::runtime_error("map '" + r.map_file + "' not found (tried " + list +
                               "); drawn without obstacles, give --map");
    }
  }
  m.path = path;
#ifdef HERD_RENDER_MAPS
  maps::LoadOptions lo;
  lo.unknown = r.map_unknown == "free" ? maps::UnknownPolicy::kFree : maps::UnknownPolicy::kObstacle;
  try {
    m.world = maps::World::load(path, lo);
  } catch (const std::exception& e) {
    if (explicit_map) throw InputError(path + ": cannot load map for --map: " + e.what());
    throw std::runtime_error("map " + path + " not loaded (" + e.what() + "); drawn without obstacles");
  }
  if (m.world->dimension() != r.dim) {
    const std::string msg = path + ": map is " + std::to_string(m.world->dimension()) + "-D but the result is " +
                            std::to_string(r.dim) + "-D";
    if (explicit_map) throw InputError(msg);
    throw std::runtime_error(msg + "; drawn without obstacles");
  }
  m.dim = m.world->dimension();
  maps::Grid g;
  try {
    g = m.world->to_grid(0.0);
  } catch (const std::exception& e) {
    if (explicit_map) throw InputError(path + ": cannot rasterise map for --map: " + e.what());
    throw std::runtime_error("map " + path + " not rasterised (" + e.what() + "); drawn without obstacles");
  }
  const maps::Bounds b = g.bounds();
  for (int k = 0; k < 3; ++k) {
    m.bmin[k] = b.min[k];
    m.bmax[k] = b.max[k];
  }
  if (r.dim == 2) {
    m.layers.push_back(project_grid(g, 0, 1, {}));
  } else {
    m.layers.push_back(project_grid(g, 0, 1, slabs[0]));
    m.layers.push_back(project_grid(g, 0, 2, slabs[1]));
    m.slabs = slabs;
  }
  m.loaded = true;
#else
  (void)slabs;
  if (explicit_map) throw InputError(path + ": this herd was built without map support (herd::maps)");
  throw std::runtime_error("built without map support; map " + path + " not drawn");
#endif
  return m;
}

//! Cells of one state merged into rectangles (identical runs of consecutive rows join), as one path in cell units.
std::string layer_path(const Layer& L, std::uint8_t state) {
  struct Rect {
    int u0, v0, w, h;
  };
  std::vector<Rect> done;
  std::map<std::pair<int, int>, Rect> open;
  for (int v = 0; v <= L.nv; ++v) {
    std::map<std::pair<int, int>, Rect> next;
    if (v < L.nv) {
      const std::uint8_t* row = &L.cells[static_cast<std::size_t>(L.nu) * v];
      int u = 0;
      while (u < L.nu) {
        if (row[u] != state) {
          ++u;
          continue;
        }
        const int a = u;
        while (u < L.nu && row[u] == state) ++u;
        const auto key = std::make_pair(a, u);
        auto it = open.find(key);
        if (it != open.end()) {
          Rect rc = it->second;
          ++rc.h;
          next.emplace(key, rc);
          open.erase(it);
        } else {
          next.emplace(key, Rect{a, v, u - a, 1});
        }
      }
    }
    for (const auto& kv : open) done.push_back(kv.second);
    open.swap(next);
  }
  std::string d;
  d.reserve(done.size() * 20);
  for (const auto& rc : done) {
    d += "M" + std::to_string(rc.u0) + " " + std::to_string(rc.v0) + "h" + std::to_string(rc.w) + "v" +
         std::to_string(rc.h) + "h-" + std::to_string(rc.w) + "z";
  }
  return d;
}

// ---------------------------------------------------------------------------------------------------------------
// Drawing pieces

struct Extent {
  P lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
       std::numeric_limits<double>::infinity()};
  P hi{-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
       -std::numeric_limits<double>::infinity()};
  void add(const P& p, double r = 0.0) {
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], p[k] - r);
      hi[k] = std::max(hi[k], p[k] + r);
    }
  }
  bool valid() const { return lo[0] <= hi[0]; }
};

void draw_axes(Svg& svg, const PanelTransform& T, const std::string& u_label, const std::string& v_label) {
  const std::string ink = std::string("stroke=\"") + col::kInk.hex + "\"";
  svg.rect(T.left, T.top, T.width(), T.height(), std::string("fill=\"none\" ") + stroke(col::kInk, 1));
  const double range = std::max(T.u_max - T.u_min, T.v_max - T.v_min);
  const double step = nice_step(range, std::max(T.width(), T.height()) / 90.0);
  const int dec = decimals_for(step);
  for (double u : ticks(T.u_min, T.u_max, step)) {
    const auto p = T.to_pixel(u, T.v_min);
    svg.line(p[0], p[1], p[0], p[1] + 5, stroke(col::kInk, 1));
    svg.text(p[0], p[1] + 17, fixed(std::abs(u) < step * 1e-6 ? 0.0 : u, dec), "text-anchor=\"middle\" font-size=\"11\"");
  }
  for (double v : ticks(T.v_min, T.v_max, step)) {
    const auto p = T.to_pixel(T.u_min, v);
    svg.line(p[0] - 5, p[1], p[0], p[1], stroke(col::kInk, 1));
    svg.text(p[0] - 7, p[1] + 4, fixed(std::abs(v) < step * 1e-6 ? 0.0 : v, dec), "text-anchor=\"end\" font-size=\"11\"");
  }
  svg.text(T.left + T.width() / 2, T.top + T.height() + 34, u_label, "text-anchor=\"middle\" font-size=\"12\"");
  const double yc = T.top + T.height() / 2;
  svg.text(T.left - 44, yc, v_label,
           "text-anchor=\"middle\" font-size=\"12\" transform=\"rotate(-90 " + num(T.left - 44) + " " + num(yc) + ")\"");
}

void draw_scale_bar(Svg& svg, const PanelTransform& T) {
  const double target = (T.u_max - T.u_min) / 5.0;
  const double p10 = std::pow(10.0, std::floor(std::log10(target)));
  double len = p10;
  for (double m : {1.0, 2.0, 5.0})
    if (m * p10 <= target) len = m * p10;
  const double px = len * T.scale;
  // Below the panel, right-aligned, clear of the map and of the axis title.
  const double x0 = T.left + T.width() - px, y0 = T.top + T.height() + 38;
  svg.rect(x0, y0 - 3, px, 5, fill(col::kInk));
  svg.line(x0, y0 - 7, x0, y0 + 2, stroke(col::kInk, 1));
  svg.line(x0 + px, y0 - 7, x0 + px, y0 + 2, stroke(col::kInk, 1));
  svg.text(x0 - 6, y0 + 3, num(len, 3) + " m", "text-anchor=\"end\" font-size=\"11\"");
}

struct LegendEntry {
  enum Kind { kLine, kDashed, kBand, kDot, kRing, kBox, kSquare, kCross, kDiamond } kind;
  RenderColor color;
  std::string label;
};

double draw_legend(Svg& svg, double x, double y, const std::string& title, const std::vector<LegendEntry>& entries) {
  const double row = 18.0, w = 230.0;
  const double h = 26.0 + row * static_cast<double>(entries.size());
  svg.rect(x, y, w, h, "fill=\"#ffffff\" stroke=\"#999999\" stroke-width=\"1\"");
  svg.text(x + 10, y + 17, title, "font-size=\"12\" font-weight=\"bold\"");
  double yy = y + 26.0 + row / 2;
  for (const auto& e : entries) {
    const double sx = x + 12, sw = 26;
    switch (e.kind) {
      case LegendEntry::kLine: svg.line(sx, yy, sx + sw, yy, stroke(e.color, 2)); break;
      case LegendEntry::kDashed: svg.line(sx, yy, sx + sw, yy, stroke(e.color, 1.5, "stroke-dasharray=\"4 3\"")); break;
      case LegendEntry::kBand: svg.line(sx, yy, sx + sw, yy, stroke(e.color, 10, "stroke-opacity=\"0.35\"")); break;
      case LegendEntry::kDot: svg.circle(sx + sw / 2, yy, 4, fill(e.color, stroke(col::kInk, 0.8))); break;
      case LegendEntry::kRing: svg.circle(sx + sw / 2, yy, 5, std::string("fill=\"none\" ") + stroke(e.color, 1.5)); break;
      case LegendEntry::kBox: svg.rect(sx + 4, yy - 6, sw - 8, 12, fill(e.color, "stroke=\"#999999\" stroke-width=\"0.5\"")); break;
      case LegendEntry::kCross:
        svg.line(sx + sw / 2 - 5, yy - 5, sx + sw / 2 + 5, yy + 5, stroke(e.color, 2.5));
        svg.line(sx + sw / 2 - 5, yy + 5, sx + sw / 2 + 5, yy - 5, stroke(e.color, 2.5));
        break;
      case LegendEntry::kDiamond:
        svg.raw("<path d=\"M" + num(sx + sw / 2) + " " + num(yy - 6) + "l6 6l-6 6l-6 -6z\" " +
                fill(col::kBackground, stroke(e.color, 2)) + "/>\n");
        break;
      case LegendEntry::kSquare:
        svg.rect(sx + sw / 2 - 4, yy - 4, 8, 8, std::string("fill=\"none\" ") + stroke(e.color, 1.5));
        break;
    }
    svg.text(sx + sw + 8, yy + 4, e.label, "font-size=\"11\"");
    yy += row;
  }
  return h;
}

//! A chart of curves against time, with its own axes. y from min(0, data) to max(data).
struct ChartBox {
  double left, top, width, height;
};
struct HLine {
  double y;
  std::string label;
  RenderColor color;
};

void draw_chart(Svg& svg, const ChartBox& B, const std::string& title, const std::string& x_label,
                const std::string& y_label, const std::vector<Series>& series, bool legend,
                const std::vector<HLine>& hlines = {}) {
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = 0.0, y1 = -std::numeric_limits<double>::infinity();
  for (const auto& s : series)
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.y[i])) continue;
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i]);
      y1 = std::max(y1, s.y[i]);
    }
  for (const auto& h : hlines) y1 = std::max(y1, h.y);
  if (!(x0 < x1)) {
    x0 = 0.0;
    x1 = std::isfinite(x1) && x1 > 0 ? x1 : 1.0;
  }
  if (!(y1 > y0)) y1 = y0 + 1.0;
  y1 += 0.05 * (y1 - y0);
  auto px = [&](double x) { return B.left + (x - x0) / (x1 - x0) * B.width; };
  auto py = [&](double y) { return B.top + B.height - (y - y0) / (y1 - y0) * B.height; };
  svg.text(B.left, B.top - 8, title, "font-size=\"13\" font-weight=\"bold\"");
  svg.rect(B.left, B.top, B.width, B.height, "fill=\"#ffffff\" stroke=\"none\"");
  const double xs = nice_step(x1 - x0, B.width / 80.0), ys = nice_step(y1 - y0, B.height / 40.0);
  for (double x : ticks(x0, x1, xs)) {
    svg.line(px(x), B.top, px(x), B.top + B.height, stroke(col::kGrid, 1));
    svg.text(px(x), B.top + B.height + 16, fixed(x, decimals_for(xs)), "text-anchor=\"middle\" font-size=\"11\"");
  }
  for (double y : ticks(y0, y1, ys)) {
    svg.line(B.left, py(y), B.left + B.width, py(y), stroke(col::kGrid, 1));
    svg.text(B.left - 6, py(y) + 4, fixed(std::abs(y) < ys * 1e-6 ? 0.0 : y, decimals_for(ys)),
             "text-anchor=\"end\" font-size=\"11\"");
  }
  if (y0 < 0.0) svg.line(B.left, py(0.0), B.left + B.width, py(0.0), stroke(col::kInk, 1));
  svg.raw("<clipPath id=\"clip-chart-" + num(B.left) + "-" + num(B.top) + "\"><rect x=\"" + num(B.left) + "\" y=\"" +
          num(B.top) + "\" width=\"" + num(B.width) + "\" height=\"" + num(B.height) + "\"/></clipPath>\n");
  svg.raw("<g clip-path=\"url(#clip-chart-" + num(B.left) + "-" + num(B.top) + ")\">\n");
  for (const auto& h : hlines)
    svg.line(B.left, py(h.y), B.left + B.width, py(h.y), stroke(h.color, 1.2, "stroke-dasharray=\"6 4\""));
  for (const auto& s : series) {
    std::vector<std::array<double, 2>> pts;
    auto flush = [&] {
      svg.polyline(pts, stroke(s.color, s.width,
                               (s.dash.empty() ? std::string() : "stroke-dasharray=\"" + s.dash + "\" ") +
                                   "stroke-linejoin=\"round\"" +
                                   (s.opacity < 1.0 ? " stroke-opacity=\"" + num(s.opacity, 2) + "\"" : "")));
      pts.clear();
    };
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.y[i])) {
        flush();
        continue;
      }
      pts.push_back({px(s.x[i]), py(s.y[i])});
    }
    flush();
  }
  svg.raw("</g>\n");
  svg.rect(B.left, B.top, B.width, B.height, std::string("fill=\"none\" ") + stroke(col::kInk, 1));
  svg.text(B.left + B.width / 2, B.top + B.height + 32, x_label, "text-anchor=\"middle\" font-size=\"12\"");
  const double yc = B.top + B.height / 2;
  svg.text(B.left - 46, yc, y_label,
           "text-anchor=\"middle\" font-size=\"12\" transform=\"rotate(-90 " + num(B.left - 46) + " " + num(yc) + ")\"");
  if (legend) {
    double yy = B.top + 14;
    const double lx = B.left + B.width - 226;
    std::size_t shown = 0;
    for (const auto& s : series)
      if (!s.label.empty()) ++shown;
    for (const auto& h : hlines)
      if (!h.label.empty()) ++shown;
    if (shown == 0) return;
    svg.rect(lx - 8, B.top + 4, 232, 8 + 16.0 * static_cast<double>(shown),
             "fill=\"#ffffff\" fill-opacity=\"0.9\" stroke=\"#999999\" stroke-width=\"0.5\"");
    for (const auto& s : series) {
      if (s.label.empty()) continue;
      svg.line(lx, yy - 4, lx + 22, yy - 4,
               stroke(s.color, 2, s.dash.empty() ? "" : "stroke-dasharray=\"" + s.dash + "\""));
      svg.text(lx + 28, yy, s.label, "font-size=\"11\"");
      yy += 16;
    }
    for (const auto& h : hlines) {
      if (h.label.empty()) continue;
      svg.line(lx, yy - 4, lx + 22, yy - 4, stroke(h.color, 1.2, "stroke-dasharray=\"6 4\""));
      svg.text(lx + 28, yy, h.label, "font-size=\"11\"");
      yy += 16;
    }
  }
}

std::string svg_header(double w, double h, const std::string& title) {
  std::string s = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  s += "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" + num(w, 0) + "\" height=\"" + num(h, 0) +
       "\" viewBox=\"0 0 " + num(w, 0) + " " + num(h, 0) + "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  s += "<title>" + xml_escape(title) + "</title>\n";
  s += "<desc>Rendered by herd render (docs/render.md)</desc>\n";
  s += "<rect x=\"0\" y=\"0\" width=\"" + num(w, 0) + "\" height=\"" + num(h, 0) + "\" " + fill(col::kBackground) +
       "/>\n";
  return s;
}

std::string opt_str(const std::optional<double>& v, int prec, const std::string& unit) {
  return v ? fixed(*v, prec) + unit : "-";
}

std::string axis_name(int a) { return a == 0 ? "x" : a == 1 ? "y" : "z"; }

// ---------------------------------------------------------------------------------------------------------------
// One map panel: everything a run shows, projected onto the axes of T.

struct PanelContent {
  const RunData* run;
  const MapData* map;
  const Layer* layer;  // may be null
  std::vector<std::size_t> idx;
  std::vector<double> marks;  // sample indices of the time marks (as double to keep one type)
  std::vector<std::size_t> mark_idx;
};

void draw_panel(Svg& svg, const PanelTransform& T, const PanelContent& C, int panel_no) {
  const RunData& r = *C.run;
  auto proj = [&](const P& p) { return T.project(p); };
  const std::string clip = "clip-panel-" + std::to_string(panel_no);
  svg.raw("<clipPath id=\"" + clip + "\"><rect x=\"" + num(T.left) + "\" y=\"" + num(T.top) + "\" width=\"" +
          num(T.width()) + "\" height=\"" + num(T.height()) + "\"/></clipPath>\n");
  svg.raw("<g id=\"panel-" + T.name + "\" data-axes=\"" + axis_name(T.axis_u) + axis_name(T.axis_v) +
          "\" data-world-to-pixel=\"px = " + num(T.left, 3) + " + (" + axis_name(T.axis_u) + " - " + num(T.u_min, 6) +
          ") * " + num(T.scale, 6) + "; py = " + num(T.top, 3) + " + (" + num(T.v_max, 6) + " - " +
          axis_name(T.axis_v) + ") * " + num(T.scale, 6) + "\" clip-path=\"url(#" + clip + ")\">\n");
  // Map: outside of bounds, free area, unknown and occupied cells.
  if (C.map && C.map->loaded) {
    svg.rect(T.left, T.top, T.width(), T.height(), fill(col::kOutside));
    const auto a = T.to_pixel(C.map->bmin[T.axis_u], C.map->bmax[T.axis_v]);
    const auto b = T.to_pixel(C.map->bmax[T.axis_u], C.map->bmin[T.axis_v]);
    svg.rect(a[0], a[1], b[0] - a[0], b[1] - a[1], fill(col::kBackground));
  }
  if (C.layer) {
    const Layer& L = *C.layer;
    const double s = L.res * T.scale;
    const double tx = T.left + (L.origin_u - T.u_min) * T.scale;
    const double ty = T.top + (T.v_max - L.origin_v) * T.scale;
    const std::string m = "matrix(" + num(s, 6) + " 0 0 " + num(-s, 6) + " " + num(tx, 3) + " " + num(ty, 3) + ")";
    if (L.unknown > 0)
      svg.raw("<path id=\"map-unknown-" + T.name + "\" transform=\"" + m + "\" " + fill(col::kUnknown) + " d=\"" +
              layer_path(L, 2) + "\"/>\n");
    if (L.occupied > 0)
      svg.raw("<path id=\"map-occupied-" + T.name + "\" transform=\"" + m + "\" " + fill(col::kOccupied) + " d=\"" +
              layer_path(L, 1) + "\"/>\n");
  }
  // Route and its footprint corridor.
  std::vector<std::array<double, 2>> route;
  for (const auto& w : r.route) route.push_back(proj(w));
  if (!r.route.empty() && r.footprint && *r.footprint > 0.0) {
    std::vector<std::array<double, 2>> corridor = route;
    if (!r.herd0.empty()) corridor.insert(corridor.begin(), proj(centroid(r.herd0)));
    if (corridor.size() == 1) corridor.push_back(corridor[0]);
    svg.polyline(corridor, stroke(col::kCorridor, 2.0 * *r.footprint * T.scale,
                                  "stroke-opacity=\"0.35\" stroke-linecap=\"round\" stroke-linejoin=\"round\""));
  }
  // After replanning: the corridor of the route followed in the end, from where the last successful replan began.
  if (!r.final_route.empty()) {
    std::optional<double> fp = r.footprint;
    std::vector<std::array<double, 2>> corridor;
    for (const auto& e : r.replans)
      if (e.status == "exact") {
        if (e.footprint) fp = e.footprint;
        corridor = {proj(e.position)};
      }
    for (const auto& w : r.final_route) corridor.push_back(proj(w));
    if (fp && *fp > 0.0 && corridor.size() >= 2)
      svg.polyline(corridor, stroke(col::kCorridor, 2.0 * *fp * T.scale,
                                    "stroke-opacity=\"0.35\" stroke-linecap=\"round\" stroke-linejoin=\"round\""));
  }
  // Route line (under the trajectories, so that the herd's path shows where it follows the route).
  {
    // The route line starts at the herd's start (a skipped plan lists only what follows it).
    std::vector<std::array<double, 2>> line = route;
    if (!r.herd0.empty() && !line.empty()) {
      const auto s0 = proj(centroid(r.herd0));
      if (std::hypot(s0[0] - line[0][0], s0[1] - line[0][1]) > 0.5) line.insert(line.begin(), s0);
    }
    if (line.size() >= 2)
      svg.polyline(line, stroke(col::kRoute, 2.0, std::string("stroke-linejoin=\"round\"") +
                                                      (r.plan_status == "skipped" && r.route.size() == 1
                                                           ? " stroke-dasharray=\"8 4\" stroke-opacity=\"0.7\""
                                                           : "")));
    std::vector<std::array<double, 2>> fr;
    for (const auto& w : r.final_route) fr.push_back(proj(w));
    svg.polyline(fr, stroke(col::kRoute, 1.5, "stroke-dasharray=\"3 3\" stroke-linejoin=\"round\""));
  }
  // Trajectories.
  const std::size_t n = r.t.size();
  if (n > 0) {
    const std::size_t m_herders = r.herders.empty() ? 0 : r.herders[0].size();
    for (std::size_t j = 0; j < m_herders; ++j) {
      std::vector<std::array<double, 2>> pts;
      for (auto k : C.idx) pts.push_back(proj(r.herders[k][j]));
      svg.polyline(pts, stroke(col::kHerders, 1.0, "stroke-opacity=\"0.8\" stroke-linejoin=\"round\""));
    }
    const std::size_t n_sheep = r.herd[0].size();
    if (n_sheep > 1 && n_sheep <= 50) {
      for (std::size_t i = 0; i < n_sheep; ++i) {
        std::vector<std::array<double, 2>> pts;
        for (auto k : C.idx)
          if (i < r.herd[k].size()) pts.push_back(proj(r.herd[k][i]));
        svg.polyline(pts, stroke(col::kHerd, 0.8, "stroke-opacity=\"0.45\" stroke-linejoin=\"round\""));
      }
    }
    if (!r.offset_point.empty()) {
      std::vector<std::array<double, 2>> pts;
      for (auto k : C.idx) pts.push_back(proj(r.offset_point[k]));
      svg.polyline(pts, stroke(col::kOffset, 1.2, "stroke-dasharray=\"4 3\" stroke-linejoin=\"round\""));
    }
    std::vector<std::array<double, 2>> pts;
    for (auto k : C.idx) pts.push_back(proj(centroid(r.herd[k])));
    svg.polyline(pts, stroke(col::kHerd, 2.2, "stroke-linejoin=\"round\" stroke-linecap=\"round\""));
  }
  // Route on top of the trajectories, so that it stays visible.
  // Waypoints on top of the trajectories.
  for (const auto& w : route) svg.circle(w[0], w[1], 4.5, fill(col::kRoute));
  for (const auto& e : r.replans) {
    const auto p = proj(e.position);
    svg.raw("<path d=\"M" + num(p[0]) + " " + num(p[1] - 7) + "l7 7l-7 7l-7 -7z\" " +
            fill(col::kBackground, stroke(col::kRoute, 2)) + "/>\n");
    svg.text(p[0] + 9, p[1] + 4, "replan" + (std::isfinite(e.t) ? " " + num(e.t, 1) + " s" : std::string()) +
                                     (e.status.empty() ? "" : " (" + e.status + ")"),
             "font-size=\"10\" stroke=\"#ffffff\" stroke-width=\"2.5\" paint-order=\"stroke\"");
  }
  // Goal ball: tolerance (filled) and offset (dashed ring, where the herd centre ends).
  {
    const auto g = proj(r.goal);
    if (r.offset > 0.0)
      svg.circle(g[0], g[1], r.offset * T.scale,
                 std::string("fill=\"none\" ") + stroke(col::kGoal, 1.5, "stroke-dasharray=\"5 3\""));
    svg.circle(g[0], g[1], std::max(4.0, r.tolerance * T.scale),
               fill(col::kGoal, "fill-opacity=\"0.6\" " + stroke(col::kGoal, 1.5)));
  }
  if (r.bottleneck) {
    const auto b = proj(*r.bottleneck);
    svg.line(b[0] - 7, b[1] - 7, b[0] + 7, b[1] + 7, stroke(col::kRoute, 3));
    svg.line(b[0] - 7, b[1] + 7, b[0] + 7, b[1] - 7, stroke(col::kRoute, 3));
  }
  // Starts: herd squares, herder rings.
  for (std::size_t i = 0; i < r.herd0.size() && i < 200; ++i) {
    const auto p = proj(r.herd0[i]);
    svg.rect(p[0] - 4.5, p[1] - 4.5, 9, 9, std::string("fill=\"none\" ") + stroke(col::kHerd, 1.8));
  }
  for (const auto& h : r.herders0) {
    const auto p = proj(h);
    svg.circle(p[0], p[1], 5, std::string("fill=\"none\" ") + stroke(col::kHerders, 1.8));
  }
  if (n > 0) {
    // Time marks on the herd centre (labelled) and the herders.
    std::vector<std::array<double, 2>> labelled;
    for (auto k : C.mark_idx) {
      if (!r.herders.empty())
        for (const auto& h : r.herders[k]) {
          const auto p = proj(h);
          svg.circle(p[0], p[1], 1.8, fill(col::kInk));
        }
      const auto c = proj(centroid(r.herd[k]));
      svg.circle(c[0], c[1], 3.0, fill(col::kInk, stroke(col::kBackground, 0.8)));
      // Label a mark only when it is clear of the labels already placed.
      const bool crowded = std::any_of(labelled.begin(), labelled.end(), [&](const std::array<double, 2>& q) {
        return std::abs(q[0] - c[0]) < 30.0 && std::abs(q[1] - c[1]) < 13.0;
      });
      if (crowded) continue;
      labelled.push_back(c);
      svg.text(c[0] + 5, c[1] - 5, num(r.t[k], 1) + " s",
               "font-size=\"10\" stroke=\"#ffffff\" stroke-width=\"2.5\" paint-order=\"stroke\"");
    }
    // Final formation.
    const std::size_t last = n - 1;
    const P c = centroid(r.herd[last]);
    const auto cp = proj(c);
    if (r.control_radius > 0.0)
      svg.circle(cp[0], cp[1], r.control_radius * T.scale,
                 "fill=\"none\" stroke=\"#555555\" stroke-width=\"1\" stroke-dasharray=\"2 2\"");
    if (!r.herders.empty())
      for (const auto& h : r.herders[last]) {
        const auto p = proj(h);
        svg.line(cp[0], cp[1], p[0], p[1], "stroke=\"#555555\" stroke-width=\"0.8\"");
      }
    for (std::size_t i = 0; i < r.herd[last].size() && i < 500; ++i) {
      const auto p = proj(r.herd[last][i]);
      svg.circle(p[0], p[1], 4.0, fill(col::kHerd, stroke(col::kInk, 0.8)));
    }
    if (!r.herders.empty())
      for (const auto& h : r.herders[last]) {
        const auto p = proj(h);
        svg.circle(p[0], p[1], 4.0, fill(col::kHerders, stroke(col::kInk, 0.8)));
      }
  }
  svg.raw("</g>\n");
  draw_axes(svg, T, axis_name(T.axis_u) + " [m]", axis_name(T.axis_v) + " [m]");
  draw_scale_bar(svg, T);
  if (T.name != "map") {
    std::string title = T.name == "top" ? "top view (x-y)" : "side view (x-z)";
    if (C.map && C.map->loaded) {
      const auto& sl = C.map->slabs[T.name == "top" ? 0 : 1];
      if (std::isfinite(sl[0]) && std::isfinite(sl[1]))
        title += ", obstacles with " + std::string(T.name == "top" ? "z" : "y") + " in [" + fixed(sl[0], 2) + ", " +
                 fixed(sl[1], 2) + "] m";
      else
        title += ", all obstacles projected";
    }
    svg.text(T.left, T.top - 8, title, "font-size=\"12\" font-weight=\"bold\"");
  }
}

std::vector<std::size_t> time_marks(const std::vector<double>& t) {
  std::vector<std::size_t> out;
  if (t.size() < 2) return out;
  const double t0 = t.front(), t1 = t.back();
  const double step = nice_step(t1 - t0, 6.0);
  for (double m : ticks(t0 + 1e-9 * step, t1 - 0.25 * step, step, 0.0)) {
    const auto it = std::lower_bound(t.begin(), t.end(), m);
    if (it == t.end()) break;
    out.push_back(static_cast<std::size_t>(it - t.begin()));
  }
  return out;
}

}  // namespace

// ---------------------------------------------------------------------------------------------------------------

RenderedSvg render_result_svg(const json& result, const std::string& source, const RenderOptions& opt) {
  RunData r = parse_result(result, source);
  RenderedSvg out;
  MapData map;
  try {
    // 3-D: project the obstacles of the slab the run occupies (its z range for the top view, its y range for the
    // side view, widened by the footprint), so that floors and ceilings do not hide the walls.
    std::array<std::array<double, 2>, 2> slabs{{{-kInf, kInf}, {-kInf, kInf}}};
    if (r.dim == 3 && !opt.full_projection) {
      Extent e;
      for (const auto& p : r.route) e.add(p);
      for (const auto& p : r.herd0) e.add(p);
      for (const auto& p : r.herders0) e.add(p);
      e.add(r.goal);
      for (std::size_t k = 0; k < r.t.size(); ++k) {
        for (const auto& p : r.herd[k]) e.add(p);
        if (!r.herders.empty())
          for (const auto& p : r.herders[k]) e.add(p);
      }
      const double pad = std::max({r.footprint.value_or(0.0), r.control_radius + r.herder_body, 0.1});
      slabs[0] = {e.lo[2] - pad, e.hi[2] + pad};
      slabs[1] = {e.lo[1] - pad, e.hi[1] + pad};
    }
    map = load_map(r, source, opt, slabs);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    out.warnings.push_back(e.what());
  }

  // Extent of everything drawn (3-D: all three axes).
  Extent ext;
  for (const auto& p : r.route) ext.add(p);
  for (const auto& p : r.herd0) ext.add(p);
  for (const auto& p : r.herders0) ext.add(p);
  ext.add(r.goal, std::max(r.offset, r.tolerance));
  for (std::size_t k = 0; k < r.t.size(); ++k) {
    for (const auto& p : r.herd[k]) ext.add(p);
    if (!r.herders.empty())
      for (const auto& p : r.herders[k]) ext.add(p);
    if (!r.offset_point.empty()) ext.add(r.offset_point[k]);
  }
  if (map.loaded && !opt.crop_to_run) {
    ext.add(map.bmin);
    ext.add(map.bmax);
  }
  if (!ext.valid()) ext.add({0.0, 0.0, 0.0}, 1.0);
  if (r.dim == 2) {
    ext.lo[2] = 0.0;
    ext.hi[2] = 0.0;
  }
  double span = 0.0;
  for (int k = 0; k < r.dim; ++k) span = std::max(span, ext.hi[k] - ext.lo[k]);
  const double pad = std::max(0.5, 0.04 * span);
  for (int k = 0; k < r.dim; ++k) {
    const bool inside_map = map.loaded && !opt.crop_to_run && ext.lo[k] >= map.bmin[k] - 1e-9 && ext.hi[k] <= map.bmax[k] + 1e-9;
    const double pk = inside_map ? std::max(0.02 * span, 0.1) : pad;
    ext.lo[k] -= pk;
    ext.hi[k] += pk;
  }
  const double wx = ext.hi[0] - ext.lo[0], wy = ext.hi[1] - ext.lo[1], wz = ext.hi[2] - ext.lo[2];

  // Legend (before the layout, which makes room for it).
  const bool has_traj = !r.t.empty();
  std::vector<LegendEntry> legend;
  if (map.loaded) {
    std::size_t occupied = 0, unknown = 0;
    for (const auto& L : map.layers) {
      occupied += L.occupied;
      unknown += L.unknown;
    }
    if (occupied > 0)
      legend.push_back({LegendEntry::kBox, col::kOccupied, r.dim == 3 ? "occupied (projected)" : "occupied"});
    if (unknown > 0) legend.push_back({LegendEntry::kBox, col::kUnknown, "unknown"});
    legend.push_back({LegendEntry::kBox, col::kOutside, "outside the map"});
  }
  if (!r.route.empty()) {
    if (r.plan_status == "skipped" && r.route.size() == 1)
      legend.push_back({LegendEntry::kDashed, col::kRoute, "straight to the goal (no route)"});
    else
      legend.push_back({LegendEntry::kLine, col::kRoute, "route and waypoints"});
    if (!r.final_route.empty()) legend.push_back({LegendEntry::kDashed, col::kRoute, "route after replanning"});
    if (!r.replans.empty()) legend.push_back({LegendEntry::kDiamond, col::kRoute, "replanned here"});
    if (r.footprint) legend.push_back({LegendEntry::kBand, col::kCorridor, "corridor (footprint " + fixed(*r.footprint, 2) + " m)"});
  }
  if (r.bottleneck) legend.push_back({LegendEntry::kCross, col::kRoute, "bottleneck of the failed plan"});
  legend.push_back({LegendEntry::kDot, col::kGoal, "goal (tolerance " + num(r.tolerance, 3) + " m)"});
  if (r.offset > 0.0) legend.push_back({LegendEntry::kDashed, col::kGoal, "goal + offset " + num(r.offset, 3) + " m"});
  legend.push_back({LegendEntry::kSquare, col::kHerd, "herd start"});
  if (!r.herders0.empty()) legend.push_back({LegendEntry::kRing, col::kHerders, "herder start"});
  if (has_traj) {
    legend.push_back({LegendEntry::kLine, col::kHerd, "herd centre path"});
    if (r.herd[0].size() > 1 && r.herd[0].size() <= 50)
      legend.push_back({LegendEntry::kLine, RenderColor{"#8fbbda", 143, 187, 218}, "each sheep's path"});
    if (!r.herders.empty()) legend.push_back({LegendEntry::kLine, col::kHerders, "herder paths"});
    if (!r.offset_point.empty()) legend.push_back({LegendEntry::kDashed, col::kOffset, "offset point path"});
    legend.push_back({LegendEntry::kDot, col::kInk, "time marks (every " + num(nice_step(r.t.back() - r.t.front(), 6.0), 2) + " s)"});
    legend.push_back({LegendEntry::kDot, col::kHerd, "final herd"});
    if (!r.herders.empty()) legend.push_back({LegendEntry::kDot, col::kHerders, "final herders"});
  }
  // Layout.
  const double left = 80.0, top = r.dim == 3 ? 100.0 : 84.0, legend_w = 240.0, gap = 84.0;
  std::vector<PanelTransform> panels;
  auto make = [&](const std::string& name, int au, int av, double l, double t, double scale) {
    PanelTransform T;
    T.name = name;
    T.axis_u = au;
    T.axis_v = av;
    T.u_min = ext.lo[au];
    T.u_max = ext.hi[au];
    T.v_min = ext.lo[av];
    T.v_max = ext.hi[av];
    T.left = l;
    T.top = t;
    T.scale = scale;
    return T;
  };
  if (r.dim == 2) {
    const double scale = std::min(760.0 / wx, 700.0 / wy);
    panels.push_back(make("map", 0, 1, left, top, scale));
  } else {
    const double stacked = std::min(760.0 / wx, (760.0 - gap) / (wy + wz));
    const double side_by_side = std::min((900.0 - gap) / (2.0 * wx), 640.0 / std::max(wy, wz));
    if (stacked >= side_by_side) {
      panels.push_back(make("top", 0, 1, left, top, stacked));
      panels.push_back(make("side", 0, 2, left, top + wy * stacked + gap, stacked));
    } else {
      panels.push_back(make("top", 0, 1, left, top, side_by_side));
      panels.push_back(make("side", 0, 2, left + wx * side_by_side + gap + 10, top, side_by_side));
    }
  }
  double panels_right = 0.0, panels_bottom = 0.0;
  for (const auto& T : panels) {
    panels_right = std::max(panels_right, T.left + T.width());
    panels_bottom = std::max(panels_bottom, T.top + T.height());
  }
  const double legend_x = panels_right + 30.0;
  const double legend_h = 26.0 + 18.0 * static_cast<double>(legend.size()) + 14.0 * (1.0 + out.warnings.size());
  const double chart_top = std::max(panels_bottom, top + legend_h) + 80.0, chart_h = 210.0;
  double chart_w = std::max(560.0, panels_right - left);
  const double width = std::max({legend_x + legend_w + 20.0, left + chart_w + 30.0, 1040.0});
  const double height =
      has_traj ? chart_top + chart_h + 56.0 : std::max({panels_bottom + 64.0, top + legend_h + 20.0, top + 420.0});
  chart_w = width - left - 40.0;

  // Content shared by the panels.
  PanelContent C;
  C.run = &r;
  C.map = &map;
  C.idx = downsample(r.t.size(), opt.max_points);
  C.mark_idx = time_marks(r.t);

  Svg svg;
  const std::string title = shorten(r.name.empty() ? fs::path(source).filename().string() : r.name, 80);
  svg.raw(svg_header(width, height, "herd render: " + title));
  svg.text(left, 26, title + " (" + std::to_string(r.dim) + "-D, " +
                         std::to_string(r.herd.empty() ? r.herd0.size() : r.herd[0].size()) + " sheep, " +
                         std::to_string(r.herders.empty() ? r.herders0.size() : r.herders[0].size()) + " herders)",
           "font-size=\"16\" font-weight=\"bold\"");
  std::string line1 = "simulation: ";
  if (r.has_sim) {
    line1 += r.sim_status.empty() ? "?" : r.sim_status;
    line1 += ", time to goal " + opt_str(r.time_to_goal, 2, " s") + ", final goal distance " +
             opt_str(r.final_goal_distance, 3, " m");
    if (r.collisions_herd || r.collisions_herders)
      line1 += ", collisions herd " + opt_str(r.collisions_herd, 0, "") + " / herders " +
               opt_str(r.collisions_herders, 0, "");
    if (r.clear_herd || r.clear_herders)
      line1 += ", min clearance herd " + opt_str(r.clear_herd, 3, " m") + " / herders " +
               opt_str(r.clear_herders, 3, " m");
    if (!r.sim_reason.empty()) line1 += " (" + r.sim_reason + ")";
  } else {
    line1 += "none";
  }
  std::string line2 = "plan: " + (r.plan_status.empty() ? std::string("-") : r.plan_status);
  if (r.plan_length) line2 += ", length " + fixed(*r.plan_length, 2) + " m";
  if (r.footprint) line2 += ", footprint radius " + fixed(*r.footprint, 2) + " m";
  if (r.plan_clearance) line2 += ", min clearance " + fixed(*r.plan_clearance, 3) + " m";
  if (!r.plan_message.empty())
    line2 += " (" + shorten(r.plan_message, 110) + ")";
  else if (!r.plan_reason.empty())
    line2 += " (" + r.plan_reason + ")";
  std::string map_name = map.loaded ? map.path : r.map_file;
  map_name = shorten_front(map_name, 60);
  line2 += "; map: " + (map.loaded ? map_name : r.map_file.empty() ? std::string("none (free space)") : map_name + " (not drawn)");
  line2 = shorten(line2, 170);
  line1 = shorten(line1, 170);
  svg.text(left, 46, line1, "font-size=\"12\"");
  svg.text(left, 63, line2, "font-size=\"12\"");

  for (std::size_t i = 0; i < panels.size(); ++i) {
    C.layer = map.loaded && i < map.layers.size() ? &map.layers[i] : nullptr;
    draw_panel(svg, panels[i], C, static_cast<int>(i));
  }

  double ly = top + draw_legend(svg, legend_x, top, "Legend", legend) + 16;
  if (C.idx.size() < r.t.size())
    svg.text(legend_x, ly, std::to_string(r.t.size()) + " samples drawn as " + std::to_string(C.idx.size()),
             "font-size=\"10\" fill=\"#555555\""), ly += 14;
  for (const auto& w : out.warnings) {
    svg.text(legend_x, ly, "warning: " + shorten(w, 60), "font-size=\"10\" fill=\"#b00000\"");
    ly += 14;
  }

  // Time series: ||p|| and clearance.
  if (has_traj) {
    std::vector<Series> series;
    std::vector<double> tt;
    for (auto k : C.idx) tt.push_back(r.t[k]);
    if (!r.offset_distance.empty()) {
      Series s{"||p|| (offset_distance)", col::kOffset, "", tt, {}};
      for (auto k : C.idx) s.y.push_back(r.offset_distance[k]);
      series.push_back(std::move(s));
    }
    const RenderColor clr_colors[] = {col::kHerd, col::kHerders, col::kRoute, col::kOccupied};
    std::size_t ci = 0;
    for (const auto& [label, vals] : r.clearance) {
      Series s{label, clr_colors[ci++ % 4], "", tt, {}};
      for (auto k : C.idx) s.y.push_back(vals[k]);
      series.push_back(std::move(s));
    }
    std::string note;
#ifdef HERD_RENDER_MAPS
    if (r.clearance.empty() && map.loaded && opt.map_clearance) {
      Series sh{"herd clearance (from map)", col::kHerd, "", tt, {}};
      Series sd{"herder clearance (from map)", col::kHerders, "", tt, {}};
      for (auto k : C.idx) {
        double mh = std::numeric_limits<double>::infinity(), md = mh;
        for (const auto& p : r.herd[k]) mh = std::min(mh, map.world->clearance({p[0], p[1], p[2]}) - r.herd_body);
        if (!r.herders.empty())
          for (const auto& p : r.herders[k])
            md = std::min(md, map.world->clearance({p[0], p[1], p[2]}) - r.herder_body);
        sh.y.push_back(std::isfinite(mh) ? mh : kNaN);
        sd.y.push_back(std::isfinite(md) ? md : kNaN);
      }
      series.push_back(std::move(sh));
      if (!r.herders.empty()) series.push_back(std::move(sd));
    }
#endif
    const bool with_clearance = std::any_of(series.begin(), series.end(), [](const Series& x) {
      return x.label.find("clearance") != std::string::npos;
    });
    std::string chart_title = std::string(r.offset_distance.empty() ? "" : "||p||, ") +
                              (with_clearance ? "clearance, " : "") +
                              (r.route_deviation.empty() ? "" : "distance from the route, ");
    chart_title = chart_title.empty() ? "over time" : chart_title.substr(0, chart_title.size() - 2) + " over time";
    if (!r.route_deviation.empty()) {
      Series s{"distance from the route", col::kRoute, "5 3", tt, {}};
      s.width = 1.2;
      for (auto k : C.idx) s.y.push_back(r.route_deviation[k]);
      series.push_back(std::move(s));
    }
    std::vector<HLine> hl;
    if (r.tolerance > 0.0) hl.push_back({r.tolerance, "goal tolerance", col::kGoal});
    if (!r.route_deviation.empty() && r.corridor_tolerance && *r.corridor_tolerance > 0.0)
      hl.push_back({*r.corridor_tolerance, "corridor tolerance", col::kRoute});
    draw_chart(svg, {left, chart_top, chart_w, chart_h},
               chart_title, "time t [s]", "distance [m]",
               series, true, hl);
  }
  svg.raw("</svg>\n");
  out.svg = svg.str();
  out.width = width;
  out.height = height;
  out.panels = panels;
  return out;
}

// ---------------------------------------------------------------------------------------------------------------
// Batches

namespace {

struct Trial {
  std::string group;         // parameters as "k=v, k=v"
  json params;               // the parameters object
  bool success{false};
  std::optional<double> time_to_goal;
  std::vector<double> t, od;  // ||p||(t) when kept
};

std::string value_text(const json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number()) return num(v.get<double>(), 6);
  return v.dump();
}

//! Orders JSON parameter values: numbers numerically, then everything else by text.
bool value_less(const json& a, const json& b) {
  if (a.is_number() && b.is_number()) return a.get<double>() < b.get<double>();
  if (a.is_number() != b.is_number()) return a.is_number();
  return value_text(a) < value_text(b);
}

const RenderColor kGroupPalette[] = {
    {"#1f77b4", 31, 119, 180}, {"#ff7f0e", 255, 127, 14}, {"#2ca02c", 44, 160, 44}, {"#d62728", 214, 39, 40},
    {"#9467bd", 148, 103, 189}, {"#8c564b", 140, 86, 75}, {"#e377c2", 227, 119, 194}, {"#7f7f7f", 127, 127, 127},
    {"#bcbd22", 188, 189, 34},  {"#17becf", 23, 190, 207}};

}  // namespace

RenderedSvg render_batch_svg(const std::vector<json>& lines, const std::string& source, const RenderOptions& opt) {
  std::vector<Trial> trials;
  std::vector<std::string> keys;  // swept keys in order of first appearance
  for (std::size_t li = 0; li < lines.size(); ++li) {
    const Source src(source, "line " + std::to_string(li + 1) + ": ");
    const json& j = lines[li];
    if (!j.is_object()) src.fail("trial", "expected a JSON object per line, got " + type_name(j));
    // Header lines (herd.batch/1) describe the batch; only trial lines are drawn.
    if (const json* sch = child(j, "schema"); sch && !child(j, "trial")) {
      if (!sch->is_string() || sch->get<std::string>().rfind("herd.batch/", 0) != 0)
        src.fail("schema", "expected a batch header \"herd.batch/1\" or a trial line, got " + sch->dump());
      continue;
    }
    Trial tr;
    const json* st = child(j, "status");
    if (!st) src.fail("status", "is required (as simulation.status)");
    if (!st->is_string()) src.fail("status", "expected a string, got " + type_name(*st));
    tr.success = st->get<std::string>() == "reached_goal";
    tr.params = json::object();
    if (const json* p = child(j, "parameters"); p && !p->is_null()) {
      if (!p->is_object()) src.fail("parameters", "expected an object {swept key: value}, got " + type_name(*p));
      tr.params = *p;
    }
    for (const auto& [k, v] : tr.params.items()) {
      (void)v;
      if (std::find(keys.begin(), keys.end(), k) == keys.end()) keys.push_back(k);
    }
    if (const json* m = child(j, "metrics"); m && m->is_object())
      tr.time_to_goal = opt_number(src, *m, "time_to_goal", "metrics.time_to_goal");
    if (!tr.time_to_goal) tr.time_to_goal = opt_number(src, j, "time_to_goal", "time_to_goal");
    const json* traj = child(j, "trajectory");
    const json* holder = traj && traj->is_object() ? traj : &j;
    const std::string base = holder == &j ? "" : "trajectory.";
    if (const json* od = child(*holder, "offset_distance"); od && od->is_array()) {
      const json* tt = child(*holder, "t");
      if (!tt) src.fail(base + "t", "is required beside " + base + "offset_distance");
      tr.t = as_numbers(src, *tt, base + "t");
      tr.od = as_numbers(src, *od, base + "offset_distance", true);
      if (tr.t.size() != tr.od.size())
        src.fail(base + "offset_distance", "expected " + std::to_string(tr.t.size()) + " entries (one per 't'), got " +
                                               std::to_string(tr.od.size()));
    }
    trials.push_back(std::move(tr));
  }
  if (trials.empty()) throw InputError(source + ": no trial lines (expected one JSON object per trial)");
  // Groups: one per distinct parameter combination, ordered by value.
  auto group_of = [&](const json& p) {
    std::string g;
    for (const auto& k : keys) {
      if (!g.empty()) g += ", ";
      g += k + "=" + (p.contains(k) ? value_text(p[k]) : std::string("-"));
    }
    return g.empty() ? std::string("all trials") : g;
  };
  struct Group {
    std::string label;
    json params;
    std::size_t n{0}, ok{0};
    std::vector<double> ttg;
    std::size_t curves{0};
  };
  std::vector<Group> groups;
  std::map<std::string, std::size_t> gi;
  for (auto& tr : trials) {
    tr.group = group_of(tr.params);
    auto it = gi.find(tr.group);
    if (it == gi.end()) {
      it = gi.emplace(tr.group, groups.size()).first;
      groups.push_back(Group{tr.group, tr.params, 0, 0, {}, 0});
    }
    Group& g = groups[it->second];
    ++g.n;
    if (tr.success) {
      ++g.ok;
      if (tr.time_to_goal) g.ttg.push_back(*tr.time_to_goal);
    }
  }
  std::vector<std::size_t> order(groups.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    for (const auto& k : keys) {
      const json& va = groups[a].params.contains(k) ? groups[a].params[k] : json();
      const json& vb = groups[b].params.contains(k) ? groups[b].params[k] : json();
      if (value_less(va, vb)) return true;
      if (value_less(vb, va)) return false;
    }
    return false;
  });
  std::vector<std::size_t> rank(groups.size());
  for (std::size_t i = 0; i < order.size(); ++i) rank[order[i]] = i;
  // x axis: the first swept key (numeric when all its values are numbers); one series per setting of the others.
  const std::string xkey = keys.empty() ? std::string() : keys[0];
  auto param = [](const Group& g, const std::string& k) { return g.params.contains(k) ? g.params[k] : json(); };
  std::vector<json> xvals;
  for (auto g : order) {
    const json v = param(groups[g], xkey);
    if (std::none_of(xvals.begin(), xvals.end(), [&](const json& x) { return x == v; })) xvals.push_back(v);
  }
  std::sort(xvals.begin(), xvals.end(), value_less);
  bool numeric = !xkey.empty() && xvals.size() > 1;
  for (const auto& v : xvals)
    if (!v.is_number()) numeric = false;
  std::vector<std::string> series_of(groups.size());
  std::vector<std::string> series_labels;
  for (auto g : order) {
    std::string lab;
    for (std::size_t i = 1; i < keys.size(); ++i)
      lab += (lab.empty() ? "" : ", ") + keys[i] + "=" + (groups[g].params.contains(keys[i]) ? value_text(groups[g].params[keys[i]]) : "-");
    series_of[g] = lab;
    if (std::find(series_labels.begin(), series_labels.end(), lab) == series_labels.end()) series_labels.push_back(lab);
  }
  auto series_index = [&](std::size_t g) {
    return static_cast<std::size_t>(std::find(series_labels.begin(), series_labels.end(), series_of[g]) -
                                    series_labels.begin());
  };
  auto series_color = [&](std::size_t si) { return series_labels.size() == 1 ? col::kSuccess : kGroupPalette[si % 10]; };

  const bool any_curves = std::any_of(trials.begin(), trials.end(), [](const Trial& t) { return !t.t.empty(); });
  const double left = 90.0, top = 104.0, cw = 600.0, ch = 320.0;
  const double table_rows = static_cast<double>(std::min<std::size_t>(groups.size(), 24));
  const double curves_top = top + ch + 90.0;
  const double table_top = any_curves ? curves_top + ch + 70.0 : top + ch + 70.0;
  const double width = left + cw + 300.0;
  const double height = table_top + 40.0 + 16.0 * table_rows + 30.0;

  Svg svg;
  const std::string title = fs::path(source).filename().string();
  svg.raw(svg_header(width, height, "herd render: " + title));
  std::size_t total_ok = 0;
  for (const auto& g : groups) total_ok += g.ok;
  svg.text(left, 26, "batch " + title, "font-size=\"16\" font-weight=\"bold\"");
  svg.text(left, 46,
           std::to_string(trials.size()) + " trials, " + std::to_string(total_ok) + " reached the goal; " +
               std::to_string(groups.size()) + " parameter setting" + (groups.size() == 1 ? "" : "s") +
               (keys.empty() ? "" : " (swept: " + [&] {
                 std::string s;
                 for (const auto& k : keys) s += (s.empty() ? "" : ", ") + k;
                 return s;
               }() + ")"),
           "font-size=\"12\"");
  svg.text(left, 63, "success = status reached_goal; bars: Wilson 95 % confidence interval", "font-size=\"12\"");

  // Success-rate chart.
  double x0 = 0.0, x1 = 1.0;
  if (numeric) {
    x0 = xvals.front().get<double>();
    x1 = xvals.back().get<double>();
    const double padx = 0.06 * (x1 - x0);
    x0 -= padx;
    x1 += padx;
  }
  const double ns = static_cast<double>(series_labels.size());
  auto gx = [&](std::size_t g) {
    const json v = param(groups[g], xkey);
    // Series side by side, so that their bars do not hide each other.
    const double dodge = (static_cast<double>(series_index(g)) - (ns - 1.0) / 2.0) * std::min(10.0, 60.0 / ns);
    if (numeric) return left + (v.get<double>() - x0) / (x1 - x0) * cw + dodge;
    const auto i = static_cast<double>(std::find(xvals.begin(), xvals.end(), v) - xvals.begin());
    return left + (i + 0.5) / static_cast<double>(xvals.size()) * cw + dodge;
  };
  auto gy = [&](double rate) { return top + ch - rate * ch; };
  svg.text(left, top - 8, "Success rate", "font-size=\"13\" font-weight=\"bold\"");
  for (int pct = 0; pct <= 100; pct += 20) {
    svg.line(left, gy(pct / 100.0), left + cw, gy(pct / 100.0), stroke(col::kGrid, 1));
    svg.text(left - 6, gy(pct / 100.0) + 4, std::to_string(pct), "text-anchor=\"end\" font-size=\"11\"");
  }
  if (numeric) {
    const double xs = nice_step(x1 - x0, cw / 90.0);
    for (double x : ticks(x0, x1, xs)) {
      const double px = left + (x - x0) / (x1 - x0) * cw;
      svg.line(px, top + ch, px, top + ch + 5, stroke(col::kInk, 1));
      svg.text(px, top + ch + 18, fixed(std::abs(x) < xs * 1e-6 ? 0.0 : x, decimals_for(xs)),
               "text-anchor=\"middle\" font-size=\"11\"");
    }
  } else {
    const bool rotate = xvals.size() > 6;
    for (std::size_t i = 0; i < xvals.size(); ++i) {
      const double px = left + (static_cast<double>(i) + 0.5) / static_cast<double>(xvals.size()) * cw;
      const std::string label = xkey.empty() ? std::string("all trials") : shorten(value_text(xvals[i]), 24);
      if (rotate)
        svg.text(px, top + ch + 14, label,
                 "text-anchor=\"end\" font-size=\"10\" transform=\"rotate(-30 " + num(px) + " " + num(top + ch + 14) + ")\"");
      else
        svg.text(px, top + ch + 18, label, "text-anchor=\"middle\" font-size=\"11\"");
    }
  }
  if (!xkey.empty())
    svg.text(left + cw / 2, top + ch + (!numeric && xvals.size() > 6 ? 60 : 36), xkey,
             "text-anchor=\"middle\" font-size=\"12\"");
  const double yc = top + ch / 2;
  svg.text(left - 50, yc, "success rate [%]",
           "text-anchor=\"middle\" font-size=\"12\" transform=\"rotate(-90 " + num(left - 50) + " " + num(yc) + ")\"");
  for (std::size_t si = 0; si < series_labels.size(); ++si) {
    std::vector<std::array<double, 2>> pts;
    for (auto g : order)
      if (series_index(g) == si)
        pts.push_back({gx(g), gy(static_cast<double>(groups[g].ok) / static_cast<double>(groups[g].n))});
    svg.polyline(pts, stroke(series_color(si), 1.5, "stroke-opacity=\"0.6\""));
  }
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const Interval wi = wilson_interval(groups[g].ok, groups[g].n);
    const std::array<double, 2> ci{wi.lo, wi.hi};
    const double px = gx(g);
    const double rate = static_cast<double>(groups[g].ok) / static_cast<double>(groups[g].n);
    svg.line(px, gy(ci[0]), px, gy(ci[1]), stroke(col::kInk, 1.5));
    svg.line(px - 4, gy(ci[0]), px + 4, gy(ci[0]), stroke(col::kInk, 1.5));
    svg.line(px - 4, gy(ci[1]), px + 4, gy(ci[1]), stroke(col::kInk, 1.5));
    svg.circle(px, gy(rate), 5, fill(series_color(series_index(g)), stroke(col::kInk, 0.8)));
    if (series_labels.size() == 1)
      svg.text(px + 7, rate > 0.9 ? gy(rate) + 16 : gy(rate) - 6,
               std::to_string(groups[g].ok) + "/" + std::to_string(groups[g].n),
               "font-size=\"10\" stroke=\"#ffffff\" stroke-width=\"2.5\" paint-order=\"stroke\"");
  }
  if (series_labels.size() > 1) {
    std::vector<LegendEntry> legend;
    for (std::size_t si = 0; si < series_labels.size() && si < 16; ++si)
      legend.push_back({LegendEntry::kDot, series_color(si), shorten(series_labels[si], 30)});
    draw_legend(svg, left + cw + 30, top, "Series", legend);
  }
  svg.rect(left, top, cw, ch, std::string("fill=\"none\" ") + stroke(col::kInk, 1));

  // Legend of groups (colours of the ||p|| curves).
  if (any_curves) {
    std::vector<Series> series;
    std::vector<std::size_t> per_group(groups.size(), 0);
    std::size_t drawn = 0, with_curves = 0;
    for (const auto& tr : trials) {
      if (tr.t.empty()) continue;
      ++with_curves;
      const std::size_t g = gi[tr.group];
      // Spread the bounded number of curves over the groups.
      const std::size_t cap = std::max<std::size_t>(1, opt.max_curves / groups.size());
      if (per_group[g] >= cap || drawn >= opt.max_curves) continue;
      ++per_group[g];
      ++drawn;
      Series s{"", groups.size() == 1 ? col::kOffset : kGroupPalette[rank[g] % 10], "", {}, {}};
      s.width = 1.0;
      s.opacity = 0.5;
      const auto idx = downsample(tr.t.size(), std::min<std::size_t>(opt.max_points, 400));
      for (auto k : idx) {
        s.x.push_back(tr.t[k]);
        s.y.push_back(tr.od[k]);
      }
      series.push_back(std::move(s));
    }
    draw_chart(svg, {left, curves_top, cw, ch},
               "||p||(t): " + std::to_string(drawn) + " of " + std::to_string(with_curves) + " trials with samples",
               "time t [s]", "||p|| [m]", series, false);
    std::vector<LegendEntry> legend;
    for (std::size_t i = 0; i < order.size() && i < 20; ++i) {
      const std::size_t g = order[i];
      legend.push_back({LegendEntry::kLine, groups.size() == 1 ? col::kOffset : kGroupPalette[i % 10],
                        shorten(groups[g].label, 30)});
    }
    draw_legend(svg, left + cw + 30, curves_top, "Curves by setting", legend);
  }

  // Table.
  double ty = table_top;
  svg.text(left, ty, "setting", "font-size=\"12\" font-weight=\"bold\"");
  svg.text(left + 330, ty, "trials", "font-size=\"12\" font-weight=\"bold\" text-anchor=\"end\"");
  svg.text(left + 420, ty, "success", "font-size=\"12\" font-weight=\"bold\" text-anchor=\"end\"");
  svg.text(left + 560, ty, "95 % interval", "font-size=\"12\" font-weight=\"bold\" text-anchor=\"end\"");
  svg.text(left + 720, ty, "median time to goal", "font-size=\"12\" font-weight=\"bold\" text-anchor=\"end\"");
  ty += 18;
  for (std::size_t i = 0; i < order.size() && i < 24; ++i) {
    Group& g = groups[order[i]];
    const Interval wi = wilson_interval(g.ok, g.n);
    const std::array<double, 2> ci{wi.lo, wi.hi};
    std::string med = "-";
    if (!g.ttg.empty()) {
      std::sort(g.ttg.begin(), g.ttg.end());
      const std::size_t h = g.ttg.size() / 2;
      med = fixed(g.ttg.size() % 2 ? g.ttg[h] : 0.5 * (g.ttg[h - 1] + g.ttg[h]), 2) + " s";
    }
    std::string label = g.label;
    label = shorten(label, 48);
    svg.text(left, ty, label, "font-size=\"11\"");
    svg.text(left + 330, ty, std::to_string(g.n), "font-size=\"11\" text-anchor=\"end\"");
    svg.text(left + 420, ty, fixed(100.0 * static_cast<double>(g.ok) / static_cast<double>(g.n), 1) + " %",
             "font-size=\"11\" text-anchor=\"end\"");
    svg.text(left + 560, ty, "[" + fixed(100.0 * ci[0], 1) + ", " + fixed(100.0 * ci[1], 1) + "] %",
             "font-size=\"11\" text-anchor=\"end\"");
    svg.text(left + 720, ty, med, "font-size=\"11\" text-anchor=\"end\"");
    ty += 16;
  }
  if (order.size() > 24) svg.text(left, ty, "... " + std::to_string(order.size() - 24) + " more settings", "font-size=\"11\"");
  svg.raw("</svg>\n");
  RenderedSvg out;
  out.svg = svg.str();
  out.width = width;
  out.height = height;
  return out;
}

RenderedSvg render_file_svg(const std::string& path, const RenderOptions& opt) {
  const std::string text = read_text_file(path, "a result JSON or batch JSONL");
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  std::size_t partial = 0;
  auto parse_lines = [&] {
    std::vector<json> lines;
    std::istringstream ls(text);
    std::string line;
    std::size_t no = 0;
    while (std::getline(ls, line)) {
      ++no;
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      try {
        lines.push_back(json::parse(line));
      } catch (const json::exception& e) {
        // A batch killed half way leaves its last line cut short, without a newline: skip it.
        if (ls.eof() && !text.empty() && text.back() != '\n') {
          partial = no;
          break;
        }
        throw InputError(path + ": line " + std::to_string(no) + ": malformed JSON (" + e.what() + ")");
      }
    }
    return lines;
  };
  auto batch = [&] {
    RenderedSvg out = render_batch_svg(parse_lines(), path, opt);
    if (partial > 0) out.warnings.push_back("line " + std::to_string(partial) + " is cut short (interrupted batch?); skipped");
    return out;
  };
  if (ext == ".jsonl" || ext == ".ndjson") return batch();
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    // Several objects, one per line: a batch with another extension.
    const auto first = text.find_first_not_of(" \t\r\n");
    const auto nl = text.find('\n', first == std::string::npos ? 0 : first);
    if (first != std::string::npos && text[first] == '{' && nl != std::string::npos &&
        text.find_first_not_of(" \t\r\n", nl) != std::string::npos) {
      return batch();
    }
    throw InputError(path + ": malformed JSON (" + std::string(e.what()) + ")");
  }
  const bool batch_header = j.is_object() && j.contains("schema") && j["schema"].is_string() &&
                            j["schema"].get<std::string>().rfind("herd.batch/", 0) == 0;
  if (j.is_object() && (j.contains("trial") || batch_header))
    return render_batch_svg({j}, path, opt);
  return render_result_svg(j, path, opt);
}

}  // namespace herd::app
