#include "herd/control/herd_model.h"

#include <algorithm>
#include <cmath>

#include "herd/control/flocking.h"
#include "herd/control/formation.h"
#include "herd/control/neighbours.h"
#include "herd/control/parallel.h"
#include "herd/control/state.h"
#include "herd/control/workspace.h"

namespace herd::control {
namespace {

constexpr double kTiny = 1e-12;

//! The paper's herd: repulsion from every herder (eq. 2) plus flocking (short-range repulsion, attraction to
//! every other sheep). Motion noise is added by the step chain. Herds below herd.flocking.exact_below sum the
//! flocking pair by pair (as before, bit for bit); larger ones use flocking.h. Sheep are split over threads.
class PotentialHerd : public HerdModel {
 public:
  void velocities(const Model& model, State* st, Workspace* ws, std::vector<Vec3>* out) const override {
    const HerdParams& hp = model.herd;
    const std::size_t n = st->sheep.size();
    out->resize(n);
    const int threads = resolve_threads(model.sim.threads, n);
    if (hp.flocking && n > 1 && n >= static_cast<std::size_t>(hp.flock_exact_below)) {
      fast(model, *st, threads, ws, out);
      return;
    }
    parallel_for(ws->pool, n, threads, [&](std::size_t begin, std::size_t end) {
      for (std::size_t i = begin; i < end; ++i) (*out)[i] = exact(hp, *st, i);
    });
  }

 private:
  // Sheep i, every term summed pair by pair: eq. 2 plus c_rep e/|e|^3 - (c_att/n) e over the other sheep.
  static Vec3 exact(const HerdParams& hp, const State& st, std::size_t i) {
    const std::size_t n = st.sheep.size();
    Vec3 v = repulsion_velocity(st.sheep[i], st.herders, hp.repulsion_gain, hp.min_distance);
    if (hp.flocking && n > 1) {
      for (std::size_t k = 0; k < n; ++k) {
        if (k == i) continue;
        const Vec3 e = st.sheep[i] - st.sheep[k];
        const double d = std::max(e.norm(), hp.min_distance);
        v += hp.flock_repulsion * e / (d * d * d) - (hp.flock_attraction / n) * e;
      }
    }
    return v;
  }

  // Large herds: eq. 2 exact, repulsion through the tree (|error| <= tau A_i), attraction -c_att (s_i - s_bar).
  static void fast(const Model& model, const State& st, int threads, Workspace* ws, std::vector<Vec3>* out) {
    const HerdParams& hp = model.herd;
    flocking::RepulsionTree& built = ws->repulsion;  // built here; the workers read it through `tree`
    const flocking::RepulsionTree& tree = built;
    std::vector<Vec3>& herders = ws->herder_push;  // eq. 2 per sheep [m/s], beside the top of the tree's build
    herders.resize(st.sheep.size());
    Vec3 mean = Vec3::Zero();
    built.build(st.sheep, model.controller.dimension, hp.flock_tolerance, flocking::cutoff(hp), hp.min_distance,
                &ws->pool, threads, [&] {
                  flocking::herder_repulsion(st.sheep, nullptr, st.sheep.size(), st.herders, hp.repulsion_gain,
                                             hp.min_distance, herders.data());
                  mean = herd_mean(st.sheep);
                });
    parallel_for(ws->pool, st.sheep.size(), threads, [&](std::size_t begin, std::size_t end) {
      for (std::size_t i = begin; i < end; ++i) {
        (*out)[i] = herders[i] + hp.flock_repulsion * tree.repulsion(i) +
                    flocking::attraction(st.sheep[i], mean, hp.flock_attraction);
      }
    });
  }
};

//! Stroembom et al. 2014: once per tick every agent picks a heading (threatened: inertia, local attraction,
//! repulsion from agents and herders, noise; undisturbed: a grazing step with probability p, else only moving
//! apart from agents within r_a) and moves delta per tick along it until the next tick. Updates are
//! synchronous: every agent decides from the positions at the tick.
class StrombomHerd : public HerdModel {
 public:
  void velocities(const Model& model, State* st, Workspace* ws, std::vector<Vec3>* out) const override {
    const StrombomHerdParams& p = model.herd.strombom;
    const int dim = model.controller.dimension;
    const std::size_t n = st->sheep.size();
    if (st->sheep_heading.size() != n) start(dim, st);
    if (st->t + 0.5 * model.sim.dt >= st->herd_tick_at) {
      tick(model, dim, st, ws);
      while (st->herd_tick_at <= st->t + 0.5 * model.sim.dt) st->herd_tick_at += p.tick;
    }
    *out = st->sheep_velocity;
  }

