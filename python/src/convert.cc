#include "common.h"

#include <cmath>

#include "herd/core/error.h"
#include "herd/mission/io.h"

namespace herd::py_bind {

py::object to_py(const nlohmann::json& j) {
  static const auto* loads = new py::object(py::module_::import("json").attr("loads"));  // leaked: used until exit
  return (*loads)(j.dump());
}

nlohmann::json from_py(py::handle obj, const std::string& source, const std::string& key) {
  static const auto* mod = new py::object(py::module_::import("herd._json"));  // leaked: used until exit
  std::string text;
  try {
    text = py::str(mod->attr("dumps")(obj));
  } catch (py::error_already_set& e) {
    // json.dumps gives up at Python's recursion limit (about 1000 levels): far deeper than the readers' limit.
    if (e.matches(PyExc_RecursionError))
      throw InputError(source, key, "JSON nested deeper than the limit of " + std::to_string(mission::kMaxJsonDepth) +
                                        " levels (deeper than Python's recursion limit)");
    if (!e.matches(PyExc_ValueError)) throw;
    const py::object bad = mod->attr("nonfinite")(obj, key);  // NaN or inf: name its key
    if (bad.is_none()) throw;
    const auto pair = bad.cast<py::tuple>();
    throw InputError(source, pair[0].cast<std::string>(),
                     "must be a finite number, got " + std::string(py::str(pair[1])));
  }
  try {
    return mission::parse_json_text(text, source);  // the readers' depth limit and errors
  } catch (const herd::Error& e) {
    if (key.empty() || !e.key().empty()) throw;
    throw InputError(e.file(), key, e.rule());
  }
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
  if (cols != dim) {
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

std::shared_ptr<mission::WorldCache> world_cache() {
  static const auto cache = std::make_shared<mission::WorldCache>();  // the module's reference, dropped at exit
  return cache;
}

}  // namespace herd::py_bind
