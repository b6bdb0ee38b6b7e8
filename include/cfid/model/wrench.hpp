#pragma once
/// @file
/// Wrenches and the sensor-to-C frame change (paper section 3, eqs. 3–7).

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products

namespace cfid {

/// A 6-D generalised force `[fx, fy, fz, mx, my, mz]`: force first, then moment about the frame's
/// origin, in the user's units (moments are force x length in the length unit of the points).
using Wrench = Eigen::Matrix<double, 6, 1>;
/// A point or direction in frame C (or S).
using Vector3 = Eigen::Vector3d;
using Matrix3 = Eigen::Matrix3d;
/// The 6x6 force transform `T_f` (eq. 4).
using ForceTransform = Eigen::Matrix<double, 6, 6>;

/// The rigid transform `T = [R P; 0 1]` from the sensor frame S to the object frame C (eq. 3):
/// a point maps as `v_C = R v_S + P`. C sits at the object's centre of gravity with its axes
/// aligned with the world frame.
///
/// Invariant: `R` is a rotation (orthonormal, det +1); the constructor checks it to `tolerance`.
class SensorFrame {
 public:
  /// The identity: S and C coincide.
  SensorFrame();
  /// @throws cfid::Error if `rotation` is not orthonormal with determinant +1 within
  ///   `tolerance` (max-norm of `R^T R - I`), or if an entry is not finite.
  SensorFrame(const Matrix3& rotation, const Vector3& translation, double tolerance = 1e-6);

  const Matrix3& rotation() const { return R_; }
  const Vector3& translation() const { return P_; }

  /// `T_f = [R 0; [P]x R  R]` (eq. 4): `f_C = R f_S`, `m_C = R m_S + P x (R f_S)`.
  [[nodiscard]] ForceTransform force_transform() const;
  /// A wrench measured in S, expressed at C: `T_f g_S` (eq. 5).
  [[nodiscard]] Wrench ToC(const Wrench& g_S) const;
  /// The inverse map: a wrench at C expressed in S, `T_f^{-1} g_C`.
  [[nodiscard]] Wrench ToSensor(const Wrench& g_C) const;

 private:
  Matrix3 R_;
  Vector3 P_;
};

/// The skew matrix `[v]x` with `[v]x u = v x u`.
[[nodiscard]] Matrix3 Skew(const Vector3& v);

}  // namespace cfid
