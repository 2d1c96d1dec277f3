#include "maps/exact_geometry.h"

#include <fcl/fcl.h>
#include <fcl/geometry/octree/octree.h>
#include <octomap/OcTree.h>

#include <limits>

namespace herd::maps {

struct ExactGeometry::Impl {
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;
};

ExactGeometry::ExactGeometry() : impl_(std::make_unique<Impl>()) {}
ExactGeometry::~ExactGeometry() = default;
ExactGeometry::ExactGeometry(ExactGeometry&&) noexcept = default;
ExactGeometry& ExactGeometry::operator=(ExactGeometry&&) noexcept = default;

namespace {

std::unique_ptr<fcl::CollisionObjectd> make_object(std::shared_ptr<fcl::CollisionGeometryd> geometry,
                                                   const Eigen::Vector3d& translation) {
  fcl::Transform3d tf = fcl::Transform3d::Identity();
  tf.translation() = translation;
  auto obj = std::make_unique<fcl::CollisionObjectd>(std::move(geometry), tf);
  obj->computeAABB();
  return obj;
}

}  // namespace

void ExactGeometry::add_box(const Eigen::Vector3d& min, const Eigen::Vector3d& max) {
  const Eigen::Vector3d size = max - min;
  impl_->objects.push_back(make_object(std::make_shared<fcl::Boxd>(size), 0.5 * (min + max)));
}

void ExactGeometry::add_sphere(const Eigen::Vector3d& center, double radius) {
  impl_->objects.push_back(make_object(std::make_shared<fcl::Sphered>(radius), center));
}

void ExactGeometry::add_cylinder(const Eigen::Vector3d& center, double radius, double height) {
  impl_->objects.push_back(make_object(std::make_shared<fcl::Cylinderd>(radius, height), center));
}

void ExactGeometry::add_cells(const Grid& grid, const std::vector<bool>& mask) {
  // OctoMap keys run 0..65535 with key 32768 at coordinate 0; cell (i, j, k) gets key (i, j, k) and the whole
  // tree is moved so that key 0 sits on the grid's origin.
  if (grid.nx > 65535 || grid.ny > 65535 || grid.nz > 65535)
    throw MapError("exact geometry", "grids wider than 65535 cells along an axis are not supported");
  auto tree = std::make_shared<octomap::OcTree>(grid.resolution);
  const float occupied = tree->getClampingThresMaxLog();
  bool any = false;
  for (int k = 0; k < grid.nz; ++k)
    for (int j = 0; j < grid.ny; ++j)
      for (int i = 0; i < grid.nx; ++i)
        if (mask[grid.index(i, j, k)]) {
          tree->setNodeValue(octomap::OcTreeKey(static_cast<octomap::key_type>(i), static_cast<octomap::key_type>(j),
                                                static_cast<octomap::key_type>(k)),
                             occupied, true);
          any = true;
        }
  if (!any) return;
  tree->updateInnerOccupancy();
  tree->prune();
  Eigen::Vector3d shift = grid.origin + Eigen::Vector3d::Constant(32768.0 * grid.resolution);
  if (grid.dimension == 2) shift.z() -= 0.5 * grid.resolution;
  impl_->objects.push_back(make_object(std::make_shared<fcl::OcTreed>(tree), shift));
}

void ExactGeometry::add_outside_of(const Eigen::Vector3d& min, const Eigen::Vector3d& max, int dimension) {
  const Eigen::Vector3d extent = max - min;
  const double t = std::max(1.0, extent.maxCoeff());  // slab thickness [m]
  for (int a = 0; a < dimension; ++a) {
    Eigen::Vector3d lo = min - Eigen::Vector3d::Constant(t), hi = max + Eigen::Vector3d::Constant(t);
    if (dimension == 2) {
      lo.z() = -t;
      hi.z() = t;
    }
    Eigen::Vector3d lo1 = lo, hi1 = hi;
    hi1[a] = min[a];
    impl_->objects.push_back(make_object(std::make_shared<fcl::Boxd>(hi1 - lo1), 0.5 * (lo1 + hi1)));
    Eigen::Vector3d lo2 = lo, hi2 = hi;
    lo2[a] = max[a];
    impl_->objects.push_back(make_object(std::make_shared<fcl::Boxd>(hi2 - lo2), 0.5 * (lo2 + hi2)));
  }
}

bool ExactGeometry::empty() const { return impl_->objects.empty(); }

double ExactGeometry::distance(const Eigen::Vector3d& p) const {
  constexpr double kProbe = 1e-7;  // radius of the probing sphere [m]
  auto probe = make_object(std::make_shared<fcl::Sphered>(kProbe), p);
  double best = std::numeric_limits<double>::infinity();
  for (const auto& obj : impl_->objects) {
    fcl::CollisionRequestd creq;
    fcl::CollisionResultd cres;
    if (fcl::collide(obj.get(), probe.get(), creq, cres) > 0) return 0.0;
    fcl::DistanceRequestd req;
    fcl::DistanceResultd res;
    const double d = fcl::distance(obj.get(), probe.get(), req, res);
    if (d >= 0.0) best = std::min(best, d + kProbe);
  }
  return best;
}

bool ExactGeometry::collides(const Eigen::Vector3d& p, double radius) const {
  if (radius <= 0.0) return distance(p) <= 0.0;
  auto ball = make_object(std::make_shared<fcl::Sphered>(radius), p);
  for (const auto& obj : impl_->objects) {
    fcl::CollisionRequestd req;
    fcl::CollisionResultd res;
    if (fcl::collide(obj.get(), ball.get(), req, res) > 0) return true;
  }
  return false;
}

}  // namespace herd::maps
