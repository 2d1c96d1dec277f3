// herd._EnvCore: the per-step work of herd.Env and herd.VectorEnv in C++ (docs/python.md, "Environments"): the
// actions clipped, every simulator stepped and its observation, reward, terminated and truncated written, in one
// call with the GIL released. The numbers are herd/env.py's Python definitions (_batch_observation,
// _batch_advance, _remaining), operation for operation, so that both paths agree bit for bit (test_env.py).
#include "simulator.h"

#include "herd/core/error.h"

#include <cmath>
#include <cstdint>
#include <string>

namespace herd::py_bind {
namespace {

enum class Feature { kHerd, kHerdVelocity, kHerdMean, kHerdSpread, kHerders, kHerdersRelative, kHerderVelocity,
                     kOffsetPoint, kGoal, kTarget, kTime };

Feature feature_of(const std::string& name) {
  static const std::pair<const char*, Feature> names[] = {
      {"herd", Feature::kHerd}, {"herd_velocity", Feature::kHerdVelocity}, {"herd_mean", Feature::kHerdMean},
      {"herd_spread", Feature::kHerdSpread}, {"herders", Feature::kHerders},
      {"herders_relative", Feature::kHerdersRelative}, {"herder_velocity", Feature::kHerderVelocity},
      {"offset_point", Feature::kOffsetPoint}, {"goal", Feature::kGoal}, {"target", Feature::kTarget},
      {"time", Feature::kTime}};
  for (const auto& [n, f] : names)
    if (name == n) return f;
  throw InputError("", "observation", "feature '" + name + "' is not computed in C++");
}

// numpy's pairwise summation of float64 (np.sum of a contiguous array: 0.0 + this), for bit-equal sums.
double pairwise_sum(const double* a, std::size_t n) {
  if (n < 8) {
    double res = 0.0;
    for (std::size_t i = 0; i < n; ++i) res += a[i];
    return res;
  }
  if (n <= 128) {
    double r[8];
    for (int j = 0; j < 8; ++j) r[j] = a[j];
    std::size_t i = 8;
    for (; i < n - (n % 8); i += 8)
      for (std::size_t j = 0; j < 8; ++j) r[j] += a[i + j];
    double res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
    for (; i < n; ++i) res += a[i];
    return res;
  }
  std::size_t n2 = n / 2;
  n2 -= n2 % 8;
  return pairwise_sum(a, n2) + pairwise_sum(a + n2, n - n2);
}

// A polyline's segments as env.py's _route_geometry keeps them: start a, direction ab, length, length^2 (1 if 0).
struct Route {
  std::vector<Vec3> points, a, ab;
  std::vector<double> seg, seg2;
  mutable std::vector<double> u, d;  // per segment, scratch of remaining()

  void set(std::vector<Vec3> route, int dim) {
    points = std::move(route);
    const std::size_t k = points.empty() ? 0 : points.size() - 1;
    a.assign(points.begin(), points.begin() + static_cast<std::ptrdiff_t>(k));
    ab.resize(k);
    seg.resize(k);
    seg2.resize(k);
    for (std::size_t i = 0; i < k; ++i) {
      double s = 0.0;
      for (int c = 0; c < dim; ++c) {
        ab[i][c] = points[i + 1][c] - a[i][c];
        s += ab[i][c] * ab[i][c];
      }
      seg[i] = std::sqrt(s);
      seg2[i] = seg[i] > 0 ? seg[i] * seg[i] : 1.0;
    }
    u.resize(k);
    d.resize(k);
  }

