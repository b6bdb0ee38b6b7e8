// The sensor model file, cfid-sensor/1 (SPEC §4, paper eqs. 8–11 and 35): bad input is refused
// with a one-line cfid::Error naming the file, the field and the problem; valid input gives the
// frame, the error box δg_C and the weights Q.

#include <cstdio>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "cfid/common/error.hpp"
#include "cfid/io/sensor.hpp"
#include "support/eigen_compare.hpp"
#include "support/test_files.hpp"

namespace cfid {
namespace {

using testing::CompareMatrices;
using testing::TestPath;
using testing::ThrowsErrorWith;
using testing::ReplacedOnce;
using testing::WriteTestFile;

constexpr double kTolerance = 1e-12;

constexpr const char* kValid = R"({
  "format": "cfid-sensor/1",
  "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
  "translation": [0, 0, 0.1],
  "bounds": [0.5, 0.6, 1.0, 0.02, 0.03, 0.01],
  "sigma": [0.1, 0.1, 0.2, 0.004, 0.004, 0.002]
}
)";

// kValid with the one occurrence of `from` replaced by `to`.
std::string Edited(const std::string& from, const std::string& to) {
  return ReplacedOnce(kValid, from, to);
}

std::string File(const std::string& text) { return WriteTestFile("sensor.json", text); }

// Whether loading `text` is refused with a message holding the file path and every part.
::testing::AssertionResult Refused(const std::string& text, std::vector<std::string> parts) {
  const std::string path = File(text);
  parts.push_back(path);
  return ThrowsErrorWith([&] { (void)LoadSensorModel(path); }, parts);
}

constexpr const char* kBounds = R"("bounds": [0.5, 0.6, 1.0, 0.02, 0.03, 0.01])";
constexpr const char* kSigma = R"("sigma": [0.1, 0.1, 0.2, 0.004, 0.004, 0.002])";

// Full-precision JSON for a matrix or vector, rows of a matrix as arrays.
template <typename Matrix>
std::string Json(const Matrix& m, bool as_rows) {
  std::string out = "[";
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    if (as_rows) out += (i ? ", [" : "[");
    for (Eigen::Index j = 0; j < m.cols(); ++j) {
      char number[32];
      std::snprintf(number, sizeof number, "%.17g", m(i, j));
      out += std::string(j || (!as_rows && i) ? ", " : "") + number;
    }
    if (as_rows) out += "]";
  }
  return out + "]";
}

// A 6x6 symmetric positive definite matrix with off-diagonal terms, as JSON rows.
std::string SpdJson(Eigen::Matrix<double, 6, 6>* q) {
  Eigen::Matrix<double, 6, 6> a;
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) a(i, j) = (i == j ? 3.0 : 0.0) + 0.25 * ((i + 2 * j) % 3);
  }
  *q = a * a.transpose();
  return Json(*q, /*as_rows=*/true);
}

TEST(SensorTest, ReadsAValidFile) {
  const SensorModel model = LoadSensorModel(File(kValid));
  EXPECT_EQ(model.frame.rotation(), Matrix3::Identity());
  EXPECT_EQ(model.frame.translation(), Vector3(0, 0, 0.1));
  ASSERT_TRUE(model.sigma.has_value());
  EXPECT_EQ(*model.sigma, (Wrench() << 0.1, 0.1, 0.2, 0.004, 0.004, 0.002).finished());
}

TEST(SensorTest, SigmaIsOptional) {
  const SensorModel model = LoadSensorModel(File(Edited(std::string(",\n  ") + kSigma, "")));
  EXPECT_FALSE(model.sigma.has_value());  // uniform noise within the bounds
}

TEST(SensorTest, FormatIsOptional) {
  EXPECT_NO_THROW((void)LoadSensorModel(File(Edited(R"("format": "cfid-sensor/1",)", ""))));
}

