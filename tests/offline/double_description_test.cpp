// Span form to face form: known answers, exact against floating, and face form against LP.

#include <algorithm>
#include <array>
#include <cstring>
#include <cmath>
#include <random>
#include <tuple>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "cfid/common/error.hpp"
#include "cfid/io/scene.hpp"
#include "cfid/model/cone.hpp"
#include "cfid/offline/double_description.hpp"
#include "cfid/offline/hypothesize.hpp"
#include "cfid/offline/library.hpp"
#include "cfid/online/lp.hpp"
#include "offline/exact_face_form.hpp"
#include "support/collinear_contacts.hpp"
#include "support/eigen_compare.hpp"
#include "support/evaluation_sets.hpp"
#include "support/random_formations.hpp"
#include "support/test_files.hpp"

namespace cfid {
namespace {

using testing::CompareMatrices;
using testing::RandomFormation;
using testing::RandomFormationSpec;

constexpr double kTolerance = 1e-9;

Contact PointContact(const Vector3& point, const Vector3& normal, double mu, int sides = 8) {
  Contact c;
  c.point = point;
  c.normal = normal;
  c.mu = mu;
  c.pyramid_sides = sides;
  return c;
}

// The orthogonal projector onto the row space of E (so two equality sets can be compared).
Eigen::Matrix<double, 6, 6> RowSpaceProjector(const RowMatrix& E) {
  if (E.rows() == 0) return Eigen::Matrix<double, 6, 6>::Zero();
  const Eigen::MatrixXd Et = E.transpose();
  return Et * (E * Et).inverse() * E;
}

// Indices of the generators on which row a is tight, for unit generators.
std::vector<int> TightGenerators(const Eigen::Matrix<double, 1, 6>& a, const GeneratorMatrix& H) {
  std::vector<int> tight;
  for (int k = 0; k < H.cols(); ++k) {
    if (std::abs(a.dot(H.col(k).normalized())) <= kTolerance) tight.push_back(k);
  }
  return tight;
}

class ArithmeticTest : public ::testing::TestWithParam<Arithmetic> {};

}  // namespace

// Names the parameter in test output ("exact", "floating") instead of its bytes.
void PrintTo(Arithmetic arithmetic, std::ostream* out) { *out << to_string(arithmetic); }

namespace {

TEST_P(ArithmeticTest, FrictionlessPointContactIsARay) {
  // Points off any dyadic grid, so that an inexact cross product would show.
  const Contact c = PointContact(Vector3(0.1, -4.12, 0.3), Vector3(0, 0.6, 0.8), 0.0);
  const ContactFormation formation("ray", {c});
  const FaceForm face = ComputeFaceForm(formation, GetParam());
  ASSERT_EQ(face.equalities().rows(), 5);
  ASSERT_EQ(face.inequalities().rows(), 1);
  EXPECT_EQ(face.dimension(), 1);
  const Wrench h = MakeSpanForm(formation).generators.col(0);
  EXPECT_TRUE(CompareMatrices(face.inequalities().row(0).transpose(), -h.normalized(), kTolerance));
  EXPECT_TRUE(CompareMatrices(face.equalities() * h, Eigen::VectorXd::Zero(5), kTolerance));
}

TEST_P(ArithmeticTest, FrictionalPointContactIsATriangularPyramidPerSide) {
  for (const int m : {3, 4, 5, 8, 16}) {
    SCOPED_TRACE(m);
    const Contact c = PointContact(Vector3(0.1, -4.12, 0.3), Vector3(0.36, 0, 0.48) / 0.6, 0.4, m);
    const ContactFormation formation("point", {c});
    const FaceForm face = ComputeFaceForm(formation, GetParam());
    ASSERT_EQ(face.equalities().rows(), 3);
    ASSERT_EQ(face.inequalities().rows(), m);
    // Its linear hull is { [f ; r x f] }: the moment of a force through r.
    const Vector3 f(0.2, -1.0, 3.0);
    Wrench w;
    w << f, c.point.cross(f);
    EXPECT_LT((face.equalities() * w).cwiseAbs().maxCoeff(), kTolerance);
    EXPECT_GT((face.equalities() * (Wrench() << 0, 0, 0, 1, 0, 0).finished()).norm(), 0.1);
    // Each facet is the plane through two adjacent pyramid edges.
    const GeneratorMatrix H = MakeSpanForm(formation).generators;
    for (Eigen::Index i = 0; i < face.inequalities().rows(); ++i) {
      const std::vector<int> tight = TightGenerators(face.inequalities().row(i), H);
      ASSERT_EQ(tight.size(), 2u);
      EXPECT_TRUE(tight[1] == tight[0] + 1 || (tight[0] == 0 && tight[1] == m - 1));
    }
  }
}

TEST_P(ArithmeticTest, TwoPointContactsSpanFiveDimensions) {
  const Vector3 r1(1.25, -4.12, -5), r2(-0.7, 0.33, -5.1);
  const ContactFormation formation(
      "edge", {PointContact(r1, Vector3::UnitZ(), 0.3), PointContact(r2, Vector3(0, 0.6, 0.8), 0.3)});
  const FaceForm face = ComputeFaceForm(formation, GetParam());
  ASSERT_EQ(face.equalities().rows(), 1);
  EXPECT_EQ(face.dimension(), 5);
  // No moment about the line through both contact points: [r2 x r1 ; r1 - r2] . w = 0.
  Wrench e;
  e << r2.cross(r1), r1 - r2;
  e.normalize();
  const double alignment = std::abs(face.equalities().row(0).dot(e));
  EXPECT_NEAR(alignment, 1.0, kTolerance);
}

TEST_P(ArithmeticTest, FrictionlessRectangularFaceIsAQuadrilateralCone) {
  // Four corners of the paper's peg, normals +z: wrenches [0 0 fz mx my 0], a 3-D cone over
  // the rectangle of corners.
  std::vector<Contact> corners;
  for (const auto& [x, y] : {std::pair{1.25, 4.12}, {1.25, -4.12}, {-1.25, -4.12}, {-1.25, 4.12}}) {
    corners.push_back(PointContact(Vector3(x, y, -5), Vector3::UnitZ(), 0.0));
  }
  const FaceForm face = ComputeFaceForm(ContactFormation("face", corners), GetParam());
  EXPECT_EQ(face.equalities().rows(), 3);
  EXPECT_EQ(face.inequalities().rows(), 4);
  // The centre of pressure must lie within the rectangle: |my| <= 1.25 fz, |mx| <= 4.12 fz.
  EXPECT_TRUE(face.Contains((Wrench() << 0, 0, 1, 4.0, -1.2, 0).finished(), kTolerance));
  EXPECT_FALSE(face.Contains((Wrench() << 0, 0, 1, 4.2, 0, 0).finished(), kTolerance));
  EXPECT_FALSE(face.Contains((Wrench() << 0, 0, 1, 0, 1.3, 0).finished(), kTolerance));
}

TEST_P(ArithmeticTest, FrictionalRectangularFaceHas132Facets) {
  // The paper's face-face formation: four corners with 8-sided pyramids (SPEC §5: 132 facets).
  std::vector<Contact> corners;
  for (const auto& [x, y] : {std::pair{1.25, 4.12}, {1.25, -4.12}, {-1.25, -4.12}, {-1.25, 4.12}}) {
    corners.push_back(PointContact(Vector3(x, y, -5), Vector3::UnitZ(), 0.3));
  }
  const ContactFormation formation("face-face", corners);
  const FaceForm face = ComputeFaceForm(formation, GetParam());
  EXPECT_EQ(face.dimension(), 6);
  EXPECT_EQ(face.inequalities().rows(), 132);
  // Pure normal load through the centre is interior; a pull (negative fz) is not.
  EXPECT_TRUE(face.Contains((Wrench() << 0, 0, 10, 0, 0, 0).finished(), -kTolerance));
  EXPECT_FALSE(face.Contains((Wrench() << 0, 0, -10, 0, 0, 0).finished(), kTolerance));
}

TEST_P(ArithmeticTest, FaceFormIsCanonical) {
  const ContactFormation formation(
      "edge", {PointContact(Vector3(1.25, -4.12, -5), Vector3::UnitZ(), 0.3),
               PointContact(Vector3(0.1, 0.2, -4.9), Vector3(0, 0.6, 0.8), 0.3)});
  const FaceForm face = ComputeFaceForm(formation, GetParam());
  const Eigen::Index e = face.equalities().rows();
  EXPECT_TRUE(CompareMatrices(face.equalities() * face.equalities().transpose(),
                              Eigen::MatrixXd::Identity(e, e), kTolerance));
  EXPECT_LT((face.inequalities() * face.equalities().transpose()).cwiseAbs().maxCoeff(), kTolerance);
}

INSTANTIATE_TEST_SUITE_P(BothArithmetics, ArithmeticTest,
                         ::testing::Values(Arithmetic::kExact, Arithmetic::kFloating),
                         [](const auto& info) { return std::string(to_string(info.param)); });

// Exact and floating conversion give the same facets (up to order) and the same linear hull.
TEST(DoubleDescriptionTest, FloatingAgreesWithExactOnRandomCones) {
  std::mt19937_64 rng(20261214);
  for (int contacts = 1; contacts <= 6; ++contacts) {
    for (const double tilt : {M_PI / 3, M_PI}) {
      SCOPED_TRACE(::testing::Message() << contacts << " contacts, max tilt " << tilt);
      const ContactFormation formation =
          RandomFormation({contacts, contacts <= 3 ? 8 : 4, 0.3, tilt}, rng);
      const FaceForm exact = ComputeFaceForm(formation, Arithmetic::kExact);
      const FaceForm floating = ComputeFaceForm(formation, Arithmetic::kFloating);
      ASSERT_EQ(exact.equalities().rows(), floating.equalities().rows());
      ASSERT_EQ(exact.inequalities().rows(), floating.inequalities().rows());
      EXPECT_TRUE(CompareMatrices(RowSpaceProjector(exact.equalities()),
                                  RowSpaceProjector(floating.equalities()), 1e-7));
      // Compare inequalities within the linear hull (rows may differ by an equality part).
      const Eigen::Matrix<double, 6, 6> hull =
          Eigen::Matrix<double, 6, 6>::Identity() - RowSpaceProjector(exact.equalities());
      const Eigen::MatrixXd a_exact = (exact.inequalities() * hull).rowwise().normalized();
      const Eigen::MatrixXd a_float = (floating.inequalities() * hull).rowwise().normalized();
      for (Eigen::Index i = 0; i < a_exact.rows(); ++i) {
        const double nearest =
            (a_float.rowwise() - a_exact.row(i)).rowwise().norm().minCoeff();
        EXPECT_LT(nearest, 1e-7) << "exact facet " << i << " has no floating counterpart";
      }
    }
  }
}

// The same set of unit rows, in any order.
::testing::AssertionResult SameRows(const RowMatrix& a, const RowMatrix& b, double tolerance) {
  if (a.rows() != b.rows()) {
    return ::testing::AssertionFailure() << a.rows() << " rows against " << b.rows();
  }
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    const double nearest = (b.rowwise() - a.row(i)).rowwise().norm().minCoeff();
    if (nearest > tolerance) return ::testing::AssertionFailure() << "row " << i << " unmatched";
  }
  return ::testing::AssertionSuccess();
}

// Six three-sided pyramids on axis normals at integer points: qhull leaves facets of the cone in
// pieces (54 rows for its 52 facets), which recomputed from their generators are the same rows
// to 1e-15; the floating face form keeps each once.
TEST(DoubleDescriptionTest, FloatingKeepsAFacetQhullLeftInPiecesOnce) {
  const auto contact = [](const Vector3& point, const Vector3& normal) { return PointContact(point, normal, 0.6, 3); };
  const ContactFormation formation("pieces", {contact(Vector3(1, -3, -5), Vector3::UnitX()),
                                              contact(Vector3(-2, 2, 4), Vector3::UnitY()),
                                              contact(Vector3(2, 4, -3), -Vector3::UnitX()),
                                              contact(Vector3(1, -5, 3), Vector3::UnitY()),
                                              contact(Vector3(-1, 3, 3), Vector3::UnitY()),
                                              contact(Vector3(-1, -4, 3), Vector3::UnitZ())});
  const FaceForm exact = ComputeFaceForm(formation, Arithmetic::kExact);
  const FaceForm floating = ComputeFaceForm(formation, Arithmetic::kFloating);
  ASSERT_EQ(exact.inequalities().rows(), 52);
  EXPECT_TRUE(SameRows(floating.inequalities(), exact.inequalities(), 1e-9));
}

// Every row of `a` within `tolerance` of a row of `b` and every row of `b` of one of `a` (unit
// rows): the same facets, where two that meet within rounding may be one row in one of them.
::testing::AssertionResult SameFacets(const RowMatrix& a, const RowMatrix& b, double tolerance) {
  for (const auto& [from, to, what] : {std::tuple{&a, &b, "first"}, std::tuple{&b, &a, "second"}}) {
    for (Eigen::Index i = 0; i < from->rows(); ++i) {
      const double nearest = (to->rowwise() - from->row(i)).rowwise().norm().minCoeff();
      if (nearest > tolerance) {
        return ::testing::AssertionFailure() << "row " << i << " of the " << what << " (of " << a.rows() << " and "
                                             << b.rows() << " rows) is " << nearest << " from the other's";
      }
    }
  }
  return ::testing::AssertionSuccess();
}

// The same half-spaces exactly: as many rows, every inequality of `a` a positive multiple of one
// of `b`'s, and the same linear hull.
::testing::AssertionResult SameHalfSpaces(const internal::RationalFaceRows& a, const internal::RationalFaceRows& b) {
  if (a.inequalities.size() != b.inequalities.size() || a.equalities.size() != b.equalities.size()) {
    return ::testing::AssertionFailure() << a.inequalities.size() << " + " << a.equalities.size()
                                         << " rows against " << b.inequalities.size() << " + "
                                         << b.equalities.size();
  }
  for (std::size_t r = 0; r < a.inequalities.size(); ++r) {
    const internal::RationalVector6& row = a.inequalities[r];
    const bool found = std::any_of(b.inequalities.begin(), b.inequalities.end(),
                                   [&](const internal::RationalVector6& other) {
                                     int pivot = 0;
                                     while (sgn(other[pivot]) == 0) ++pivot;
                                     const mpq_class ratio = row[pivot] / other[pivot];
                                     if (sgn(ratio) <= 0) return false;
                                     for (int i = 0; i < 6; ++i) {
                                       if (row[i] != ratio * other[i]) return false;
                                     }
                                     return true;
                                   });
    if (!found) return ::testing::AssertionFailure() << "inequality " << r << " has no counterpart";
  }
  if (!CompareMatrices(RowSpaceProjector(internal::ToFaceForm(a).equalities()),
                       RowSpaceProjector(internal::ToFaceForm(b).equalities()), 1e-12)) {
    return ::testing::AssertionFailure() << "the linear hulls differ";
  }
  return ::testing::AssertionSuccess();
}

// The floor-and-wall contacts of DegenerateConesGiveTheExactDoubleDescriptionsRows (four on the
// floor, then four on the wall), turned by `angle` about a skew axis in double precision.
std::vector<Contact> RotatedFloorAndWall(double angle) {
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(angle, Vector3(1, 2, 3).normalized()).toRotationMatrix();
  std::vector<Contact> contacts;
  for (const auto& [x, y] : {std::pair{1.25, 4.12}, {1.25, -4.12}, {-1.25, -4.12}, {-1.25, 4.12}}) {
    contacts.push_back(PointContact(turn * Vector3(x, y, -5), (turn * Vector3::UnitZ()).normalized(), 0.3));
  }
  for (const auto& [y, z] : {std::pair{4.12, -5.0}, {-4.12, -5.0}, {-4.12, 5.0}, {4.12, 5.0}}) {
    contacts.push_back(PointContact(turn * Vector3(1.25, y, z), (turn * -Vector3::UnitX()).normalized(), 0.3));
  }
  return contacts;
}

// The certified floating conversion (exact facets rebuilt from floating ones, completeness shown
// by ridges) gives exactly the double description's face form, or declines.
TEST(DoubleDescriptionTest, CertifiedFloatingMatchesExactDoubleDescription) {
  using internal::ExactFaceForm;
  using internal::ExactMethod;
  std::mt19937_64 rng(41);
  int certified = 0;
  std::vector<ContactFormation> formations;
  for (int contacts = 1; contacts <= 5; ++contacts) {
    formations.push_back(RandomFormation({contacts, contacts <= 2 ? 8 : 5, 0.3, M_PI / 3}, rng));
  }
  formations.push_back(RandomFormation({3, 4, 0.3, M_PI}, rng));  // may contain a line
  std::vector<Contact> corners;  // the paper's face-face: symmetric, non-generic facets
  for (const auto& [x, y] : {std::pair{1.25, 4.12}, {1.25, -4.12}, {-1.25, -4.12}, {-1.25, 4.12}}) {
    corners.push_back(PointContact(Vector3(x, y, -5), Vector3::UnitZ(), 0.3));
  }
  formations.emplace_back("face-face", corners);
  for (const ContactFormation& formation : formations) {
    SCOPED_TRACE(::testing::Message() << formation.name() << " with " << formation.contacts().size()
                                      << " contacts");
    const std::optional<FaceForm> by_dd = ExactFaceForm(formation, ExactMethod::kDoubleDescription);
    const std::optional<FaceForm> by_certificate =
        ExactFaceForm(formation, ExactMethod::kCertifiedFloating);
    ASSERT_TRUE(by_dd.has_value());
    if (!by_certificate.has_value()) continue;
    ++certified;
    EXPECT_TRUE(SameRows(by_dd->inequalities(), by_certificate->inequalities(), 1e-12));
    EXPECT_TRUE(CompareMatrices(RowSpaceProjector(by_dd->equalities()),
                                RowSpaceProjector(by_certificate->equalities()), 1e-12));
  }
  EXPECT_GE(certified, 4);
}

// Degenerate cones, as generated scenes are full of: four coplanar contacts per face (the peg
// on the floor against a wall, the corners shared), a symmetric four-sided pyramid at each
// corner, and repeated contacts. Whichever exact route a cone takes (the certificate seeded by the
// floating result, or the exact double description when the certificate declines), the rows are
// the exact double description's.
TEST(DoubleDescriptionTest, DegenerateConesGiveTheExactDoubleDescriptionsRows) {
  using internal::ExactFaceRows;
  using internal::ExactMethod;
  std::vector<Contact> floor_and_wall;
  for (const auto& [x, y] : {std::pair{1.25, 4.12}, {1.25, -4.12}, {-1.25, -4.12}, {-1.25, 4.12}}) {
    floor_and_wall.push_back(PointContact(Vector3(x, y, -5), Vector3::UnitZ(), 0.3));
  }
  for (const auto& [y, z] : {std::pair{4.12, -5.0}, {-4.12, -5.0}, {-4.12, 5.0}, {4.12, 5.0}}) {
    floor_and_wall.push_back(PointContact(Vector3(1.25, y, z), -Vector3::UnitX(), 0.3));
  }
  std::vector<Contact> pyramids;
  for (const auto& [x, y] : {std::pair{1.0, 1.0}, {1.0, -1.0}, {-1.0, -1.0}, {-1.0, 1.0}}) {
    pyramids.push_back(PointContact(Vector3(x, y, -2), Vector3::UnitZ(), 0.5, 4));
  }
  const Contact once = PointContact(Vector3(0.5, -0.25, -1), Vector3(0, 0.6, 0.8), 0.3);
  const std::vector<ContactFormation> formations = {
      ContactFormation("floor-and-wall", floor_and_wall),
      ContactFormation("floor", std::vector<Contact>(floor_and_wall.begin(), floor_and_wall.begin() + 4)),
      ContactFormation("symmetric-pyramids", pyramids),
      ContactFormation("repeated", {once, once, PointContact(Vector3(0.5, -0.25, -1), Vector3::UnitZ(), 0.3)}),
  };
  for (const ContactFormation& formation : formations) {
    SCOPED_TRACE(formation.name());
    const internal::RationalFaceRows by_dd = *ExactFaceRows(formation, ExactMethod::kDoubleDescription);
    const internal::RationalFaceRows by_auto = *ExactFaceRows(formation, ExactMethod::kAuto);
    EXPECT_TRUE(SameHalfSpaces(by_auto, by_dd));
  }
}

// Contacts that share a plane, rotated in double precision as hypothesize rotates a part to each
// orientation: coplanar only to rounding, so the exact cone has sliver facets that cddlib's
// floating conversion merges, leaves out or doubles. The certificate drops what does not certify,
// finds the rest by turning certified facets about their ridges, and gives exactly the double
// description's face form (the version before gift wrapping declined on all of these).
TEST(DoubleDescriptionTest, CertificateCompletesConesOfContactsCoplanarToRounding) {
  using internal::ExactFaceRows;
  using internal::ExactMethod;
  for (const double angle : {0.1, 0.7}) {
    const std::vector<Contact> contacts = RotatedFloorAndWall(angle);
    for (const std::size_t count : {std::size_t{4}, std::size_t{8}}) {
      SCOPED_TRACE(::testing::Message() << "angle " << angle << ", " << count << " contacts");
      const ContactFormation formation("rotated", std::vector<Contact>(contacts.begin(), contacts.begin() + count));
      const std::optional<internal::RationalFaceRows> certified =
          ExactFaceRows(formation, ExactMethod::kCertifiedFloating);
      ASSERT_TRUE(certified.has_value());
      EXPECT_TRUE(SameHalfSpaces(*certified, *ExactFaceRows(formation, ExactMethod::kDoubleDescription)));
    }
  }
}

// Every facet of a dominant-contact cone, against the exact double description of its exact
// generators: on the rotated floor and wall above, and on the generated peg on the floor (its
// four corners) and on a wall (two corners, two edges), whose pyramids are symmetric and whose
// contacts are coplanar. cddlib's floating conversion, which the dominant-contact cones took
// before qhull's, dropped 32 of the 190 facets of the first corner's cone on the floor and 78 of
// the wall's fourth, and passed its check.
TEST(DoubleDescriptionTest, DominantContactConesHaveEveryFacetOfTheExactCone) {
  std::vector<std::pair<ContactFormation, std::size_t>> cones = {{ContactFormation("rotated", RotatedFloorAndWall(0.1)), 0},
                                                                 {ContactFormation("rotated", RotatedFloorAndWall(0.1)), 7}};
  const Scene scene = LoadScene(std::string(CFID_SOURCE_DIR) + "/examples/scenes/peg-in-hole.json");
  for (const GeneratedFormation& g : Hypothesize(scene).formations) {
    const std::string& name = g.formation.name();
    if (name == "W.v0~floor.f5+W.v1~floor.f5+W.v2~floor.f5+W.v3~floor.f5@o0") {
      for (std::size_t c = 0; c < 4; ++c) cones.emplace_back(g.formation, c);
    }
    if (name == "W.e0~wall_xm.e6+W.e2~wall_xm.e6+W.v0~wall_xm.f1+W.v2~wall_xm.f1@o1") cones.emplace_back(g.formation, 3);
  }
  ASSERT_EQ(cones.size(), 7u);
  for (const auto& [formation, dominant] : cones) {
    SCOPED_TRACE(::testing::Message() << formation.name() << ", dominant contact " << dominant);
    const FaceForm face = ComputeDominantFaceForm(formation, dominant, kDefaultDominantShare);
    const internal::RationalFaceRows exact = internal::ExactDoubleDescription(
        internal::ExactDominantGenerators(formation, dominant, kDefaultDominantShare));
    ASSERT_TRUE(exact.equalities.empty());  // full-dimensional: the rows need no orthogonalising
    EXPECT_TRUE(SameFacets(face.inequalities(), internal::ToFaceForm(exact).inequalities(), kTolerance));
  }
}

// Face-form membership against LP membership (w = H c, c >= 0, solved by cddlib's LP without
// the face form), on unit wrenches, for random cones of 1 to 8 contacts. Points within the band
// |violation| <= kBand of the boundary are not compared: there either answer is right.
TEST(DoubleDescriptionTest, FaceFormMembershipAgreesWithLpMembership) {
  constexpr double kBand = 1e-6;
  constexpr double kLpTolerance = 1e-9;
  constexpr int kConesPerSize = 6;
  constexpr int kWrenchesPerCone = 220;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> gaussian;
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  int compared = 0, excluded = 0, inside = 0;
  for (int contacts = 1; contacts <= 8; ++contacts) {
    for (int cone = 0; cone < kConesPerSize; ++cone) {
      const ContactFormation formation = RandomFormation(
          {contacts, contacts <= 4 ? 8 : 4, 0.2 + 0.4 * uniform(rng), cone % 3 == 2 ? M_PI : M_PI / 3},
          rng);
      const SpanForm span = MakeSpanForm(formation);
      const FaceForm face = ComputeFaceForm(formation, Arithmetic::kExact);
      const Eigen::Index k = span.generators.cols();
      for (int trial = 0; trial < kWrenchesPerCone; ++trial) {
        Eigen::VectorXd c(k);
        Wrench w;
        switch (trial % 3) {
          case 0:  // a non-negative combination: inside (or on a face)
            for (Eigen::Index i = 0; i < k; ++i) c[i] = uniform(rng) < 0.5 ? uniform(rng) : 0.0;
            w = span.generators * c;
            break;
          case 1:  // a mixed combination: in the linear hull, often outside the cone
            for (Eigen::Index i = 0; i < k; ++i) c[i] = gaussian(rng) + 0.5;
            w = span.generators * c;
            break;
          default:  // anywhere
            for (int i = 0; i < 6; ++i) w[i] = gaussian(rng);
        }
        if (w.norm() == 0) continue;
        w.normalize();
        const double inequality =
            face.inequalities().rows() ? (face.inequalities() * w).maxCoeff() : -1.0;
        const double equality =
            face.equalities().rows() ? (face.equalities() * w).cwiseAbs().maxCoeff() : 0.0;
        const bool face_in = inequality < -kBand && equality < 1e-12;
        const bool face_out = inequality > kBand || equality > kBand;
        if (!face_in && !face_out) {
          ++excluded;
          continue;
        }
        const bool lp_in = LpContains(span, w, kLpTolerance);
        ASSERT_EQ(face_in, lp_in) << formation.contacts().size() << " contacts, trial " << trial
                                  << ", A-violation " << inequality << ", E-violation " << equality
                                  << ", LP separation " << LpSeparation(span, w);
        ++compared;
        inside += face_in;
      }
    }
  }
  EXPECT_GE(compared, 10000);
  EXPECT_GT(inside, compared / 5);
  EXPECT_LT(inside, compared * 4 / 5);
  RecordProperty("compared", compared);
  RecordProperty("excluded_boundary_band", excluded);
  std::cout << "compared " << compared << " wrenches (" << inside << " inside), excluded "
            << excluded << " within " << kBand << " of the boundary\n";
}


// A dominant-contact cone spans its formation's hull (its generators are the dominant contact's
// edges and the others' plus its normal). Of the formations the peg-in-hole scene generates at
// resolution 15, this one's dominant-contact cones are slivers that cddlib's floating conversion
// took for 5-dimensional (and its check passed): the face form must have the formation's
// dimension, or the library refuses it.
TEST(DoubleDescriptionTest, DominantContactConesHaveTheirFormationsDimension) {
  Scene scene = LoadScene(std::string(CFID_SOURCE_DIR) + "/examples/scenes/peg-in-hole.json");
  scene.resolution.rotation_levels = 15;
  const std::string name = "W.e2~wall_yp.e9+W.e5~wall_xp.e1+W.e5~wall_yp.e9@o30";
  for (const GeneratedFormation& g : Hypothesize(scene).formations) {
    if (g.formation.name() != name) continue;
    const int dimension = ComputeFaceForm(g.formation).dimension();
    for (std::size_t c = 0; c < g.formation.contacts().size(); ++c) {
      EXPECT_EQ(ComputeDominantFaceForm(g.formation, c, kDefaultDominantShare).dimension(), dimension) << "contact " << c;
    }
    return;
  }
  FAIL() << name << " is not generated";
}

// The per-formation call gives each contact's face form as the per-contact call does, in order:
// on generated formations, the paper's face-face, and two contacts at one point to 1 ulp, whose
// hull is thin by rounding (their dominant-contact cones are flattened to that point's
// 3 dimensions); none for a formation of one contact.
TEST(DoubleDescriptionTest, DominantFaceFormsAreEachContactsInOrder) {
  std::vector<ContactFormation> formations = {ContactFormation(
      "one point", {PointContact(Vector3(0.1, 0.7, 0.3), Vector3(0, 0, 1), 0.5, 4),
                    PointContact(Vector3(std::nextafter(0.1, 1.0), 0.7, 0.3), Vector3(0, 1, 1).normalized(), 0.5, 4)})};
  for (const GeneratedFormation& g :
       Hypothesize(LoadScene(std::string(CFID_SOURCE_DIR) + "/examples/scenes/peg-in-hole.json")).formations) {
    if (g.formation.contacts().size() >= 2 && formations.size() < 4) formations.push_back(g.formation);
  }
  for (const ContactFormation& f : testing::PlateHypotheses()) {
    if (f.name() == "face-face") formations.push_back(f);
  }
  ASSERT_EQ(formations.size(), 5u);
  for (const ContactFormation& formation : formations) {
    const std::vector<FaceForm> all = ComputeDominantFaceForms(formation, kDefaultDominantShare);
    ASSERT_EQ(all.size(), formation.contacts().size()) << formation.name();
    for (std::size_t c = 0; c < all.size(); ++c) {
      const FaceForm one = ComputeDominantFaceForm(formation, c, kDefaultDominantShare);
      EXPECT_EQ(all[c].inequalities(), one.inequalities()) << formation.name() << ", contact " << c;
      EXPECT_EQ(all[c].equalities(), one.equalities()) << formation.name() << ", contact " << c;
    }
  }
  for (const FaceForm& face : ComputeDominantFaceForms(formations.front(), kDefaultDominantShare)) {
    EXPECT_EQ(face.dimension(), 3);
  }
  const ContactFormation alone("alone", {formations.back().contacts().front()});
  EXPECT_TRUE(ComputeDominantFaceForms(alone, kDefaultDominantShare).empty());
}

// Three contacts on one line in the user's geometry, their coordinates rounded to doubles so
// that the exact points leave the line by about 1e-16 (drawn by the agreement campaign,
// `cfid_agreement nnls --seed 7 --first 211`). Their exact cone is 6-dimensional, a sliver whose
// double rows all round to plus or minus one vector: a slab that held the whole hyperplane (the
// negative of an interior wrench passed every row to 2e-15). The face form is the
// 5-dimensional cone the contacts describe; the exact rows stay the sliver's; a cone as thin
// in the geometry itself (the middle point 1e-8 off the line) stays 6-dimensional.
TEST(DoubleDescriptionTest, ContactsCollinearToRoundingGiveTheConeTheyDescribe) {
  const std::array<Contact, 3> collinear = testing::CollinearToRoundingContacts();
  const ContactFormation formation("collinear", {collinear[0], collinear[1], collinear[2]});
  ASSERT_TRUE(internal::ExactFaceRows(formation, internal::ExactMethod::kAuto)->equalities.empty());

  const GeneratorMatrix H = MakeSpanForm(formation).generators.colwise().normalized();
  const FaceForm face = ComputeFaceForm(formation);
  ASSERT_EQ(face.dimension(), 5);
  EXPECT_LE((face.inequalities() * H).maxCoeff(), 1e-12);
  EXPECT_LE((face.equalities() * H).cwiseAbs().maxCoeff(), 1e-12);
  const Wrench interior = H.rowwise().sum();
  const Wrench e = face.equalities().row(0).transpose();
  const Wrench opposite = -interior + e * e.dot(interior);  // in the hull, far outside the cone
  EXPECT_LT((face.inequalities() * interior).maxCoeff(), -0.01 * interior.norm());
  EXPECT_GT((face.inequalities() * opposite).maxCoeff(), 0.1 * opposite.norm());
  for (std::size_t c = 0; c < 3; ++c) {
    EXPECT_EQ(ComputeDominantFaceForm(formation, c, kDefaultDominantShare).dimension(), 5) << "contact " << c;
  }
  // The library holds it and loads it again (the loader checks the dominant cones' dimension).
  const std::string path = testing::TestPath("collinear.cfidlib");
  CompileLibrary({formation}).Save(path);
  EXPECT_EQ(Library::Load(path).formations()[0].face.dimension(), 5);

  Contact off = collinear[2];
  off.point += 1e-8 * (collinear[1].point - collinear[0].point).cross(collinear[2].normal).normalized();
  const ContactFormation thin("thin", {collinear[0], collinear[1], off});
  EXPECT_EQ(ComputeFaceForm(thin).dimension(), 6);
}

// A frictionless contact's only generator is its normal rounded to the direction grid; its
// dominant-contact cone is built on that same direction (PyramidNormal), or the cone of a
// formation of exact rank 4 would have a dominant-contact cone of dimension 5 and the compile
// would refuse it.
TEST(DoubleDescriptionTest, AFrictionlessDominantContactKeepsItsFormationsDimension) {
  const ContactFormation formation(
      "frictionless", {PointContact(Vector3(0.1, 0.2, 0.3), Vector3(0, 0.6, 0.8), 0.5, 4),
                       PointContact(Vector3(1.4, -0.5, 0.75), Vector3(0.48, 0, 0.877496438739212).normalized(), 0)});
  ASSERT_EQ(ComputeFaceForm(formation).dimension(), 4);
  for (std::size_t c = 0; c < 2; ++c) {
    EXPECT_EQ(ComputeDominantFaceForm(formation, c, kDefaultDominantShare).dimension(), 4) << "contact " << c;
  }
  EXPECT_NO_THROW((void)CompileLibrary({formation}));
}

// What counts as thin by rounding is judged with moments about the contacts' centroid and
// without overflow: contacts 1 apart but 1e6 from the origin are 6-dimensional (about the origin
// their moments swamp their forces, and real directions looked as thin as rounding); a
// coordinate of 1e-150 makes the exact generators huge integers and changes nothing; two
// contacts at one point to 1 ulp are one point's 3-dimensional cone.
TEST(DoubleDescriptionTest, ThinByRoundingIsJudgedAboutTheContactsCentroid) {
  const auto contact = [](const Vector3& point, const Vector3& normal) {
    return PointContact(point, normal.normalized(), 0.5, 4);
  };
  const auto dimensions = [](const ContactFormation& formation) {
    std::vector<int> out = {ComputeFaceForm(formation).dimension()};
    for (std::size_t c = 0; formation.contacts().size() >= 2 && c < formation.contacts().size(); ++c) {
      out.push_back(ComputeDominantFaceForm(formation, c, kDefaultDominantShare).dimension());
    }
    return out;
  };
  const Vector3 far(1e6, 2e6, -3e6);
  EXPECT_EQ(dimensions(ContactFormation("far", {contact(far, Vector3(0, 0, 1)),
                                                contact(far + Vector3(1, 0, 0), Vector3(0, 0.3, 1)),
                                                contact(far + Vector3(0, 1, 0), Vector3(0.2, 0, 1))})),
            (std::vector<int>{6, 6, 6, 6}));
  EXPECT_EQ(dimensions(ContactFormation("tiny", {contact(Vector3(1e-150, 1, 2), Vector3(0, 0, 1))})),
            (std::vector<int>{3}));
  EXPECT_EQ(dimensions(ContactFormation("tinier", {contact(Vector3(1e-300, 1, 2), Vector3(0, 0, 1)),
                                                   contact(Vector3(1, 0, 0), Vector3(0, 1, 1))})),
            (std::vector<int>{5, 5, 5}));
  EXPECT_EQ(dimensions(ContactFormation("one point", {contact(Vector3(0.1, 0.7, 0.3), Vector3(0, 0, 1)),
                                                      contact(Vector3(std::nextafter(0.1, 1.0), 0.7, 0.3),
                                                              Vector3(0, 1, 1))})),
            (std::vector<int>{3, 3, 3}));
}


// ToFaceForm rounds each row's entries divided by its largest without forming the rational
// quotients; the doubles must be those of the quotients (mpq_get_d, which truncates), bit for bit,
// since the library file stores them.
TEST(DoubleDescriptionTest, UnitRowsAreTheRationalQuotientsRounded) {
  std::mt19937_64 random(17);
  auto integer = [&](int bits) -> mpz_class {
    mpz_class z = 0;
    for (int b = 0; b < bits; b += 32) z = (z << 32) + static_cast<unsigned>(random());
    return mpz_class(z >> static_cast<mp_bitcnt_t>((bits + 31) / 32 * 32 - bits)) + 1;
  };
  auto entry = [&](int bits, int denominator_bits) -> mpq_class {
    mpq_class x(integer(bits), denominator_bits > 0 ? integer(denominator_bits) : mpz_class(1));
    x.canonicalize();
    if (random() % 2 == 0) x = -x;
    return random() % 7 == 0 ? mpq_class(0) : x;
  };
  internal::RationalFaceRows rows;
  for (int t = 0; t < 3000; ++t) {
    internal::RationalVector6 row;
    const int spread = static_cast<int>(random() % 4);
    for (mpq_class& x : row) {
      const int bits = 1 + static_cast<int>(random() % (spread == 0 ? 8 : spread == 1 ? 64 : spread == 2 ? 300 : 1200));
      x = entry(bits, random() % 2 == 0 ? 0 : 1 + static_cast<int>(random() % 200));
    }
    if (t % 5 == 0) row[t % 6] = -row[(t + 1) % 6];  // two largest entries of equal size
    if (std::all_of(row.begin(), row.end(), [](const mpq_class& x) { return sgn(x) == 0; })) row[0] = 1;
    rows.inequalities.push_back(row);
  }
  // Entries in the subnormal range of the quotient, and just above it.
  rows.inequalities.push_back({mpq_class(mpz_class(1) << 1100), 1, -3, 0, 0, 0});
  rows.inequalities.push_back({mpq_class(mpz_class(1) << 1010), 1, -3, mpq_class(1, 7), 0, 0});
  rows.inequalities.push_back({mpq_class(1, mpz_class(1) << 900), mpq_class(1, 3), 0, 0, 0, -1});

  RowMatrix expected(static_cast<Eigen::Index>(rows.inequalities.size()), 6);
  for (std::size_t i = 0; i < rows.inequalities.size(); ++i) {
    mpq_class largest = 0;
    for (const mpq_class& x : rows.inequalities[i]) largest = std::max(largest, mpq_class(abs(x)));
    for (int j = 0; j < 6; ++j) expected(static_cast<Eigen::Index>(i), j) = mpq_class(rows.inequalities[i][j] / largest).get_d();
    expected.row(static_cast<Eigen::Index>(i)).normalize();
  }
  const RowMatrix unit = internal::ToFaceForm(rows).inequalities();
  ASSERT_EQ(unit.rows(), expected.rows());
  for (Eigen::Index i = 0; i < unit.rows(); ++i) {
    for (int j = 0; j < 6; ++j) {
      ASSERT_EQ(std::memcmp(&unit(i, j), &expected(i, j), sizeof(double)), 0)
          << "row " << i << " entry " << j << ": " << unit(i, j) << " against " << expected(i, j);
    }
  }
}

}  // namespace
}  // namespace cfid
