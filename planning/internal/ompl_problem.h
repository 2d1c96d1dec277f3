// Internal to herd::planning (not installed; the only header that names OMPL types): the OMPL problem over a
// World, shared by plan() and benchmark_planners().
#pragma once

#include <Eigen/Core>

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <ompl/base/MotionValidator.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/SimpleSetup.h>

#include "herd/maps/world.h"

namespace herd::planning::internal {

//! What the checkers share for one query: the world, the radius kept clear and the counters.
struct Clearance {
  const maps::World* world{nullptr};
  int dimension{2};
  double radius{0.0};       //!< radius the planner keeps clear: footprint + discretisation margin [m]
  double step{0.05};        //!< motion-check step near obstacles [m]
  double lipschitz{1.414};  //!< bound on |grad clearance| of the interpolated field (sqrt(dimension))
  double footprint{0.0};    //!< footprint radius without the margin [m] (HerdShortest's bend spacing); 0 = radius
  mutable std::atomic<std::uint64_t> checks{0};  //!< clearance queries made by the checkers

  Eigen::Vector3d point(const ompl::base::State* s) const;
  //! clearance(p) - radius [m], counted.
  double slack(const Eigen::Vector3d& p) const;
};

//! Valid iff the fast clearance at the state fits the radius; clearance() is the free slack beyond it.
class ValidityChecker : public ompl::base::StateValidityChecker {
 public:
  ValidityChecker(const ompl::base::SpaceInformationPtr& si, std::shared_ptr<const Clearance> c);
  bool isValid(const ompl::base::State* s) const override;
  double clearance(const ompl::base::State* s) const override;
  const std::shared_ptr<const Clearance>& field() const { return c_; }

 private:
  std::shared_ptr<const Clearance> c_;
};

//! Straight motions checked by sphere tracing on the clearance: from each checked point the next one is
//! max(step, slack / lipschitz) further, so open space costs few queries and tight spots are checked every step.
class MotionValidator : public ompl::base::MotionValidator {
 public:
  MotionValidator(const ompl::base::SpaceInformationPtr& si, std::shared_ptr<const Clearance> c);
  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2) const override;
  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2,
                   std::pair<ompl::base::State*, double>& last_valid) const override;

 private:
  //! Fraction in [0, 1] of the first invalid point along s1 -> s2, or a value > 1 if the motion is valid.
  double first_invalid(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;
  std::shared_ptr<const Clearance> c_;
};

//! cost = integral over the path of (1 + w / (slack + kSoftening)) ds: path length plus w times a clearance
//! term, i.e. MultiOptimizationObjective{length: 1, clearance: w} written as one objective so that path length
//! stays an admissible heuristic and the informed planners keep the direct ellipsoidal sampler.
class LengthClearanceObjective : public ompl::base::PathLengthOptimizationObjective {
 public:
  static constexpr double kSoftening = 0.1;  //!< [m], keeps the integrand finite at zero slack
  LengthClearanceObjective(const ompl::base::SpaceInformationPtr& si, std::shared_ptr<const Clearance> c,
                           double weight);
  ompl::base::Cost motionCost(const ompl::base::State* s1, const ompl::base::State* s2) const override;
  //! The direct informed sampler of path length, in batches ordered by heuristic cost when set_ordered_batch()
  //! asked for it (SORRT*; see OrderedSampler in ompl_problem.cc).
  ompl::base::InformedSamplerPtr allocInformedStateSampler(const ompl::base::ProblemDefinitionPtr& problem,
                                                           unsigned int max_calls) const override;
  void set_ordered_batch(unsigned int batch) { ordered_batch_ = batch; }
  //! The clearance weight w [-]; the benchmark sets 0 for the planners that must not weigh clearance.
  void set_weight(double weight) { weight_ = weight; }

 private:
  std::shared_ptr<const Clearance> c_;
  double weight_;
  unsigned int ordered_batch_{0};
};

//! A SimpleSetup over R^2 / R^3 bounded by the world, with the checkers, the objective, start and goal set.
std::unique_ptr<ompl::geometric::SimpleSetup> make_setup(std::shared_ptr<const Clearance> c,
                                                         double clearance_weight, const Eigen::Vector3d& start,
                                                         const Eigen::Vector3d& goal);

//! Allocates a planner by name; throws InputError (key planner.algorithm) listing the allowed names.
ompl::base::PlannerPtr make_planner(const std::string& name, const ompl::base::SpaceInformationPtr& si);

//! False for BIT* and ABIT*: in OMPL 1.5.2 their batch sampling loops forever or crashes once the cost bound
//! exceeds every path length through the map, which a clearance-weighted cost can; they optimise length only.
bool weighs_clearance(const std::string& name);

//! Known names, in a stable order.
const std::vector<std::string>& known_planners();

std::vector<Eigen::Vector3d> to_points(const ompl::geometric::PathGeometric& path, int dimension);
ompl::geometric::PathGeometric to_path(const ompl::base::SpaceInformationPtr& si,
                                       const std::vector<Eigen::Vector3d>& points);

//! A PathSimplifier for the problem (its RNG draws one seed from OMPL's process-wide generator).
std::unique_ptr<ompl::geometric::PathSimplifier> make_simplifier(const ompl::base::SpaceInformationPtr& si,
                                                                 const ompl::base::ProblemDefinitionPtr& pdef);

//! Shortcuts and prunes a path with `ps` (no B-spline smoothing), repeated until it stops improving.
//! Deterministic for a given OMPL seed.
void simplify(ompl::geometric::PathSimplifier& ps, ompl::geometric::PathGeometric& path);

//! Re-seeds OMPL's process-wide seed generator (RNGs created afterwards follow from `seed`) and silences OMPL's
//! console output. Callers hold the plugin's seed lock (ompl_plugin.cc).
void seed_ompl(std::uint64_t seed);

}  // namespace herd::planning::internal
