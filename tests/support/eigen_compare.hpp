#pragma once
// CompareMatrices in the style of Drake's common/test_utilities/eigen_matrix_compare.h: an
// AssertionResult that prints both matrices and the largest difference.

#include <cmath>
#include <sstream>

#include <Eigen/Core>
#include <gtest/gtest.h>

namespace cfid::testing {

template <typename A, typename B>
::testing::AssertionResult CompareMatrices(const Eigen::MatrixBase<A>& a,
                                           const Eigen::MatrixBase<B>& b, double tolerance) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure() << "sizes differ: " << a.rows() << "x" << a.cols()
                                         << " vs " << b.rows() << "x" << b.cols();
  }
  double worst = 0;
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    for (Eigen::Index j = 0; j < a.cols(); ++j) {
      const double d = std::abs(static_cast<double>(a(i, j)) - static_cast<double>(b(i, j)));
      if (!(d <= tolerance)) worst = std::isnan(d) ? d : std::max(worst, d);
    }
  }
  if (worst == 0) return ::testing::AssertionSuccess();
  std::ostringstream out;
  out << "largest difference " << worst << " exceeds " << tolerance << "\nfirst:\n"
      << a << "\nsecond:\n" << b;
  return ::testing::AssertionFailure() << out.str();
}

}  // namespace cfid::testing
