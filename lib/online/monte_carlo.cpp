#include "cfid/online/monte_carlo.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "cfid/common/error.hpp"
#include "common/random.hpp"
#include "online/sensor_error.hpp"
#include "online/vector_lanes.hpp"

namespace cfid {

std::uint64_t ReadingSeed(std::uint64_t seed, std::uint64_t index) {
  return internal::SplitMix64(internal::SplitMix64(seed) ^ index);
}

void MonteCarloSet::Draw(const SensorModel& sensor, const Wrench& g_hat_S, Eigen::Index count,
                         std::uint64_t seed) {
  CFID_THROW_UNLESS(count > 0 && count <= samples_.rows(),
                    "Monte Carlo sample count must be in [1, " + std::to_string(samples_.rows()) +
                        "] (got " + std::to_string(count) + ")");
  size_ = count;
  internal::RandomStream random(seed);
  const ForceTransform T_f = sensor.frame.force_transform();
  const Wrench g_hat_C = sensor.frame.ToC(g_hat_S);
  // In chunks: the errors in bulk, then added to the reading, component by component.
  constexpr Eigen::Index kChunk = 256;
  Eigen::Matrix<double, 6, kChunk> errors;
  for (Eigen::Index start = 0; start < count; start += kChunk) {
    const Eigen::Index m = std::min(kChunk, count - start);
    internal::DrawSensorErrors(sensor, T_f, random, errors.data(), m);
    for (int i = 0; i < 6; ++i) {
      for (Eigen::Index k = 0; k < m; ++k) samples_(start + k, i) = g_hat_C[i] + errors(i, k);
    }
  }
  UpdateBounds();
}

void MonteCarloSet::UpdateBounds() {
  using internal::kLanes;
  using internal::Lanes;
  using internal::Load;
  if (size_ == 0) return;
  // One pass per component, kLanes samples at a time (Eigen's reductions took three, scalar).
  // 0 x v is NaN exactly for a non-finite v, and NaN stays NaN through the sum.
  Lanes poison = {};
  for (int i = 0; i < 6; ++i) {
    const double* v = samples_.col(i).data();
    double lower = v[0], upper = v[0];
    Eigen::Index k = 0;
    if (size_ >= kLanes) {
      Lanes low, high;
      Load(v, low);
      high = low;
      for (; k + kLanes <= size_; k += kLanes) {
        Lanes x;
        Load(v + k, x);
        low = x < low ? x : low;
        high = x > high ? x : high;
        poison += 0.0 * x;
      }
      for (int l = 0; l < kLanes; ++l) {
        lower = std::min(lower, low[l]);
        upper = std::max(upper, high[l]);
      }
    }
    for (; k < size_; ++k) {
      lower = std::min(lower, v[k]);
      upper = std::max(upper, v[k]);
      poison[0] += 0.0 * v[k];
    }
    lower_[i] = lower;
    upper_[i] = upper;
    // Clamped: a double beyond float's range has no conversion (NaN stays NaN).
    using Singles = float __attribute__((vector_size(kLanes * sizeof(float))));
    constexpr double kLargest = std::numeric_limits<float>::max();
    const Lanes smallest_lanes = Lanes{} - kLargest, largest_lanes = Lanes{} + kLargest;
    float* single = single_samples_.col(i).data();
    for (k = 0; k + kLanes <= size_; k += kLanes) {
      Lanes x;
      Load(v + k, x);
      x = x < smallest_lanes ? smallest_lanes : x;
      x = x > largest_lanes ? largest_lanes : x;
      const Singles rounded = __builtin_convertvector(x, Singles);
      std::memcpy(single + k, &rounded, sizeof rounded);
    }
    for (; k < size_; ++k) single[k] = static_cast<float>(std::min(std::max(v[k], -kLargest), kLargest));
  }
  double sum = 0;
  for (int l = 0; l < kLanes; ++l) sum += poison[l];
  finite_ = sum == 0;
}

MonteCarloSet MonteCarloSet::FromSamples(const Eigen::Matrix<double, 6, Eigen::Dynamic>& samples_C) {
  MonteCarloSet set(samples_C.cols());
  set.samples_ = samples_C.transpose();
  set.size_ = samples_C.cols();
  set.UpdateBounds();
  return set;
}

}  // namespace cfid
