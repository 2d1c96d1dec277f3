// A small, portable, seedable random generator (xoshiro256**), identical on every platform and library,
// so that the same scenario and seed give byte-identical results.
#pragma once

#include <cmath>
#include <cstdint>

namespace herd::control {

class Rng {
 public:
  explicit Rng(std::uint64_t seed = 1) { reseed(seed); }

  //! Seeds the four words from splitmix64(seed).
  void reseed(std::uint64_t seed) {
    for (auto& w : s_) {
      seed += 0x9e3779b97f4a7c15ULL;
      std::uint64_t z = seed;
      z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
      z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
      w = z ^ (z >> 31);
    }
  }

  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  //! Uniform on [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  //! Uniform on [a, b).
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  //! Standard normal (Box-Muller, no cached pair so the stream stays simple).
  double gaussian() {
    double u1 = uniform();
    if (u1 < 1e-300) u1 = 1e-300;
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }

  //! A generator for sub-stream `index` of `seed` (trial i of a batch, herder j, ...), independent of order.
  static Rng substream(std::uint64_t seed, std::uint64_t index) {
    Rng r(seed ^ (0xd1b54a32d192ed03ULL * (index + 1)));
    r.next();
    return r;
  }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4]{};
};

}  // namespace herd::control
