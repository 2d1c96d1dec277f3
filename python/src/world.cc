#include "world.h"

#include "herd/control/error.h"

namespace herd::py_bind {
namespace {

PyWorld load(const std::string& path, const std::string& unknown) {
  if (unknown != "obstacle" && unknown != "free")
    throw InputError("", "unknown", "must be \"obstacle\" or \"free\", got \"" + unknown + "\"");
  maps::LoadOptions opt;
  opt.unknown = unknown == "free" ? maps::UnknownPolicy::kFree : maps::UnknownPolicy::kObstacle;
  std::shared_ptr<const maps::World> w;
  {
    py::gil_scoped_release release;
    w = maps::World::load(path, opt);
  }
  return PyWorld{w, path, unknown == "free"};
}

// Applies f to every point of `points` with the GIL released; a single point (shape (dim,)) gives a scalar.
template <class T, class F>
py::object query(const PyWorld& w, py::handle points, F f) {
  bool single = false;
  const std::vector<Vec3> p = points_from(points, w.world->dimension(), "points", &single);
  py::array_t<T> out(static_cast<py::ssize_t>(p.size()));
  T* o = out.mutable_data();
  {
    py::gil_scoped_release release;
    for (std::size_t i = 0; i < p.size(); ++i) o[i] = f(p[i]);
  }
  if (single) return py::cast(o[0]);
  return std::move(out);
}

double checked_radius(double r) {
  if (!(std::isfinite(r) && r >= 0.0)) throw InputError("", "radius", "must be a finite number >= 0, got " + std::to_string(r));
  return r;
}

}  // namespace

void bind_world(py::module_& m) {
  py::class_<PyWorld>(m, "World", "An immutable collision world loaded from a map file (docs/maps.md). Thread-safe.")
      .def_static("load", &load, py::arg("path"), py::arg("unknown") = "obstacle",
                  "Loads a ROS map YAML (+PGM), an OctoMap .bt/.ot or a primitives .json; unknown cells count as "
                  "\"obstacle\" (default) or \"free\". Raises herd.MapError.")
      .def_property_readonly("dimension", [](const PyWorld& w) { return w.world->dimension(); })
      .def_property_readonly("resolution", [](const PyWorld& w) { return w.world->resolution(); },
                             "Cell/voxel edge [m]; 0 for exact primitives.")
      .def_property_readonly("bounds", [](const PyWorld& w) {
        const maps::Bounds b = w.world->bounds();
        const int d = w.world->dimension();
        return py::make_tuple(position(b.min, d), position(b.max, d));
      }, "(min, max) corners of the region where space may be free [m].")
      .def_property_readonly("path", [](const PyWorld& w) { return w.path; })
      .def("info", [](const PyWorld& w) { return to_py(w.world->info()); }, "What `herd map info` prints, as a dict.")
      .def("clearance", [](const PyWorld& w, py::handle points, bool exact) {
        const maps::World& world = *w.world;
        return query<double>(w, points, [&](const Vec3& p) { return exact ? world.clearance_exact(p) : world.clearance(p); });
      }, py::arg("points"), py::arg("exact") = false,
         "Signed distance [m] to the nearest obstacle of each point of `points` (N, dim) [m] -> (N,) float64 "
         "(negative inside); exact=True asks FCL (slow, the ground truth). One point (dim,) gives a float.")
      .def("collides", [](const PyWorld& w, py::handle points, double radius, bool exact) {
        const maps::World& world = *w.world;
        const double r = checked_radius(radius);
        return query<bool>(w, points, [&](const Vec3& p) { return exact ? world.collides_exact(p, r) : world.collides(p, r); });
      }, py::arg("points"), py::arg("radius"), py::arg("exact") = false,
         "Whether a disc/ball of `radius` [m] at each point touches an obstacle -> (N,) bool.")
      .def("__repr__", [](const PyWorld& w) {
        return "World(path='" + w.path + "', dimension=" + std::to_string(w.world->dimension()) +
               ", resolution=" + std::to_string(w.world->resolution()) + ")";
      });
}

}  // namespace herd::py_bind
