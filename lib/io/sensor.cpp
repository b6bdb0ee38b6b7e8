#include "cfid/io/sensor.hpp"

#include <Eigen/Cholesky>

#include "cfid/common/error.hpp"
#include "common/file_io.hpp"
#include "io/json_reader.hpp"
#include "io/parsers.hpp"

namespace cfid {
namespace {

using internal::AtField;
using internal::JsonField;

Wrench ReadPositive6(const JsonField& field) {
  const Wrench v = field.Vector6Value();
  for (int i = 0; i < 6; ++i) {
    if (!(v[i] > 0)) field[static_cast<std::size_t>(i)].Fail("must be > 0");
  }
  return v;
}

Eigen::Matrix<double, 6, 6> ReadQ(const JsonField& field) {
  Eigen::Matrix<double, 6, 6> Q;
  if (field.IsArrayOfArrays()) {
    Q = field.Matrix6Value();
    if ((Q - Q.transpose()).cwiseAbs().maxCoeff() > 1e-12 * Q.cwiseAbs().maxCoeff()) {
      field.Fail("must be symmetric");
    }
  } else {
    Q = ReadPositive6(field).asDiagonal();
  }
  if (Eigen::LLT<Eigen::Matrix<double, 6, 6>>(Q).info() != Eigen::Success) {
    field.Fail("must be positive definite");
  }
  return Q;
}

}  // namespace

}  // namespace cfid

namespace cfid::internal {

SensorModel ParseSensorModel(const std::string& text, const std::string& source) {
  const nlohmann::json json = JsonField::Parse(text, source);
  const JsonField root(json, source);
  root.RequireObject({"format", "rotation", "translation", "bounds", "bounds_C", "sigma", "Q"});
  if (const auto format = root.Optional("format")) {
    const std::string tag = format->String();
    if (tag != kSensorFormat) {
      format->Fail("must be \"" + std::string(kSensorFormat) + "\" (got " + internal::Quoted(tag) +
                   ")");
    }
  }
  const Matrix3 R = root["rotation"].Matrix3Value();
  const Vector3 P = root["translation"].Vector3Value();
  const SensorFrame frame = AtField(root["rotation"], [&] { return SensorFrame(R, P); });

  const bool in_sensor = root.Has("bounds");
  if (in_sensor == root.Has("bounds_C")) {
    root.Fail("give exactly one of \"bounds\" (sensor frame) and \"bounds_C\" (frame C)");
  }
  const JsonField bounds = root[in_sensor ? "bounds" : "bounds_C"];
  const ErrorBox box = in_sensor ? ErrorBox::FromSensorBounds(frame, ReadPositive6(bounds))
                                 : ErrorBox::FromCBounds(ReadPositive6(bounds));
  // |T_f| δg_S can overflow for huge bounds or a huge translation, and the default weights
  // 1/δg_C² for tiny bounds; either would break ErrorBox's and Q's finiteness.
  if (!box.half_widths().allFinite()) {
    bounds.Fail("too large: the bounds in C, |T_f| bounds, overflow a double");
  }

  SensorModel model{frame, box, std::nullopt, std::nullopt, Eigen::Matrix<double, 6, 6>::Zero()};
  if (in_sensor) model.bounds_S = ReadPositive6(bounds);
  if (const auto sigma = root.Optional("sigma")) model.sigma = ReadPositive6(*sigma);
  // The specific method whitens by the noise covariance: it must be a finite positive-definite
  // matrix (sigma or bounds of 1e-200 or 1e200 are positive numbers whose squares are not).
  const Eigen::Matrix<double, 6, 6> covariance = NoiseCovariance(model);
  const Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt(covariance);
  if (!(covariance.allFinite() && llt.info() == Eigen::Success &&
        covariance.inverse().allFinite())) {
    (model.sigma.has_value() ? root["sigma"] : bounds)
        .Fail("out of range: the noise covariance in C is not a finite positive-definite matrix of "
              "doubles");
  }
  if (const auto q = root.Optional("Q")) {
    model.Q = ReadQ(*q);
  } else {
    model.Q = box.half_widths().cwiseAbs2().cwiseInverse().asDiagonal();
    const Wrench weights = model.Q.diagonal();
    if (!(weights.allFinite() && (weights.array() > 0).all())) {
      bounds.Fail("out of range: the default Q = diag(1/bound^2) in C is not a finite positive "
                  "double");
    }
  }
  return model;
}

}  // namespace cfid::internal

namespace cfid {

SensorModel LoadSensorModel(const std::string& path) {
  return internal::ParseSensorModel(internal::ReadWholeFile(path, ""), path);
}

Eigen::Matrix<double, 6, 6> NoiseCovariance(const SensorModel& sensor) {
  if (!sensor.sigma.has_value() && !sensor.bounds_S.has_value()) {
    return (sensor.box.half_widths().cwiseAbs2() / 3.0).asDiagonal();
  }
  const Wrench variance_S = sensor.sigma.has_value() ? Wrench(sensor.sigma->cwiseAbs2())
                                                     : Wrench(sensor.bounds_S->cwiseAbs2() / 3.0);
  const ForceTransform T_f = sensor.frame.force_transform();
  return T_f * variance_S.asDiagonal() * T_f.transpose();
}

}  // namespace cfid
