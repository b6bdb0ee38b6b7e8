// Span form (eqs. 15, 26) and the face-form container.

#include <gtest/gtest.h>

#include "cfid/common/error.hpp"
#include "cfid/model/cone.hpp"
#include "support/eigen_compare.hpp"
#include "support/quadrant_cone.hpp"

namespace cfid {
namespace {

using testing::CompareMatrices;

constexpr double kTolerance = 1e-12;

TEST(SpanFormTest, GeneratorsAreEdgesAndTheirMomentsContactByContact) {
  Contact a;
  a.point = Vector3(1, 2, -5);
  a.normal = Vector3::UnitZ();
  a.mu = 0.3;
  a.pyramid_sides = 4;
  Contact b = a;
  b.point = Vector3(-1, 0.5, -5);
  b.mu = 0;
  const ContactFormation formation("pair", {a, b});
  const SpanForm span = MakeSpanForm(formation);
  ASSERT_EQ(span.generators.cols(), 5);
  const Eigen::Matrix3Xd edges = FrictionPyramidEdges(a);
  for (int k = 0; k < 4; ++k) {
    EXPECT_TRUE(CompareMatrices(span.generators.col(k).head<3>(), edges.col(k), 0.0));
    EXPECT_TRUE(CompareMatrices(span.generators.col(k).tail<3>(), a.point.cross(Vector3(edges.col(k))),
                                kTolerance));
  }
  // The frictionless contact contributes [n ; r x n].
  EXPECT_TRUE(CompareMatrices(span.generators.col(4),
                              (Wrench() << 0, 0, 1, 0.5, 1, 0).finished(), kTolerance));
}

TEST(FaceFormTest, ViolationIsTheLargestRowResidual) {
  // The positive quadrant cone in (fx, fy), with fz = mx = my = mz = 0.
  const FaceForm face = testing::QuadrantFaceForm();
  EXPECT_EQ(face.dimension(), 2);
  // Inside a lower-dimensional cone the equalities hold with equality: the violation is 0.
  EXPECT_DOUBLE_EQ(face.Violation((Wrench() << 2, 3, 0, 0, 0, 0).finished()), 0.0);
  EXPECT_DOUBLE_EQ(face.Violation((Wrench() << 2, -3, 0, 0, 0, 0).finished()), 3.0);
  EXPECT_DOUBLE_EQ(face.Violation((Wrench() << 2, 3, 0, 0, -0.5, 0).finished()), 0.5);
  EXPECT_TRUE(face.Contains((Wrench() << 2, 3, 0, 0, 1e-10, 0).finished(), 1e-9));
  EXPECT_FALSE(face.Contains((Wrench() << 2, 3, 0, 0, 1e-8, 0).finished(), 1e-9));
}

TEST(FaceFormTest, RejectsRowsWithoutUnitNorm) {
  RowMatrix A(1, 6);
  A << -2, 0, 0, 0, 0, 0;
  EXPECT_THROW(FaceForm(A, RowMatrix(0, 6)), Error);
  EXPECT_THROW(FaceForm(RowMatrix(0, 6), A), Error);
}

}  // namespace
}  // namespace cfid
