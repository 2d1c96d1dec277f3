// herd._batch: mission::run_batch into memory, on the library's own worker threads.
#include "scenario.h"

#include "herd/core/error.h"
#include "herd/mission/batch.h"
#include "herd/mission/statistics.h"

namespace herd::py_bind {
namespace {

// One sweep through parse_sweep (its rules for keys and values); errors of the whole spec name the argument.
mission::SweepAxis parsed(const std::string& spec) {
  try {
    return mission::parse_sweep(spec);
  } catch (const herd::Error& e) {
    if (!e.key().empty() && e.key() != "--sweep") throw;
    throw InputError("", "sweep", e.rule());
  }
}

// Sweeps as "KEY=V1,V2" strings or (key, [values]) pairs (given to parse_sweep as the same string).
std::vector<mission::SweepAxis> sweeps_from(const py::list& sweeps) {
  std::vector<mission::SweepAxis> out;
  for (const py::handle& s : sweeps) {
    if (py::isinstance<py::str>(s)) {
      out.push_back(parsed(s.cast<std::string>()));
      continue;
    }
    const auto pair = s.cast<py::tuple>();
    if (pair.size() != 2) throw py::type_error("sweep: expected 'KEY=V1,V2' or (key, values)");
    const std::string key = pair[0].cast<std::string>();
    const nlohmann::json v = from_py(pair[1], "sweep " + key);
    if (!v.is_array()) throw InputError("", "sweep " + key, "values must be a list");
    if (v.empty()) throw InputError("", "--sweep " + key, "no values");
    std::string spec = key + "=";
    for (std::size_t i = 0; i < v.size(); ++i) spec += (i ? "," : "") + v[i].dump();
    out.push_back(parsed(spec));
  }
  return out;
}

std::pair<int, int> check_jobs_shard(int jobs, std::pair<int, int> shard) {
  if (jobs < 0) throw InputError("", "jobs", "must be >= 0, got " + std::to_string(jobs));
  if (shard.second < 1 || shard.first < 0 || shard.first >= shard.second)
    throw InputError("", "shard", "must be (I, N) with 0 <= I < N, got (" + std::to_string(shard.first) + ", " +
                                      std::to_string(shard.second) + ")");
  return shard;
}

py::tuple batch(const PyScenario& s, int trials, const py::list& sweeps, int jobs, std::pair<int, int> shard,
                bool trajectory, bool success_flags) {
  if (trials < 1) throw InputError("", "trials", "must be >= 1, got " + std::to_string(trials));
  check_jobs_shard(jobs, shard);
  mission::BatchSpec spec;
  spec.scenario = s.source;
  spec.scenario_file = s.file;
  spec.trials = trials;
  spec.sweeps = sweeps_from(sweeps);
  spec.shard = {shard.first, shard.second};
  spec.trajectory = trajectory;
  spec.success_flags = success_flags;
  mission::MemorySink sink;
  const std::shared_ptr<mission::WorldCache> worlds = world_cache();  // held while the batch runs
  const mission::BatchReport report = interruptible([&](const std::atomic<bool>* cancel) {
    mission::BatchControl control;
    control.jobs = jobs;
    control.cancel = cancel;
    return mission::run_batch(spec, sink, *worlds, control);
  });
  py::list lines;
  for (const auto& l : sink.lines) lines.append(to_py(l));
  py::dict rep;
  rep["tasks"] = report.tasks;
  rep["in_shard"] = report.in_shard;
  rep["ran"] = report.ran;
  rep["warnings"] = report.warnings;
  py::list axes;  // the sweeps as parsed: (key, [values]), for the task order
  for (const auto& ax : spec.sweeps) axes.append(py::make_tuple(ax.key, to_py(nlohmann::json(ax.values))));
  return py::make_tuple(to_py(sink.header), lines, rep, axes);
}

// `herd summarize` of trial lines (the same code): the herd.summary/1 JSON as a dict.
py::object summarize(const py::list& rows, const std::vector<std::string>& by, const std::string& success) {
  mission::SummaryOptions opt;
  opt.by = by;
  opt.success = mission::parse_success_rule(success);
  std::vector<nlohmann::json> trials;
  for (const py::handle& r : rows) trials.push_back(from_py(r, "<rows>"));
  if (trials.empty()) throw InputError("", "rows", "no trials to summarize");
  return to_py(mission::summarize(trials, opt));
}

}  // namespace

void bind_batch(py::module_& m) {
  m.def("_batch", &batch, py::arg("scenario"), py::arg("trials"), py::arg("sweeps"), py::arg("jobs"),
        py::arg("shard"), py::arg("trajectory"), py::arg("success_flags"),
        "run_batch into memory: (header, lines in completion order, report, sweeps as (key, values)). Use herd.batch.");
  m.def("_summarize", &summarize, py::arg("rows"), py::arg("by"), py::arg("success"));
  m.def("_check_jobs_shard", &check_jobs_shard, py::arg("jobs"), py::arg("shard"));
  m.def("trial_seed", &mission::trial_seed, py::arg("scenario_seed"), py::arg("trial"),
        "Seed of trial `trial` of a batch (docs/batch.md).");
}

}  // namespace herd::py_bind
