// Internal to herd::planning (not installed): the near-shortest route without OMPL. A* over the clearance grid
// (16-connected in 2-D, 26 in 3-D) picks the route's way around the obstacles; line-of-sight shortcutting and
// tightening (vertices pulled towards their neighbours' chord, with refinement at the corners) make it taut.
// Every segment is checked by sphere tracing on the world's fast clearance.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "herd/maps/world.h"
#include "planning/internal/clearance_grid.h"

namespace herd::planning::internal {

//! Straight segments against the fast clearance: clear iff every traced point keeps clearance >= radius. From a
//! point with slack s the next one is max(step, s / lipschitz) further (the interpolated field is
//! sqrt(dimension)-Lipschitz), so open space costs few queries and tight spots are checked every `step`.
class SegmentCheck {
 public:
  SegmentCheck(const maps::World& world, double radius, double step);
  double radius() const { return radius_; }
  double slack(const Eigen::Vector3d& p) const {
    ++queries_;
    return world_.clearance(p) - radius_;
  }
  bool clear(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;
  std::uint64_t queries() const { return queries_; }
  std::uint64_t segments() const { return segments_; }

 private:
  const maps::World& world_;
  double radius_, step_, lipschitz_;
  mutable std::uint64_t queries_{0}, segments_{0};
};

//! Counters of one search (deterministic; no clock).
struct SearchStats {
  std::uint64_t expanded{0};  //!< cells taken off the open list
  bool direct{false};         //!< start and goal see each other: no search was needed
  //! No chain of open cells joins the start's links to the goal's: no route at this radius as far as the grid
  //! knows (the widest route then has a smaller value; the planner refuses without OMPL).
  bool proven_none{false};
  bool stopped{false};  //!< the stop function said true: the search ended without an answer
};

//! Shortest chain through grid cells whose clearance is >= check.radius(), framed by the exact start and goal
//! (joined to cells within two cells of them that they see). Moves to the 8 (26 in 3-D) neighbours and, in 2-D,
//! the 8 knight moves (the cells a move crosses must be open too), costed by their Euclidean length; A* with
//! the straight-line heuristic. The chain's collinear runs are merged. nullopt if the goal is not reachable, or
//! if `stop` (polled every 256 expansions, when set) said true (then stats->stopped).
std::optional<std::vector<Eigen::Vector3d>> grid_shortest(const ClearanceGrid& grid, const SegmentCheck& check,
                                                          const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                                                          SearchStats* stats,
                                                          const std::function<bool()>& stop = {});

//! Greedy line of sight: from each kept vertex the farthest later vertex it sees (exponential then binary
//! search; a vertex that sees nothing keeps its next one).
std::vector<Eigen::Vector3d> shortcut(const std::vector<Eigen::Vector3d>& route, const SegmentCheck& check);

struct TightenParams {
  int levels{4};          //!< refinement levels after the first (corner points inserted at r, r/2, r/4, ...)
  int max_passes{60};     //!< passes over the vertices per level at most
  double tolerance{1e-4}; //!< a pass that shortens the route by less than this [m] ends the level
  std::uint64_t max_segment_checks{400000};  //!< budget of segment checks for the whole tightening
};

//! Makes the route taut: drops vertices whose neighbours see each other, moves each vertex towards the chord of
//! its neighbours as far as both segments stay clear (bisection), and between levels inserts points on both
//! sides of every bend, `spacing` (then half of it, ...) from the bend, so that the polyline can wrap the
//! rounded obstacle corners. Endpoints stay fixed; every segment of the result passed check.clear().
std::vector<Eigen::Vector3d> tighten(std::vector<Eigen::Vector3d> route, const SegmentCheck& check, double spacing,
                                     const TightenParams& params = {});

}  // namespace herd::planning::internal
