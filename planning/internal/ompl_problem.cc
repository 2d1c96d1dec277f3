#include "planning/internal/ompl_problem.h"

#include "planning/internal/herd_shortest.h"

#include "herd/core/error.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <mutex>
#include <stdexcept>
#include <utility>
#include <vector>

#include <ompl/base/samplers/InformedStateSampler.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/informedtrees/ABITstar.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/prm/LazyPRMstar.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/BiTRRT.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRT.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/geometric/planners/rrt/SORRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace herd::planning::internal {

Eigen::Vector3d Clearance::point(const ob::State* s) const {
  const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
  return Eigen::Vector3d(v->values[0], v->values[1], dimension == 3 ? v->values[2] : 0.0);
}

double Clearance::slack(const Eigen::Vector3d& p) const {
  checks.fetch_add(1, std::memory_order_relaxed);
  return world->clearance(p) - radius;
}

ValidityChecker::ValidityChecker(const ob::SpaceInformationPtr& si, std::shared_ptr<const Clearance> c)
    : ob::StateValidityChecker(si), c_(std::move(c)) {
  specs_.clearanceComputationType = ob::StateValidityCheckerSpecs::EXACT;
}

bool ValidityChecker::isValid(const ob::State* s) const { return c_->slack(c_->point(s)) >= 0.0; }

double ValidityChecker::clearance(const ob::State* s) const { return c_->slack(c_->point(s)); }

MotionValidator::MotionValidator(const ob::SpaceInformationPtr& si, std::shared_ptr<const Clearance> c)
    : ob::MotionValidator(si), c_(std::move(c)) {}

double MotionValidator::first_invalid(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  const double length = (b - a).norm();
  if (!(length > 0.0)) return c_->slack(a) >= 0.0 ? 2.0 : 0.0;
  double t = 0.0;  // arc length
  while (true) {
    const double slack = c_->slack(a + (b - a) * (t / length));
    if (slack < 0.0) return t / length;
    if (t >= length) return 2.0;
    t = std::min(length, t + std::max(c_->step, slack / c_->lipschitz));
  }
}

bool MotionValidator::checkMotion(const ob::State* s1, const ob::State* s2) const {
  const bool ok = first_invalid(c_->point(s1), c_->point(s2)) > 1.0;
  if (ok) {
    ++valid_;
  } else {
    ++invalid_;
  }
  return ok;
}

bool MotionValidator::checkMotion(const ob::State* s1, const ob::State* s2,
                                  std::pair<ob::State*, double>& last_valid) const {
  const Eigen::Vector3d a = c_->point(s1), b = c_->point(s2);
  const double f = first_invalid(a, b);
  if (f > 1.0) {
    ++valid_;
    return true;
  }
  ++invalid_;
  // Back off one step from the first invalid point (which is not itself checked valid).
  const double length = (b - a).norm();
  const double back = length > 0.0 ? std::max(0.0, f - c_->step / length) : 0.0;
  last_valid.second = back;
  if (last_valid.first != nullptr) si_->getStateSpace()->interpolate(s1, s2, back, last_valid.first);
  return false;
}

LengthClearanceObjective::LengthClearanceObjective(const ob::SpaceInformationPtr& si,
                                                   std::shared_ptr<const Clearance> c, double weight)
    : ob::PathLengthOptimizationObjective(si), c_(std::move(c)), weight_(weight) {
  description_ = "Path length + weighted clearance";
}

ob::Cost LengthClearanceObjective::motionCost(const ob::State* s1, const ob::State* s2) const {
  const Eigen::Vector3d a = c_->point(s1), b = c_->point(s2);
  const double length = (b - a).norm();
  if (weight_ <= 0.0 || !(length > 0.0)) return ob::Cost(length);
  // Trapezoidal rule on pieces of at most 1 m.
  const int pieces = std::clamp(static_cast<int>(std::ceil(length / 1.0)), 1, 64);
  auto g = [&](double u) { return 1.0 / (std::max(0.0, c_->slack(a + (b - a) * u)) + kSoftening); };
  double sum = 0.5 * (g(0.0) + g(1.0));
  for (int i = 1; i < pieces; ++i) sum += g(static_cast<double>(i) / pieces);
  return ob::Cost(length * (1.0 + weight_ * sum / pieces));
}

namespace {

// Samples of a wrapped informed sampler, handed out best heuristic cost first, a batch at a time: what OMPL's
// OrderedInfSampler does for SORRT*, which in OMPL 1.5.2 (and later) has a defaulted destructor and so leaks the
// states of the batch it holds when the planner lets it go (RealVectorStateSpace::allocState in
// OrderedInfSampler::createBatch, ~100 states per solve). This one frees them.
class OrderedSampler : public ob::InformedSampler {
 public:
  OrderedSampler(ob::InformedSamplerPtr inner, unsigned int batch)
      : ob::InformedSampler(inner->getProblemDefn(), inner->getMaxNumberOfIters()),
        inner_(std::move(inner)), batch_(std::max(1u, batch)) {}
  ~OrderedSampler() override { clear(); }

