#include "cfid/model/wrench.hpp"

#include <sstream>

#include "cfid/common/error.hpp"

namespace cfid {

Matrix3 Skew(const Vector3& v) {
  Matrix3 s;
  s << 0, -v.z(), v.y(),  //
      v.z(), 0, -v.x(),   //
      -v.y(), v.x(), 0;
  return s;
}

SensorFrame::SensorFrame() : R_(Matrix3::Identity()), P_(Vector3::Zero()) {}

SensorFrame::SensorFrame(const Matrix3& rotation, const Vector3& translation, double tolerance)
    : R_(rotation), P_(translation) {
  CFID_THROW_UNLESS(R_.allFinite() && P_.allFinite(), "rotation and translation must be finite");
  const double orthogonality = (R_.transpose() * R_ - Matrix3::Identity()).cwiseAbs().maxCoeff();
  const double det = R_.determinant();
  if (!(orthogonality <= tolerance && std::abs(det - 1.0) <= tolerance)) {
    std::ostringstream out;
    out << "not a rotation matrix (max |R^T R - I| = " << orthogonality
        << ", det R = " << det << ", tolerance " << tolerance << ")";
    throw Error(out.str());
  }
}

ForceTransform SensorFrame::force_transform() const {
  ForceTransform t = ForceTransform::Zero();
  t.topLeftCorner<3, 3>() = R_;
  t.bottomLeftCorner<3, 3>() = Skew(P_) * R_;
  t.bottomRightCorner<3, 3>() = R_;
  return t;
}

Wrench SensorFrame::ToC(const Wrench& g_S) const {
  Wrench g_C;
  g_C.head<3>() = R_ * g_S.head<3>();
  g_C.tail<3>() = R_ * g_S.tail<3>() + P_.cross(g_C.head<3>());
  return g_C;
}

Wrench SensorFrame::ToSensor(const Wrench& g_C) const {
  Wrench g_S;
  g_S.head<3>() = R_.transpose() * g_C.head<3>();
  g_S.tail<3>() = R_.transpose() * (g_C.tail<3>() - P_.cross(g_C.head<3>()));
  return g_S;
}

}  // namespace cfid
