#include "world.h"

#include "herd/core/error.h"
#include "herd/maps/grid.h"
#include "herd/maps/grid_world.h"

#include <cmath>
#include <limits>

namespace herd::py_bind {
namespace {

maps::LoadOptions options_for(const std::string& unknown);

PyWorld load(const std::string& path, const std::string& unknown) {
  const maps::LoadOptions opt = options_for(unknown);
  std::shared_ptr<const maps::World> w;
  {
    py::gil_scoped_release release;
    w = maps::World::load(path, opt);
  }
  return PyWorld{w, path, unknown == "free", nullptr};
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

maps::LoadOptions options_for(const std::string& unknown) {
  if (unknown != "obstacle" && unknown != "free")
    throw InputError("", "unknown", "must be \"obstacle\" or \"free\", got \"" + unknown + "\"");
  maps::LoadOptions opt;
  opt.unknown = unknown == "free" ? maps::UnknownPolicy::kFree : maps::UnknownPolicy::kObstacle;
  return opt;
}

// World.from_grid: occupancy (ny, nx) or (nz, ny, nx), row 0 at origin's y (bottom); values 0 free, 1 or True
// occupied, -1 (or 2) unknown.
PyWorld from_grid(py::handle occupancy, double resolution, py::handle origin, const std::string& unknown) {
  const maps::LoadOptions opt = options_for(unknown);
  py::array_t<int, py::array::c_style | py::array::forcecast> a;
  try {
    a = py::array_t<int, py::array::c_style | py::array::forcecast>::ensure(occupancy);
  } catch (const py::error_already_set&) {
  }
  if (!a) throw py::type_error("occupancy: expected a 2-D or 3-D array of cells");
  if (a.ndim() != 2 && a.ndim() != 3)
    throw InputError("", "occupancy", "expected a 2-D (ny, nx) or 3-D (nz, ny, nx) array, got " +
                                          std::to_string(a.ndim()) + " dimensions");
  const int dim = static_cast<int>(a.ndim());
  if (!(std::isfinite(resolution) && resolution >= maps::kMinMapResolution && resolution <= maps::kMaxMapResolution))
    throw InputError("", "resolution", "must be a finite number in [1e-6, 1e3] m, got " + std::to_string(resolution));
  const int nx = static_cast<int>(a.shape(dim - 1)), ny = static_cast<int>(a.shape(dim - 2)),
            nz = dim == 3 ? static_cast<int>(a.shape(0)) : 1;
  if (nx < 1 || ny < 1 || nz < 1) throw InputError("", "occupancy", "must have at least one cell along each axis");
  const std::size_t cells = static_cast<std::size_t>(nx) * ny * nz;
  if (cells > (dim == 2 ? maps::kMaxGridCells2d : maps::kMaxGridCells3d))
    throw InputError("", "occupancy", "too many cells (" + std::to_string(cells) + ")");
  Vec3 o = Vec3::Zero();
  std::vector<double> origin_v(dim, 0.0);
  if (!origin.is_none()) {
    const std::vector<Vec3> p = points_from(origin, dim, "origin");
    if (p.size() != 1) throw InputError("", "origin", "expected one point of shape (" + std::to_string(dim) + ",)");
    o = p[0];
    for (int k = 0; k < dim; ++k) origin_v[k] = o[k];
  }
  maps::Grid g = maps::Grid::filled(dim, nx, ny, nz, resolution, o, maps::Cell::kFree);
  const int* d = a.data();
  py::array_t<std::int8_t> kept(std::vector<py::ssize_t>(a.shape(), a.shape() + a.ndim()));
  std::int8_t* kd = kept.mutable_data();
  for (std::size_t i = 0; i < cells; ++i) {
    const int v = d[i];
    if (v == 0) g.cells[i] = maps::Cell::kFree;
    else if (v == 1) g.cells[i] = maps::Cell::kOccupied;
    else if (v == -1 || v == 2) g.cells[i] = maps::Cell::kUnknown;
    else
      throw InputError("", "occupancy", "cells must be 0 (free), 1 (occupied) or -1 (unknown), got " + std::to_string(v) +
                                            " at flat index " + std::to_string(i));
    kd[i] = static_cast<std::int8_t>(g.cells[i] == maps::Cell::kUnknown ? -1 : v);
  }
  std::shared_ptr<const maps::World> w;
  {
    py::gil_scoped_release release;
    w = maps::make_grid_world(std::move(g), opt);
  }
  PyWorld out{w, "", unknown == "free", nullptr};
  out.grid = std::make_shared<PyWorld::GridSource>(PyWorld::GridSource{kept, resolution, origin_v});
  return out;
}

// Central differences of the clearance, step h [m] (half a cell; 1e-4 m for exact primitives): (N, dim).
Array clearance_gradient(const PyWorld& w, py::handle points) {
  bool single = false;
  const int dim = w.world->dimension();
  const std::vector<Vec3> p = points_from(points, dim, "points", &single);
  const maps::World& world = *w.world;
  const double h = world.resolution() > 0.0 ? 0.5 * world.resolution() : 1e-4;
  Array out({static_cast<py::ssize_t>(p.size()), static_cast<py::ssize_t>(dim)});
  double* o = out.mutable_data();
  {
    py::gil_scoped_release release;
    for (std::size_t i = 0; i < p.size(); ++i)
      for (int k = 0; k < dim; ++k) {
        Vec3 a = p[i], b = p[i];
        a[k] += h;
        b[k] -= h;
        o[i * dim + k] = (world.clearance(a) - world.clearance(b)) / (2.0 * h);
      }
  }
  if (single) return out.attr("reshape")(dim).cast<Array>();
  return out;
}

// Sphere tracing along each ray: the distance [m] to the first point with clearance <= 0, or inf within max_range.
py::array_t<double> raycast(const PyWorld& w, py::handle origins, py::handle directions, double max_range) {
  const int dim = w.world->dimension();
  if (!(max_range > 0.0) || std::isnan(max_range))
    throw InputError("", "max_range", "must be > 0, got " + std::to_string(max_range));
  bool one_o = false, one_d = false;  // single rows broadcast
  const std::vector<Vec3> o = points_from(origins, dim, "origins", &one_o);
  std::vector<Vec3> d = points_from(directions, dim, "directions", &one_d);
  if (o.size() != d.size() && o.size() != 1 && d.size() != 1)
    throw InputError("", "directions", "expected as many rows as origins (" + std::to_string(o.size()) + ") or one, got " +
                                           std::to_string(d.size()));
  for (std::size_t i = 0; i < d.size(); ++i) {
    const double n = d[i].norm();
    if (!(n > 0.0)) throw InputError("", "directions", "row " + std::to_string(i) + " is zero");
    d[i] /= n;
  }
  const std::size_t rows = std::max(o.size(), d.size());
  py::array_t<double> out(static_cast<py::ssize_t>(rows));
  double* r = out.mutable_data();
  const maps::World& world = *w.world;
  const double eps = world.resolution() > 0.0 ? 0.05 * world.resolution() : 1e-6;
  {
    py::gil_scoped_release release;
    for (std::size_t i = 0; i < rows; ++i) {
      const Vec3& a = o[o.size() == 1 ? 0 : i];
      const Vec3& u = d[d.size() == 1 ? 0 : i];
      double t = 0.0, hit = std::numeric_limits<double>::infinity();
      for (int it = 0; it < 1000000; ++it) {
        const double c = world.clearance(a + t * u);
        if (c <= 0.0) {
          hit = t;
          break;
        }
        if (t >= max_range) break;
        t = std::min(max_range, t + std::max(c, eps));
      }
      r[i] = hit;
    }
  }
  return out;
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
      .def_static("from_grid", &from_grid, py::arg("occupancy"), py::arg("resolution"), py::arg("origin") = py::none(),
                  py::arg("unknown") = "obstacle",
                  "A grid world from an array: occupancy (ny, nx) or (nz, ny, nx) indexed [y, x] / [z, y, x] with row "
                  "0 at the origin (the bottom; a PGM image is the other way up: np.flipud it), cells 0 free, 1 (or "
                  "True) occupied, -1 unknown; resolution [m] the cell edge, origin (dim,) [m] the lower corner of cell "
                  "0 (default 0). The same World as a map file of these cells.")
      .def_property_readonly("unknown", [](const PyWorld& w) { return w.unknown_is_free ? "free" : "obstacle"; })
      .def("clearance_gradient", &clearance_gradient, py::arg("points"),
           "Gradient of the clearance at each point (N, dim) -> (N, dim) (central differences over half a cell; "
           "1e-4 m on exact primitives): the direction away from the nearest obstacle, unit length away from "
           "medial axes.")
      .def("raycast", &raycast, py::arg("origins"), py::arg("directions"), py::arg("max_range"),
           "Distance [m] along each ray (origins (N, dim), directions (N, dim), either may be one row) to the "
           "first point whose clearance is <= 0 (sphere tracing on the distance field: within a tenth of a cell "
           "on grids), inf when none within max_range [m] -> (N,).")
      .def("__reduce__", [](const PyWorld& w) {
        const py::module_ m = py::module_::import("herd._pickle");
        const char* unknown = w.unknown_is_free ? "free" : "obstacle";
        if (w.grid)
          return py::make_tuple(m.attr("world_grid"),
                                py::make_tuple(w.grid->cells, w.grid->resolution, py::cast(w.grid->origin), unknown));
        return py::make_tuple(m.attr("world_load"), py::make_tuple(w.path, unknown));
      }, "Pickles as World.load(path, unknown) (the file must be there when unpickled) or World.from_grid(...).")
      .def("__repr__", [](const PyWorld& w) {
        return "World(path='" + w.path + "', dimension=" + std::to_string(w.world->dimension()) +
               ", resolution=" + std::to_string(w.world->resolution()) + ")";
      });
}

}  // namespace herd::py_bind
