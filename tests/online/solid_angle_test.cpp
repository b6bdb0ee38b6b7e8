// The solid angle of a cone within its linear hull (solid_angle.hpp) against closed forms: an
// orthant (2^-k of the sphere), planar wedges (α / 2π), in a stretched metric too, the inscribed
// pyramid of a friction cone (exact by triangles, and tending to the circular cap as its sides
// grow), a cone inside another; and the standard error it states.

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "cfid/common/error.hpp"
#include "cfid/offline/double_description.hpp"
#include "cfid/online/solid_angle.hpp"
#include "support/test_files.hpp"

namespace cfid {
namespace {

using testing::ThrowsErrorWith;

constexpr int kDirections = 4096;
// An estimate is within this many of its standard errors of the truth (a 5-sigma miss has odds
// below 1e-6 per test).
constexpr double kStandardErrors = 5;

// The cone spanned by the first k axes of R^6: face form -x_i <= 0 (i < k), x_j = 0 (j >= k).
struct Cone {
  SpanForm span;
  FaceForm face;
};

Cone Orthant(int k) {
  GeneratorMatrix H = GeneratorMatrix::Zero(6, k);
  RowMatrix A = RowMatrix::Zero(k, 6), E = RowMatrix::Zero(6 - k, 6);
  for (int i = 0; i < k; ++i) {
    H(i, i) = 1;
    A(i, i) = -1;
  }
  for (int j = k; j < 6; ++j) E(j - k, j) = 1;
  return Cone{SpanForm{H}, FaceForm(A, E)};
}

// The planar wedge of the (fx, fy) plane between the directions at angles 0 and α (< π).
Cone Wedge(double alpha) {
  GeneratorMatrix H = GeneratorMatrix::Zero(6, 2);
  H(0, 0) = 1;
  H(0, 1) = std::cos(alpha);
  H(1, 1) = std::sin(alpha);
  RowMatrix A = RowMatrix::Zero(2, 6), E = RowMatrix::Zero(4, 6);
  A(0, 1) = -1;  // fy >= 0
  A(1, 0) = -std::sin(alpha);  // on the first ray's side of the second
  A(1, 1) = std::cos(alpha);
  for (int j = 2; j < 6; ++j) E(j - 2, j) = 1;
  return Cone{SpanForm{H}, FaceForm(A, E)};
}

// A friction pyramid of one contact at C's origin: a 3-dimensional cone of forces.
Cone Pyramid(double mu, int sides) {
  Contact c;
  c.point = Vector3::Zero();
  c.normal = Vector3::UnitZ();
  c.mu = mu;
  c.pyramid_sides = sides;
  const ContactFormation formation("pyramid", {c});
  return Cone{MakeSpanForm(formation), ComputeFaceForm(formation)};
}

// The exact solid angle of the pyramid, as the sum of its triangles (axis, d_k, d_k+1) by Van
// Oosterom and Strackee's formula, as a share of the sphere's 4π.
double PyramidFraction(const Cone& pyramid) {
  const Vector3 axis = Vector3::UnitZ();
  const Eigen::Index m = pyramid.span.generators.cols();
  double omega = 0;
  for (Eigen::Index k = 0; k < m; ++k) {
    const Vector3 b = pyramid.span.generators.col(k).head<3>().normalized();
    const Vector3 c = pyramid.span.generators.col((k + 1) % m).head<3>().normalized();
    omega += 2 * std::atan2(std::abs(axis.dot(b.cross(c))), 1 + axis.dot(b) + b.dot(c) + c.dot(axis));
  }
  return omega / (4 * M_PI);
}

::testing::AssertionResult Near(const SolidAngle& estimate, double exact) {
  if (std::abs(estimate.fraction - exact) <= kStandardErrors * estimate.standard_error + 1e-12) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "estimate " << estimate.fraction << " ± "
                                       << estimate.standard_error << ", exact " << exact;
}

TEST(SolidAngleTest, UnitSphereAreas) {
  EXPECT_DOUBLE_EQ(UnitSphereArea(1), 2);
  EXPECT_NEAR(UnitSphereArea(2), 2 * M_PI, 1e-12);
  EXPECT_NEAR(UnitSphereArea(3), 4 * M_PI, 1e-12);
  EXPECT_NEAR(UnitSphereArea(6), std::pow(M_PI, 3), 1e-10);
}

TEST(SolidAngleTest, AnOrthantIsTwoToTheMinusItsDimension) {
  for (int k = 1; k <= 6; ++k) {
    SCOPED_TRACE(k);
    const Cone orthant = Orthant(k);
    const SolidAngle s = EstimateSolidAngle(orthant.span, orthant.face, Weight::Identity(), kDirections, k);
    EXPECT_EQ(s.dimension, k);
    EXPECT_TRUE(Near(s, std::pow(0.5, k)));
    // The weighted estimate is better than counting hits among uniform directions would be.
    EXPECT_LT(s.standard_error, 0.8 * std::sqrt(std::pow(0.5, k) * (1 - std::pow(0.5, k)) / kDirections) + 1e-12);
    // An axis-aligned stretch of the metric maps the orthant onto itself.
    Weight stretched = Weight::Identity();
    stretched.diagonal() << 4, 0.25, 9, 1, 2, 0.5;
    EXPECT_TRUE(Near(EstimateSolidAngle(orthant.span, orthant.face, stretched, kDirections, k), std::pow(0.5, k)));
  }
}

TEST(SolidAngleTest, APlanarWedgeIsItsAngleOverTwoPi) {
  for (double alpha : {0.05, 0.5, 1.5, 2.5, 3.0}) {
    SCOPED_TRACE(alpha);
    const Cone wedge = Wedge(alpha);
    EXPECT_TRUE(Near(EstimateSolidAngle(wedge.span, wedge.face, Weight::Identity(), kDirections, 3), alpha / (2 * M_PI)));
  }
  // In the metric diag(1, 4), the wedge between (1, 0) and (1, 1) whitens to the wedge between
  // (1, 0) and (1, 2), of angle atan 2.
  const Cone wedge = Wedge(M_PI / 4);
  Weight metric = Weight::Identity();
  metric(1, 1) = 4;
  EXPECT_TRUE(Near(EstimateSolidAngle(wedge.span, wedge.face, metric, kDirections, 4), std::atan(2.0) / (2 * M_PI)));
}

TEST(SolidAngleTest, APyramidIsItsTrianglesAndTendsToTheCircularCap) {
  const double mu = 0.3;
  const double cap = (1 - std::cos(std::atan(mu))) / 2;
  double previous = 0;
  for (int sides : {3, 4, 8, 16, 64, 256}) {
    SCOPED_TRACE(sides);
    const Cone pyramid = Pyramid(mu, sides);
    const SolidAngle s = EstimateSolidAngle(pyramid.span, pyramid.face, Weight::Identity(), kDirections, sides);
    EXPECT_EQ(s.dimension, 3);
    EXPECT_TRUE(Near(s, PyramidFraction(pyramid)));
    EXPECT_LT(s.standard_error, 0.02 * s.fraction);  // measured 1.1-1.2% with 4096 directions
    EXPECT_GT(PyramidFraction(pyramid), previous);  // the inscribed pyramids grow to the cap
    previous = PyramidFraction(pyramid);
  }
  EXPECT_NEAR(previous, cap, 1e-4 * cap);
}

TEST(SolidAngleTest, AConeInsideAnotherIsSmaller) {
  const SolidAngle inner = [] {
    const Cone c = Pyramid(0.2, 8);
    return EstimateSolidAngle(c.span, c.face, Weight::Identity(), kDirections, 1);
  }();
  const SolidAngle outer = [] {
    const Cone c = Pyramid(0.3, 8);
    return EstimateSolidAngle(c.span, c.face, Weight::Identity(), kDirections, 1);
  }();
  EXPECT_LT(inner.fraction + kStandardErrors * inner.standard_error,
            outer.fraction - kStandardErrors * outer.standard_error);
  // For small angles the solid angle goes as the square of the friction coefficient.
  EXPECT_NEAR(inner.fraction / outer.fraction, 0.2 * 0.2 / (0.3 * 0.3), 0.05);
}

// A cone wider than the gnomonic proposal takes (generators beyond 84° of their mean) is
// sampled uniformly: a wedge of 170°.
TEST(SolidAngleTest, AWideConeIsSampledUniformly) {
  const double alpha = 170 * M_PI / 180;
  const Cone wedge = Wedge(alpha);
  const SolidAngle s = EstimateSolidAngle(wedge.span, wedge.face, Weight::Identity(), kDirections, 5);
  EXPECT_TRUE(Near(s, alpha / (2 * M_PI)));
  const double f = alpha / (2 * M_PI);
  EXPECT_NEAR(s.standard_error, std::sqrt(f * (1 - f) / kDirections), 0.1 * s.standard_error);
}

// The stated standard error is the spread of estimates over seeds.
TEST(SolidAngleTest, TheStandardErrorIsTheSpreadOverSeeds) {
  const Cone orthant = Orthant(5);
  const double exact = std::pow(0.5, 5);
  double sum_z2 = 0;
  const int seeds = 40;
  for (int seed = 0; seed < seeds; ++seed) {
    const SolidAngle s = EstimateSolidAngle(orthant.span, orthant.face, Weight::Identity(), 1024, 100 + seed);
    const double z = (s.fraction - exact) / s.standard_error;
    sum_z2 += z * z;
  }
  // The mean square z-score of an honest error is 1 (a chi-square with 40 degrees of freedom
  // lies in [0.5, 1.6] times its mean with probability above 0.99).
  EXPECT_GT(sum_z2 / seeds, 0.5);
  EXPECT_LT(sum_z2 / seeds, 1.6);
}

TEST(SolidAngleTest, SameSeedSameEstimate) {
  const Cone p = Pyramid(0.3, 8);
  const SolidAngle a = EstimateSolidAngle(p.span, p.face, Weight::Identity(), 512, 7);
  const SolidAngle b = EstimateSolidAngle(p.span, p.face, Weight::Identity(), 512, 7);
  EXPECT_EQ(a.fraction, b.fraction);
  EXPECT_EQ(a.standard_error, b.standard_error);
  EXPECT_NE(a.fraction, EstimateSolidAngle(p.span, p.face, Weight::Identity(), 512, 8).fraction);
}

TEST(SolidAngleTest, RefusesTooFewDirectionsAndAMetricThatIsNotPositiveDefinite) {
  const Cone p = Pyramid(0.3, 8);
  EXPECT_TRUE(ThrowsErrorWith([&] { (void)EstimateSolidAngle(p.span, p.face, Weight::Identity(), 15, 0); },
                              {"16", "got 15"}));
  Weight bad = Weight::Identity();
  bad(2, 2) = -1;
  EXPECT_TRUE(ThrowsErrorWith([&] { (void)EstimateSolidAngle(p.span, p.face, bad, 64, 0); },
                              {"positive definite"}));
}

}  // namespace
}  // namespace cfid
