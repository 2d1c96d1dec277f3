#include "herd/maps/distance_field.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace herd::maps {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Squared per-axis distance, in half cells, from a cell centre to the nearest face of a cell k cells away.
inline double half_cells2(int k) {
  if (k == 0) return 0.0;
  const double a = 2.0 * std::abs(k) - 1.0;
  return a * a;
}

// First pass along one axis: the sites are the cells with f == 0; distances by two sweeps.
void nearest_along(const double* f, int n, std::ptrdiff_t stride, double* out) {
  int last = -1;
  for (int x = 0; x < n; ++x) {
    if (f[x * stride] == 0.0) last = x;
    out[x * stride] = last < 0 ? kInf : half_cells2(x - last);
  }
  last = -1;
  for (int x = n - 1; x >= 0; --x) {
    if (f[x * stride] == 0.0) last = x;
    if (last >= 0) out[x * stride] = std::min(out[x * stride], half_cells2(last - x));
  }
}

// Squared distances (in half cells) from every cell centre to the nearest site cell, in `a` or `b` (the one
// returned); both are scratch buffers of the grid's size.
const std::vector<double>& transform(const std::vector<bool>& site, int nx, int ny, int nz, std::vector<double>& a,
                                     std::vector<double>& b) {
  const std::size_t total = site.size();
  for (std::size_t i = 0; i < total; ++i) a[i] = site[i] ? 0.0 : kInf;
  std::vector<int> v, z;
  const std::ptrdiff_t sx = 1, sy = nx, sz = static_cast<std::ptrdiff_t>(nx) * ny;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j) nearest_along(&a[j * sy + k * sz], nx, sx, &b[j * sy + k * sz]);
  for (int k = 0; k < nz; ++k)
    for (int i = 0; i < nx; ++i) lower_envelope_1d(&b[i + k * sz], ny, sy, &a[i + k * sz], v, z);
  if (nz == 1) return a;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) lower_envelope_1d(&a[i + j * sy], nz, sz, &b[i + j * sy], v, z);
  return b;
}

}  // namespace

void lower_envelope_1d(const double* f, int n, std::ptrdiff_t stride, double* out, std::vector<int>& v,
                       std::vector<int>& z) {
  v.resize(n);
  z.resize(n + 1);
  auto value = [&](int q, int x) { return f[q * stride] + half_cells2(x - q); };
  // Smallest x in [lo, n) where site q (right of site p) is at least as good as p; n if nowhere. The test is
  // monotone in x; start from where the parabolas 4 k^2 would cross, walk a few cells, else bisect.
  auto separation = [&](int p, int q, int lo) {
    auto ok = [&](int x) { return value(q, x) <= value(p, x); };
    auto bisect = [&](int a, int b) {  // first ok in [a, b), b if none; ok(b) assumed true or b == n
      while (a < b) {
        const int mid = a + (b - a) / 2;
        if (ok(mid)) {
          b = mid;
        } else {
          a = mid + 1;
        }
      }
      return a;
    };
    const double fp = f[p * stride], fq = f[q * stride];
    const double est = ((fq + 4.0 * q * q) - (fp + 4.0 * p * p)) / (8.0 * (q - p)) + 0.5;
    int x = est <= lo ? lo : est >= n ? n : static_cast<int>(std::ceil(est));
    if (x < n && ok(x)) {
      for (int step = 0; x > lo && ok(x - 1); ++step) {
        if (step == 4) return bisect(lo, x);
        --x;
      }
      return x;
    }
    for (int step = 0; x < n && !ok(x); ++step) {
      if (step == 4) return bisect(x + 1, n);
      ++x;
    }
    return x;
  };
  int k = -1;
  for (int q = 0; q < n; ++q) {
    if (f[q * stride] == kInf) continue;
    int s = 0;
    while (k >= 0) {
      s = separation(v[k], q, z[k]);
      if (s <= z[k]) {
        --k;
      } else {
        break;
      }
    }
    ++k;
    v[k] = q;
    z[k] = k == 0 ? 0 : s;
  }
  if (k < 0) {
    for (int x = 0; x < n; ++x) out[x * stride] = kInf;
    return;
  }
  int j = 0;
  for (int x = 0; x < n; ++x) {
    while (j < k && z[j + 1] <= x) ++j;
    out[x * stride] = value(v[j], x);
  }
}

