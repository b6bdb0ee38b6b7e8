#pragma once
// cfid's random streams: a SplitMix64-seeded 64-bit Mersenne Twister with cfid's own uniform and
// Gaussian transforms, so that every stream is a function of its seed alone, whatever the
// standard library (its distributions are implementation-defined).

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cmath>

namespace cfid::internal {

inline std::uint64_t SplitMix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// MT19937-64 (Matsumoto and Nishimura, 2000), the sequence of std::mt19937_64 for the same seed
/// (a test compares them), tempered a block at a time: Fill is a loop the compiler vectorises,
/// where the standard engine's per-call state check kept the Monte Carlo draws scalar.
class MersenneTwister64 {
 public:
  explicit MersenneTwister64(std::uint64_t seed) {
    state_[0] = seed;
    for (std::size_t i = 1; i < kSize; ++i) {
      state_[i] = 6364136223846793005ULL * (state_[i - 1] ^ (state_[i - 1] >> 62)) + i;
    }
  }

  std::uint64_t operator()() {
    if (next_ == kSize) Twist();
    return Temper(state_[next_++]);
  }

  /// The next `n` outputs, as n calls would give them.
  void Fill(std::uint64_t* out, std::size_t n) {
    while (n > 0) {
      if (next_ == kSize) Twist();
      const std::size_t take = std::min(n, kSize - next_);
      const std::uint64_t* from = state_ + next_;
      for (std::size_t k = 0; k < take; ++k) out[k] = Temper(from[k]);
      out += take;
      next_ += take;
      n -= take;
    }
  }

 private:
  static constexpr std::size_t kSize = 312;
  static constexpr std::size_t kShift = 156;
  static constexpr std::uint64_t kUpper = ~0ULL << 31;
  static constexpr std::uint64_t kLower = ~kUpper;

  static std::uint64_t Temper(std::uint64_t y) {
    y ^= (y >> 29) & 0x5555555555555555ULL;
    y ^= (y << 17) & 0x71d67fffeda60000ULL;
    y ^= (y << 37) & 0xfff7eee000000000ULL;
    return y ^ (y >> 43);
  }
  static std::uint64_t Mix(std::uint64_t far, std::uint64_t upper, std::uint64_t lower) {
    const std::uint64_t y = (upper & kUpper) | (lower & kLower);
    return far ^ (y >> 1) ^ ((0 - (y & 1)) & 0xb5026f5aa96619e9ULL);
  }
  void Twist() {
    std::size_t i = 0;
    for (; i < kSize - kShift; ++i) state_[i] = Mix(state_[i + kShift], state_[i], state_[i + 1]);
    for (; i < kSize - 1; ++i) state_[i] = Mix(state_[i + kShift - kSize], state_[i], state_[i + 1]);
    state_[kSize - 1] = Mix(state_[kShift - 1], state_[kSize - 1], state_[0]);
    next_ = 0;
  }

  std::uint64_t state_[kSize];
  std::size_t next_ = kSize;
};

/// The engine of one stream.
class RandomStream {
 public:
  explicit RandomStream(std::uint64_t seed) : engine_(SplitMix64(seed)) {}

  /// Uniform in (0, 1) from the engine's top 53 bits (never exactly 0 or 1).
  double Uniform() { return ToUniform(engine_()); }
  /// Uniform in (-1, 1).
  double UniformSymmetric() { return Uniform() * 2.0 - 1.0; }
  /// The next `n` values of UniformSymmetric, at once.
  void UniformSymmetric(double* out, std::size_t n) {
    constexpr std::size_t kChunk = 256;
    std::uint64_t bits[kChunk];
    for (std::size_t start = 0; start < n; start += kChunk) {
      const std::size_t m = std::min(kChunk, n - start);
      engine_.Fill(bits, m);
      for (std::size_t k = 0; k < m; ++k) out[start + k] = ToUniform(bits[k]) * 2.0 - 1.0;
    }
  }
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
  static double ToUniform(std::uint64_t bits) { return (static_cast<double>(bits >> 11) + 0.5) * 0x1.0p-53; }

  MersenneTwister64 engine_;
  double spare_ = 0;
  bool has_spare_ = false;
};

}  // namespace cfid::internal
