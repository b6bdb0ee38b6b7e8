#pragma once
// cfid's random streams: a SplitMix64-seeded 64-bit Mersenne Twister with cfid's own uniform and
// Gaussian transforms, so that every stream is a function of its seed alone, whatever the
// standard library (its distributions are implementation-defined).

#include <cstdint>
#include <cmath>
#include <random>

namespace cfid::internal {

inline std::uint64_t SplitMix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// The engine of one stream.
class RandomStream {
 public:
  explicit RandomStream(std::uint64_t seed) : engine_(SplitMix64(seed)) {}

  /// Uniform in (0, 1) from the engine's top 53 bits (never exactly 0 or 1).
  double Uniform() { return (static_cast<double>(engine_() >> 11) + 0.5) * 0x1.0p-53; }
  /// Uniform in (-1, 1).
  double UniformSymmetric() { return Uniform() * 2.0 - 1.0; }
  /// Uniform in (lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  /// Uniform in {0, ..., n - 1}, n >= 1.
  std::size_t Index(std::size_t n) {
    const std::size_t k = static_cast<std::size_t>(Uniform() * static_cast<double>(n));
    return k < n ? k : n - 1;
  }
  /// Standard normal, in pairs by the Marsaglia polar method.
  double Gaussian() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u, v, s;
    do {
      u = UniformSymmetric();
      v = UniformSymmetric();
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double factor = std::sqrt(-2.0 * std::log(s) / s);
    spare_ = v * factor;
    has_spare_ = true;
    return u * factor;
  }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0;
  bool has_spare_ = false;
};

}  // namespace cfid::internal
