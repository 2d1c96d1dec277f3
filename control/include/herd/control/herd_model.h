// Herd models: what moves the sheep, chosen by `herd.model`. The first link of the step chain that reads the
// herders (docs/controller.md): velocities of every sheep for the current positions of sheep and herders.
#pragma once

#include <cstddef>
#include <vector>

#include "herd/control/params.h"
#include "herd/control/random.h"
#include "herd/control/vec.h"

namespace herd::control {

struct State;
struct Workspace;
class NeighbourIndex;
struct NeighbourScratch;

//! Stroembom herds of at least this many agents find neighbours through a k-d tree; smaller ones pair by pair.
constexpr std::size_t kStrombomIndexed = 64;

//! A herd model. Implementations are stateless; per-sheep state (headings, ticks) lives in State, their scratch
//! (trees, neighbour index, worker threads) in the Workspace.
class HerdModel {
 public:
  virtual ~HerdModel() = default;
  //! Sheep velocities s_dot_i [m/s] into `v` (resized to the herd); may update the model's state in `state`.
  virtual void velocities(const Model& model, State* state, Workspace* ws, std::vector<Vec3>* v) const = 0;
};

//! The model of `kind` (a process-wide, stateless instance).
const HerdModel& herd_model(HerdModelKind kind);

//! Stroembom's rules, exposed for tests; lengths in metres (paper units times length_scale), vectors unit or 0.
namespace strombom {
//! Unit vector of v, or zero when |v| is (numerically) zero.
Vec3 unit(const Vec3& v);
//! Local centre of mass of agent i: the mean of its n nearest other agents (n capped at N - 1) [m].
Vec3 local_centre(const std::vector<Vec3>& agents, std::size_t i, int n);
//! The same through `index` (built over `agents`) with `total` = sum of the agents [m]: the same neighbours,
//! summed in index order; every other agent as (total - a_i)/(N - 1). O(log N) instead of O(N).
Vec3 local_centre(const std::vector<Vec3>& agents, const NeighbourIndex& index, const Vec3& total, std::size_t i,
                  int n, NeighbourScratch* scratch);
//! R_a: sum of unit vectors away from every other agent within r_a, normalised (0 if none).
Vec3 agent_repulsion(const std::vector<Vec3>& agents, std::size_t i, double r_a);
//! The same through `index` (built over `agents`): bit for bit the pairwise result (same terms, same order).
Vec3 agent_repulsion(const std::vector<Vec3>& agents, const NeighbourIndex& index, std::size_t i, double r_a,
                     NeighbourScratch* scratch);
//! R_s: sum of unit vectors away from every herder within r_s, normalised (0 if none).
Vec3 herder_repulsion(const Vec3& agent, const std::vector<Vec3>& herders, double r_s);
//! n for the local centre of mass: herd.strombom.neighbours, or N - 1 (all the others) when it is 0.
int neighbour_count(const StrombomHerdParams& p, std::size_t n);
//! Threatened: the nearest herder is within r_s (what R_s sums to does not matter: a symmetric threat counts).
bool threatened(const Vec3& agent, const std::vector<Vec3>& herders, double r_s);
//! H' = unit(h H + c C + rho_a R_a + rho_s R_s + e eps) with C the unit vector to the local centre of mass.
Vec3 heading(const StrombomHerdParams& p, const Vec3& previous, const Vec3& to_centre, const Vec3& r_a,
             const Vec3& r_s, const Vec3& eps);
//! A uniformly random unit vector in 2-D (z = 0) or 3-D.
Vec3 random_unit(Rng& rng, int dim);
}  // namespace strombom

}  // namespace herd::control
