#include "cfid/sensor.hpp"

#include <Eigen/Cholesky>

#include "cfid/error.hpp"
#include "json_reader.hpp"

namespace cfid {
namespace {

using internal::JsonField;

// Runs `make` and reports a cfid::Error it throws at `field`.
template <typename Make>
auto AtField(const JsonField& field, Make make) -> decltype(make()) {
  try {
    return make();
  } catch (const Error& e) {
    field.Fail(e.what());
  }
}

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

SensorModel LoadSensorModel(const std::string& path) {
  const nlohmann::json json = JsonField::ParseFile(path);
  const JsonField root(json, path);
  root.RequireObject({"format", "rotation", "translation", "bounds", "bounds_C", "sigma", "Q"});
  if (const auto format = root.Optional("format")) {
    const std::string tag = format->String();
    if (tag != kSensorFormat) {
      format->Fail("must be \"" + std::string(kSensorFormat) + "\" (got \"" + tag + "\")");
    }
  }
  const Matrix3 R = root["rotation"].Matrix3Value();
  const Vector3 P = root["translation"].Vector3Value();
  const SensorFrame frame = AtField(root["rotation"], [&] { return SensorFrame(R, P); });

  const bool in_sensor = root.Has("bounds");
  if (in_sensor == root.Has("bounds_C")) {
    root.Fail("give exactly one of \"bounds\" (sensor frame) and \"bounds_C\" (frame C)");
  }
  const ErrorBox box =
      in_sensor ? ErrorBox::FromSensorBounds(frame, ReadPositive6(root["bounds"]))
                : ErrorBox::FromCBounds(ReadPositive6(root["bounds_C"]));

  SensorModel model{frame, box, std::nullopt, Eigen::Matrix<double, 6, 6>::Zero()};
  if (const auto sigma = root.Optional("sigma")) model.sigma = ReadPositive6(*sigma);
  if (const auto q = root.Optional("Q")) {
    model.Q = ReadQ(*q);
  } else {
    model.Q = box.half_widths().cwiseAbs2().cwiseInverse().asDiagonal();
  }
  return model;
}

}  // namespace cfid
