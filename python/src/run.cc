// herd.run / plan / simulate / formation and herd.Result.
#include "result.h"
#include "scenario.h"
#include "world.h"

#include "herd/mission/io.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>

#include "herd/control/params.h"
#include "herd/control/speed_map.h"
#include "herd/mission/batch.h"

namespace herd::py_bind {

std::shared_ptr<const maps::World> world_for(const mission::Scenario& sc, py::handle world) {
  if (world.is_none()) return world_cache()->get(sc);
  if (!py::isinstance<PyWorld>(world)) throw py::type_error("world: expected a herd.World or None");
  const PyWorld& w = world.cast<const PyWorld&>();
  if (w.world->dimension() != sc.model.controller.dimension)
    throw InputError(sc.file, "world", "a " + std::to_string(w.world->dimension()) +
                                           "-D world for a scenario of dimension " +
                                           std::to_string(sc.model.controller.dimension));
  // The run records the scenario's map: the world must be that map, loaded under the scenario's unknown rule.
  if (!sc.map)
    throw InputError(sc.file, "world", "the scenario has no map (free space): pass world=None");
  if (w.path.empty())
    throw InputError(sc.file, "world", "a World built from an array cannot stand for the scenario's map '" +
                                           sc.map->file + "': pass world=None or a World.load of that file");
  std::error_code ec1, ec2;
  const auto a = std::filesystem::weakly_canonical(w.path, ec1), b = std::filesystem::weakly_canonical(sc.map->resolved_path, ec2);
  if (ec1 || ec2 || a != b)
    throw InputError(sc.file, "world", "loaded from '" + w.path + "', but the scenario's map is '" +
                                           sc.map->resolved_path + "'");
  if (w.unknown_is_free != sc.map->unknown_is_free)
    throw InputError(sc.file, "world", std::string("loaded with unknown=\"") + (w.unknown_is_free ? "free" : "obstacle") +
                                           "\", but the scenario's map.unknown is \"" +
                                           (sc.map->unknown_is_free ? "free" : "obstacle") + "\"");
  return w.world;
}

namespace {

using Traj = control::Trajectory;

const Traj& trajectory(const PyResult& r) {
  static const Traj empty;
  return r.result->simulation ? r.result->simulation->outcome.trajectory : empty;
}
int dim(const PyResult& r) { return r.result->scenario.model.controller.dimension; }

// (K, count, dim) array of per-sample position lists [m].
Array series(const std::vector<std::vector<Vec3>>& s, int dim, std::size_t count) {
  Array a({static_cast<py::ssize_t>(s.size()), static_cast<py::ssize_t>(count), static_cast<py::ssize_t>(dim)});
  auto v = a.mutable_unchecked<3>();
  for (std::size_t k = 0; k < s.size(); ++k)
    for (std::size_t i = 0; i < count && i < s[k].size(); ++i)
      for (int c = 0; c < dim; ++c) v(k, i, c) = s[k][i][c];
  return a;
}

Array values(const std::vector<double>& x) {
  Array a(static_cast<py::ssize_t>(x.size()));
  std::copy(x.begin(), x.end(), a.mutable_data());
  return a;
}

std::string to_json_text(const PyResult& r, bool timing) {
  nlohmann::json j = mission::to_json(*r.result);
  if (!timing) {
    j.erase("timing");
    if (j.contains("plan")) {
      j["plan"].erase("planning_time");
      j["plan"].erase("timing");
    }
  }
  return mission::dump_result(j);
}

// The simulation object without its trajectory: built once per Result (the trajectory's JSON is most of the
// work), then a new dict from the cached text on each access.
py::object outcome(const PyResult& r) {
  if (!r.result->simulation) return py::none();
  if (!r.cache->outcome) {
    nlohmann::json j = mission::to_json(*r.result->simulation, r.result->scenario);
    j.erase("trajectory");
    r.cache->outcome = j.dump();
  }
  static const auto* loads = new py::object(py::module_::import("json").attr("loads"));  // leaked: used until exit
  return (*loads)(*r.cache->outcome);
}

std::string repr(const PyResult& r) {
  std::string s = "Result(status='" + mission::result_status(*r.result) + "', scenario='" + r.result->scenario.name + "'";
  if (r.result->simulation) {
    char buf[64];
    std::snprintf(buf, sizeof buf, ", time=%.2f s, samples=%zu", r.result->simulation->outcome.time, trajectory(r).t.size());
    s += buf;
  }
  return s + ")";
}

// run_mission with Ctrl-C; the world comes from `world` or the cache.
PyResult mission_call(const PyScenario& s, py::handle world, mission::RunOptions opt) {
  const auto w = world_for(*s.parsed, world);
  const auto sc = s.parsed;
  return PyResult{interruptible([&](const std::atomic<bool>* cancel) {
    opt.cancel = cancel;
    return std::make_shared<const mission::Result>(mission::run_mission(*sc, w.get(), opt));
  })};
}

PyResult run(const PyScenario& s, py::handle world, bool timing) {
  mission::RunOptions opt;
  opt.timing = timing;
  return mission_call(s, world, opt);
}

PyResult plan(const PyScenario& s, py::handle world, bool timing) {
  if (!s.parsed->map) throw InputError(s.file, "map", "herd plan needs a map (free space needs no route)");
  mission::RunOptions opt;
  opt.plan_only = true;
  opt.timing = timing;
  return mission_call(s, world, opt);
}

PyResult simulate(const PyScenario& s, py::handle world) {
  mission::RunOptions opt;
  opt.plan = false;
  return mission_call(s, world, opt);
}

// herd formation as a dict; ConfigError keys renamed to the argument names.
py::dict formation(int dim, int herders, double radius, std::optional<double> speed, double gain,
                   const std::string& branch, double spread_beta) {
  if (branch != "full" && branch != "paper") throw InputError("", "branch", "must be \"full\" or \"paper\", got \"" + branch + "\"");
  control::FormationSizing f;
  try {
    f = control::size_formation(dim, herders, radius, gain, speed,
                                branch == "paper" ? control::SpeedBranch::kPaper : control::SpeedBranch::kFullMonotone,
                                spread_beta);
  } catch (const control::ConfigError& e) {
    std::string key = e.key();
    for (auto [from, to] : {std::pair<std::string, std::string>{"herders.count", "herders"}, {"controller.radius", "radius"},
                            {"herd.repulsion_gain", "gain"}, {"dimension", "dim"}, {"controller.spread_beta", "spread_beta"}})
      if (key == from) key = to;
    throw InputError("", key, e.rule());
  }
  py::dict d;
  d["dimension"] = f.dimension;
  d["herders"] = f.herders;
  d["radius"] = f.radius;
  d["gain"] = f.gain;
  d["speed_range"] = py::make_tuple(f.min_speed, f.max_speed);
  d["speed"] = f.speed;
  d["spread"] = f.spread;
  d["spread_range"] = py::make_tuple(0.0, f.branch_end);
  d["offsets"] = positions(f.offsets, f.dimension);
  if (f.dimension == 3) d["spread_beta"] = f.spread_beta;
  return d;
}

Array round6(const Array& a) {
  Array out(py::array::ShapeContainer(a.shape(), a.shape() + a.ndim()));
  const double* in = a.data();
  double* o = out.mutable_data();
  for (py::ssize_t i = 0; i < a.size(); ++i) o[i] = mission::round6(in[i]);
  return out;
}

// For bench/python: smallest wall and process CPU time [s] of n run_mission calls made here in C++ (the world from
// the cache, the GIL released), to set against herd.run in the same process.
py::tuple bench_run_mission(const PyScenario& s, int n) {
  const auto w = world_for(*s.parsed, py::none());
  std::vector<double> wall, cpu;
  {
    py::gil_scoped_release release;
    for (int i = 0; i < n; ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      const std::clock_t c0 = std::clock();
      const mission::Result r = mission::run_mission(*s.parsed, w.get());
      cpu.push_back(static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
      wall.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
  }
  if (wall.empty()) throw InputError("", "n", "must be >= 1");
  std::sort(wall.begin(), wall.end());
  std::sort(cpu.begin(), cpu.end());
  return py::make_tuple(wall.front(), cpu.front());
}

// The pickle of a Result: its JSON text, with each non-finite number (a diverged run's inf positions, which the
// JSON writes as null and the reader refuses) replaced by 0 and listed as (JSON pointer, value) to be put back.
py::tuple pickle_state(const PyResult& r) {
  nlohmann::json j = mission::to_json(*r.result);
  py::list bad;
  std::vector<std::pair<nlohmann::json*, std::string>> stack{{&j, ""}};
  while (!stack.empty()) {
    auto [v, where] = stack.back();
    stack.pop_back();
    if (v->is_object()) {
      for (auto it = v->begin(); it != v->end(); ++it) stack.push_back({&it.value(), where + "/" + it.key()});
    } else if (v->is_array()) {
      for (std::size_t i = 0; i < v->size(); ++i) stack.push_back({&(*v)[i], where + "/" + std::to_string(i)});
    } else if (v->is_number_float() && !std::isfinite(v->get<double>())) {
      bad.append(py::make_tuple(where, v->get<double>()));
      *v = 0.0;
    }
  }
  return py::make_tuple(mission::dump_result(j), bad);
}

// Puts a non-finite value back into the Result at JSON pointer `where` (the trajectory and the outcome's numbers;
// elsewhere the 0 stays).
void restore(mission::Result* r, const std::string& where, double value) {
  if (!r->simulation) return;
  std::vector<std::string> p;
  for (std::size_t a = 1, b; a <= where.size(); a = b + 1) {
    b = where.find('/', a);
    if (b == std::string::npos) b = where.size();
    p.push_back(where.substr(a, b - a));
  }
  auto idx = [&](std::size_t i) { return static_cast<std::size_t>(std::stoull(p[i])); };
  control::Outcome& o = r->simulation->outcome;
  control::Trajectory& t = o.trajectory;
  if (p.size() < 2 || p[0] != "simulation") return;
  if (p.size() == 2) {
    const std::string& k = p[1];
    if (k == "final_goal_distance") o.final_goal_distance = value;
    else if (k == "final_offset_distance") o.final_offset_distance = value;
    else if (k == "min_offset_distance") o.min_offset_distance = value;
    else if (k == "max_spread") o.max_spread = value;
    else if (k == "min_herder_separation") o.min_herder_separation = value;
    return;
  }
  if (p.size() == 3 && p[1] == "herder_distance" && idx(2) < o.herder_distance.size()) {
    o.herder_distance[idx(2)] = value;
    return;
  }
  if (p.size() < 4 || p[1] != "trajectory") return;
  const std::string& k = p[2];
  const std::size_t s = idx(3);
  if ((k == "herd" || k == "herders") && p.size() == 6) {
    auto& series = k == "herd" ? t.herd : t.herders;
    if (s < series.size() && idx(4) < series[s].size() && idx(5) < 3) series[s][idx(4)][static_cast<int>(idx(5))] = value;
  } else if (k == "offset_point" && p.size() == 5) {
    if (s < t.offset_point.size() && idx(4) < 3) t.offset_point[s][static_cast<int>(idx(4))] = value;
  } else if (k == "offset_distance" && p.size() == 4) {
    if (s < t.offset_distance.size()) t.offset_distance[s] = value;
  } else if (k == "spread" && p.size() == 4) {
    if (s < t.spread.size()) t.spread[s] = value;
  }
}

PyResult result_from_pickle(const std::string& text, py::handle nonfinite) {
  mission::Result r = mission::result_from_json(mission::parse_json_text(text, "<pickle>"), "<pickle>");
  if (!nonfinite.is_none())
    for (const py::handle& h : nonfinite.cast<py::list>()) {
      const auto t = h.cast<py::tuple>();
      restore(&r, t[0].cast<std::string>(), t[1].cast<double>());
    }
  return PyResult{std::make_shared<const mission::Result>(std::move(r))};
}

}  // namespace

void bind_run(py::module_& m) {
  py::class_<PyResult>(m, "Result", "What a mission produced (docs/cli.md, herd.result/1). Arrays are new copies.")
      .def_property_readonly("status", [](const PyResult& r) { return mission::result_status(*r.result); },
                             "reached_goal, timeout, collision, diverged, cancelled; plan_failed, start_blocked, "
                             "approach_failed; or the plan's status (herd.plan).")
      .def_property_readonly("ok", [](const PyResult& r) { return r.result->ok(); })
      .def_property_readonly("failure", [](const PyResult& r) -> py::object {
        const auto& f = r.result->failure;
        if (f.stage == mission::Stage::kNone) return py::none();
        py::dict d;
        d["stage"] = mission::to_string(f.stage);
        d["reason"] = f.reason;
        d["message"] = f.message;
        return std::move(d);
      }, "None on success, else {stage, reason, message}.")
      .def_property_readonly("plan", [](const PyResult& r) { return to_py(mission::to_json(r.result->plan, dim(r))); },
                             "The result's plan object (dict).")
      .def_property_readonly("outcome", &outcome, "The result's simulation object without the trajectory (dict), or None.")
      .def_property_readonly("scenario", [](const PyResult& r) { return to_py(mission::to_json(r.result->scenario)); },
                             "The scenario as run (resolved, run sizing applied), as a dict.")
      .def_property_readonly("t", [](const PyResult& r) { return values(trajectory(r).t); }, "Sample times (K,) [s].")
      .def_property_readonly("herd", [](const PyResult& r) {
        const Traj& t = trajectory(r);
        return series(t.herd, dim(r), t.herd.empty() ? 0 : t.herd.front().size());
      }, "Recorded sheep (K, n, dim) [m] (n: simulation.herd_sampling).")
      .def_property_readonly("herders", [](const PyResult& r) {
        const Traj& t = trajectory(r);
        return series(t.herders, dim(r), t.herders.empty() ? 0 : t.herders.front().size());
      }, "Herders (K, m, dim) [m].")
      .def_property_readonly("offset_point", [](const PyResult& r) { return positions(trajectory(r).offset_point, dim(r)); },
                             "The tracked point h + l b_x (K, dim) [m].")
      .def_property_readonly("offset_distance", [](const PyResult& r) { return values(trajectory(r).offset_distance); },
                             "|offset point - goal| (K,) [m].")
      .def_property_readonly("spread", [](const PyResult& r) { return values(trajectory(r).spread); }, "Herd spread (K,) [m].")
      .def("to_json", &to_json_text, py::arg("timing") = false,
           "The herd.result/1 JSON text; timing=False is byte-equal to `herd run --no-timing`.")
      .def("to_dict", [](const PyResult& r, bool timing) { return to_py(nlohmann::json::parse(to_json_text(r, timing))); },
           py::arg("timing") = false)
      .def("__repr__", &repr)
      // __reduce__ rather than py::pickle's __getstate__ alone: protocols 0 and 1 abort the interpreter otherwise
      // (pybind11 issue 3745; see Scenario).
      .def("__reduce__", [](const PyResult& r) {
        const py::tuple st = pickle_state(r);
        return py::make_tuple(py::module_::import("herd._pickle").attr("result"), st);
      })
      .def(py::pickle([](const PyResult& r) { return to_json_text(r, true); },
                      [](const std::string& text) { return result_from_pickle(text, py::none()); }));
  m.def("_result_from_pickle", &result_from_pickle, py::arg("text"), py::arg("nonfinite") = py::none());

  m.def("run", &run, py::arg("scenario"), py::arg("world") = py::none(), py::kw_only(), py::arg("timing") = false,
        "Plans (unless waypoints are given), then runs the monitored closed loop: `herd run`. Releases the GIL; "
        "Ctrl-C raises KeyboardInterrupt.");
  m.def("plan", &plan, py::arg("scenario"), py::arg("world") = py::none(), py::kw_only(), py::arg("timing") = false,
        "Plans the herd's route only: `herd plan` (needs a map).");
  m.def("simulate", &simulate, py::arg("scenario"), py::arg("world") = py::none(),
        "The closed loop only, straight to the goal or along the waypoints (on a map too): `herd simulate`.");
  m.def("formation", &formation, py::arg("dim"), py::arg("herders"), py::arg("radius"), py::kw_only(),
        py::arg("speed") = py::none(), py::arg("gain") = 1.0, py::arg("branch") = "full",
        py::arg("spread_beta") = 3.14159265358979323846,
        "Sizing (`herd formation`): speed range [m/s], spread [rad] and herder offsets (m, dim) [m] of `herders` "
        "herders on radius `radius` [m] for herd speed `speed` [m/s] (default the largest).");
  m.def("_bench_run_mission", &bench_run_mission, py::arg("scenario"), py::arg("n"));
  m.def("round6", &round6, py::arg("values"), "Rounds to 1e-6 as the result JSON does.");
}

}  // namespace herd::py_bind
