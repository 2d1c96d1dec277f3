// herd.Simulator: a mission's closed loop stepped from Python (mission::MissionRun), with an optional external
// herder command per step.
#include "result.h"
#include "scenario.h"
#include "simulator.h"

#include "herd/control/corridor.h"
#include "herd/core/error.h"
#include "herd/control/simulation.h"
#include "herd/mission/batch.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>

#include <pthread.h>

namespace herd::py_bind {
namespace {

constexpr std::size_t kChunk = kStepChunk;

}  // namespace

class PySimulator {
 public:
  PySimulator(const PyScenario& s, py::handle world, bool plan)
      : source_(s), scenario_(s.parsed), world_(world_for(*s.parsed, world)), plan_(plan) {
    build();
  }
  // A copy of `other` at its current step (clone()): a new mission, the same calls replayed.
  PySimulator(const PySimulator& other)
      : source_(other.source_), scenario_(other.scenario_), world_(other.world_), plan_(other.plan_) {
    if (!other.keep_log_)
      throw InputError("", "state", "this Simulator keeps no record of its calls (an Env's): it cannot be cloned");
    build();
    replay(other.log_);
  }

  std::size_t step(long long n, py::handle command) {
    if (n < 0) throw InputError("", "n", "must be >= 0, got " + std::to_string(n));
    control::Simulation* sim = result_ ? nullptr : run_->simulation();
    if (!sim || sim->done())
      throw InputError("", "step", "the run has ended (status " + status() +
                                       "): read result(), or start a new Simulator (Env.reset)");
    std::optional<std::vector<Vec3>> cmd;
    if (!command.is_none()) {
      const std::size_t m = sim->state().herders.size();
      cmd = points_from(command, dimension(), "herder_command");
      if (cmd->size() != m)
        throw InputError("", "herder_command", "expected one velocity per herder (" + std::to_string(m) + "), got " +
                                                   std::to_string(cmd->size()));
    }
    return advance(static_cast<std::size_t>(n), cmd, true);
  }

  // Steps n (fewer at the end) under `cmd` (none: the strategy), logged for get_state/clone; with `signals`,
  // Ctrl-C is checked between chunks (the GIL is held on entry).
  std::size_t advance(std::size_t total, const std::optional<std::vector<Vec3>>& command, bool signals) {
    control::Simulation* sim = run_->simulation();
    auto& cmd = sim->mutable_state().input.herder_command;
    if (command) cmd.assign(command->begin(), command->end());
    std::size_t ran = 0;
    bool interrupted = false;
    while (ran < total && !sim->done()) {
      const std::size_t chunk = std::min(kChunk, total - ran);
      if (chunk < 64) {
        ran += sim->advance(chunk);
      } else {
        py::gil_scoped_release release;
        ran += sim->advance(chunk);
      }
      if (signals && ran < total && PyErr_CheckSignals() != 0) {
        interrupted = true;
        break;
      }
    }
    cmd.clear();
    log(ran, command);
    if (interrupted) throw py::error_already_set();
    return ran;
  }

  // The same without the GIL (VectorEnv's worker threads): no signal checks, no Python objects.
  std::size_t advance_nogil(std::size_t total, const std::vector<Vec3>* command) {
    control::Simulation* sim = run_ && !result_ ? run_->simulation() : nullptr;
    if (!sim || sim->done()) return 0;
    auto& cmd = sim->mutable_state().input.herder_command;
    if (command) cmd.assign(command->begin(), command->end());
    const std::size_t ran = sim->advance(total);
    cmd.clear();
    if (keep_log_) pending_ = {ran, command ? std::optional<std::vector<Vec3>>(*command) : std::nullopt};
    return ran;
  }
  void commit_pending() {
    if (pending_.first) log(pending_.first, pending_.second);
    pending_ = {};
  }
  control::Simulation* simulation() { return result_ ? nullptr : run_->simulation(); }

  // get_state(): a picklable snapshot (the scenario and the calls made), set_state() replays it.
  // Env's simulators keep no log (an episode of new commands every step would grow it without bound).
  void set_keep_log(bool keep) {
    keep_log_ = keep;
    if (!keep) log_.clear();
  }

