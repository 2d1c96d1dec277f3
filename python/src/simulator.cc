// herd.Simulator: a mission's closed loop stepped from Python (mission::MissionRun), with an optional external
// herder command per step.
#include "result.h"
#include "scenario.h"

#include "herd/control/error.h"
#include "herd/control/simulation.h"

namespace herd::py_bind {
namespace {

constexpr std::size_t kChunk = 4096;  // steps run between two checks for Ctrl-C

class PySimulator {
 public:
  PySimulator(const PyScenario& s, py::handle world, bool plan) : scenario_(s.parsed), world_(world_for(*s.parsed, world)) {
    mission::RunOptions opt;
    opt.plan = plan;
    run_ = interruptible([&](const std::atomic<bool>*) {
      return std::make_unique<mission::MissionRun>(*scenario_, world_.get(), opt);
    });
  }

  std::size_t step(long long n, py::handle command) {
    if (n < 0) throw InputError("", "n", "must be >= 0, got " + std::to_string(n));
    if (result_) return 0;
    control::Simulation* sim = run_->simulation();
    if (!sim) return 0;
    auto& cmd = sim->mutable_state().herder_command;
    if (!command.is_none()) {
      const std::size_t m = sim->state().herders.size();
      const std::vector<Vec3> v = points_from(command, dimension(), "herder_command");
      if (v.size() != m)
        throw InputError("", "herder_command", "expected one velocity per herder (" + std::to_string(m) + "), got " +
                                                   std::to_string(v.size()));
      cmd.assign(v.begin(), v.end());
    }
    std::size_t ran = 0;
    const auto total = static_cast<std::size_t>(n);
    while (ran < total && !sim->done()) {
      const std::size_t chunk = std::min(kChunk, total - ran);
      if (chunk < 64) {
        ran += sim->advance(chunk);
      } else {
        py::gil_scoped_release release;
        ran += sim->advance(chunk);
      }
      if (ran < total && PyErr_CheckSignals() != 0) {
        cmd.clear();
        throw py::error_already_set();
      }
    }
    cmd.clear();
    return ran;
  }

  py::dict state() const {
    const control::Simulation* sim = run_->simulation();
    if (!sim) return state_dict(last_ ? *last_ : initial(), last_offset_);
    const control::State& st = sim->state();
    return state_dict(st, control::tracked_point(sim->model(), sim->controller(), st, control::herd_mean(st.sheep)));
  }

  std::string status() const {
    if (result_) return result_status(*result_->result);
    const control::Simulation* sim = run_->simulation();
    if (!sim) return "stopped";  // before the loop: result() says why
    if (!sim->done()) return "running";
    if (sim->status() != control::RunStatus::kRunning) return control::to_string(sim->status());
    // Out of steps: finish() will say reached_goal when the goal holds, else timeout.
    const bool held = control::at_goal(sim->model(), sim->controller(), sim->mission(), sim->state());
    return held ? "reached_goal" : "timeout";
  }

  bool done() const { return result_ || run_->done(); }

  PyResult result() {
    if (result_) return *result_;
    if (const control::Simulation* sim = run_->simulation()) {
      last_ = std::make_unique<control::State>(sim->state());
      last_offset_ = control::tracked_point(sim->model(), sim->controller(), *last_, control::herd_mean(last_->sheep));
    }
    result_ = PyResult{std::make_shared<const mission::Result>(run_->finish())};
    return *result_;
  }

  int dimension() const { return scenario_->model.controller.dimension; }
  double dt() const { return run_->scenario().model.sim.dt; }
  double duration() const { return run_->scenario().model.sim.duration; }
  std::size_t steps() const {
    if (const control::Simulation* sim = run_->simulation()) return sim->steps();
    return result_ && result_->result->simulation ? result_->result->simulation->outcome.steps : 0;
  }
  std::size_t herders() const { return scenario_->herders.size(); }
  std::size_t sheep() const { return scenario_->sheep.size(); }

 private:
  py::dict state_dict(const control::State& st, const Vec3& offset_point) const {
    const int dim = dimension();
    py::dict d;
    d["t"] = st.t;
    d["herd"] = positions(st.sheep, dim);
    d["herders"] = positions(st.herders, dim);
    d["offset_point"] = position(offset_point, dim);
    d["target"] = position(st.current_target, dim);
    d["waypoint"] = st.target;
    return d;
  }
  // The scenario's start (the loop never ran).
  const control::State& initial() const {
    if (!initial_) {
      initial_ = std::make_unique<control::State>();
      initial_->sheep = scenario_->sheep;
      initial_->herders = scenario_->herders;
      last_offset_ = control::herd_mean(scenario_->sheep);
    }
    return *initial_;
  }

  std::shared_ptr<const mission::Scenario> scenario_;
  std::shared_ptr<const maps::World> world_;
  std::unique_ptr<mission::MissionRun> run_;
  std::optional<PyResult> result_;
  mutable std::unique_ptr<control::State> initial_;
  std::unique_ptr<control::State> last_;  // the state at finish
  mutable Vec3 last_offset_{Vec3::Zero()};
};

}  // namespace

void bind_simulator(py::module_& m) {
  py::class_<PySimulator>(m, "Simulator",
                          "A mission stepped from Python: the constructor plans (unless plan=False or waypoints are "
                          "given), checks the start and routes the herders' approach, as herd.run; step() advances "
                          "the monitored closed loop by steps of simulation.dt [s].")
      .def(py::init<const PyScenario&, py::handle, bool>(), py::arg("scenario"), py::arg("world") = py::none(),
           py::kw_only(), py::arg("plan") = true)
      .def("step", &PySimulator::step, py::arg("n") = 1, py::kw_only(), py::arg("herder_command") = py::none(),
           "Runs up to n steps (fewer when the run ends); returns the steps run. herder_command (m, dim) [m/s]: "
           "the velocity of each herder for these steps, replacing its strategy and vehicle (the step chain's "
           "external command); the herd model, collision checks and stop rules still apply.")
      .def_property_readonly("state", &PySimulator::state,
                             "Copies: t [s], herd (n, dim) [m] (every sheep), herders (m, dim) [m], offset_point "
                             "(dim,) [m], target (dim,) [m] (the route target), waypoint (index).")
      .def_property_readonly("status", &PySimulator::status,
                             "running; how the loop ended (reached_goal, timeout, collision, diverged); stopped "
                             "(the mission ended before the loop: see result().failure)")
      .def_property_readonly("done", &PySimulator::done)
      .def_property_readonly("steps", &PySimulator::steps, "Steps run so far.")
      .def_property_readonly("dt", &PySimulator::dt, "Step length [s].")
      .def_property_readonly("duration", &PySimulator::duration, "Time limit of the run [s] (sized to the route).")
      .def_property_readonly("dimension", &PySimulator::dimension)
      .def_property_readonly("herd_count", &PySimulator::sheep)
      .def_property_readonly("herder_count", &PySimulator::herders)
      .def("result", &PySimulator::result,
           "Ends the run (a running loop ends now) and returns its Result; the same Result on later calls.")
      .def("__repr__", [](const PySimulator& s) {
        return "Simulator(status='" + s.status() + "', steps=" + std::to_string(s.steps()) + ")";
      });
}

}  // namespace herd::py_bind