TEST(SensorTest, SensorBoundsMapThroughAbsoluteForceTransform) {
  const Matrix3 R = Eigen::AngleAxisd(0.7, Vector3(1, -2, 0.5).normalized()).toRotationMatrix();
  const Vector3 P(0.3, -1.2, 4.0);
  const Wrench bounds_S = (Wrench() << 0.5, 0.6, 1.0, 0.02, 0.03, 0.01).finished();
  const std::string text = std::string(R"({ "format": "cfid-sensor/1", "rotation": )") +
                           Json(R, true) + R"(, "translation": )" + Json(P, false) +
                           R"(, "bounds": )" + Json(bounds_S, false) + " }";
  const SensorModel rotated = LoadSensorModel(File(text));
  EXPECT_EQ(rotated.frame.rotation(), R);
  EXPECT_EQ(rotated.frame.translation(), P);

  // δg_C = |T_f| δg_S, T_f = [R 0; [P]x R  R] (eqs. 4, 9-10), written out component by
  // component: f_C,i = Σ_j R_ij f_S,j and m_C,i = Σ_j (P x R_j)_i f_S,j + R_ij m_S,j.
  Wrench expected = Wrench::Zero();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const Vector3 moment_arm = P.cross(Vector3(R.col(j)));
      expected[i] += std::abs(R(i, j)) * bounds_S[j];
      expected[3 + i] +=
          std::abs(moment_arm[i]) * bounds_S[j] + std::abs(R(i, j)) * bounds_S[3 + j];
    }
  }
  EXPECT_TRUE(CompareMatrices(rotated.box.half_widths(), expected, kTolerance));
  // The moment bounds grow with the lever arm P: wider than the sensor's own.
  for (int i = 3; i < 6; ++i) EXPECT_GT(rotated.box.half_widths()[i], bounds_S[i]);
}

TEST(SensorTest, DefaultQIsInverseSquaredBoundsInC) {
  const SensorModel model = LoadSensorModel(File(kValid));
  const Wrench d = model.box.half_widths();
  Eigen::Matrix<double, 6, 6> expected = Eigen::Matrix<double, 6, 6>::Zero();
  for (int i = 0; i < 6; ++i) expected(i, i) = 1.0 / (d[i] * d[i]);
  EXPECT_TRUE(CompareMatrices(model.Q, expected, kTolerance));
}

TEST(SensorTest, CBoundsAreUsedAsGiven) {
  const SensorModel model = LoadSensorModel(File(Edited(R"("bounds")", R"("bounds_C")")));
  EXPECT_EQ(model.box.half_widths(), (Wrench() << 0.5, 0.6, 1.0, 0.02, 0.03, 0.01).finished());
}

TEST(SensorTest, AcceptsFullQ) {
  Eigen::Matrix<double, 6, 6> q;
  const std::string text =
      Edited(std::string(kSigma), std::string(kSigma) + R"(, "Q": )" + SpdJson(&q));
  const SensorModel model = LoadSensorModel(File(text));
  EXPECT_TRUE(CompareMatrices(model.Q, q, kTolerance));
}

TEST(SensorTest, AcceptsQAsSixDiagonalEntries) {
  const SensorModel model =
      LoadSensorModel(File(Edited(kSigma, std::string(kSigma) + R"(, "Q": [1, 2, 3, 4, 5, 6])")));
  EXPECT_EQ(model.Q, Wrench(1, 2, 3, 4, 5, 6).asDiagonal().toDenseMatrix());
}

TEST(SensorTest, RejectsMissingFile) {
  const std::string path = TestPath("no-such-sensor.json");
  EXPECT_TRUE(ThrowsErrorWith([&] { (void)LoadSensorModel(path); }, {path, "cannot open"}));
}

TEST(SensorTest, RejectsMalformedJson) {
  EXPECT_TRUE(Refused(Edited("[0, 0, 0.1],", "[0, 0, 0.1]"), {"invalid JSON", "line 5", "column"}));
}

TEST(SensorTest, RejectsTopLevelNotObject) {
  EXPECT_TRUE(Refused(R"("cfid-sensor/1")", {"top level", "must be an object", "string"}));
}

TEST(SensorTest, RejectsUnknownKey) {
  EXPECT_TRUE(Refused(Edited(R"("sigma")", R"("sigmas")"),
                      {"top level", "unknown field \"sigmas\"", "sigma"}));
}

TEST(SensorTest, RejectsDuplicateKey) {
  EXPECT_TRUE(
      Refused(Edited(kSigma, std::string(kSigma) + ", " + kSigma), {"sigma", "duplicate field"}));
}

