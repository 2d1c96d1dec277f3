// The exact World of a primitives scene.
#include <nlohmann/json.hpp>

#include "maps/exact_geometry.h"
#include "herd/maps/primitives.h"

namespace herd::maps {
namespace {

nlohmann::json vec(const Eigen::Vector3d& v, int dim) {
  nlohmann::json a = nlohmann::json::array();
  for (int i = 0; i < dim; ++i) a.push_back(v[i]);
  return a;
}

class SceneWorld final : public World {
 public:
  explicit SceneWorld(Scene scene) : scene_(std::move(scene)) {
    const int d = scene_.dimension;
    const Eigen::Vector3d extent = scene_.bounds.max - scene_.bounds.min;
    const double tall = 2.0 * extent.maxCoeff() + 2.0;  // 2-D solids become prisms through z = 0 [m]
    for (const Box& b : scene_.boxes) {
      Eigen::Vector3d lo = b.min, hi = b.max;
      if (d == 2) {
        lo.z() = -tall;
        hi.z() = tall;
      }
      exact_.add_box(lo, hi);
    }
    for (const Sphere& s : scene_.spheres) {
      if (d == 2) {
        exact_.add_cylinder(Eigen::Vector3d(s.center.x(), s.center.y(), 0.0), s.radius, 2.0 * tall);
      } else {
        exact_.add_sphere(s.center, s.radius);
      }
    }
    for (const Cylinder& c : scene_.cylinders) exact_.add_cylinder(c.center, c.radius, c.height);
    exact_.add_outside_of(scene_.bounds.min, scene_.bounds.max, d);
  }

  int dimension() const override { return scene_.dimension; }
  double resolution() const override { return 0.0; }
  Bounds bounds() const override { return scene_.bounds; }

  double clearance(const Eigen::Vector3d& p) const override { return signed_distance(scene_, planar(p)); }

  double clearance_exact(const Eigen::Vector3d& p) const override {
    const Eigen::Vector3d q = planar(p);
    const double d = exact_.distance(q);
    // FCL gives the distance outside the solids; depth inside them comes from the analytic formula.
    return d > 0.0 ? d : std::min(0.0, signed_distance(scene_, q));
  }

  bool collides_exact(const Eigen::Vector3d& p, double radius) const override {
    return exact_.collides(planar(p), radius);
  }

  nlohmann::json info() const override {
    const int d = scene_.dimension;
    nlohmann::json j;
    j["kind"] = "primitives";
    j["dimension"] = d;
    j["resolution"] = 0.0;
    j["raster_resolution"] = scene_.resolution;
    j["bounds"] = {{"min", vec(scene_.bounds.min, d)}, {"max", vec(scene_.bounds.max, d)}};
    j[d == 2 ? "rectangles" : "boxes"] = scene_.boxes.size();
    j[d == 2 ? "circles" : "spheres"] = scene_.spheres.size();
    if (d == 3) j["cylinders"] = scene_.cylinders.size();
    return j;
  }

  Grid to_grid(double resolution) const override { return rasterize(scene_, resolution); }

 private:
  Eigen::Vector3d planar(const Eigen::Vector3d& p) const {
    return scene_.dimension == 2 ? Eigen::Vector3d(p.x(), p.y(), 0.0) : p;
  }

  Scene scene_;
  ExactGeometry exact_;
};

}  // namespace

std::unique_ptr<World> make_scene_world(Scene scene) { return std::make_unique<SceneWorld>(std::move(scene)); }

}  // namespace herd::maps