  // Distance [m] along the route from the projection of p to its end (env.py's _remaining).
  double remaining(const Vec3& p, int dim) const {
    if (points.size() == 1) {
      double s = 0.0;
      for (int c = 0; c < dim; ++c) s += (p[c] - points[0][c]) * (p[c] - points[0][c]);
      return std::sqrt(s);
    }
    std::size_t best = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      double dot = 0.0;
      for (int c = 0; c < dim; ++c) dot += (p[c] - a[i][c]) * ab[i][c];
      u[i] = std::min(std::max(dot / seg2[i], 0.0), 1.0);  // np.minimum(np.maximum(...)): NaN stays NaN
      double s = 0.0;
      for (int c = 0; c < dim; ++c) {
        const double q = a[i][c] + u[i] * ab[i][c];
        s += (p[c] - q) * (p[c] - q);
      }
      d[i] = std::sqrt(s);
      if (std::isnan(d[best])) continue;  // np.argmin: the first NaN, else the first smallest
      if (std::isnan(d[i]) || d[i] < d[best]) best = i;
    }
    const double after = 0.0 + pairwise_sum(seg.data() + best + 1, seg.size() - best - 1);
    return d[best] + (1.0 - u[best]) * seg[best] + after;
  }
};

struct Row {
  py::object handle;             // the Simulator (kept alive)
  PySimulator* sim{nullptr};
  Vec3 goal{Vec3::Zero()};       // [m]
  double duration{0.0};          // [s]
  std::int64_t episode_seed{0};
  Route route;
  SimSnapshot now, before;       // the state after the last step (or reset), and the one before it
  double remaining{0.0};         // [m] along the route, of `now`
  bool fresh{false};             // reset since the last output: the next step reports it without stepping
  bool ended{false};             // terminated or truncated
};

// The output arrays of one call, written row by row (by the worker threads, each its own rows).
struct Out {
  double *obs, *reward, *t, *remaining, *progress;
  bool *terminated, *truncated;
  std::int64_t *status, *seed, *new_contacts;
};

class EnvCore {
 public:
  EnvCore(std::size_t rows, const std::vector<std::string>& features, std::size_t sheep, std::size_t herders, int dim,
          int steps_per_action, double dt, const std::vector<double>& reward, const std::vector<double>& action,
          int threads)
      : rows_(rows), n_(sheep), m_(herders), dim_(dim), spa_(steps_per_action), dt_(dt), threads_(threads) {
    if (reward.size() != 4 || action.size() != 3) throw InputError("", "_EnvCore", "reward: 4 numbers, action: 3");
    progress_weight_ = reward[0], goal_bonus_ = reward[1], contact_penalty_ = reward[2], time_penalty_ = reward[3];
    low_ = action[0], high_ = action[1], scale_ = action[2];
    for (const std::string& f : features) {
      features_.push_back(feature_of(f));
      width_ += size_of(features_.back());
    }
    cmds_.assign(rows, std::vector<Vec3>(herders, Vec3::Zero()));
  }

  // Row i starts an episode of `sim` (after Env.reset): its state, route and distance to go.
  void set_row(std::size_t i, py::object sim, const Array& goal, double duration, std::int64_t episode_seed) {
    Row& r = row(i);
    PySimulator& s = simulator_of(sim);
    if (sheep_count(s) != n_ || herder_count(s) != m_ || dimension_of(s) != dim_)
      throw InputError("", "simulators", "must all have the same herd, herders and dimension");
    r.handle = std::move(sim);
    r.sim = &s;
    for (int c = 0; c < dim_; ++c) r.goal[c] = goal.at(c);
    r.duration = duration;
    r.episode_seed = episode_seed;
    r.route.set(route_of(s), dim_);
    snapshot(s, &r.now);
    r.remaining = r.route.remaining(r.now.offset_point, dim_);
    r.fresh = true;
    r.ended = false;
  }
  // Row i of this core becomes row j of `other` (VectorEnv: env i after its Env.reset), reported at the next call.
  void copy_row(std::size_t i, const EnvCore& other, std::size_t j) {
    row(i) = other.row(j);
    row(i).fresh = true;
  }

  // The reset outputs of every row: (obs (N, D), t, status, episode_seed, remaining).
  py::tuple observe() {
    Arrays o = arrays();
    for (std::size_t i = 0; i < rows_.size(); ++i) report(i, o.out);
    return py::make_tuple(o.obs, o.t, o.status, o.seed, o.remaining);
  }

