#include "maps/distance_field.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <utility>

namespace herd::maps {
namespace {

// Squared per-axis distance, in half cells, from a cell centre to the nearest face of a cell k cells away.
template <typename T>
inline T half_cells2(int k) {
  if (k == 0) return T(0);
  const T a = static_cast<T>(2 * std::abs(k) - 1);
  return a * a;
}

template <typename T>
constexpr T no_site() {
  return std::numeric_limits<T>::has_infinity ? std::numeric_limits<T>::infinity() : std::numeric_limits<T>::max();
}

// The lower envelope over a contiguous line (see lower_envelope_1d): out[x] = min_q f[q] + c(x - q). For q != x,
// c(x - q) = (2|x - q| - 1)^2 is the squared distance, in half cells, from the centre of x (at 2x) to the nearer
// face of cell q (at 2q - 1 or 2q + 1); the farther face only adds a larger term and q = x adds f[x] + 1 >= f[x].
// So out[x] = min(f[x], min over faces j (at 2j - 1) of F[j] + (2x - (2j - 1))^2) with F[j] = min(f[j - 1], f[j]):
// the classic lower envelope of parabolas (Felzenszwalb & Huttenlocher) over the n + 1 faces, whose
// intersections have a closed form.
template <typename T>
void envelope(const T* f, int n, T* out, std::vector<int>& v, std::vector<double>& z, std::vector<double>& face) {
  constexpr T kNone = no_site<T>();
  face.resize(n + 1);
  v.resize(n + 1);
  z.resize(n + 2);
  for (int j = 0; j <= n; ++j) {
    const T a = j > 0 ? f[j - 1] : kNone, b = j < n ? f[j] : kNone;
    face[j] = a == kNone && b == kNone ? -1.0 : static_cast<double>(std::min(a, b));
  }
  int k = -1;
  for (int q = 0; q <= n; ++q) {
    if (face[q] < 0.0) continue;
    const double pq = 2.0 * q - 1.0, vq = face[q] + pq * pq;
    double s = -std::numeric_limits<double>::infinity();
    while (k >= 0) {
      const double pp = 2.0 * v[k] - 1.0;
      s = (vq - (face[v[k]] + pp * pp)) / (2.0 * (pq - pp));
      if (s <= z[k]) {
        --k;
      } else {
        break;
      }
    }
    ++k;
    v[k] = q;
    z[k] = k == 0 ? -std::numeric_limits<double>::infinity() : s;
    z[k + 1] = std::numeric_limits<double>::infinity();
  }
  if (k < 0) {
    std::copy(f, f + n, out);
    return;
  }
  int j = 0;
  for (int x = 0; x < n; ++x) {
    const double at = 2.0 * x;
    while (z[j + 1] < at) ++j;
    const double d = at - (2.0 * v[j] - 1.0);
    const double value = face[v[j]] + d * d;
    out[x] = f[x] != kNone && static_cast<double>(f[x]) <= value ? f[x] : static_cast<T>(value);
  }
}

// Squared distances (in half cells) from every cell centre of the padded grid to the nearest cell where
// site[i] == want, into `a`. The strided passes gather each line into a contiguous buffer and write it back in
// place, which keeps the envelope in cache and needs no second grid-sized buffer.
template <typename T>
void transform(const std::uint8_t* site, std::uint8_t want, int nx, int ny, int nz, T* a) {
  constexpr T kNone = no_site<T>();
  const std::ptrdiff_t sy = nx, sz = static_cast<std::ptrdiff_t>(nx) * ny;
  // Along x: nearest site by two sweeps.
  for (std::ptrdiff_t row = 0; row < static_cast<std::ptrdiff_t>(ny) * nz; ++row) {
    const std::uint8_t* s = &site[row * nx];
    T* out = a + row * nx;
    int last = -1;
    for (int x = 0; x < nx; ++x) {
      if (s[x] == want) last = x;
      out[x] = last < 0 ? kNone : half_cells2<T>(x - last);
    }
    last = -1;
    for (int x = nx - 1; x >= 0; --x) {
      if (s[x] == want) last = x;
      if (last >= 0) out[x] = std::min(out[x], half_cells2<T>(last - x));
    }
  }
  // Lines along a strided axis are processed 16 neighbours at a time: each step along the axis then reads and
  // writes one contiguous run of 16 values (a cache line) instead of 16 scattered ones.
  constexpr int kBlock = 16;
  std::vector<T> block_in, block_out;
  std::vector<int> v;
  std::vector<double> z, face;
  auto pass = [&](int n, std::ptrdiff_t stride, int lines_a, std::ptrdiff_t step_a, int lines_b,
                  std::ptrdiff_t step_b) {
    block_in.resize(static_cast<std::size_t>(kBlock) * n);
    block_out.resize(static_cast<std::size_t>(kBlock) * n);
    for (int lb = 0; lb < lines_b; ++lb)
      for (int la0 = 0; la0 < lines_a; la0 += kBlock) {
        const int w = std::min(kBlock, lines_a - la0);
        T* base = a + la0 * step_a + lb * step_b;
        for (int x = 0; x < n; ++x) {
          const T* src = base + x * stride;
          for (int c = 0; c < w; ++c) block_in[static_cast<std::size_t>(c) * n + x] = src[c * step_a];
        }
        for (int c = 0; c < w; ++c)
          envelope(&block_in[static_cast<std::size_t>(c) * n], n, &block_out[static_cast<std::size_t>(c) * n], v, z,
                   face);
        for (int x = 0; x < n; ++x) {
          T* dst = base + x * stride;
          for (int c = 0; c < w; ++c) dst[c * step_a] = block_out[static_cast<std::size_t>(c) * n + x];
        }
      }
  };
  pass(ny, sy, nx, 1, nz, sz);  // along y
  if (nz > 1) pass(nz, sz, nx, 1, ny, sy);  // along z
}

// The outside part of the signed field (in metres) into d, computed in T: free cells get their distance, obstacle
// cells next to free space their (closed-form) depth, deeper obstacle cells NaN.
template <typename T>
void outside_field(const std::uint8_t* blocked, std::size_t total, int px, int py, int pz, double res, float* d) {
  BigBuffer<T> sq(total);
  transform<T>(blocked, 1, px, py, pz, sq.data());
  for (std::size_t i = 0; i < total; ++i)
    if (!blocked[i]) d[i] = static_cast<float>(0.5 * res * std::sqrt(static_cast<double>(sq[i])));
  // An obstacle cell whose nearest free cell touches it: depth = half a cell along each axis it is offset by
  // (the nearest free cell shares the most axes, so a face neighbour wins over an edge or corner one).
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::ptrdiff_t sy = px, sz = static_cast<std::ptrdiff_t>(px) * py;
  const int kz = pz > 1 ? 1 : 0;
  for (int k = 0; k < pz; ++k)
    for (int j = 0; j < py; ++j)
      for (int i = 0; i < px; ++i) {
        const std::ptrdiff_t c = i + j * sy + k * sz;
        if (!blocked[c]) continue;
        int best = 4;  // axes of offset to the nearest touching free cell (4 = none)
        for (int dk = -kz; dk <= kz; ++dk)
          for (int dj = -1; dj <= 1; ++dj)
            for (int di = -1; di <= 1; ++di) {
              const int x = i + di, y = j + dj, z = k + dk;
              if (x < 0 || y < 0 || z < 0 || x >= px || y >= py || z >= pz) continue;
              const int axes = (di != 0) + (dj != 0) + (dk != 0);
              if (axes > 0 && axes < best && !blocked[x + y * sy + z * sz]) best = axes;
            }
        d[c] = best < 4 ? static_cast<float>(-0.5 * res * std::sqrt(static_cast<double>(best))) : nan;
      }
}

// Depth of every obstacle cell (in metres, negative) into deep, computed in T.
template <typename T>
void inside_field(const std::uint8_t* blocked, std::size_t total, int px, int py, int pz, double res, float* deep) {
  BigBuffer<T> sq(total);
  transform<T>(blocked, 0, px, py, pz, sq.data());
  // An all-obstacle grid has no free site: inside distances are then unbounded; cap them at the padded extent.
  const double cap = 2.0 * (px + py + pz);
  for (std::size_t i = 0; i < total; ++i)
    if (blocked[i])
      deep[i] = static_cast<float>(-0.5 * res * (sq[i] != no_site<T>() ? std::sqrt(static_cast<double>(sq[i])) : cap));
}

bool fits_u32(int px, int py, int pz) {
  // Squared half-cell distances are integers: exact in 32 bits while 4 (px^2 + py^2 + pz^2) fits.
  return 4.0 * (double(px) * px + double(py) * py + double(pz) * pz) < 4.0e9;
}

}  // namespace

void lower_envelope_1d(const double* f, int n, std::ptrdiff_t stride, double* out, std::vector<int>& v,
                       std::vector<int>& z) {
  (void)z;
  std::vector<double> in(n), res(n), zz, face;
  for (int x = 0; x < n; ++x) in[x] = f[x * stride];
  envelope(in.data(), n, res.data(), v, zz, face);
  for (int x = 0; x < n; ++x) out[x * stride] = res[x];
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
  blocked_.allocate(total);
  std::uint8_t* blocked = blocked_.data();
  std::fill(blocked, blocked + total, std::uint8_t{1});
  for (int k = 0; k < grid.nz; ++k)
    for (int j = 0; j < grid.ny; ++j) {
      std::uint8_t* row = &blocked[1 + static_cast<std::size_t>(px_) * ((j + 1) + static_cast<std::size_t>(py_) * (k + off_z))];
      const std::size_t src = grid.index(0, j, k);
      for (int i = 0; i < grid.nx; ++i) row[i] = obstacle[src + i] ? 1 : 0;
    }
  d_.allocate(total);
  if (fits_u32(px_, py_, pz_)) {
    outside_field<std::uint32_t>(blocked, total, px_, py_, pz_, res_, d_.data());
  } else {
    outside_field<double>(blocked, total, px_, py_, pz_, res_, d_.data());
  }
  lo_ = grid.origin - res_ * Eigen::Vector3d(0.5, 0.5, dim_ == 3 ? 0.5 : 0.0);
  const Bounds b = grid.bounds();
  box_min_ = b.min;
  box_max_ = b.max;
}

const float* DistanceField::make_inside() const {
  std::call_once(inside_once_, [this] {
    const std::size_t total = blocked_.size();
    full_.allocate(total);
    if (fits_u32(px_, py_, pz_)) {
      inside_field<std::uint32_t>(blocked_.data(), total, px_, py_, pz_, res_, full_.data());
    } else {
      inside_field<double>(blocked_.data(), total, px_, py_, pz_, res_, full_.data());
    }
    for (std::size_t i = 0; i < total; ++i)
      if (!std::isnan(d_[i])) full_[i] = d_[i];
    values_.store(full_.data(), std::memory_order_release);
  });
  return values_.load(std::memory_order_acquire);
}

double DistanceField::at_cell(int i, int j, int k) const {
  const std::size_t idx = static_cast<std::size_t>(i + 1) +
                          static_cast<std::size_t>(px_) * ((j + 1) + static_cast<std::size_t>(py_) * (dim_ == 3 ? k + 1 : 0));
  const float v = d_[idx];
  return std::isnan(v) ? make_inside()[idx] : v;
}

// Bi/trilinear interpolation of the values d at q (inside the grid's box).
double DistanceField::interpolate(const float* d, const Eigen::Vector3d& q) const {
  const double fx = (q.x() - lo_.x()) * inv_res_;
  const double fy = (q.y() - lo_.y()) * inv_res_;
  const int ix = std::min(static_cast<int>(fx), px_ - 2);
  const int iy = std::min(static_cast<int>(fy), py_ - 2);
  const double tx = fx - ix, ty = fy - iy;
  const std::size_t row = static_cast<std::size_t>(px_);
  if (dim_ == 2) {
    const float* r0 = d + static_cast<std::size_t>(iy) * row + ix;
    const float* r1 = r0 + row;
    return (1 - ty) * ((1 - tx) * r0[0] + tx * r0[1]) + ty * ((1 - tx) * r1[0] + tx * r1[1]);
  }
  const double fz = (q.z() - lo_.z()) * inv_res_;
  const int iz = std::min(static_cast<int>(fz), pz_ - 2);
  const double tz = fz - iz;
  const std::size_t plane = row * py_;
  const float* a = d + iz * plane + static_cast<std::size_t>(iy) * row + ix;
  const float* b = a + plane;
  const double v0 = (1 - ty) * ((1 - tx) * a[0] + tx * a[1]) + ty * ((1 - tx) * a[row] + tx * a[row + 1]);
  const double v1 = (1 - ty) * ((1 - tx) * b[0] + tx * b[1]) + ty * ((1 - tx) * b[row] + tx * b[row + 1]);
  return (1 - tz) * v0 + tz * v1;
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
  const float* full = values_.load(std::memory_order_acquire);
  double value = interpolate(full ? full : d_.data(), q);
  if (std::isnan(value)) value = interpolate(make_inside(), q);  // the stencil reaches deep inside an obstacle
  if (outside2 == 0.0) return value;
  const double away = std::sqrt(outside2);
  return std::min(value - away, -away);
}

}  // namespace herd::maps