  py::dict get_state() const {
    if (!keep_log_)
      throw InputError("", "state", "this Simulator keeps no record of its calls (an Env's): no snapshot");
    py::list calls;
    for (const auto& e : log_) {
      py::object c = py::none();
      if (e.command) c = positions(*e.command, dimension());
      calls.append(py::make_tuple(e.steps, c));
    }
    py::dict d;
    d["schema"] = "herd.simulator_state/1";
    d["scenario"] = py::cast(source_);
    d["plan"] = plan_;
    d["steps"] = steps();
    d["calls"] = calls;
    d["ended"] = result_.has_value();
    return d;
  }

  void set_state(const py::dict& d) {
    if (!d.contains("schema") || py::str(d["schema"]).cast<std::string>() != "herd.simulator_state/1")
      throw InputError("", "state", "not a Simulator.get_state() snapshot (schema herd.simulator_state/1)");
    const PyScenario& sc = d["scenario"].cast<const PyScenario&>();
    if (sc.source != source_.source || sc.file != source_.file || d["plan"].cast<bool>() != plan_)
      throw InputError("", "state", "a snapshot of another scenario: set_state needs a Simulator of the same scenario");
    std::vector<Entry> calls;
    for (const py::handle& c : d["calls"].cast<py::list>()) {
      const auto t = c.cast<py::tuple>();
      Entry e{t[0].cast<std::size_t>(), std::nullopt};
      if (!t[1].is_none()) e.command = points_from(t[1], dimension(), "state.calls");
      calls.push_back(std::move(e));
    }
    result_.reset();
    last_.reset();
    build();
    replay(calls);
    if (d.contains("ended") && d["ended"].cast<bool>()) result();
  }
  py::dict state() const {
    const control::Simulation* sim = run_->simulation();
    if (!sim) return state_dict(last_ ? *last_ : initial(), last_offset_);
    const control::State& st = sim->state();
    return state_dict(st, control::tracked_point(sim->model(), sim->controller(), st, control::herd_mean(st.sheep)));
  }

  // state() as plain numbers (no Python objects: callable without the GIL); status left to the caller.
  void snapshot(SimSnapshot* o) const {
    const control::Simulation* sim = run_->simulation();
    const control::State& st = sim ? sim->state() : (last_ ? *last_ : initial());
    const Vec3 mean = control::herd_mean(st.sheep);
    o->offset_point = sim ? control::tracked_point(sim->model(), sim->controller(), st, mean) : last_offset_;
    o->herd = st.sheep;
    o->herders = st.herders;
    o->herder_velocity.assign(st.herder_velocity.begin(),
                              st.herder_velocity.begin() + static_cast<std::ptrdiff_t>(std::min(st.herder_velocity.size(), st.herders.size())));
    o->herder_velocity.resize(st.herders.size(), Vec3::Zero());
    o->target = st.report.current_target;
    o->herd_mean = mean;
    o->herd_spread = control::herd_spread(st.sheep);
    o->t = st.t;
    o->waypoint = static_cast<std::int64_t>(st.target);
    o->herder_contacts = static_cast<std::int64_t>(st.report.herder_contacts);
    o->sheep_contacts = static_cast<std::int64_t>(st.report.sheep_contacts);
  }

  std::string status() const {
    if (result_) return mission::result_status(*result_->result);
    const control::Simulation* sim = run_->simulation();
    if (!sim) return "stopped";  // before the loop: result() says why
    if (!sim->done()) return "running";
    if (sim->status() != control::RunStatus::kRunning) return control::to_string(sim->status());
    // Out of steps: finish() will say reached_goal when the goal holds, else timeout.
    const bool held = control::at_goal(sim->model(), sim->controller(), sim->mission(), sim->state());
    return held ? "reached_goal" : "timeout";
  }

  bool done() const { return result_ || run_->done(); }
  // status() == "running", without building the string.
  bool running() const {
    const control::Simulation* sim = result_ ? nullptr : run_->simulation();
    return sim && !sim->done();
  }