TEST(SensorTest, RejectsWrongFormat) {
  EXPECT_TRUE(Refused(Edited("cfid-sensor/1", "cfid-hypotheses/1"),
                      {"format", "must be \"cfid-sensor/1\"", "cfid-hypotheses/1"}));
}

TEST(SensorTest, RejectsMissingRotation) {
  EXPECT_TRUE(Refused(Edited(R"("rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 1]],)", ""),
                      {"rotation", "missing"}));
}

TEST(SensorTest, RejectsNonOrthonormalRotation) {
  EXPECT_TRUE(Refused(
      Edited("[[1, 0, 0], [0, 1, 0], [0, 0, 1]]", "[[1.1, 0, 0], [0, 1.1, 0], [0, 0, 1.1]]"),
      {"rotation", "not a rotation matrix"}));
}

TEST(SensorTest, RejectsReflection) {
  // Orthonormal, but det R = -1.
  EXPECT_TRUE(
      Refused(Edited("[[1, 0, 0], [0, 1, 0], [0, 0, 1]]", "[[1, 0, 0], [0, 1, 0], [0, 0, -1]]"),
              {"rotation", "not a rotation matrix", "det R = -1"}));
}

TEST(SensorTest, AcceptsRotationWithinTolerance) {
  EXPECT_NO_THROW((void)LoadSensorModel(File(
      Edited("[[1, 0, 0], [0, 1, 0], [0, 0, 1]]", "[[1.0000001, 0, 0], [0, 1, 0], [0, 0, 1]]"))));
}

TEST(SensorTest, RejectsRotationOfWrongShape) {
  EXPECT_TRUE(Refused(Edited("[[1, 0, 0], [0, 1, 0], [0, 0, 1]]", "[[1, 0, 0], [0, 1, 0]]"),
                      {"rotation", "3 rows of 3 numbers"}));
  EXPECT_TRUE(Refused(Edited("[[1, 0, 0], [0, 1, 0], [0, 0, 1]]", "[[1, 0, 0], [0, 1], [0, 0, 1]]"),
                      {"rotation[1]", "array of 3 numbers"}));
  EXPECT_TRUE(Refused(Edited("[[1, 0, 0], [0, 1, 0], [0, 0, 1]]", "[1, 0, 0, 0, 1, 0, 0, 0, 1]"),
                      {"rotation", "3 rows of 3 numbers"}));
}

TEST(SensorTest, RejectsTranslationOfWrongLength) {
  EXPECT_TRUE(Refused(Edited("[0, 0, 0.1]", "[0, 0.1]"), {"translation", "array of 3 numbers"}));
}

TEST(SensorTest, RejectsMissingTranslation) {
  EXPECT_TRUE(Refused(Edited(R"("translation": [0, 0, 0.1],)", ""), {"translation", "missing"}));
}

TEST(SensorTest, RejectsBothBoundsAndCBounds) {
  EXPECT_TRUE(Refused(Edited(kBounds, std::string(kBounds) + R"(, "bounds_C": [1, 1, 1, 1, 1, 1])"),
                      {"top level", "exactly one of", "bounds_C"}));
}

TEST(SensorTest, RejectsNeitherBoundsNorCBounds) {
  EXPECT_TRUE(
      Refused(Edited(std::string(kBounds) + ",", ""), {"top level", "exactly one of", "bounds_C"}));
}

TEST(SensorTest, RejectsZeroBound) {
  EXPECT_TRUE(Refused(Edited("0.6, 1.0, 0.02", "0.6, 0, 0.02"), {"bounds[2]", "> 0"}));
}

TEST(SensorTest, RejectsNegativeBound) {
  EXPECT_TRUE(Refused(Edited("0.03, 0.01]", "0.03, -0.01]"), {"bounds[5]", "> 0"}));
}

TEST(SensorTest, RejectsNonFiniteBound) {
  EXPECT_TRUE(Refused(Edited("0.6, 1.0, 0.02", "0.6, 1e999, 0.02"), {"bounds[2]", "finite"}));
}

TEST(SensorTest, RejectsBoundsOfWrongLength) {
  EXPECT_TRUE(Refused(Edited("0.6, 1.0, 0.02, 0.03, 0.01]", "0.6]"), {"bounds", "6 numbers"}));
}

