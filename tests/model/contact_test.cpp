// Elementary contacts and their inscribed friction pyramids (SPEC §2, eq. 28).

#include <cmath>

#include <gtest/gtest.h>

#include "cfid/common/error.hpp"
#include "cfid/model/contact.hpp"
#include "support/eigen_compare.hpp"

namespace cfid {
namespace {

using testing::CompareMatrices;

// Pyramid edges are rounded to a 2^-30 grid: per component at most half a grid step away.
const double kGridTolerance = std::ldexp(1.0, -kDirectionGridBits);

Contact MakeContact(const Vector3& normal, double mu, int sides) {
  Contact c;
  c.point = Vector3(1.25, -4.12, -5);
  c.normal = normal;
  c.mu = mu;
  c.pyramid_sides = sides;
  return c;
}

class PyramidTest : public ::testing::TestWithParam<int> {};

TEST_P(PyramidTest, EdgesLieOnTheCoulombConeSurface) {
  const int m = GetParam();
  const Vector3 n = Vector3(0.3, -0.4, 0.866).normalized();
  const Contact c = MakeContact(n, 0.3, m);
  const Eigen::Matrix3Xd edges = FrictionPyramidEdges(c);
  ASSERT_EQ(edges.cols(), m);
  for (int k = 0; k < m; ++k) {
    const Vector3 d = edges.col(k);
    // Normal part 1, tangential part mu: each edge is on the cone |f_t| = mu f_n (inscribed).
    EXPECT_NEAR(d.dot(n), 1.0, 4 * kGridTolerance);
    EXPECT_NEAR((d - d.dot(n) * n).norm(), 0.3, 4 * kGridTolerance);
    // And every coordinate sits on the dyadic grid.
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(std::ldexp(d[i], kDirectionGridBits), std::nearbyint(std::ldexp(d[i], kDirectionGridBits)));
    }
  }
}

TEST_P(PyramidTest, EdgesAreEquallySpacedStartingAtTheTangent) {
  const int m = GetParam();
  Contact c = MakeContact(Vector3::UnitZ(), 0.5, m);
  c.tangent = Vector3(1, 1, 3);  // projected onto the contact plane: (1, 1, 0) / sqrt(2)
  const Eigen::Matrix3Xd edges = FrictionPyramidEdges(c);
  const Vector3 t = Vector3(1, 1, 0).normalized();
  const Vector3 o = Vector3::UnitZ().cross(t);
  for (int k = 0; k < m; ++k) {
    const double angle = 2 * M_PI * k / m;
    const Vector3 expected = Vector3::UnitZ() + 0.5 * (std::cos(angle) * t + std::sin(angle) * o);
    EXPECT_TRUE(CompareMatrices(edges.col(k), expected, kGridTolerance));
  }
}

INSTANTIATE_TEST_SUITE_P(SideCounts, PyramidTest, ::testing::Values(3, 4, 8, 16, 256));

TEST(PyramidTest, FrictionlessContactHasTheNormalAsItsOnlyEdge) {
  const Vector3 n = Vector3(0, 0.6, 0.8);
  const Eigen::Matrix3Xd edges = FrictionPyramidEdges(MakeContact(n, 0.0, 8));
  ASSERT_EQ(edges.cols(), 1);
  EXPECT_TRUE(CompareMatrices(edges.col(0), n, kGridTolerance));
}

TEST(DefaultTangentTest, IsAUnitVectorInTheContactPlaneAndDeterministic) {
  for (const Vector3& raw : {Vector3(0, 0, 1), Vector3(1, 0, 0), Vector3(0.3, -0.4, 0.866),
                             Vector3(-1, -1, -1), Vector3(0, 1, 1)}) {
    const Vector3 n = raw.normalized();
    const Vector3 t = DefaultTangent(n);
    EXPECT_NEAR(t.norm(), 1.0, 1e-15);
    EXPECT_NEAR(t.dot(n), 0.0, 1e-15);
    EXPECT_EQ(t, DefaultTangent(n));
  }
  // For the plate normal +z the least aligned axis is x (first on the tie with y).
  EXPECT_TRUE(CompareMatrices(DefaultTangent(Vector3::UnitZ()), Vector3::UnitX(), 0.0));
}

TEST(ContactProblemTest, AcceptsAValidContactAndNamesTheBadField) {
  EXPECT_EQ(ContactProblem(MakeContact(Vector3::UnitZ(), 0.3, 8)), "");
  EXPECT_EQ(ContactProblem(MakeContact(Vector3(0, 0, 1 + 5e-7), 0.3, 8)), "");

  EXPECT_EQ(ContactProblem(MakeContact(Vector3(0, 0, 2), 0.3, 8)).rfind("normal: not unit", 0), 0u);
  EXPECT_EQ(ContactProblem(MakeContact(Vector3::UnitZ(), -0.1, 8)).rfind("mu:", 0), 0u);
  EXPECT_EQ(ContactProblem(MakeContact(Vector3::UnitZ(), std::nan(""), 8)).rfind("mu:", 0), 0u);
  EXPECT_EQ(ContactProblem(MakeContact(Vector3::UnitZ(), 0.3, 2)).rfind("pyramid_sides:", 0), 0u);
  EXPECT_EQ(ContactProblem(MakeContact(Vector3::UnitZ(), 0.0, 2)), "");  // frictionless: unused
  EXPECT_EQ(ContactProblem(MakeContact(Vector3::UnitZ(), 1e300, 8)).rfind("mu: too large", 0), 0u);
  // So little friction that the rounded pyramid might not be convex: use mu = 0 instead.
  EXPECT_EQ(ContactProblem(MakeContact(Vector3::UnitZ(), 1e-9, 8)).rfind("mu: too small", 0), 0u);
  EXPECT_EQ(ContactProblem(MakeContact(Vector3::UnitZ(), 1e-3, 256)).rfind("mu: too small", 0), 0u);
  EXPECT_EQ(ContactProblem(MakeContact(Vector3::UnitZ(), 1e-3, 8)), "");

  Contact c = MakeContact(Vector3::UnitZ(), 0.3, 8);
  c.point.x() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(ContactProblem(c).rfind("point:", 0), 0u);
  c = MakeContact(Vector3::UnitZ(), 0.3, 8);
  c.tangent = Vector3(0, 0, -3);
  EXPECT_EQ(ContactProblem(c).rfind("tangent: parallel", 0), 0u);
  c.tangent = Vector3::Zero();
  EXPECT_EQ(ContactProblem(c).rfind("tangent: parallel", 0), 0u);
}

TEST(ContactFormationTest, CountsGeneratorsAndRejectsBadContacts) {
  const ContactFormation f("two", {MakeContact(Vector3::UnitZ(), 0.3, 8),
                                   MakeContact(Vector3::UnitX(), 0.0, 8)});
  EXPECT_EQ(f.generator_count(), 9);
  EXPECT_THROW(ContactFormation("", {MakeContact(Vector3::UnitZ(), 0.3, 8)}), Error);
  EXPECT_THROW(ContactFormation("none", {}), Error);
  try {
    ContactFormation("bad", {MakeContact(Vector3::UnitZ(), 0.3, 8), MakeContact(Vector3(1, 1, 0), 0.3, 8)});
    FAIL() << "a non-unit normal was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("contacts[1].normal:", 0), 0u) << e.what();
  }
}

// Names and labels are one line of UTF-8: a library file (which no JSON parser has checked) with
// other bytes is refused when its formations are built.
TEST(ContactFormationTest, NamesAndLabelsAreOneLineOfUtf8) {
  EXPECT_EQ(NameProblem("face-face"), "");
  EXPECT_EQ(NameProblem("Fläche \xe2\x80\x93 Ecke \xf0\x9f\x94\xa9"), "");  // 2-, 3- and 4-byte characters
  EXPECT_EQ(NameProblem(""), "must be a non-empty string");
  EXPECT_EQ(NameProblem("a\nb"), "must not contain control characters");
  for (const char* bad : {"\xff", "\xc3", "\xc0\xaf", "\xe0\x80\xaf", "\xed\xa0\x80", "\xf4\x90\x80\x80", "a\x80"}) {
    EXPECT_EQ(NameProblem(bad), "must be UTF-8") << bad;
    EXPECT_EQ(LabelProblem(bad), "must be UTF-8") << bad;
  }
  EXPECT_EQ(LabelProblem(""), "");
  EXPECT_EQ(LabelProblem(std::string(kMaxLabelLength, 'x')), "");
  EXPECT_EQ(LabelProblem(std::string(kMaxLabelLength + 1, 'x')), "longer than 80 bytes");
  Contact c;
  c.normal = Vector3(0, 0, 1);
  c.mu = 0.3;
  EXPECT_THROW(ContactFormation("\xff", {c}), Error);
  EXPECT_THROW(ContactFormation("ok", {c}, std::nullopt, "\xc0\xaf"), Error);
  EXPECT_EQ(ContactFormation("ok", {c}, std::nullopt, "plate(1) @o0").label(), "plate(1) @o0");
}

}  // namespace
}  // namespace cfid