  PyResult result() {
    if (result_) return *result_;
    bool early = false;  // the loop is still running: it ends now, by the caller's choice
    if (const control::Simulation* sim = run_->simulation()) {
      last_ = std::make_unique<control::State>(sim->state());
      last_offset_ = control::tracked_point(sim->model(), sim->controller(), *last_, control::herd_mean(last_->sheep));
      early = !sim->done();
    }
    mission::Result r = run_->finish();
    // finish() counts a running loop as ended now: reached_goal when the goal holds, else timeout. Before the time
    // limit that timeout is not one: the result says the run was cancelled, and when.
    if (early && r.simulation && r.simulation->outcome.status == control::RunStatus::kTimeout) {
      control::Outcome& o = r.simulation->outcome;
      char buf[160];
      std::snprintf(buf, sizeof buf, "ended by Simulator.result() at t = %.2f s, before the goal and the time limit (%.2f s)",
                    o.time, run_->scenario().model.sim.duration);
      o.status = control::RunStatus::kCancelled;
      o.reason = buf;
      if (r.failure.stage == mission::Stage::kSimulation) {
        r.failure.reason = control::to_string(o.status);
        r.failure.message = o.reason;
      }
    }
    result_ = PyResult{std::make_shared<const mission::Result>(std::move(r))};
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
    d["target"] = position(st.report.current_target, dim);
    d["waypoint"] = st.target;
    std::vector<Vec3> v = st.herder_velocity;
    v.resize(st.herders.size(), Vec3::Zero());
    d["herder_velocity"] = positions(v, dim);
    d["contacts"] = py::make_tuple(st.report.herder_contacts, st.report.sheep_contacts);
    return d;
  }

 public:
  // The route the loop follows (its waypoints, then the goal unless it repeats the last one) [m]: (K, dim).
  Array route() const { return positions(route_points(), dimension()); }
  std::vector<Vec3> route_points() const {
    if (const control::Simulation* sim = run_->simulation())
      return control::route_points(sim->mission().waypoints, sim->mission().goal);
    if (result_ && result_->result->simulation && !result_->result->simulation->route.empty())
      return result_->result->simulation->route;
    return control::route_points(scenario_->mission.waypoints, scenario_->mission.goal);
  }

 private:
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

  struct Entry {
    std::size_t steps{0};
    std::optional<std::vector<Vec3>> command;
  };
  void build() {
    mission::RunOptions opt;
    opt.plan = plan_;
    log_.clear();
    // Planning can take seconds: on a worker thread, Ctrl-C polled. Without a plan (waypoints given, free space,
    // plan=False) the constructor is short: here, without a thread to start (Env.reset's cached routes).
    const bool plans = plan_ && scenario_->map && scenario_->mission.waypoints.empty();
    if (!plans) {
      py::gil_scoped_release release;
      run_ = std::make_unique<mission::MissionRun>(*scenario_, world_.get(), opt);
      return;
    }
    run_ = interruptible([&](const std::atomic<bool>*) {
      return std::make_unique<mission::MissionRun>(*scenario_, world_.get(), opt);
    });
  }
  void replay(const std::vector<Entry>& calls) {
    for (const Entry& e : calls) {
      if (!run_->simulation() || run_->simulation()->done()) break;
      advance(e.steps, e.command, true);
    }
  }
  void log(std::size_t steps, const std::optional<std::vector<Vec3>>& command) {
    if (!steps || !keep_log_) return;
    if (!log_.empty() && log_.back().command == command) {
      log_.back().steps += steps;
      return;
    }
    log_.push_back(Entry{steps, command});
  }

