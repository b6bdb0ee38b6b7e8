#pragma once
/// @file
/// The Monte Carlo set F of possible actual wrenches around a reading (paper section 5.2, eq. 40).

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "cfid/io/sensor.hpp"
#include "cfid/model/wrench.hpp"

namespace cfid {

/// `F = { ĝ_C + δg_C }`, N samples in frame C, stored as structure of arrays (one contiguous
/// array per wrench component) so that face-form rows can be applied to many samples at once.
/// The storage is sized once; Draw reuses it.
class MonteCarloSet {
 public:
  MonteCarloSet() = default;
  /// Preallocates for `capacity` samples.
  explicit MonteCarloSet(Eigen::Index capacity) : samples_(capacity, 6), single_samples_(capacity, 6) {}

  /// Draws `count` samples around the sensor-frame reading `g_hat_S` from the sensor's error
  /// statistics: errors `δg_S` in the sensor frame, uniform within `bounds` (or Gaussian with
  /// `sigma` when the model has it), mapped to C with `T_f`; when the bounds were given in C, the
  /// errors are drawn uniform within the C box directly. The stream is a function of `seed`
  /// alone (a SplitMix64-seeded 64-bit Mersenne Twister with cfid's own uniform and Gaussian
  /// transforms, so results do not depend on the standard library).
  /// @throws cfid::Error if `count` exceeds the capacity or is not positive.
  void Draw(const SensorModel& sensor, const Wrench& g_hat_S, Eigen::Index count,
            std::uint64_t seed);

  /// A set holding the given wrenches in C, one per column (for benchmarks and tests that need
  /// chosen samples rather than drawn ones).
  [[nodiscard]] static MonteCarloSet FromSamples(const Eigen::Matrix<double, 6, Eigen::Dynamic>& samples_C);

  [[nodiscard]] Eigen::Index size() const { return size_; }
  /// Component `i` (0..5) of every sample, contiguous.
  [[nodiscard]] const double* component(int i) const { return samples_.col(i).data(); }
  /// Component `i` of every sample rounded to single precision (to nearest), contiguous: the
  /// batched kernel's first pass, whose rounding it bounds.
  [[nodiscard]] const float* single_component(int i) const { return single_samples_.col(i).data(); }
  /// Sample `k` as a wrench.
  [[nodiscard]] Wrench sample(Eigen::Index k) const { return samples_.row(k).transpose(); }
  /// The samples' bounding box: per component the smallest and the largest value (meaningful
  /// only when finite()).
  [[nodiscard]] const Wrench& lower() const { return lower_; }
  [[nodiscard]] const Wrench& upper() const { return upper_; }
  /// Whether every sample is finite.
  [[nodiscard]] bool finite() const { return finite_; }

 private:
  // The bounding box, finite() and the single-precision copy, after the samples changed.
  void UpdateBounds();

  Eigen::Matrix<double, Eigen::Dynamic, 6> samples_;  // column-major: one column per component
  Eigen::Matrix<float, Eigen::Dynamic, 6> single_samples_;
  Eigen::Index size_ = 0;
  Wrench lower_ = Wrench::Zero();
  Wrench upper_ = Wrench::Zero();
  bool finite_ = true;
};

/// The seed of reading `index` in a stream seeded with `seed`: readings get independent,
/// reproducible streams whatever order (or thread) they are processed in.
[[nodiscard]] std::uint64_t ReadingSeed(std::uint64_t seed, std::uint64_t index);

}  // namespace cfid
