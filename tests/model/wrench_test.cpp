// Frame change and error box (paper eqs. 3–11).

#include <cmath>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "cfid/common/error.hpp"
#include "cfid/model/error_box.hpp"
#include "cfid/model/wrench.hpp"
#include "support/eigen_compare.hpp"

namespace cfid {
namespace {

using testing::CompareMatrices;

constexpr double kTolerance = 1e-12;

SensorFrame RotatedOffsetFrame() {
  const Matrix3 R =
      Eigen::AngleAxisd(0.7, Vector3(1, -2, 0.5).normalized()).toRotationMatrix();
  return SensorFrame(R, Vector3(0.3, -1.2, 4.0));
}

TEST(SensorFrameTest, ForceTransformMatchesEquationFour) {
  const SensorFrame frame = RotatedOffsetFrame();
  const Wrench g_S = (Wrench() << 1.5, -2, 3, 0.25, -0.5, 2).finished();
  const Wrench g_C = frame.ToC(g_S);
  // f_C = R f_S, m_C = R m_S + P x (R f_S).
  const Vector3 f = frame.rotation() * g_S.head<3>();
  const Vector3 m = frame.rotation() * g_S.tail<3>() + frame.translation().cross(f);
  EXPECT_TRUE(CompareMatrices(g_C.head<3>(), f, kTolerance));
  EXPECT_TRUE(CompareMatrices(g_C.tail<3>(), m, kTolerance));
  EXPECT_TRUE(CompareMatrices(frame.force_transform() * g_S, g_C, kTolerance));
}

TEST(SensorFrameTest, MomentOfAPureForceMovesWithTheOrigin) {
  // A force f through the sensor origin has moment P x f about C (R = I).
  const SensorFrame frame(Matrix3::Identity(), Vector3(0, 0, 2));
  const Wrench g_C = frame.ToC((Wrench() << 1, 0, 0, 0, 0, 0).finished());
  EXPECT_TRUE(CompareMatrices(g_C, (Wrench() << 1, 0, 0, 0, 2, 0).finished(), kTolerance));
}

TEST(SensorFrameTest, ToSensorInvertsToC) {
  const SensorFrame frame = RotatedOffsetFrame();
  const Wrench g = (Wrench() << -3, 1, 7, 2, -4, 0.5).finished();
  EXPECT_TRUE(CompareMatrices(frame.ToSensor(frame.ToC(g)), g, kTolerance));
  EXPECT_TRUE(CompareMatrices(frame.ToC(frame.ToSensor(g)), g, kTolerance));
}

TEST(SensorFrameTest, RejectsNonRotations) {
  EXPECT_THROW(SensorFrame(1.1 * Matrix3::Identity(), Vector3::Zero()), Error);
  EXPECT_THROW(SensorFrame(Vector3(1, 1, -1).asDiagonal(), Vector3::Zero()), Error);  // det -1
  Matrix3 nan = Matrix3::Identity();
  nan(0, 1) = std::nan("");
  EXPECT_THROW(SensorFrame(nan, Vector3::Zero()), Error);
}

TEST(ErrorBoxTest, SensorBoundsMapThroughAbsoluteForceTransform) {
  const SensorFrame frame = RotatedOffsetFrame();
  const Wrench bounds_S = (Wrench() << 0.04, 0.05, 0.06, 1.0, 1.2, 1.4).finished();
  const ErrorBox box = ErrorBox::FromSensorBounds(frame, bounds_S);
  EXPECT_TRUE(CompareMatrices(box.half_widths(), frame.force_transform().cwiseAbs() * bounds_S,
                              kTolerance));
  // Eq. 9 for the first component, written out.
  const Matrix3& R = frame.rotation();
  EXPECT_NEAR(box.half_widths()[0],
              std::abs(R(0, 0)) * 0.04 + std::abs(R(0, 1)) * 0.05 + std::abs(R(0, 2)) * 0.06,
              kTolerance);
}

TEST(ErrorBoxTest, EveryCornerOfTheSensorBoxMapsInsideTheCBox) {
  const SensorFrame frame = RotatedOffsetFrame();
  const Wrench bounds_S = (Wrench() << 0.04, 0.05, 0.06, 1.0, 1.2, 1.4).finished();
  const ErrorBox box = ErrorBox::FromSensorBounds(frame, bounds_S);
  const Wrench g_hat_S = (Wrench() << 1, 2, -30, 4, 5, 6).finished();
  const Wrench g_hat_C = frame.ToC(g_hat_S);
  for (int corner = 0; corner < 64; ++corner) {
    Wrench g_S = g_hat_S;
    for (int i = 0; i < 6; ++i) g_S[i] += ((corner >> i) & 1 ? 1 : -1) * bounds_S[i];
    EXPECT_TRUE(box.Contains(g_hat_C, frame.ToC(g_S) - 1e-12 * (frame.ToC(g_S) - g_hat_C)));
  }
}

TEST(ErrorBoxTest, CBoundsAreTakenAsGiven) {
  const Wrench bounds = (Wrench() << 0.0445, 0.0445, 0.0445, 1.356, 1.356, 1.356).finished();
  const ErrorBox box = ErrorBox::FromCBounds(bounds);
  EXPECT_TRUE(CompareMatrices(box.half_widths(), bounds, 0.0));
  const Wrench g = Wrench::Constant(1.0);
  EXPECT_TRUE(CompareMatrices(box.lower(g), g - bounds, 0.0));
  EXPECT_TRUE(CompareMatrices(box.upper(g), g + bounds, 0.0));
  EXPECT_TRUE(box.Contains(g, box.upper(g)));
  EXPECT_FALSE(box.Contains(g, g + 1.01 * bounds));
}

TEST(ErrorBoxTest, RejectsBoundsThatAreNotPositiveAndFinite) {
  Wrench bounds = Wrench::Constant(1.0);
  bounds[3] = 0;
  EXPECT_THROW((void)ErrorBox::FromCBounds(bounds), Error);
  bounds[3] = -1;
  EXPECT_THROW((void)ErrorBox::FromSensorBounds(SensorFrame(), bounds), Error);
  bounds[3] = std::numeric_limits<double>::infinity();
  EXPECT_THROW((void)ErrorBox::FromCBounds(bounds), Error);
  bounds[3] = std::nan("");
  EXPECT_THROW((void)ErrorBox::FromCBounds(bounds), Error);
}

}  // namespace
}  // namespace cfid
