#include "herd/control/speed_map.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <sstream>
#include <tuple>

#include "herd/control/formation.h"

namespace herd::control {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr int kTableIntervals = 1024;

// Speed maps already built, by their parameters (exact values): building one scans the branch (about 25,000
// evaluations), which was 80 % of a mission's set-up (Python's Env.reset builds one per episode). A copy is the
// same map, bit for bit. Bounded: cleared when full.
using SpeedMapKey = std::tuple<int, int, double, double, double, int>;
std::mutex& speed_map_mutex() {
  static std::mutex m;
  return m;
}
std::map<SpeedMapKey, SpeedMap>& speed_map_cache() {
  static auto* cache = new std::map<SpeedMapKey, SpeedMap>();  // never destroyed: maps may be built at exit
  return *cache;
}
}  // namespace

double spread_coefficient(int j, int m) { return (2.0 * j - m - 1.0) / (2.0 * m - 2.0); }

SpeedMap::SpeedMap(int dimension, int herders, double radius, double repulsion_gain, SpeedBranch branch,
                   double spread_beta)
    : dim_(dimension), m_(herders), r_(radius), gain_(repulsion_gain), beta_(dimension == 3 ? spread_beta : 0.0) {
  std::ostringstream err;
  if (dim_ != 2 && dim_ != 3) {
    err << "must be 2 or 3, got " << dim_;
    throw ConfigError("dimension", err.str());
  }
  if (!(std::isfinite(r_) && r_ > 0.0)) {
    err << "must be a finite number > 0, got " << r_;
    throw ConfigError("controller.radius", err.str());
  }
  if (!(std::isfinite(gain_) && gain_ > 0.0)) {
    err << "must be a finite number > 0, got " << gain_;
    throw ConfigError("herd.repulsion_gain", err.str());
  }
  const int m_min = dim_ == 2 ? 2 : 4;
  if (m_ < m_min || m_ > 1000) {
    err << "must be in [" << m_min << ", 1000] in " << dim_ << "-D, got " << m_;
    if (dim_ == 3 && m_ == 3)
      err << " (with Delta_beta = pi the m = 3 speed map is constant, ERRATA row 12)";
    throw ConfigError("herders.count", err.str());
  }
  if (dim_ == 3 && !(std::isfinite(beta_) && beta_ > 0.0 && beta_ <= 2.0 * kPi)) {
    err << "must be in (0, 2 pi], got " << beta_;
    throw ConfigError("controller.spread_beta", err.str());
  }
  const SpeedMapKey key{dim_, m_, r_, gain_, beta_, static_cast<int>(branch)};
  {
    const std::lock_guard<std::mutex> lock(speed_map_mutex());
    const auto it = speed_map_cache().find(key);
    if (it != speed_map_cache().end()) {
      *this = it->second;
      return;
    }
  }
  scale_ = gain_ / (r_ * r_);
  weight_.resize(m_);
  for (int j = 1; j <= m_; ++j) weight_[j - 1] = std::cos(beta_ * spread_coefficient(j, m_));

  // Monotone branch: eq. 9 is one-to-one on [0, 2 pi] (ERRATA row 3; wider spreads overlap the herders).
  // Eq. 22 is decreasing from 0 to its first stationary point (ERRATA row 12), found by scan + bisection.
  double full_end = 0.0;
  {
    const double cap = 12.0 * kPi, step = kPi / 2000.0;
    double a = 1e-6, v, dv;
    speed_and_derivative(a, &v, &dv);
    const double tol = 1e-12 * scale_ * m_;
    if (dv < -tol) {
      double b = a;
      while (b < cap) {
        const double next = std::min(cap, b + step);
        speed_and_derivative(next, &v, &dv);
        if (dv >= 0.0) {
          double lo = b, hi = next;
          for (int it = 0; it < 200 && hi - lo > 1e-15 * hi; ++it) {
            const double mid = 0.5 * (lo + hi);
            speed_and_derivative(mid, &v, &dv);
            (dv < 0.0 ? lo : hi) = mid;
          }
          b = lo;
          break;
        }
        b = next;
      }
      full_end = b;
    }
  }
  if (dim_ == 2) {
    end_ = std::min(2.0 * kPi, full_end > 0.0 ? full_end : 2.0 * kPi);
  } else {
    end_ = branch == SpeedBranch::kPaper ? std::min(3.0 * kPi, full_end) : full_end;
  }
  v_max_ = speed(0.0);
  v_min_ = end_ > 0.0 ? speed(end_) : v_max_;
  if (!(end_ > 1e-3) || !(v_max_ - v_min_ > 1e-9 * std::abs(v_max_))) {
    err << "the speed map for m = " << m_ << " in " << dim_ << "-D with Delta_beta = " << beta_
        << " is not strictly monotone (no usable spread)";
    if (dim_ == 3 && m_ == 3) err << "; m = 3 gives a constant speed (ERRATA row 12), use m >= 4";
    throw ConfigError("herders.count", err.str());
  }
  h_ = end_ / kTableIntervals;
  auto tab = std::make_shared<std::vector<double>>(kTableIntervals + 1);
  for (int i = 0; i <= kTableIntervals; ++i) (*tab)[i] = speed(i * h_);
  tab->back() = v_min_;
  tab_v_ = std::move(tab);
  const std::lock_guard<std::mutex> lock(speed_map_mutex());
  if (speed_map_cache().size() >= 256) speed_map_cache().clear();
  speed_map_cache().emplace(key, *this);
}

