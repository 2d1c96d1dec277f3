#include "herd/control/neighbours.h"

#include <algorithm>
#include <utility>

#include <nanoflann.hpp>

namespace herd::control {

struct NeighbourIndex::Impl {
  // nanoflann's view of the points: the first `dim` coordinates of each Vec3.
  struct Cloud {
    const std::vector<Vec3>* points{nullptr};
    std::size_t kdtree_get_point_count() const { return points->size(); }
    double kdtree_get_pt(std::size_t k, std::size_t a) const { return (*points)[k][static_cast<int>(a)]; }
    template <class Box>
    bool kdtree_get_bbox(Box&) const { return false; }
  };
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>, Cloud, -1,
                                                   std::size_t>;
  Cloud cloud;
  int dim{2};
  std::unique_ptr<Tree> tree;
};

NeighbourIndex::NeighbourIndex() : impl_(std::make_unique<Impl>()) {}
NeighbourIndex::~NeighbourIndex() = default;
NeighbourIndex::NeighbourIndex(NeighbourIndex&&) noexcept = default;
NeighbourIndex& NeighbourIndex::operator=(NeighbourIndex&&) noexcept = default;

void NeighbourIndex::build(const std::vector<Vec3>& points, int dim) {
  impl_->cloud.points = &points;
  impl_->dim = dim;
  impl_->tree.reset();  // the constructor builds the index over the cloud
  impl_->tree = std::make_unique<Impl::Tree>(dim, impl_->cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
}

void NeighbourIndex::within(std::size_t i, double r, NeighbourScratch* s) const {
  const std::vector<Vec3>& p = *impl_->cloud.points;
  std::vector<std::size_t>* out = &s->found;
  std::vector<std::pair<std::size_t, double>>& hits = s->hits;
  out->clear();
  const double r2 = r * r * (1.0 + 1e-9) + 1e-300;  // a margin: the caller's own |e| < r decides
  impl_->tree->radiusSearch(p[i].data(), r2, hits, nanoflann::SearchParams(32, 0.0f, false));
  for (const auto& h : hits)
    if (h.first != i && (p[i] - p[h.first]).norm() < r) out->push_back(h.first);
  std::sort(out->begin(), out->end());
}

void NeighbourIndex::nearest(std::size_t i, std::size_t k, NeighbourScratch* s) const {
  const std::vector<Vec3>& p = *impl_->cloud.points;
  const std::size_t want = std::min(k, p.size() - 1) + 1;  // + the point itself
  std::vector<std::size_t>* out = &s->found;
  std::vector<double>& d2 = s->d2;
  out->resize(want);
  d2.resize(want);
  const std::size_t got = impl_->tree->knnSearch(p[i].data(), want, out->data(), d2.data());
  out->resize(got);
  const auto self = std::find(out->begin(), out->end(), i);
  out->erase(self != out->end() ? self : out->end() - 1);  // i tied at distance 0 with others: drop one of them
  std::sort(out->begin(), out->end());
}

}  // namespace herd::control