  // One action per row (N, m, dim), or None (the strategies): rows reset since the last call report their first
  // observation (not stepped), the others step steps_per_action times. -> (obs, reward, terminated, truncated, t,
  // status, episode_seed, remaining, progress, new_contacts, any ended).
  py::tuple step(py::handle actions) {
    const bool strategy = actions.is_none();
    if (!strategy) read_actions(actions);
    Arrays o = arrays();
    const auto total = static_cast<std::size_t>(spa_);
    const std::size_t count = rows_.size();
    const int workers = step_workers(count * std::min(total, kStepChunk), threads_, count);
    for (std::size_t done = 0; done < total;) {
      const std::size_t chunk = std::min(kStepChunk, total - done);
      const bool last = done + chunk == total;
      {
        py::gil_scoped_release release;
        run_parallel(workers, [&](int first) {
          for (std::size_t i = static_cast<std::size_t>(first); i < count; i += static_cast<std::size_t>(workers)) {
            Row& r = rows_[i];
            if (!r.fresh && r.sim) advance_nogil(*r.sim, chunk, strategy ? nullptr : &cmds_[i]);
            if (last) r.fresh ? report(i, o.out) : advance_report(i, o.out);
          }
        });
      }
      done += chunk;
      if (!last && PyErr_CheckSignals() != 0) throw py::error_already_set();
    }
    bool any_ended = false;
    for (const Row& r : rows_) any_ended = any_ended || r.ended;
    return py::make_tuple(o.obs, o.reward, o.terminated, o.truncated, o.t, o.status, o.seed, o.remaining, o.progress,
                          o.new_contacts, any_ended);
  }

  std::vector<std::size_t> ended_rows() const {
    std::vector<std::size_t> out;
    for (std::size_t i = 0; i < rows_.size(); ++i)
      if (rows_[i].ended) out.push_back(i);
    return out;
  }
  std::size_t width() const { return width_; }

 private:
  struct Arrays {
    Array obs, reward, t, remaining, progress;
    py::array_t<bool> terminated, truncated;
    py::array_t<std::int64_t> status, seed, new_contacts;
    Out out;
  };
  Arrays arrays() const {
    const auto n = static_cast<py::ssize_t>(rows_.size());
    Arrays a{Array({n, static_cast<py::ssize_t>(width_)}), Array(n), Array(n), Array(n), Array(n),
             py::array_t<bool>(n), py::array_t<bool>(n), py::array_t<std::int64_t>(n), py::array_t<std::int64_t>(n),
             py::array_t<std::int64_t>(n), Out{}};
    a.out = Out{a.obs.mutable_data(), a.reward.mutable_data(), a.t.mutable_data(), a.remaining.mutable_data(),
                a.progress.mutable_data(), a.terminated.mutable_data(), a.truncated.mutable_data(),
                a.status.mutable_data(), a.seed.mutable_data(), a.new_contacts.mutable_data()};
    return a;
  }

  Row& row(std::size_t i) {
    if (i >= rows_.size()) throw InputError("", "row", "out of range");
    return rows_[i];
  }
  const Row& row(std::size_t i) const { return const_cast<EnvCore*>(this)->row(i); }

  std::size_t size_of(Feature f) const {
    switch (f) {
      case Feature::kHerd: case Feature::kHerdVelocity: return n_ * static_cast<std::size_t>(dim_);
      case Feature::kHerders: case Feature::kHerdersRelative: case Feature::kHerderVelocity:
        return m_ * static_cast<std::size_t>(dim_);
      case Feature::kHerdSpread: case Feature::kTime: return 1;
      default: return static_cast<std::size_t>(dim_);
    }
  }

