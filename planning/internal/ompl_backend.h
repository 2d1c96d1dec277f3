// Internal to herd::planning: OMPL behind a plain interface, in a plugin loaded on first use (libherd_ompl.so,
// docs/planning.md "OMPL as a plugin"). Every route is an OMPL solve (the default one by the HerdShortest planner),
// so the first plan() loads libompl; commands that plan nothing never do.
#pragma once

#include <Eigen/Core>

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "herd/maps/world.h"
#include "planning/internal/clearance_grid.h"

namespace herd::planning::internal {

//! One OMPL query: what the checkers keep clear and how to solve.
struct OmplQuery {
  const maps::World* world{nullptr};
  int dimension{2};
  double radius{0.0};            //!< radius the checkers keep clear: footprint + discretisation margin [m]
  double step{0.05};             //!< motion-check step near obstacles [m]
  double lipschitz{1.414};       //!< bound on |grad clearance| of the interpolated field
  double clearance_weight{0.0};  //!< objective: length + weight x clearance term (ignored by BIT*, ABIT*)
  std::string algorithm{"RRTConnect"};
  std::uint64_t seed{1};
  double time_limit{1.0};        //!< [s]
  std::uint64_t iterations{0};   //!< 0 = no cap on termination-condition polls
  bool simplify{true};           //!< simplify an exact solution (PathSimplifier; never HerdShortest's taut route)
  Eigen::Vector3d start{Eigen::Vector3d::Zero()}, goal{Eigen::Vector3d::Zero()};
  double footprint{0.0};         //!< footprint without the margin [m] (HerdShortest's bend spacing); 0 = radius
  bool timed{true};              //!< false: no time limit (HerdShortest in plan(): bounded by its grid)
  const std::atomic<bool>* cancel{nullptr};  //!< when set and true the solve stops (termination condition)
  //! HerdShortest only: the grid to search (shared cache) and the check a candidate route must pass.
  const ClearanceGrid* grid{nullptr};
  std::function<bool(const std::vector<Eigen::Vector3d>&)> route_check;
};

//! What one solve found. Points with the query's start (and goal, when exact) put back in place.
struct OmplSolution {
  bool have_path{false};                 //!< any path (exact or approximate)
  bool exact{false};                     //!< an exact solution path
  std::vector<Eigen::Vector3d> raw;      //!< the planner's path [m]
  std::vector<Eigen::Vector3d> smooth;   //!< the simplified exact path (empty unless exact and simplify) [m]
  double solve_time{0.0};                //!< wall clock of solve() [s]
  std::uint64_t checks{0};               //!< clearance queries made by the checkers
  std::string status;                    //!< OMPL's PlannerStatus as text ("Exact solution", "Timeout", ...)
  bool cancelled{false};                 //!< the query's cancel flag ended the solve
  // HerdShortest only:
  std::uint64_t cells_expanded{0};       //!< grid cells expanded
  bool proven_none{false};               //!< no chain of cells fits: no route at this footprint
  bool chain{false};                     //!< the grid search found a chain (no candidate may have passed)
  double search_time{0.0};               //!< [s] grid search
  double improve_time{0.0};              //!< [s] shortcutting and tightening
};

//! One query's OMPL setup (space, checkers, objective, planner), alive for the follow-up simplification.
class OmplSession {
 public:
  virtual ~OmplSession() = default;
  virtual OmplSolution solve() = 0;
  //! The points simplified by the session's PathSimplifier (the grid fallback's route).
  virtual std::vector<Eigen::Vector3d> simplify(const std::vector<Eigen::Vector3d>& points) = 0;
};

//! ompl::tools::Benchmark over one query; `route_min_clearance` measures each run's solution.
struct OmplBenchmark {
  OmplQuery query;
  std::vector<std::string> planners;
  int runs{1};
  double footprint{0.0};  //!< [m]
  std::string log_path;
  std::function<double(const std::vector<Eigen::Vector3d>&)> route_min_clearance;
};

class OmplBackend {
 public:
  virtual ~OmplBackend() = default;
  //! Seeds OMPL and sets the query up, under the plugin's lock (OMPL's seeding is process-wide; ompl_plugin.cc).
  virtual std::unique_ptr<OmplSession> session(const OmplQuery& query) const = 0;
  //! Throws std::runtime_error when the log cannot be written.
  virtual void benchmark(const OmplBenchmark& request) const = 0;
  //! The planner names the plugin can make, in a stable order.
  virtual std::vector<std::string> planners() const = 0;
};

//! The planner names herd accepts (planner.algorithm); the plugin makes every one of them (tested).
const std::vector<std::string>& planner_names_list();

//! The plugin, loaded on first call (thread-safe). Throws herd::EnvironmentError naming the files tried and
//! dlerror() (the command line's exit code 3).
const OmplBackend& ompl_backend();

}  // namespace herd::planning::internal

//! The plugin's entry point (C linkage for dlsym): a process-wide backend instance.
extern "C" const herd::planning::internal::OmplBackend* herd_ompl_backend();
