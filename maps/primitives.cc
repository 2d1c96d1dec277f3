#include "herd/maps/primitives.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>
#include <set>
#include <sstream>

#include "maps/file_bytes.h"

namespace herd::maps {
namespace {

using nlohmann::json;

class Reader {
 public:
  Reader(const std::string& name, int dim) : name_(name), dim_(dim) {}

  [[noreturn]] void fail(const std::string& key, const std::string& rule) const {
    throw MapError(name_, key, rule);
  }

  void only(const json& obj, const std::string& where, const std::set<std::string>& allowed) const {
    if (!obj.is_object()) fail(where, "must be an object");
    for (auto it = obj.begin(); it != obj.end(); ++it)
      if (!allowed.count(it.key())) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        fail(where.empty() ? it.key() : where + "." + it.key(), "unknown (allowed: " + list + ")");
      }
  }

  const json& need(const json& obj, const std::string& key, const std::string& where) const {
    if (!obj.contains(key)) fail(where + key, "missing (required)");
    return obj.at(key);
  }

  double number(const json& v, const std::string& key) const {
    if (!v.is_number()) fail(key, "must be a number");
    const double d = v.get<double>();
    if (!std::isfinite(d)) fail(key, "must be finite");
    return d;
  }

  double positive(const json& v, const std::string& key) const {
    const double d = number(v, key);
    if (!(d > 0.0)) {
      std::ostringstream s;
      s << "must be > 0, got " << d;
      fail(key, s.str());
    }
    return d;
  }

  Eigen::Vector3d point(const json& v, const std::string& key) const {
    if (!v.is_array() || static_cast<int>(v.size()) != dim_)
      fail(key, "must be a list of " + std::to_string(dim_) + " numbers");
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    for (int i = 0; i < dim_; ++i) p[i] = number(v[static_cast<std::size_t>(i)], key);
    return p;
  }

  void box(const json& obj, const std::string& where, Box& b) const {
    only(obj, where, {"min", "max"});
    b.min = point(need(obj, "min", where + "."), where + ".min");
    b.max = point(need(obj, "max", where + "."), where + ".max");
    for (int i = 0; i < dim_; ++i)
      if (!(b.max[i] > b.min[i])) fail(where, "max must exceed min along every axis");
  }

 private:
  const std::string& name_;
  int dim_;
};

json vec(const Eigen::Vector3d& v, int dim) {
  json a = json::array();
  for (int i = 0; i < dim; ++i) a.push_back(v[i]);
  return a;
}

double box_sdf(const Eigen::Vector3d& c, const Eigen::Vector3d& h, const Eigen::Vector3d& p, int dim) {
  double outside2 = 0.0, inside = -std::numeric_limits<double>::infinity();
  for (int a = 0; a < dim; ++a) {
    const double q = std::abs(p[a] - c[a]) - h[a];
    if (q > 0) outside2 += q * q;
    inside = std::max(inside, q);
  }
  return outside2 > 0.0 ? std::sqrt(outside2) : inside;
}

}  // namespace

Scene parse_scene(const json& j, const std::string& name) {
  Reader top(name, 2);
  if (!j.is_object()) throw MapError(name, "a primitives scene must be a JSON object");
  Scene s;
  const json& dim = top.need(j, "dimension", "");
  if (!dim.is_number_integer() || (dim.get<int>() != 2 && dim.get<int>() != 3))
    top.fail("dimension", "must be 2 or 3");
  s.dimension = dim.get<int>();
  const bool d2 = s.dimension == 2;
  const Reader r(name, s.dimension);
  if (d2) {
    r.only(j, "", {"dimension", "resolution", "bounds", "rectangles", "circles", "name", "comment"});
  } else {
    r.only(j, "", {"dimension", "resolution", "bounds", "boxes", "spheres", "cylinders", "name", "comment"});
  }
  if (j.contains("resolution")) s.resolution = r.positive(j.at("resolution"), "resolution");
  Box bounds;
  r.box(r.need(j, "bounds", ""), "bounds", bounds);
  s.bounds.min = bounds.min;
  s.bounds.max = bounds.max;
  auto list = [&](const char* key) -> const json& {
    static const json empty = json::array();
    if (!j.contains(key)) return empty;
    if (!j.at(key).is_array()) r.fail(key, "must be a list");
    return j.at(key);
  };
  const std::string box_key = d2 ? "rectangles" : "boxes";
  const json& boxes = list(box_key.c_str());
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    Box b;
    r.box(boxes[i], box_key + "[" + std::to_string(i) + "]", b);
    s.boxes.push_back(b);
  }
  const std::string ball_key = d2 ? "circles" : "spheres";
  const json& balls = list(ball_key.c_str());
  for (std::size_t i = 0; i < balls.size(); ++i) {
    const std::string w = ball_key + "[" + std::to_string(i) + "]";
    r.only(balls[i], w, {"center", "radius"});
    Sphere b;
    b.center = r.point(r.need(balls[i], "center", w + "."), w + ".center");
    b.radius = r.positive(r.need(balls[i], "radius", w + "."), w + ".radius");
    s.spheres.push_back(b);
  }
  if (!d2) {
    const json& cyl = list("cylinders");
    for (std::size_t i = 0; i < cyl.size(); ++i) {
      const std::string w = "cylinders[" + std::to_string(i) + "]";
      r.only(cyl[i], w, {"center", "radius", "height"});
      Cylinder c;
      c.center = r.point(r.need(cyl[i], "center", w + "."), w + ".center");
      c.radius = r.positive(r.need(cyl[i], "radius", w + "."), w + ".radius");
      c.height = r.positive(r.need(cyl[i], "height", w + "."), w + ".height");
      s.cylinders.push_back(c);
    }
  }
  return s;
}

