#include "online/sensor_error.hpp"

namespace cfid::internal {

Wrench DrawSensorError(const SensorModel& sensor, const ForceTransform& T_f, RandomStream& random) {
  Wrench error;
  DrawSensorErrors(sensor, T_f, random, error.data(), 1);
  return error;
}

void DrawSensorErrors(const SensorModel& sensor, const ForceTransform& T_f, RandomStream& random,
                      double* errors, Eigen::Index count) {
  Eigen::Map<Eigen::Matrix<double, 6, Eigen::Dynamic>> out(errors, 6, count);
  if (sensor.sigma.has_value()) {
    for (Eigen::Index k = 0; k < count; ++k) {
      Wrench error;
      for (int i = 0; i < 6; ++i) error[i] = (*sensor.sigma)[i] * random.Gaussian();
      out.col(k) = T_f * error;
    }
    return;
  }
  // Error k's component i is the (6 k + i)-th uniform of the stream, scaled to its bound.
  random.UniformSymmetric(errors, static_cast<std::size_t>(6 * count));
  const Wrench& bounds = sensor.bounds_S.has_value() ? *sensor.bounds_S : sensor.box.half_widths();
  for (Eigen::Index k = 0; k < count; ++k) {
    const Wrench error = bounds.cwiseProduct(out.col(k));
    if (sensor.bounds_S.has_value()) {
      out.col(k) = T_f * error;
    } else {
      out.col(k) = error;
    }
  }
}

}  // namespace cfid::internal
