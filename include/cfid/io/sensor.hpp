#pragma once
/// @file
/// The sensor model file, `cfid-sensor/1` (SPEC §4; fields in docs/file-formats.md): where the
/// sensor sits relative to C and how wrong its readings can be.

#include <optional>
#include <string>

#include <Eigen/Core>

#include "cfid/model/error_box.hpp"
#include "cfid/model/wrench.hpp"

namespace cfid {

/// The `format` value of a sensor file (the field is optional; when present it must match).
inline constexpr const char* kSensorFormat = "cfid-sensor/1";

/// A force/torque sensor: its frame, its error bounds, its noise statistics and the weights of
/// the distance d_min (eq. 35).
struct SensorModel {
  /// `T`, sensor frame S to object frame C (eq. 3).
  SensorFrame frame;
  /// `δg_C`, from sensor-frame bounds through `|T_f|` or given directly in C (eqs. 8–11).
  ErrorBox box;
  /// `δg_S` when the bounds were given in the sensor frame (the Monte Carlo set then draws its
  /// errors there); absent when they were given in C.
  std::optional<Wrench> bounds_S;
  /// Sensor-frame standard deviations of Gaussian noise; absent means uniform within the bounds.
  std::optional<Wrench> sigma;
  /// `Q` of eq. 35, symmetric positive definite; `diag(1/δg_C²)` unless the file gives one.
  Eigen::Matrix<double, 6, 6> Q;
};

/// The covariance of the error `δg_C` in C, `Σ_C = T_f Σ_S T_f^T`: `Σ_S = diag(sigma²)` for
/// Gaussian noise, `diag(δg_S²) / 3` for noise uniform within sensor-frame bounds (the variance of
/// a uniform variable on [-b, b] is b²/3), and `diag(δg_C²) / 3` directly when the bounds were
/// given in C. Symmetric positive definite.
[[nodiscard]] Eigen::Matrix<double, 6, 6> NoiseCovariance(const SensorModel& sensor);

/// Reads and validates a sensor file.
/// @throws cfid::Error as `PATH: FIELD: problem` for a missing file, malformed JSON, an unknown
///   field, a rotation that is not orthonormal with det +1 (tolerance 1e-6), a non-finite value,
///   both or neither of `bounds` and `bounds_C`, a bound or sigma that is not positive, or a `Q`
///   that is not symmetric positive definite.
[[nodiscard]] SensorModel LoadSensorModel(const std::string& path);

}  // namespace cfid
