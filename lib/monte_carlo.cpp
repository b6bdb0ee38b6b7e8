#include "cfid/monte_carlo.hpp"

#include <cmath>

#include "cfid/error.hpp"
#include "random.hpp"
#include "sensor_error.hpp"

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
  for (Eigen::Index k = 0; k < count; ++k) {
    samples_.row(k) = (g_hat_C + internal::DrawSensorError(sensor, T_f, random)).transpose();
  }
  UpdateBounds();
}

void MonteCarloSet::UpdateBounds() {
  if (size_ == 0) return;
  const auto samples = samples_.topRows(size_);
  finite_ = samples.allFinite();
  lower_ = samples.colwise().minCoeff().transpose();
  upper_ = samples.colwise().maxCoeff().transpose();
}

MonteCarloSet MonteCarloSet::FromSamples(const Eigen::Matrix<double, 6, Eigen::Dynamic>& samples_C) {
  MonteCarloSet set(samples_C.cols());
  set.samples_ = samples_C.transpose();
  set.size_ = samples_C.cols();
  set.UpdateBounds();
  return set;
}

}  // namespace cfid