DistanceField::DistanceField(const Grid& grid, const std::vector<bool>& obstacle)
    : dim_(grid.dimension),
      px_(grid.nx + 2),
      py_(grid.ny + 2),
      pz_(grid.dimension == 3 ? grid.nz + 2 : 1),
      res_(grid.resolution),
      inv_res_(1.0 / grid.resolution) {
  const int off_z = dim_ == 3 ? 1 : 0;
  const std::size_t total = static_cast<std::size_t>(px_) * py_ * pz_;
  std::vector<bool> blocked(total, true);
  for (int k = 0; k < grid.nz; ++k)
    for (int j = 0; j < grid.ny; ++j)
      for (int i = 0; i < grid.nx; ++i)
        blocked[(i + 1) + static_cast<std::size_t>(px_) * ((j + 1) + static_cast<std::size_t>(py_) * (k + off_z))] =
            obstacle[grid.index(i, j, k)];
  std::vector<double> scratch_a(total), scratch_b(total);
  d_.resize(total);
  const std::vector<double>& out = transform(blocked, px_, py_, pz_, scratch_a, scratch_b);
  for (std::size_t i = 0; i < total; ++i)
    if (!blocked[i]) d_[i] = static_cast<float>(0.5 * res_ * std::sqrt(out[i]));
  blocked.flip();  // now true on free cells, the sites of the inside transform
  const std::vector<double>& in = transform(blocked, px_, py_, pz_, scratch_a, scratch_b);
  // An all-obstacle grid has no free site: inside distances are then unbounded; cap them at the padded extent.
  const double cap = 2.0 * (px_ + py_ + pz_);
  for (std::size_t i = 0; i < total; ++i)
    if (!blocked[i]) d_[i] = static_cast<float>(-0.5 * res_ * (std::isfinite(in[i]) ? std::sqrt(in[i]) : cap));
  lo_ = grid.origin - res_ * Eigen::Vector3d(0.5, 0.5, dim_ == 3 ? 0.5 : 0.0);
  const Bounds b = grid.bounds();
  box_min_ = b.min;
  box_max_ = b.max;
}

double DistanceField::at_cell(int i, int j, int k) const {
  const std::size_t idx = static_cast<std::size_t>(i + 1) +
                          static_cast<std::size_t>(px_) * ((j + 1) + static_cast<std::size_t>(py_) * (dim_ == 3 ? k + 1 : 0));
  return d_[idx];
}

double DistanceField::at(const Eigen::Vector3d& p) const {
  // Points beyond the grid: evaluate at the nearest point of the grid and move away from it.
  double outside2 = 0.0;
  Eigen::Vector3d q = p;
  for (int a = 0; a < dim_; ++a) {
    if (q[a] < box_min_[a]) {
      outside2 += (box_min_[a] - q[a]) * (box_min_[a] - q[a]);
      q[a] = box_min_[a];
    } else if (q[a] > box_max_[a]) {
      outside2 += (q[a] - box_max_[a]) * (q[a] - box_max_[a]);
      q[a] = box_max_[a];
    }
  }
  const double fx = (q.x() - lo_.x()) * inv_res_;
  const double fy = (q.y() - lo_.y()) * inv_res_;
  int ix = std::min(static_cast<int>(fx), px_ - 2);
  int iy = std::min(static_cast<int>(fy), py_ - 2);
  const double tx = fx - ix, ty = fy - iy;
  double value;
  if (dim_ == 2) {
    const float* r0 = &d_[static_cast<std::size_t>(iy) * px_ + ix];
    const float* r1 = r0 + px_;
    value = (1 - ty) * ((1 - tx) * r0[0] + tx * r0[1]) + ty * ((1 - tx) * r1[0] + tx * r1[1]);
  } else {
    const double fz = (q.z() - lo_.z()) * inv_res_;
    const int iz = std::min(static_cast<int>(fz), pz_ - 2);
    const double tz = fz - iz;
    const std::size_t plane = static_cast<std::size_t>(px_) * py_;
    const float* c0 = &d_[iz * plane + static_cast<std::size_t>(iy) * px_ + ix];
    const float* c1 = c0 + plane;
    const double v0 = (1 - ty) * ((1 - tx) * c0[0] + tx * c0[1]) + ty * ((1 - tx) * c0[px_] + tx * c0[px_ + 1]);
    const double v1 = (1 - ty) * ((1 - tx) * c1[0] + tx * c1[1]) + ty * ((1 - tx) * c1[px_] + tx * c1[px_ + 1]);
    value = (1 - tz) * v0 + tz * v1;
  }
  if (outside2 == 0.0) return value;
  const double away = std::sqrt(outside2);
  return std::min(value - away, -away);
}

}  // namespace herd::maps