 private:
  static void start(int dim, State* st) {
    const std::size_t n = st->sheep.size();
    st->sheep_heading.resize(n);
    for (auto& h : st->sheep_heading) h = strombom::random_unit(st->rng, dim);
    st->sheep_velocity.assign(n, Vec3::Zero());
    st->herd_tick_at = st->t;
  }

  // What an agent sees at a tick (no random draws: computed for every agent first, on threads).
  struct Sight {
    Vec3 ra{Vec3::Zero()}, rs{Vec3::Zero()}, to_centre{Vec3::Zero()};
    bool threatened{false};
  };

  static Sight look(const StrombomHerdParams& p, const State& st, const NeighbourIndex* index, const Vec3& total,
                    std::size_t i, NeighbourScratch* scratch) {
    const double L = p.length_scale;
    const std::size_t n = st.sheep.size();
    Sight s;
    s.ra = index ? strombom::agent_repulsion(st.sheep, *index, i, p.agent_radius * L, scratch)
                 : strombom::agent_repulsion(st.sheep, i, p.agent_radius * L);
    s.rs = strombom::herder_repulsion(st.sheep[i], st.herders, p.herder_radius * L);
    s.threatened = strombom::threatened(st.sheep[i], st.herders, p.herder_radius * L);
    if (s.threatened && n > 1) {
      const int k = strombom::neighbour_count(p, n);
      const Vec3 c = index ? strombom::local_centre(st.sheep, *index, total, i, k, scratch)
                           : strombom::local_centre(st.sheep, i, k);
      s.to_centre = strombom::unit(c - st.sheep[i]);
    }
    return s;
  }

  // Every agent's sight; herds of at least kStrombomIndexed through a k-d tree (else pair by pair, as before).
  static std::vector<Sight> sights(const Model& model, const State& st, Workspace* ws) {
    const std::size_t n = st.sheep.size();
    std::vector<Sight> out(n);
    NeighbourIndex& index = ws->neighbours;  // built here; the workers only read it
    const bool indexed = n >= kStrombomIndexed;
    if (indexed) index.build(st.sheep, model.controller.dimension);
    Vec3 total = Vec3::Zero();  // sum of the agents [m]
    for (const Vec3& a : st.sheep) total += a;
    const NeighbourIndex* use = indexed ? &index : nullptr;
    const int threads = resolve_threads(model.sim.threads, n);
    ws->queries.resize(chunk_count(n, threads));  // one per chunk: the workers query at once
    parallel_for(ws->pool, n, threads, [&](std::size_t begin, std::size_t end) {
      NeighbourScratch* scratch = &ws->queries[chunk_index(begin, n, threads)];
      for (std::size_t i = begin; i < end; ++i) out[i] = look(model.herd.strombom, st, use, total, i, scratch);
    });
    return out;
  }

