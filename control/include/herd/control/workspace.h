// The scratch of the step chain (Pinocchio's `algorithm(model, data, ...)`: parameters, state and workspace
// apart). A Workspace holds every buffer a step reuses (no allocation per step) and the worker threads of the
// large-herd models; nothing in it carries over from one step to the next as state: a step gives the same
// result with a fresh Workspace as with a used one. One Workspace per simulation, used by one thread at a time.
#pragma once

#include <vector>

#include "herd/control/avoidance.h"
#include "herd/control/flocking.h"
#include "herd/control/neighbours.h"
#include "herd/control/parallel.h"
#include "herd/control/vec.h"

namespace herd::control {

struct Workspace {
  // step(): route polyline, herd estimates, herder and sheep velocities, the commands before the safety layer,
  // positions at the start of the step, the corridor's trial rollout, the slots of the step before [m, m/s].
  std::vector<Vec3> route, estimates, herder_vel, sheep_vel, asked, herders0, sheep0, rollout, slots0;
  std::vector<OrcaPlane> planes;      //!< HerderAvoidance's half-planes of one herder
  flocking::RepulsionTree repulsion;  //!< the potential herd's far field (herds of herd.flocking.exact_below+)
  std::vector<Vec3> herder_push;      //!< with it, the herders' repulsion (eq. 2) per sheep [m/s]
  NeighbourIndex neighbours;          //!< Stroembom's neighbour index (herds of kStrombomIndexed+)
  std::vector<NeighbourScratch> queries;  //!< its query buffers, one per parallel_for chunk
  std::vector<std::size_t> contact_counts;  //!< herder-sheep contacts begun, one per parallel_for chunk
  std::vector<char> within_reach;           //!< per sheep: some herder not kept apart by the axis test
  ThreadPool pool;                    //!< the herd models' and the contact count's workers (sim.threads > 1)
};

}  // namespace herd::control
