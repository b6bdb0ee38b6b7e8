// The floating conversion by qhull on cones whose face forms are known: rays, lines, half-spaces
// (the hull through the origin) and pointed cones (the section), lower-dimensional ones in their
// hull, and its refusals.

#include <cmath>
#include <limits>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "cfid/common/error.hpp"
#include "offline/cone_hull.hpp"

namespace cfid {
namespace {

constexpr double kRank = 1e-7;

GeneratorMatrix Columns(std::initializer_list<Eigen::Matrix<double, 6, 1>> columns) {
  GeneratorMatrix out(6, static_cast<Eigen::Index>(columns.size()));
  Eigen::Index k = 0;
  for (const auto& c : columns) out.col(k++) = c.normalized();
  return out;
}

Eigen::Matrix<double, 6, 1> W(double a, double b, double c, double d = 0, double e = 0, double f = 0) {
  return (Eigen::Matrix<double, 6, 1>() << a, b, c, d, e, f).finished();
}

// Whether `rows` holds a row within 1e-12 of `expected` (normalised).
bool HasRow(const RowMatrix& rows, const Eigen::Matrix<double, 6, 1>& expected) {
  for (Eigen::Index i = 0; i < rows.rows(); ++i) {
    if ((rows.row(i).transpose() - expected.normalized()).norm() < 1e-12) return true;
  }
  return false;
}

TEST(ConeHullTest, ARayHasOneInequalityAndFiveEqualities) {
  RowMatrix A, E;
  internal::FloatingConeFacets(Columns({W(1, 2, 0), W(2, 4, 0)}), kRank, A, E);
  ASSERT_EQ(A.rows(), 1);
  EXPECT_EQ(E.rows(), 5);
  EXPECT_TRUE(HasRow(A, W(-1, -2, 0)));
  EXPECT_LT((E * W(1, 2, 0)).norm(), 1e-15);
}

TEST(ConeHullTest, ALineHasNoInequality) {
  RowMatrix A, E;
  internal::FloatingConeFacets(Columns({W(0, 0, 1), W(0, 0, -1)}), kRank, A, E);
  EXPECT_EQ(A.rows(), 0);
  EXPECT_EQ(E.rows(), 5);
}

// Holds the line of x and y: no section, the facets come from the hull of the origin.
TEST(ConeHullTest, AHalfPlaneOfThreeDimensionsIsItsOneFacet) {
  RowMatrix A, E;
  internal::FloatingConeFacets(Columns({W(1, 0, 0), W(-1, 0, 0), W(0, 1, 0), W(0, -1, 0), W(0, 0, 1)}), kRank, A, E);
  ASSERT_EQ(A.rows(), 1);
  EXPECT_EQ(E.rows(), 3);
  EXPECT_TRUE(HasRow(A, W(0, 0, -1)));
}

// A generator at 90 degrees from the mean of the unit generators: no section, the hull of the
// origin too.
TEST(ConeHullTest, AWideConeIsTheHullThroughTheOrigin) {
  RowMatrix A, E;
  internal::FloatingConeFacets(Columns({W(1, 0, 0), W(-1, 0.001, 0), W(0, 1, 0), W(0, 0, 1)}), kRank, A, E);
  EXPECT_EQ(E.rows(), 3);
  EXPECT_EQ(A.rows(), 3);
  EXPECT_TRUE(HasRow(A, W(0, 0, -1)));
  EXPECT_TRUE(HasRow(A, W(0, -1, 0)));         // through (1, 0, 0) and z
  EXPECT_TRUE(HasRow(A, W(-0.001, -1, 0)));    // through (-1, 0.001, 0) and z
}

// The cone over a cube, in four of the six dimensions: on its section, the cube's six faces,
// each held by four coplanar generators and given once, whatever pieces qhull cuts it into.
TEST(ConeHullTest, APointedConeHasEachFacetOnce) {
  GeneratorMatrix cube(6, 8);
  for (int k = 0; k < 8; ++k) {
    cube.col(k) = W(k & 1 ? 1 : -1, k & 2 ? 1 : -1, k & 4 ? 1 : -1, 3, 0, 0).normalized();
  }
  RowMatrix A, E;
  internal::FloatingConeFacets(cube, kRank, A, E);
  EXPECT_EQ(E.rows(), 2);
  ASSERT_EQ(A.rows(), 6);
  for (int axis = 0; axis < 3; ++axis) {
    for (const double side : {-1.0, 1.0}) {
      Eigen::Matrix<double, 6, 1> row = W(0, 0, 0, -1.0 / 3);
      row[axis] = side;
      EXPECT_TRUE(HasRow(A, row)) << axis << " " << side;
    }
  }
}

TEST(ConeHullTest, NonFiniteOrZeroGeneratorsAreRefused) {
  RowMatrix A, E;
  GeneratorMatrix bad = Columns({W(1, 0, 0), W(0, 1, 0)});
  bad(0, 1) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(internal::FloatingConeFacets(bad, kRank, A, E), Error);
  EXPECT_THROW(internal::FloatingConeFacets(GeneratorMatrix::Zero(6, 2), kRank, A, E), Error);
}

}  // namespace
}  // namespace cfid
