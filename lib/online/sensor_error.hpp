#pragma once
// One draw of a sensor's error, shared by the Monte Carlo set (eq. 40) and the simulator, so that
// both use the same error statistics.

#include "cfid/io/sensor.hpp"
#include "cfid/model/wrench.hpp"
#include "common/random.hpp"

namespace cfid::internal {

/// An error `δg_C` in frame C: Gaussian with the sensor-frame `sigma` when the model has it,
/// else uniform within the sensor-frame bounds, both mapped by `T_f`; uniform within the C box
/// when the bounds were given in C.
Wrench DrawSensorError(const SensorModel& sensor, const ForceTransform& T_f, RandomStream& random);

/// `count` such errors into `errors` (6 x count, column-major: error k at errors + 6 k), the
/// values of as many calls of DrawSensorError, with the uniforms drawn in bulk.
void DrawSensorErrors(const SensorModel& sensor, const ForceTransform& T_f, RandomStream& random,
                      double* errors, Eigen::Index count);

}  // namespace cfid::internal
