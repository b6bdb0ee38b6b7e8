#include "sensor_error.hpp"

namespace cfid::internal {

Wrench DrawSensorError(const SensorModel& sensor, const ForceTransform& T_f, RandomStream& random) {
  Wrench error;
  if (sensor.sigma.has_value()) {
    for (int i = 0; i < 6; ++i) error[i] = (*sensor.sigma)[i] * random.Gaussian();
    return T_f * error;
  }
  if (sensor.bounds_S.has_value()) {
    for (int i = 0; i < 6; ++i) error[i] = (*sensor.bounds_S)[i] * random.UniformSymmetric();
    return T_f * error;
  }
  for (int i = 0; i < 6; ++i) error[i] = sensor.box.half_widths()[i] * random.UniformSymmetric();
  return error;
}

}  // namespace cfid::internal