void SpeedMap::speed_and_derivative(double spread, double* v, double* dv) const {
  // z_j = exp(i spread c_j) by the recurrence z_{j+1} = z_j w, c_j equally spaced by 1/(m-1).
  const double c0 = -0.5, dc = 1.0 / (m_ - 1);
  double zr = std::cos(spread * c0), zi = std::sin(spread * c0);
  const double wr = std::cos(spread * dc), wi = std::sin(spread * dc);
  double sv = 0.0, sd = 0.0;
  for (int j = 0; j < m_; ++j) {
    const double c = c0 + j * dc;
    sv += weight_[j] * zr;
    sd -= weight_[j] * c * zi;
    const double nr = zr * wr - zi * wi;
    zi = zr * wi + zi * wr;
    zr = nr;
  }
  *v = scale_ * sv;
  *dv = scale_ * sd;
}

double SpeedMap::speed(double spread) const {
  double v, dv;
  speed_and_derivative(spread, &v, &dv);
  return v;
}

double SpeedMap::derivative(double spread) const {
  double v, dv;
  speed_and_derivative(spread, &v, &dv);
  return dv;
}

double SpeedMap::spread(double v) const {
  if (!(v < v_max_)) return 0.0;  // also maps NaN to 0 (no motion demanded beyond the maximum)
  if (v <= v_min_) return end_;
  // tab_v_ is strictly decreasing: find i with tab_v_[i] >= v > tab_v_[i+1].
  const std::vector<double>& tab = *tab_v_;
  const auto it = std::upper_bound(tab.begin(), tab.end(), v, [](double a, double b) { return a > b; });
  const int i = std::clamp(static_cast<int>(it - tab.begin()) - 1, 0, kTableIntervals - 1);
  double lo = i * h_, hi = (i + 1) * h_;
  const double vlo = tab[i], vhi = tab[i + 1];
  double x = lo + (hi - lo) * (vlo - v) / (vlo - vhi);
  // Safeguarded Newton on f(x) = v(x) - v, f decreasing on [lo, hi].
  for (int iter = 0; iter < 30; ++iter) {
    double fx, dfx;
    speed_and_derivative(x, &fx, &dfx);
    fx -= v;
    if (fx == 0.0) break;
    if (fx > 0.0) lo = x; else hi = x;
    double next = dfx < 0.0 ? x - fx / dfx : 0.5 * (lo + hi);
    if (!(next >= lo && next <= hi)) next = 0.5 * (lo + hi);
    const double step = std::abs(next - x);
    x = next;
    if (step <= 1e-15 * std::max(1.0, x)) break;
  }
  return x;
}

FormationSizing size_formation(int dimension, int herders, double radius, double gain, std::optional<double> speed,
                               SpeedBranch branch, double spread_beta) {
  const SpeedMap map(dimension, herders, radius, gain, branch, spread_beta);
  double v = map.max_speed();
  if (speed) {
    v = *speed;
    if (!std::isfinite(v) || v > map.max_speed() || v < map.min_speed()) {
      std::ostringstream os;
      os << "must be within the speed range [" << map.min_speed() << ", " << map.max_speed() << "] m/s of m = "
         << herders << " herders at r = " << radius << " m, got " << *speed;
      throw ConfigError("speed", os.str());
    }
  }
  FormationSizing f;
  f.dimension = dimension;
  f.herders = herders;
  f.radius = radius;
  f.gain = gain;
  f.min_speed = map.min_speed();
  f.max_speed = map.max_speed();
  f.spread = map.spread(v);
  f.speed = map.speed(f.spread);
  f.branch_end = map.branch_end();
  f.spread_beta = map.spread_beta();
  formation_offsets(herders, radius, f.spread, dimension == 3 ? map.spread_beta() : 0.0, &f.offsets);
  return f;
}

}  // namespace herd::control
