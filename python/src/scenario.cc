#include "scenario.h"

#include "herd/core/error.h"
#include "herd/mission/batch.h"
#include "herd/mission/io.h"

namespace herd::py_bind {

PyScenario PyScenario::make(nlohmann::json source, std::string file) {
  PyScenario s;
  s.parsed = std::make_shared<const mission::Scenario>(mission::parse_scenario(source, file));
  s.source = std::move(source);
  s.file = std::move(file);
  return s;
}

namespace {

std::string repr(const PyScenario& s) {
  const mission::Scenario& sc = *s.parsed;
  std::string r = "Scenario(name='" + sc.name + "', file='" + s.file + "', dimension=" +
                  std::to_string(sc.model.controller.dimension) + ", sheep=" + std::to_string(sc.sheep.size()) +
                  ", herders=" + std::to_string(sc.herders.size());
  if (sc.map) r += ", map='" + sc.map->file + "'";
  return r + ")";
}

// The resolved section `name` of the scenario (docs/scenario.md), or AttributeError.
py::object section(const PyScenario& s, const std::string& name) {
  const nlohmann::json j = mission::to_json(*s.parsed);
  if (name.empty() || name[0] == '_' || !j.contains(name)) throw py::attribute_error("Scenario has no section '" + name + "'");
  return to_py(j.at(name));
}

PyScenario with_values(const PyScenario& s, const py::dict& values) {
  nlohmann::json j = s.source;
  for (const auto& [k, v] : values) {
    const std::string key = py::str(k);
    mission::set_dotted(&j, key, from_py(v, "values['" + key + "']", key));
  }
  return PyScenario::make(std::move(j), s.file);
}

// A copy at simulation.seed = seed without parsing again (Env.reset with a cached route): the same scenario as
// with_values({"simulation.seed": seed}) when nothing the parser draws depends on the seed (seed_invariant).
PyScenario with_seed(const PyScenario& s, std::uint64_t seed) {
  PyScenario r;
  r.source = s.source;
  r.source["simulation"]["seed"] = seed;
  auto parsed = std::make_shared<mission::Scenario>(*s.parsed);
  parsed->model.sim.seed = seed;
  r.parsed = std::move(parsed);
  r.file = s.file;
  return r;
}

// Whether the parse draws nothing from simulation.seed (no herd or herder box, no moving_random): the resolved
// scenario at two other seeds equals this one but for the seed.
bool seed_invariant(const PyScenario& s) {
  auto resolved = [&](const mission::Scenario& sc) {
    nlohmann::json j = mission::to_json(sc);
    j["simulation"].erase("seed");
    return j;
  };
  const nlohmann::json own = resolved(*s.parsed);
  for (const std::uint64_t seed : {std::uint64_t{1}, std::uint64_t{2}}) {
    nlohmann::json j = s.source;
    mission::set_dotted(&j, "simulation.seed", seed);
    if (resolved(mission::parse_scenario(j, s.file)) != own) return false;
  }
  return true;
}

py::object to_dict(const PyScenario& s, bool resolved) {
  if (!resolved) return to_py(s.source);
  nlohmann::json j = mission::to_json(*s.parsed);
  if (!s.parsed->duration_given && j.contains("simulation")) j["simulation"].erase("duration");
  return to_py(j);
}

PyScenario from_pickle(const py::tuple& t) {
  if (t.size() != 2) throw py::value_error("bad Scenario pickle");
  const std::string file = t[1].cast<std::string>();
  return PyScenario::make(mission::parse_json_text(t[0].cast<std::string>(), file + " (pickle)"), file);
}

}  // namespace

void bind_scenario(py::module_& m) {
  py::class_<PyScenario>(m, "Scenario", "A scenario (docs/scenario.md): its source JSON, resolved and validated.")
      .def_static("from_file", [](const std::string& path) { return PyScenario::make(mission::read_scenario_file(path), path); },
                  py::arg("path"), "Reads a scenario JSON file; relative map paths resolve against its folder.")
      .def_static("from_dict",
                  [](const py::dict& d, const std::string& file) { return PyScenario::make(from_py(d, file), file); },
                  py::arg("d"), py::arg("file") = "<dict>",
                  "A scenario from a dict; `file` names it in errors and relative map paths resolve against its folder.")
      .def("to_dict", &to_dict, py::arg("resolved") = false,
           "The source JSON as a dict, or (resolved=True) with every default filled in; a time limit the run sizes "
           "to the route (simulation.duration not given) stays out, so that from_dict(to_dict(resolved=True)) runs "
           "as the scenario does.")
      .def("with_values", &with_values, py::arg("values"),
           "A copy with dotted keys set, e.g. {'herd.noise.motion': 1.5} (as `herd batch --sweep`).")
      .def("_with_seed", &with_seed, py::arg("seed"))
      .def("_seed_invariant", &seed_invariant)
      .def_property_readonly("name", [](const PyScenario& s) { return s.parsed->name; })
      .def_property_readonly("file", [](const PyScenario& s) { return s.file; })
      .def_property_readonly("dimension", [](const PyScenario& s) { return s.parsed->model.controller.dimension; })
      .def_property_readonly("seed", [](const PyScenario& s) { return s.parsed->model.sim.seed; })
      .def_property_readonly("herd_count", [](const PyScenario& s) { return s.parsed->sheep.size(); })
      .def_property_readonly("herder_count", [](const PyScenario& s) { return s.parsed->herders.size(); })
      .def_property_readonly("map_file", [](const PyScenario& s) -> py::object {
        return s.parsed->map ? py::object(py::str(s.parsed->map->resolved_path)) : py::object(py::none());
      }, "The map file resolved against the scenario's folder (None in free space).")
      .def_property_readonly("warnings", [](const PyScenario& s) { return s.parsed->warnings; })
      .def("__getattr__", &section, py::arg("name"), "A resolved section as a dict: herd, herders, controller, simulation, ...")
      .def("__repr__", &repr)
      // __reduce__ (a module function and its arguments) over py::pickle's __getstate__: protocols 0 and 1 would
      // allocate the instance through copyreg, which aborts the interpreter for a pybind11 class (pybind11 issue
      // 3745). __setstate__ stays for pickles written before.
      .def("__reduce__", [](const PyScenario& s) {
        return py::make_tuple(py::module_::import("herd._pickle").attr("scenario"),
                              py::make_tuple(s.source.dump(), s.file));
      })
      .def(py::pickle([](const PyScenario& s) { return py::make_tuple(s.source.dump(), s.file); }, &from_pickle));
  m.def("_scenario_from_pickle", [](const std::string& text, const std::string& file) {
    return from_pickle(py::make_tuple(text, file));
  });
}

}  // namespace herd::py_bind
