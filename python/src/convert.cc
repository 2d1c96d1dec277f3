#include "common.h"

#include <cmath>

#include "herd/control/error.h"

namespace herd::py_bind {

py::object to_py(const nlohmann::json& j) {
  static const auto* loads = new py::object(py::module_::import("json").attr("loads"));  // leaked: used until exit
  return (*loads)(j.dump());
}

nlohmann::json from_py(py::handle obj) {
  static const auto* dumps = new py::object(py::module_::import("json").attr("dumps"));  // leaked: used until exit
  const std::string text = py::str((*dumps)(obj, py::arg("allow_nan") = false));
  return nlohmann::json::parse(text);
}

Array positions(const std::vector<Vec3>& p, int dim) {
  Array a({static_cast<py::ssize_t>(p.size()), static_cast<py::ssize_t>(dim)});
  auto v = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < p.size(); ++i)
    for (int k = 0; k < dim; ++k) v(static_cast<py::ssize_t>(i), k) = p[i][k];
  return a;
}

Array position(const Vec3& p, int dim) {
  Array a(static_cast<py::ssize_t>(dim));
  auto v = a.mutable_unchecked<1>();
  for (int k = 0; k < dim; ++k) v(k) = p[k];
  return a;
}

std::vector<Vec3> points_from(py::handle obj, int dim, const std::string& key, bool* single) {
  Array a;
  try {
    a = Array::ensure(obj);
  } catch (const py::error_already_set&) {
    a = Array();
  }
  if (!a) throw py::type_error(key + ": expected an array of numbers");
  const bool one = a.ndim() == 1;
  if (single) *single = one;
  const py::ssize_t cols = one ? a.shape(0) : (a.ndim() == 2 ? a.shape(1) : -1);
  if (cols != dim && cols != 3) {
    std::string shape;
    for (py::ssize_t k = 0; k < a.ndim(); ++k) shape += (k ? ", " : "") + std::to_string(a.shape(k));
    throw InputError("", key, "expected shape (N, " + std::to_string(dim) + ") or (" + std::to_string(dim) +
                                  ",), got (" + shape + ")");
  }
  const py::ssize_t rows = one ? 1 : a.shape(0);
  const double* d = a.data();
  std::vector<Vec3> out(static_cast<std::size_t>(rows), Vec3::Zero());
  for (py::ssize_t i = 0; i < rows; ++i)
    for (py::ssize_t k = 0; k < cols; ++k) {
      const double x = d[i * cols + k];
      if (!std::isfinite(x)) throw InputError("", key, "must be finite numbers, got " + std::to_string(x));
      if (k < dim) out[static_cast<std::size_t>(i)][k] = x;
    }
  return out;
}

mission::WorldCache& world_cache() {
  static auto* cache = new mission::WorldCache();  // never destroyed: worlds may be in use at exit
  return *cache;
}

}  // namespace herd::py_bind
