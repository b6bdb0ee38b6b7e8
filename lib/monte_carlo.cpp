#include "cfid/monte_carlo.hpp"

#include <cmath>
#include <random>

#include "cfid/error.hpp"

namespace cfid {
namespace {

std::uint64_t SplitMix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// Uniform in (-1, 1) from the engine's top 53 bits (never exactly ±1).
double UniformSymmetric(std::mt19937_64& engine) {
  return ((static_cast<double>(engine() >> 11) + 0.5) * 0x1.0p-53) * 2.0 - 1.0;
}

// Standard normal pairs by the Marsaglia polar method.
class Gaussian {
 public:
  double operator()(std::mt19937_64& engine) {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u, v, s;
    do {
      u = UniformSymmetric(engine);
      v = UniformSymmetric(engine);
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double factor = std::sqrt(-2.0 * std::log(s) / s);
    spare_ = v * factor;
    has_spare_ = true;
    return u * factor;
  }

 private:
  double spare_ = 0;
  bool has_spare_ = false;
};

}  // namespace

std::uint64_t ReadingSeed(std::uint64_t seed, std::uint64_t index) {
  return SplitMix64(SplitMix64(seed) ^ index);
}

void MonteCarloSet::Draw(const SensorModel& sensor, const Wrench& g_hat_S, Eigen::Index count,
                         std::uint64_t seed) {
  CFID_THROW_UNLESS(count > 0 && count <= samples_.rows(),
                    "Monte Carlo sample count must be in [1, " + std::to_string(samples_.rows()) +
                        "] (got " + std::to_string(count) + ")");
  size_ = count;
  std::mt19937_64 engine(SplitMix64(seed));
  const ForceTransform T_f = sensor.frame.force_transform();
  const Wrench g_hat_C = sensor.frame.ToC(g_hat_S);
  Gaussian gaussian;
  for (Eigen::Index k = 0; k < count; ++k) {
    Wrench error_C;
    if (sensor.sigma.has_value()) {
      Wrench error_S;
      for (int i = 0; i < 6; ++i) error_S[i] = (*sensor.sigma)[i] * gaussian(engine);
      error_C = T_f * error_S;
    } else if (sensor.bounds_S.has_value()) {
      Wrench error_S;
      for (int i = 0; i < 6; ++i) error_S[i] = (*sensor.bounds_S)[i] * UniformSymmetric(engine);
      error_C = T_f * error_S;
    } else {
      for (int i = 0; i < 6; ++i) error_C[i] = sensor.box.half_widths()[i] * UniformSymmetric(engine);
    }
    samples_.row(k) = (g_hat_C + error_C).transpose();
  }
}

}  // namespace cfid