  bool sampleUniform(ob::State* state, const ob::Cost& max_cost) override {
    while (true) {
      if (heap_.empty()) fill(max_cost);
      // The bound may have tightened since the batch was drawn: a batch whose best no longer fits is redrawn.
      if (opt_->isCostBetterThan(heuristicSolnCost(heap_.front()), max_cost)) {
        std::pop_heap(heap_.begin(), heap_.end(), worse_);
        space_->copyState(state, heap_.back());
        space_->freeState(heap_.back());
        heap_.pop_back();
        return true;
      }
      clear();
    }
  }
  bool sampleUniform(ob::State* state, const ob::Cost& min_cost, const ob::Cost& max_cost) override {
    return inner_->sampleUniform(state, min_cost, max_cost);
  }
  bool hasInformedMeasure() const override { return inner_->hasInformedMeasure(); }
  double getInformedMeasure(const ob::Cost& cost) const override { return inner_->getInformedMeasure(cost); }

 private:
  void fill(const ob::Cost& max_cost) {
    for (unsigned int i = 0; i < batch_; ++i) {
      ob::State* s = space_->allocState();
      inner_->sampleUniform(s, max_cost);
      heap_.push_back(s);
      std::push_heap(heap_.begin(), heap_.end(), worse_);
    }
  }
  void clear() {
    for (ob::State* s : heap_) space_->freeState(s);
    heap_.clear();
  }

  ob::InformedSamplerPtr inner_;
  unsigned int batch_;
  std::vector<ob::State*> heap_;  // a max-heap under worse_: the front has the best heuristic cost
  std::function<bool(const ob::State*, const ob::State*)> worse_ = [this](const ob::State* a, const ob::State* b) {
    return opt_->isCostBetterThan(heuristicSolnCost(b), heuristicSolnCost(a));
  };
};

// SORRT* with its ordered batches drawn by OrderedSampler instead of OMPL's leaking one: RRT* allocates its
// informed sampler from the objective during solve(), so the objective hands out ordered samplers for the length
// of this planner's solve() only (a benchmark shares one objective between planners).
class SortedRRTstar : public og::SORRTstar {
 public:
  explicit SortedRRTstar(const ob::SpaceInformationPtr& si) : og::SORRTstar(si) { setOrderedSampling(false); }
  ob::PlannerStatus solve(const ob::PlannerTerminationCondition& ptc) override {
    auto* objective = dynamic_cast<LengthClearanceObjective*>(opt_.get());
    struct Ordered {
      LengthClearanceObjective* o;
      ~Ordered() {
        if (o) o->set_ordered_batch(0);
      }
    } scope{objective};
    if (objective) objective->set_ordered_batch(getBatchSize());
    return og::SORRTstar::solve(ptc);
  }
};

// OMPL 1.5.2's LazyPRM (and so LazyPRM*) destructor is defaulted and frees none of the roadmap's states
// (ompl/ompl#833; fixed upstream by clearing in the destructor, ompl/ompl#909): the same here.
template <typename P>
class ClearedOnDestruction : public P {
 public:
  using P::P;
  ~ClearedOnDestruction() override { this->P::clear(); }
};

// OMPL 1.5.2's Benchmark samples progress properties on a second thread while the planner runs; BIT*'s "current
// free states" and "current graph vertices" walk its nearest-neighbour structures as they change and crashed
// herd bench-plan (SIGSEGV in 3 of 20 runs). Those two are dropped; the counters and the cost stay.
template <typename P>
class WithoutGraphWalkingProgress : public P {
 public:
  explicit WithoutGraphWalkingProgress(const ob::SpaceInformationPtr& si) : P(si) {
    for (const char* key : kGraphWalking) this->plannerProgressProperties_.erase(key);
  }
  static constexpr const char* kGraphWalking[] = {"current free states INTEGER", "current graph vertices INTEGER"};
};

}  // namespace

ob::InformedSamplerPtr LengthClearanceObjective::allocInformedStateSampler(const ob::ProblemDefinitionPtr& problem,
                                                                          unsigned int max_calls) const {
  ob::InformedSamplerPtr direct = ob::PathLengthOptimizationObjective::allocInformedStateSampler(problem, max_calls);
  if (ordered_batch_ == 0) return direct;
  return std::make_shared<OrderedSampler>(std::move(direct), ordered_batch_);
}