  // The actions, checked and clipped to the action box (then times max_speed when normalized): np.clip's numbers.
  void read_actions(py::handle actions) {
    const Array a = Array::ensure(actions);
    const std::size_t count = rows_.size();
    if (!a || a.ndim() != 3 || static_cast<std::size_t>(a.shape(0)) != count ||
        static_cast<std::size_t>(a.shape(1)) != m_ || a.shape(2) != dim_)
      throw InputError("", "actions", "expected shape (" + std::to_string(count) + ", " + std::to_string(m_) + ", " +
                                          std::to_string(dim_) + ")");
    const double* x = a.data();
    for (std::size_t i = 0; i < count; ++i)
      for (std::size_t j = 0; j < m_; ++j)
        for (int k = 0; k < dim_; ++k, ++x) {
          if (!std::isfinite(*x)) throw InputError("", "actions", "must be finite numbers");
          const double c = std::min(std::max(*x, low_), high_);
          cmds_[i][j][k] = scale_ > 0 ? c * scale_ : c;
        }
  }

  // The observation of `s` (with `before` the herd one action earlier) into o[0 .. width): _batch_observation.
  void write_obs(const Row& r, const SimSnapshot& s, const std::vector<Vec3>& before, double* o) const {
    const double per_action = static_cast<double>(spa_) * dt_;  // [s]
    for (Feature f : features_) {
      switch (f) {
        case Feature::kHerd: o = put(s.herd, o); break;
        case Feature::kHerdVelocity:
          for (std::size_t a = 0; a < n_; ++a)
            for (int k = 0; k < dim_; ++k) *o++ = (s.herd[a][k] - before[a][k]) / per_action;
          break;
        case Feature::kHerdMean: o = put(s.herd_mean, o); break;
        case Feature::kHerdSpread: *o++ = s.herd_spread; break;
        case Feature::kHerders: o = put(s.herders, o); break;
        case Feature::kHerdersRelative:
          for (std::size_t a = 0; a < m_; ++a)
            for (int k = 0; k < dim_; ++k) *o++ = s.herders[a][k] - s.herd_mean[k];
          break;
        case Feature::kHerderVelocity: o = put(s.herder_velocity, o); break;
        case Feature::kOffsetPoint: o = put(s.offset_point, o); break;
        case Feature::kGoal: o = put(r.goal, o); break;
        case Feature::kTarget: o = put(s.target, o); break;
        case Feature::kTime: *o++ = s.t / r.duration; break;
      }
    }
  }
  double* put(const std::vector<Vec3>& p, double* o) const {
    for (const Vec3& v : p) o = put(v, o);
    return o;
  }
  double* put(const Vec3& v, double* o) const {
    for (int k = 0; k < dim_; ++k) *o++ = v[k];
    return o;
  }

  // Row i as just reset: its first observation, reward 0, not ended (the auto-reset step, or reset()).
  void report(std::size_t i, const Out& o) {
    Row& r = rows_[i];
    write_obs(r, r.now, r.now.herd, o.obs + i * width_);
    o.reward[i] = 0.0;
    o.terminated[i] = o.truncated[i] = false;
    o.t[i] = r.now.t;
    o.status[i] = r.now.status;
    o.seed[i] = r.episode_seed;
    o.remaining[i] = r.remaining;
    o.progress[i] = 0.0;
    o.new_contacts[i] = 0;
    r.fresh = false;
  }

