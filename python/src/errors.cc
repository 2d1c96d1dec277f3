// herd::Error (and its kinds) into herd.Error subclasses (python/herd/errors.py) carrying file, key, rule, kind.
#include "common.h"

#include "herd/core/error.h"
#include "herd/control/params.h"
#include "herd/maps/world.h"

namespace herd::py_bind {
namespace {

const char* kind_name(herd::Error::Kind kind) {
  switch (kind) {
    case herd::Error::Kind::kInput: return "input";
    case herd::Error::Kind::kEnvironment: return "environment";
    case herd::Error::Kind::kInternal: return "internal";
  }
  return "internal";
}

//! The Python class of a kind (MapError is caught before, by its C++ class).
const char* class_name(herd::Error::Kind kind) {
  switch (kind) {
    case herd::Error::Kind::kInput: return "InputError";
    case herd::Error::Kind::kEnvironment: return "EnvironmentError";
    case herd::Error::Kind::kInternal: return "InternalError";
  }
  return "InternalError";
}

void raise(const char* cls_name, const herd::Error& e) {
  const py::object cls = py::module_::import("herd.errors").attr(cls_name);
  const py::object err = cls(e.what());
  err.attr("file") = e.file();
  err.attr("key") = e.key();
  err.attr("rule") = e.rule();
  err.attr("kind") = kind_name(e.kind());
  PyErr_SetObject(cls.ptr(), err.ptr());
}

}  // namespace

void bind_errors(py::module_& m) {
  // Hidden, for python/tests/test_error_table.py: throws the C++ error of `kind` (internal: a failed HERD_DEMAND).
  m.def("_raise_for_test", [](const std::string& kind, const std::string& file, const std::string& key,
                              const std::string& rule) {
    if (kind == "input") throw InputError(file, key, rule);
    if (kind == "environment") throw EnvironmentError(file, rule);
    HERD_DEMAND(kind != "internal");
    throw InputError("", "kind", "must be input, environment or internal, got " + kind);
  });
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const maps::MapError& e) {
      raise("MapError", e);
    } catch (const herd::Error& e) {
      raise(class_name(e.kind()), e);
    } catch (const nlohmann::json::exception& e) {
      raise("InputError", herd::Error(herd::Error::Kind::kInput, "", "", e.what()));
    }
  });
}

}  // namespace herd::py_bind
