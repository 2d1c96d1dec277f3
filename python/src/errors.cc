// herd::Error (and its kinds) into herd.Error subclasses (python/herd/errors.py) carrying file, key, rule, kind.
#include "common.h"

#include "herd/control/error.h"
#include "herd/control/params.h"
#include "herd/maps/world.h"

namespace herd::py_bind {
namespace {

void raise(const char* cls_name, const herd::Error& e) {
  const py::object cls = py::module_::import("herd.errors").attr(cls_name);
  const py::object err = cls(e.what());
  err.attr("file") = e.file();
  err.attr("key") = e.key();
  err.attr("rule") = e.rule();
  err.attr("kind") = e.kind() == herd::Error::Kind::kInput ? "input" : "environment";
  PyErr_SetObject(cls.ptr(), err.ptr());
}

}  // namespace

void bind_errors(py::module_&) {
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const maps::MapError& e) {
      raise("MapError", e);
    } catch (const herd::Error& e) {
      raise(e.kind() == herd::Error::Kind::kInput ? "InputError" : "EnvironmentError", e);
    } catch (const nlohmann::json::exception& e) {
      raise("InputError", herd::Error(herd::Error::Kind::kInput, "", "", e.what()));
    }
  });
}

}  // namespace herd::py_bind