  static void tick(const Model& model, int dim, State* st, Workspace* ws) {
    const StrombomHerdParams& p = model.herd.strombom;
    const double L = p.length_scale, speed = p.step * L / p.tick;
    const std::size_t n = st->sheep.size();
    const std::vector<Sight> seen = sights(model, *st, ws);
    std::vector<Vec3> heading(n);
    std::vector<double> moving(n, 0.0);
    for (std::size_t i = 0; i < n; ++i) {  // the random draws, in agent order
      const Sight& s = seen[i];
      heading[i] = st->sheep_heading[i];
      if (s.threatened) {  // a herder within r_s: the full rule
        heading[i] = strombom::heading(p, st->sheep_heading[i], s.to_centre, s.ra, s.rs,
                                       strombom::random_unit(st->rng, dim));
        moving[i] = 1.0;
      } else if (st->rng.uniform() < p.graze_probability) {  // grazing: a random step
        heading[i] = strombom::random_unit(st->rng, dim);
        moving[i] = 1.0;
      } else if (s.ra.squaredNorm() > 0.0) {  // undisturbed but crowded: move apart
        heading[i] = s.ra;
        moving[i] = 1.0;
      }
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (heading[i].squaredNorm() > 0.0) st->sheep_heading[i] = heading[i];
      st->sheep_velocity[i] = moving[i] * speed * heading[i];
    }
  }
};

}  // namespace

const HerdModel& herd_model(HerdModelKind kind) {
  static const PotentialHerd potential;
  static const StrombomHerd strombom;
  return kind == HerdModelKind::kStrombom ? static_cast<const HerdModel&>(strombom) : potential;
}

namespace strombom {

Vec3 unit(const Vec3& v) {
  const double len = v.norm();
  return len > kTiny ? Vec3(v / len) : Vec3::Zero();
}

Vec3 local_centre(const std::vector<Vec3>& agents, std::size_t i, int n) {
  std::vector<std::pair<double, std::size_t>> d;
  d.reserve(agents.size());
  for (std::size_t k = 0; k < agents.size(); ++k)
    if (k != i) d.emplace_back((agents[k] - agents[i]).squaredNorm(), k);
  const std::size_t count = std::min<std::size_t>(static_cast<std::size_t>(std::max(1, n)), d.size());
  if (count == 0) return agents[i];
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(count - 1), d.end());
  Vec3 sum = Vec3::Zero();
  for (std::size_t k = 0; k < count; ++k) sum += agents[d[k].second];
  return sum / static_cast<double>(count);
}

Vec3 local_centre(const std::vector<Vec3>& agents, const NeighbourIndex& index, const Vec3& total, std::size_t i,
                  int n, NeighbourScratch* scratch) {
  const std::size_t others = agents.size() - 1;
  if (others == 0) return agents[i];
  const auto count = std::min<std::size_t>(static_cast<std::size_t>(std::max(1, n)), others);
  if (count == others) return (total - agents[i]) / static_cast<double>(others);  // every other agent
  index.nearest(i, count, scratch);
  Vec3 sum = Vec3::Zero();
  for (std::size_t k : scratch->found) sum += agents[k];
  return sum / static_cast<double>(scratch->found.size());
}

Vec3 agent_repulsion(const std::vector<Vec3>& agents, const NeighbourIndex& index, std::size_t i, double r_a,
                     NeighbourScratch* scratch) {
  index.within(i, r_a, scratch);
  Vec3 sum = Vec3::Zero();
  for (std::size_t k : scratch->found) sum += unit(agents[i] - agents[k]);
  return unit(sum);
}

Vec3 agent_repulsion(const std::vector<Vec3>& agents, std::size_t i, double r_a) {
  Vec3 sum = Vec3::Zero();
  for (std::size_t k = 0; k < agents.size(); ++k) {
    if (k == i) continue;
    const Vec3 e = agents[i] - agents[k];
    if (e.norm() < r_a) sum += unit(e);
  }
  return unit(sum);
}

Vec3 herder_repulsion(const Vec3& agent, const std::vector<Vec3>& herders, double r_s) {
  Vec3 sum = Vec3::Zero();
  for (const Vec3& d : herders) {
    const Vec3 e = agent - d;
    if (e.norm() < r_s) sum += unit(e);
  }
  return unit(sum);
}

int neighbour_count(const StrombomHerdParams& p, std::size_t n) {
  return p.neighbours > 0 ? p.neighbours : static_cast<int>(std::max<std::size_t>(n, 2) - 1);
}

bool threatened(const Vec3& agent, const std::vector<Vec3>& herders, double r_s) {
  for (const Vec3& d : herders)
    if ((agent - d).norm() < r_s) return true;
  return false;
}

Vec3 heading(const StrombomHerdParams& p, const Vec3& previous, const Vec3& to_centre, const Vec3& r_a,
             const Vec3& r_s, const Vec3& eps) {
  return unit(p.inertia * previous + p.attraction * to_centre + p.agent_repulsion * r_a + p.herder_repulsion * r_s +
              p.noise * eps);
}

Vec3 random_unit(Rng& rng, int dim) {
  if (dim == 2) {
    const double a = rng.uniform(0.0, 2.0 * 3.14159265358979323846);
    return Vec3(std::cos(a), std::sin(a), 0.0);
  }
  const double z = rng.uniform(-1.0, 1.0), a = rng.uniform(0.0, 2.0 * 3.14159265358979323846);
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  return Vec3(r * std::cos(a), r * std::sin(a), z);
}

}  // namespace strombom
}  // namespace herd::control