std::unique_ptr<og::SimpleSetup> make_setup(std::shared_ptr<const Clearance> c, double clearance_weight,
                                            const Eigen::Vector3d& start, const Eigen::Vector3d& goal) {
  const int dim = c->dimension;
  auto space = std::make_shared<ob::RealVectorStateSpace>(static_cast<unsigned int>(dim));
  const maps::Bounds b = c->world->bounds();
  ob::RealVectorBounds bounds(static_cast<unsigned int>(dim));
  for (int a = 0; a < dim; ++a) {
    bounds.setLow(static_cast<unsigned int>(a), b.min[a]);
    bounds.setHigh(static_cast<unsigned int>(a), b.max[a]);
  }
  space->setBounds(bounds);
  auto ss = std::make_unique<og::SimpleSetup>(space);
  const ob::SpaceInformationPtr& si = ss->getSpaceInformation();
  ss->setStateValidityChecker(std::make_shared<ValidityChecker>(si, c));
  si->setMotionValidator(std::make_shared<MotionValidator>(si, c));
  // Used by OMPL where it interpolates itself (path interpolation, some planners' segment counts).
  const double extent = space->getMaximumExtent();
  if (extent > 0.0) si->setStateValidityCheckingResolution(std::clamp(c->step / extent, 1e-6, 0.05));
  ss->setOptimizationObjective(std::make_shared<LengthClearanceObjective>(si, c, clearance_weight));
  ob::ScopedState<> s(space), g(space);
  for (int a = 0; a < dim; ++a) {
    s[static_cast<unsigned int>(a)] = start[a];
    g[static_cast<unsigned int>(a)] = goal[a];
  }
  ss->setStartAndGoalStates(s, g);
  return ss;
}

namespace {
using Alloc = std::function<ob::PlannerPtr(const ob::SpaceInformationPtr&)>;
template <typename P>
Alloc alloc() {
  return [](const ob::SpaceInformationPtr& si) { return std::make_shared<P>(si); };
}
const std::vector<std::pair<std::string, Alloc>>& registry() {
  static const std::vector<std::pair<std::string, Alloc>> r = {
      {"RRTConnect", alloc<og::RRTConnect>()},    {"RRT", alloc<og::RRT>()},
      {"RRTstar", alloc<og::RRTstar>()},          {"InformedRRTstar", alloc<og::InformedRRTstar>()},
      {"SORRTstar", alloc<SortedRRTstar>()},      {"BITstar", alloc<WithoutGraphWalkingProgress<og::BITstar>>()},
      {"ABITstar", alloc<WithoutGraphWalkingProgress<og::ABITstar>>()},        {"PRM", alloc<og::PRM>()},
      {"PRMstar", alloc<og::PRMstar>()},          {"LazyPRMstar", alloc<ClearedOnDestruction<og::LazyPRMstar>>()},
      {"BiTRRT", alloc<og::BiTRRT>()},            {"HerdShortest", alloc<HerdShortest>()},
  };
  return r;
}
}  // namespace

bool weighs_clearance(const std::string& name) { return name != "BITstar" && name != "ABITstar"; }

const std::vector<std::string>& known_planners() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& [name, a] : registry()) n.push_back(name);
    return n;
  }();
  return names;
}

ob::PlannerPtr make_planner(const std::string& name, const ob::SpaceInformationPtr& si) {
  for (const auto& [n, a] : registry()) {
    if (n == name) return a(si);
  }
  std::string allowed;
  for (const auto& n : known_planners()) allowed += (allowed.empty() ? "" : ", ") + n;
  throw InputError("", "planner.algorithm", "unknown planner \"" + name + "\"; allowed: " + allowed);
}

std::vector<Eigen::Vector3d> to_points(const og::PathGeometric& path, int dimension) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(path.getStateCount());
  for (std::size_t i = 0; i < path.getStateCount(); ++i) {
    const auto* v = path.getState(static_cast<unsigned int>(i))->as<ob::RealVectorStateSpace::StateType>();
    out.emplace_back(v->values[0], v->values[1], dimension == 3 ? v->values[2] : 0.0);
  }
  return out;
}

og::PathGeometric to_path(const ob::SpaceInformationPtr& si, const std::vector<Eigen::Vector3d>& points) {
  og::PathGeometric path(si);
  const unsigned int dim = si->getStateDimension();
  ob::ScopedState<> s(si->getStateSpace());
  for (const auto& p : points) {
    for (unsigned int a = 0; a < dim; ++a) s[a] = p[static_cast<int>(a)];
    path.append(s.get());
  }
  return path;
}

std::unique_ptr<og::PathSimplifier> make_simplifier(const ob::SpaceInformationPtr& si,
                                                    const ob::ProblemDefinitionPtr& pdef) {
  return std::make_unique<og::PathSimplifier>(si, pdef->getGoal(), pdef->getOptimizationObjective());
}

void simplify(og::PathSimplifier& ps, og::PathGeometric& path) {
  for (int round = 0; round < 8 && path.getStateCount() > 2; ++round) {
    bool changed = ps.reduceVertices(path);
    changed = ps.shortcutPath(path) || changed;
    changed = ps.collapseCloseVertices(path) || changed;
    if (!changed) break;
  }
}

void seed_ompl(std::uint64_t seed) {
  static std::once_flag quiet;
  std::call_once(quiet, [] { ompl::msg::noOutputHandler(); });
  auto s32 = static_cast<std::uint_fast32_t>((seed ^ (seed >> 32)) & 0xffffffffu);
  if (s32 == 0) s32 = 0x9e3779b9u;  // OMPL rejects 0
  // After the first RNG exists OMPL logs an error here but still re-seeds its seed generator, so every RNG
  // created afterwards (planner, samplers, simplifier) gets the same seed sequence; see docs/planning.md.
  ompl::RNG::setSeed(s32);
}

}  // namespace herd::planning::internal