  PyScenario source_;
  std::shared_ptr<const mission::Scenario> scenario_;
  std::shared_ptr<const maps::World> world_;
  bool plan_{true};
  bool keep_log_{true};
  std::vector<Entry> log_;
  std::pair<std::size_t, std::optional<std::vector<Vec3>>> pending_;
  std::unique_ptr<mission::MissionRun> run_;
  std::optional<PyResult> result_;
  mutable std::unique_ptr<control::State> initial_;
  std::unique_ptr<control::State> last_;  // the state at finish
  mutable Vec3 last_offset_{Vec3::Zero()};
};

namespace {

// Status codes of _states_many (herd.env.STATUS).
int status_code(const std::string& s) {
  static const char* names[] = {"running", "reached_goal", "timeout", "collision", "diverged", "stalled", "cancelled", "stopped"};
  for (int i = 0; i < 8; ++i)
    if (s == names[i]) return i;
  return 7;
}

}  // namespace

PySimulator& simulator_of(py::handle h) { return h.cast<PySimulator&>(); }
std::size_t advance_nogil(PySimulator& s, std::size_t steps, const std::vector<Vec3>* command) {
  const std::size_t ran = s.advance_nogil(steps, command);
  s.commit_pending();
  return ran;
}
void snapshot(const PySimulator& s, SimSnapshot* out) {
  s.snapshot(out);
  out->status = s.running() ? 0 : status_code(s.status());
}
std::vector<Vec3> route_of(const PySimulator& s) { return s.route_points(); }
std::size_t herder_count(const PySimulator& s) { return s.herders(); }
std::size_t sheep_count(const PySimulator& s) { return s.sheep(); }
int dimension_of(const PySimulator& s) { return s.dimension(); }

namespace {

std::vector<PySimulator*> sims_of(const py::sequence& sims) {
  std::vector<PySimulator*> out;
  out.reserve(sims.size());
  for (const py::handle& h : sims) out.push_back(&h.cast<PySimulator&>());
  return out;
}

// VectorEnv's worker threads, started once and kept waiting (starting threads per call cost more than the steps of
// a small batch): run(workers, fn) calls fn(0) here and fn(1) .. fn(workers - 1) on the pool, and returns when all
// are done. One batch at a time (a mutex); never destroyed (threads may wait at exit). A forked child (whose copy
// has no threads) starts a new pool.
class StepPool {
 public:
  static StepPool& instance() {
    static const bool registered = [] {
      pthread_atfork(nullptr, nullptr, [] { current() = new StepPool(); });  // the old one leaks: its locks may be held
      return true;
    }();
    (void)registered;
    if (!current()) current() = new StepPool();
    return *current();
  }
  void run(int workers, const std::function<void(int)>& fn) {
    const std::lock_guard<std::mutex> batch(batch_);
    std::unique_lock<std::mutex> lock(mutex_);
    while (static_cast<int>(threads_.size()) < workers - 1) {
      const int id = static_cast<int>(threads_.size()) + 1;
      threads_.emplace_back([this, id] { loop(id); });
      threads_.back().detach();
    }
    fn_ = &fn;
    active_ = workers - 1;
    pending_ = workers - 1;
    ++generation_;
    wake_.notify_all();
    lock.unlock();
    std::exception_ptr error;
    try {
      fn(0);
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    done_.wait(lock, [&] { return pending_ == 0; });
    fn_ = nullptr;
    if (error) std::rethrow_exception(error);
  }

 private:
  void loop(int id) {
    std::uint64_t seen = 0;
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      wake_.wait(lock, [&] { return generation_ != seen; });
      seen = generation_;
      if (id > active_) continue;  // not needed for this batch
      const std::function<void(int)>* fn = fn_;
      lock.unlock();
      try {
        (*fn)(id);
      } catch (...) {  // advance_nogil does not throw; nothing to report
      }
      lock.lock();
      if (--pending_ == 0) done_.notify_all();
    }
  }
  static StepPool*& current() {
    static StepPool* pool = nullptr;
    return pool;
  }
  std::mutex batch_, mutex_;
  std::condition_variable wake_, done_;
  std::vector<std::thread> threads_;
  const std::function<void(int)>* fn_{nullptr};
  int active_{0}, pending_{0};
  std::uint64_t generation_{0};
};

}  // namespace

void run_parallel(int workers, const std::function<void(int)>& fn) {
  if (workers <= 1) fn(0);
  else StepPool::instance().run(workers, fn);
}

// Pool threads only when there is work enough to pay for waking them (tens of microseconds on a busy machine):
// about 256 steps (~0.15 ms for a fig5-size mission) per extra thread.
int step_workers(std::size_t work, int threads, std::size_t rows) {
  const int affordable = static_cast<int>(std::max<std::size_t>(1, work / 256));
  return std::max(1, std::min({threads, static_cast<int>(rows), affordable}));
}

namespace {

// VectorEnv's step: every simulator advanced `n` steps under its command (commands (N, m, dim), or None: the
// strategies) on `threads` threads with the GIL released; Ctrl-C is checked every kChunk steps. Returns the steps
// each ran (0 for a simulator that had ended).
py::array_t<std::int64_t> step_many(const py::sequence& list, py::handle commands, long long n, int threads) {
  if (n < 0) throw InputError("", "n", "must be >= 0, got " + std::to_string(n));
  const std::vector<PySimulator*> sims = sims_of(list);
  const std::size_t count = sims.size();
  std::vector<std::vector<Vec3>> cmds;
  if (!commands.is_none()) {
    Array a = Array::ensure(commands);
    if (!a || a.ndim() != 3 || static_cast<std::size_t>(a.shape(0)) != count)
      throw InputError("", "actions", "expected an array of shape (num_envs, herders, dim)");
    cmds.resize(count);
    const py::ssize_t m = a.shape(1), dim = a.shape(2);
    for (std::size_t i = 0; i < count; ++i) {
      if (static_cast<std::size_t>(m) != sims[i]->herders() || dim != sims[i]->dimension())
        throw InputError("", "actions", "expected shape (" + std::to_string(count) + ", " +
                                            std::to_string(sims[i]->herders()) + ", " +
                                            std::to_string(sims[i]->dimension()) + ")");
      cmds[i].assign(static_cast<std::size_t>(m), Vec3::Zero());
      for (py::ssize_t j = 0; j < m; ++j)
        for (py::ssize_t k = 0; k < dim; ++k) {
          const double x = a.at(static_cast<py::ssize_t>(i), j, k);
          if (!std::isfinite(x)) throw InputError("", "actions", "must be finite numbers, got " + std::to_string(x));
          cmds[i][j][k] = x;
        }
    }
  }
  py::array_t<std::int64_t> ran(static_cast<py::ssize_t>(count));
  std::int64_t* r = ran.mutable_data();
  std::fill(r, r + count, 0);
  const auto total = static_cast<std::size_t>(n);
  std::size_t done_steps = 0;
  const int workers = step_workers(count * std::min(total, kChunk), threads, count);
  while (done_steps < total || (total == 0 && done_steps == 0)) {
    const std::size_t chunk = total == 0 ? 0 : std::min(kChunk, total - done_steps);
    {
      py::gil_scoped_release release;
      const std::function<void(int)> work = [&](int first) {
        for (std::size_t i = static_cast<std::size_t>(first); i < count; i += static_cast<std::size_t>(workers))
          r[i] += static_cast<std::int64_t>(sims[i]->advance_nogil(chunk, cmds.empty() ? nullptr : &cmds[i]));
      };
      run_parallel(workers, work);
    }
    for (PySimulator* s : sims) s->commit_pending();
    if (total == 0) break;
    done_steps += chunk;
    if (done_steps < total && PyErr_CheckSignals() != 0) throw py::error_already_set();
  }
  return ran;
}

// The simulators' states as arrays (VectorEnv's observations): herd (N, n, dim), herders (N, m, dim),
// herder_velocity (N, m, dim), target (N, dim), offset_point (N, dim), t (N,), waypoint (N,), status (N,) codes,
// contacts (N, 2).
py::dict states_many(const py::sequence& list) {
  const std::vector<PySimulator*> sims = sims_of(list);
  const py::ssize_t count = static_cast<py::ssize_t>(sims.size());
  if (count == 0) throw InputError("", "simulators", "none given");
  const py::ssize_t n = static_cast<py::ssize_t>(sims[0]->sheep()), m = static_cast<py::ssize_t>(sims[0]->herders()),
                    dim = sims[0]->dimension();
  Array herd({count, n, dim}), herders({count, m, dim}), vel({count, m, dim}), target({count, dim}), offset({count, dim}),
      t(count), mean({count, dim}), spread(count);
  auto M = mean.mutable_unchecked<2>();
  py::array_t<std::int64_t> wp(count), status(count), contacts({count, py::ssize_t{2}});
  auto H = herd.mutable_unchecked<3>();
  auto D = herders.mutable_unchecked<3>();
  auto V = vel.mutable_unchecked<3>();
  auto T = target.mutable_unchecked<2>();
  auto O = offset.mutable_unchecked<2>();
  auto C = contacts.mutable_unchecked<2>();
  SimSnapshot snap;
  for (py::ssize_t i = 0; i < count; ++i) {
    PySimulator& s = *sims[static_cast<std::size_t>(i)];
    if (static_cast<py::ssize_t>(s.sheep()) != n || static_cast<py::ssize_t>(s.herders()) != m || s.dimension() != dim)
      throw InputError("", "simulators", "must all have the same herd, herders and dimension");
    snapshot(s, &snap);
    status.mutable_at(i) = snap.status;
    for (py::ssize_t a = 0; a < n; ++a)
      for (py::ssize_t k = 0; k < dim; ++k) H(i, a, k) = snap.herd[static_cast<std::size_t>(a)][k];
    for (py::ssize_t a = 0; a < m; ++a)
      for (py::ssize_t k = 0; k < dim; ++k) {
        D(i, a, k) = snap.herders[static_cast<std::size_t>(a)][k];
        V(i, a, k) = snap.herder_velocity[static_cast<std::size_t>(a)][k];
      }
    for (py::ssize_t k = 0; k < dim; ++k) {
      T(i, k) = snap.target[k];
      O(i, k) = snap.offset_point[k];
      M(i, k) = snap.herd_mean[k];
    }
    t.mutable_at(i) = snap.t;
    spread.mutable_at(i) = snap.herd_spread;
    wp.mutable_at(i) = snap.waypoint;
    C(i, 0) = snap.herder_contacts;
    C(i, 1) = snap.sheep_contacts;
  }
  py::dict d;
  d["herd"] = herd;
  d["herders"] = herders;
  d["herder_velocity"] = vel;
  d["target"] = target;
  d["offset_point"] = offset;
  d["t"] = t;
  d["herd_mean"] = mean;
  d["herd_spread"] = spread;
  d["waypoint"] = wp;
  d["status"] = status;
  d["contacts"] = contacts;
  return d;
}

}  // namespace

void bind_simulator(py::module_& m) {
  py::class_<PySimulator>(m, "Simulator",
                          "A mission stepped from Python: the constructor plans (unless plan=False or waypoints are "
                          "given), checks the start and routes the herders' approach, as herd.run; step() advances "
                          "the monitored closed loop by steps of simulation.dt [s].")
      .def(py::init<const PyScenario&, py::handle, bool>(), py::arg("scenario"), py::arg("world") = py::none(),
           py::kw_only(), py::arg("plan") = true)
      .def("step", &PySimulator::step, py::arg("n") = 1, py::kw_only(), py::arg("herder_command") = py::none(),
           "Runs up to n steps (fewer when the run ends); returns the steps run; after the end raises herd.InputError "
           "(key step). herder_command (m, dim) [m/s]: "
           "the velocity of each herder for these steps, replacing its strategy's (the step chain's external command), "
           "clipped to herders.max_speed and moved through the vehicle model; the herd model, collision checks and "
           "stop rules still apply.")
      .def_property_readonly("state", &PySimulator::state,
                             "Copies: t [s], herd (n, dim) [m] (every sheep), herders (m, dim) [m], offset_point "
                             "(dim,) [m], target (dim,) [m] (the route target), waypoint (index).")
      .def_property_readonly("status", &PySimulator::status,
                             "running; how the loop ended (reached_goal, timeout, collision, diverged, stalled, "
                             "cancelled: result() before the end); stopped (the mission ended before the loop: "
                             "plan_failed, start_blocked or approach_failed, see result().status and .failure)")
      .def_property_readonly("done", &PySimulator::done)
      .def_property_readonly("steps", &PySimulator::steps, "Steps run so far.")
      .def_property_readonly("dt", &PySimulator::dt, "Step length [s].")
      .def_property_readonly("duration", &PySimulator::duration, "Time limit of the run [s] (sized to the route).")
      .def_property_readonly("dimension", &PySimulator::dimension)
      .def_property_readonly("herd_count", &PySimulator::sheep)
      .def_property_readonly("herder_count", &PySimulator::herders)
      .def("result", &PySimulator::result,
           "Ends the run and returns its Result; the same Result on later calls. A loop still running ends now with "
           "status cancelled (reached_goal if the goal holds at that instant).")
      .def_property_readonly("route", &PySimulator::route,
                             "The route the loop follows: its waypoints (as planned, or replanned), then the goal "
                             "(K, dim) [m].")
      .def("get_state", &PySimulator::get_state,
           "A picklable snapshot: the scenario and the step() calls made so far (a dict, herd.simulator_state/1). "
           "set_state() replays it: the same trajectory bit for bit (the loop is deterministic), at the cost of "
           "re-running the mission up to that step.")
      .def("set_state", &PySimulator::set_state, py::arg("state"),
           "Returns this Simulator (of the same scenario) to a get_state() snapshot.")
      .def("_keep_log", &PySimulator::set_keep_log, py::arg("keep"))
      .def("clone", [](const PySimulator& s) { return PySimulator(s); },
           "A new Simulator at the same step (replayed), independent of this one.")
      .def("__copy__", [](const PySimulator& s) { return PySimulator(s); })
      .def("__deepcopy__", [](const PySimulator& s, py::handle) { return PySimulator(s); }, py::arg("memo"))
      .def("__reduce__", [](const PySimulator&) -> py::object {
        throw py::type_error("cannot pickle a herd.Simulator: pickle sim.get_state() and restore it with "
                             "herd.Simulator(scenario).set_state(state)");
      })
      .def("__repr__", [](const PySimulator& s) {
        return "Simulator(status='" + s.status() + "', steps=" + std::to_string(s.steps()) + ")";
      });
  m.def("_step_many", &step_many, py::arg("simulators"), py::arg("commands"), py::arg("n"), py::arg("threads"));
  m.def("_states_many", &states_many, py::arg("simulators"));
}

}  // namespace herd::py_bind