  // Row i after its steps: the new state, observation and reward (_batch_advance's default reward).
  void advance_report(std::size_t i, const Out& o) {
    Row& r = rows_[i];
    std::swap(r.before, r.now);
    if (r.sim) snapshot(*r.sim, &r.now);
    else r.now = r.before;
    const SimSnapshot &s = r.now, &p = r.before;
    const double after = r.route.remaining(s.offset_point, dim_);
    const double progress = r.remaining - after;
    r.remaining = after;
    const std::int64_t contacts = (s.herder_contacts + s.sheep_contacts) - (p.herder_contacts + p.sheep_contacts);
    double reward = progress_weight_ * progress - contact_penalty_ * static_cast<double>(contacts);
    if (time_penalty_ != 0.0) reward = reward - time_penalty_ * (s.t - p.t);
    reward = reward + (s.status == 1 ? goal_bonus_ : 0.0) - (s.status == 3 ? contact_penalty_ : 0.0);
    write_obs(r, s, p.herd, o.obs + i * width_);
    o.reward[i] = reward;
    o.terminated[i] = s.status == 1 || s.status == 3 || s.status == 4;  // reached_goal, collision, diverged
    o.truncated[i] = s.status == 2 || s.status == 5 || s.status == 6;   // timeout, stalled, cancelled
    o.t[i] = s.t;
    o.status[i] = s.status;
    o.seed[i] = r.episode_seed;
    o.remaining[i] = after;
    o.progress[i] = progress;
    o.new_contacts[i] = contacts;
    r.ended = o.terminated[i] || o.truncated[i];
  }

  std::vector<Row> rows_;
  std::vector<Feature> features_;
  std::size_t width_{0}, n_, m_;
  int dim_, spa_;
  double dt_;
  int threads_;
  double progress_weight_{1.0}, goal_bonus_{100.0}, contact_penalty_{10.0}, time_penalty_{0.0};
  double low_{0.0}, high_{0.0}, scale_{0.0};  // the action box; scale > 0: normalized actions times it
  std::vector<std::vector<Vec3>> cmds_;       // this call's clipped commands [m/s]
};

// env.py's _remaining for each point (N, dim) along route (K, dim), for the tests.
Array route_remaining(py::handle route, py::handle points) {
  const Array r = Array::ensure(route), p = Array::ensure(points);
  if (!r || r.ndim() != 2 || r.shape(0) < 1 || !p || p.ndim() != 2 || p.shape(1) != r.shape(1))
    throw InputError("", "route", "expected route (K, dim) and points (N, dim)");
  const int dim = static_cast<int>(r.shape(1));
  std::vector<Vec3> pts(static_cast<std::size_t>(r.shape(0)), Vec3::Zero());
  for (py::ssize_t i = 0; i < r.shape(0); ++i)
    for (int k = 0; k < dim; ++k) pts[static_cast<std::size_t>(i)][k] = r.at(i, k);
  Route g;
  g.set(std::move(pts), dim);
  Array out(p.shape(0));
  for (py::ssize_t i = 0; i < p.shape(0); ++i) {
    Vec3 q = Vec3::Zero();
    for (int k = 0; k < dim; ++k) q[k] = p.at(i, k);
    out.mutable_at(i) = g.remaining(q, dim);
  }
  return out;
}

}  // namespace

void bind_env(py::module_& m) {
  py::class_<EnvCore>(m, "_EnvCore", "herd.Env's and herd.VectorEnv's steps, observations and rewards in C++.")
      .def(py::init<std::size_t, const std::vector<std::string>&, std::size_t, std::size_t, int, int, double,
                    const std::vector<double>&, const std::vector<double>&, int>(),
           py::arg("rows"), py::arg("features"), py::arg("sheep"), py::arg("herders"), py::arg("dim"),
           py::arg("steps_per_action"), py::arg("dt"), py::arg("reward"), py::arg("action"), py::arg("threads"))
      .def("set_row", &EnvCore::set_row, py::arg("i"), py::arg("sim"), py::arg("goal"), py::arg("duration"),
           py::arg("episode_seed"))
      .def("copy_row", &EnvCore::copy_row, py::arg("i"), py::arg("other"), py::arg("j"))
      .def("observe", &EnvCore::observe)
      .def("step", &EnvCore::step, py::arg("actions"))
      .def("ended_rows", &EnvCore::ended_rows)
      .def_property_readonly("width", &EnvCore::width);
  m.def("_route_remaining", &route_remaining, py::arg("route"), py::arg("points"));
}

}  // namespace herd::py_bind