Scene read_scene(const std::string& path) {
  const std::string bytes = read_file_bytes(path);
  json j;
  try {
    j = json::parse(bytes);
  } catch (const json::parse_error& e) {
    throw MapError(path, "malformed JSON (" + std::string(e.what()) + ")");
  }
  return parse_scene(j, path);
}

json scene_to_json(const Scene& s) {
  const int d = s.dimension;
  json j;
  j["dimension"] = d;
  j["resolution"] = s.resolution;
  j["bounds"] = {{"min", vec(s.bounds.min, d)}, {"max", vec(s.bounds.max, d)}};
  json boxes = json::array(), balls = json::array(), cyl = json::array();
  for (const Box& b : s.boxes) boxes.push_back({{"min", vec(b.min, d)}, {"max", vec(b.max, d)}});
  for (const Sphere& b : s.spheres) balls.push_back({{"center", vec(b.center, d)}, {"radius", b.radius}});
  for (const Cylinder& c : s.cylinders)
    cyl.push_back({{"center", vec(c.center, d)}, {"radius", c.radius}, {"height", c.height}});
  j[d == 2 ? "rectangles" : "boxes"] = boxes;
  j[d == 2 ? "circles" : "spheres"] = balls;
  if (d == 3) j["cylinders"] = cyl;
  return j;
}

double signed_distance(const Scene& s, const Eigen::Vector3d& p) {
  const int d = s.dimension;
  const Eigen::Vector3d bc = 0.5 * (s.bounds.min + s.bounds.max), bh = 0.5 * (s.bounds.max - s.bounds.min);
  double best = -box_sdf(bc, bh, p, d);
  for (const Box& b : s.boxes) best = std::min(best, box_sdf(0.5 * (b.min + b.max), 0.5 * (b.max - b.min), p, d));
  for (const Sphere& b : s.spheres) {
    const Eigen::Vector3d q = p - b.center;
    const double r = d == 2 ? std::hypot(q.x(), q.y()) : q.norm();
    best = std::min(best, r - b.radius);
  }
  for (const Cylinder& c : s.cylinders) {
    const double dr = std::hypot(p.x() - c.center.x(), p.y() - c.center.y()) - c.radius;
    const double dz = std::abs(p.z() - c.center.z()) - 0.5 * c.height;
    const double out = std::hypot(std::max(dr, 0.0), std::max(dz, 0.0));
    best = std::min(best, out > 0.0 ? out : std::max(dr, dz));
  }
  return best;
}

Grid rasterize(const Scene& s, double resolution) {
  const double res = resolution > 0.0 ? resolution : s.resolution;
  const Eigen::Vector3d extent = s.bounds.max - s.bounds.min;
  auto cells_along = [&](int a) { return std::max(1.0, std::ceil(extent[a] / res - 1e-9)); };
  const double fx = cells_along(0), fy = cells_along(1), fz = s.dimension == 3 ? cells_along(2) : 1.0;
  const double limit = static_cast<double>(s.dimension == 2 ? kMaxGridCells2d : kMaxGridCells3d);
  if (fx * fy * fz > limit)
    throw MapError("rasterize", "resolution", "a raster at " + std::to_string(res) + " m would exceed " +
                   std::to_string(static_cast<std::size_t>(limit)) + " cells; use a coarser resolution");
  const int nx = static_cast<int>(fx), ny = static_cast<int>(fy), nz = static_cast<int>(fz);
  Grid g = Grid::filled(s.dimension, nx, ny, nz, res, s.bounds.min, Cell::kFree);
  // Only the solids decide (cells beyond the bounds' edge, when it is not a multiple of res, stay free).
  Scene solids = s;
  solids.bounds.min = s.bounds.min - Eigen::Vector3d::Constant(1e6);
  solids.bounds.max = s.bounds.max + Eigen::Vector3d::Constant(1e6);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        if (signed_distance(solids, g.center(i, j, k)) < 0.0) g.cells[g.index(i, j, k)] = Cell::kOccupied;
  return g;
}

}  // namespace herd::maps