TEST(SensorTest, RejectsNonPositiveCBound) {
  EXPECT_TRUE(Refused(Edited(R"("bounds": [0.5)", R"("bounds_C": [0)"), {"bounds_C[0]", "> 0"}));
}

TEST(SensorTest, RejectsBoundsThatOverflowInC) {
  // |T_f| δg_S overflows through the moment arm P x R: δg_C would be infinite.
  const std::string text = std::string(R"({ "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 1]],)") +
                           R"( "translation": [0, 0, 1e300],)" +
                           R"( "bounds": [1e300, 1e300, 1, 1, 1, 1] })";
  EXPECT_TRUE(Refused(text, {"bounds", "overflow"}));
}

TEST(SensorTest, RejectsBoundsTooSmallForDefaultQ) {
  // 1/δg_C² overflows a double: the default weights would be infinite.
  EXPECT_TRUE(
      Refused(Edited(R"("bounds": [0.5)", R"("bounds_C": [1e-200)"), {"bounds_C", "default Q"}));
}

TEST(SensorTest, RejectsNonPositiveSigma) {
  EXPECT_TRUE(Refused(Edited("[0.1, 0.1, 0.2", "[0.1, 0, 0.2"), {"sigma[1]", "> 0"}));
  EXPECT_TRUE(Refused(Edited("[0.1, 0.1, 0.2", "[-0.1, 0.1, 0.2"), {"sigma[0]", "> 0"}));
}

TEST(SensorTest, RejectsSigmaWhoseSquareIsNotADouble) {
  // Positive numbers whose squares underflow or overflow: no noise covariance to whiten by.
  EXPECT_TRUE(Refused(Edited("[0.1, 0.1, 0.2", "[1e-200, 1e-200, 1e-200"), {"sigma", "noise covariance"}));
  EXPECT_TRUE(Refused(Edited("[0.1, 0.1, 0.2", "[1e200, 0.1, 0.2"), {"sigma", "noise covariance"}));
}

TEST(SensorTest, RejectsAsymmetricQ) {
  Eigen::Matrix<double, 6, 6> q;
  SpdJson(&q);
  q(0, 5) += 0.5;
  EXPECT_TRUE(Refused(Edited(kSigma, std::string(kSigma) + R"(, "Q": )" + Json(q, true)),
                      {"Q", "symmetric"}));
}

TEST(SensorTest, RejectsQNotPositiveDefinite) {
  // Symmetric with eigenvalues 3 and -1 in its first 2x2 block.
  Eigen::Matrix<double, 6, 6> q = Eigen::Matrix<double, 6, 6>::Identity();
  q(0, 1) = q(1, 0) = 2;
  EXPECT_TRUE(Refused(Edited(kSigma, std::string(kSigma) + R"(, "Q": )" + Json(q, true)),
                      {"Q", "positive definite"}));
  EXPECT_TRUE(Refused(Edited(kSigma, std::string(kSigma) + R"(, "Q": )" +
                                         Json(Eigen::Matrix<double, 6, 6>::Zero().eval(), true)),
                      {"Q", "positive definite"}));
}

TEST(SensorTest, RejectsQOfWrongShape) {
  EXPECT_TRUE(Refused(Edited(kSigma, std::string(kSigma) + R"(, "Q": [[1, 0], [0, 1]])"),
                      {"Q", "6 rows of 6 numbers"}));
  EXPECT_TRUE(
      Refused(Edited(kSigma, std::string(kSigma) + R"(, "Q": [1, 2, 3])"), {"Q", "6 numbers"}));
  Eigen::Matrix<double, 6, 6> q;
  std::string rows = SpdJson(&q);
  rows.replace(rows.find("], ["), 4, ", 1], [");  // a first row of 7
  EXPECT_TRUE(
      Refused(Edited(kSigma, std::string(kSigma) + R"(, "Q": )" + rows), {"Q[0]", "6 numbers"}));
}

TEST(SensorTest, RejectsNonPositiveDiagonalQ) {
  EXPECT_TRUE(Refused(Edited(kSigma, std::string(kSigma) + R"(, "Q": [1, 2, 0, 4, 5, 6])"),
                      {"Q[2]", "> 0"}));
}

}  // namespace
}  // namespace cfid
