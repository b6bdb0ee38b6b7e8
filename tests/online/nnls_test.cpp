// Lawson–Hanson NNLS: KKT conditions, and agreement with exhaustive search over active sets.

#include <random>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "cfid/common/error.hpp"
#include "cfid/online/nnls.hpp"

namespace cfid {
namespace {

constexpr double kTolerance = 1e-9;

// The NNLS optimum by brute force: the best non-negative least-squares solution over every
// support set (the optimum is the LS solution on its support).
double ExhaustiveResidual(const Eigen::MatrixXd& M, const Eigen::VectorXd& b) {
  double best = b.norm();
  const int n = static_cast<int>(M.cols());
  for (int mask = 1; mask < (1 << n); ++mask) {
    std::vector<int> support;
    for (int j = 0; j < n; ++j) if (mask >> j & 1) support.push_back(j);
    if (static_cast<int>(support.size()) > M.rows()) continue;
    const Eigen::MatrixXd Ms = M(Eigen::all, support);
    const Eigen::VectorXd c = Ms.colPivHouseholderQr().solve(b);
    if (c.minCoeff() < 0) continue;
    best = std::min(best, (Ms * c - b).norm());
  }
  return best;
}

// KKT for min ‖Mc - b‖², c >= 0: c >= 0, gradient g = M^T (b - M c) <= 0, g_j = 0 where c_j > 0.
void ExpectKkt(const Eigen::MatrixXd& M, const Eigen::VectorXd& b, const Eigen::VectorXd& c) {
  const double scale = M.norm() * std::max(1.0, b.norm());
  EXPECT_GE(c.minCoeff(), 0.0);
  const Eigen::VectorXd g = M.transpose() * (b - M * c);
  for (Eigen::Index j = 0; j < c.size(); ++j) {
    EXPECT_LE(g[j], kTolerance * scale) << "column " << j;
    if (c[j] > 0) {
      EXPECT_NEAR(g[j], 0.0, kTolerance * scale) << "column " << j;
    }
  }
}

TEST(NonNegativeLeastSquaresTest, SatisfiesKktAndMatchesExhaustiveSearch) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> gaussian;
  NonNegativeLeastSquares nnls(12);
  for (int trial = 0; trial < 300; ++trial) {
    const int rows = 6 + trial % 2;
    const int cols = 1 + trial % 12;
    Eigen::MatrixXd M(rows, cols);
    Eigen::VectorXd b(rows);
    for (Eigen::Index i = 0; i < M.size(); ++i) M.data()[i] = gaussian(rng);
    for (int i = 0; i < rows; ++i) b[i] = gaussian(rng);
    ASSERT_EQ(nnls.compute(M, b).info(), SolverInfo::kSuccess);
    ExpectKkt(M, b, nnls.solution());
    EXPECT_NEAR(nnls.residual_norm(), ExhaustiveResidual(M, b), kTolerance);
    EXPECT_TRUE(nnls.residual().isApprox(M * nnls.solution() - b));
  }
}

TEST(NonNegativeLeastSquaresTest, ColumnsOfVeryDifferentScalesAreAllConsidered) {
  // A column a million times shorter than another still enters when it helps.
  std::mt19937_64 rng(9);
  std::normal_distribution<double> gaussian;
  std::uniform_real_distribution<double> exponent(-6.0, 6.0);
  NonNegativeLeastSquares nnls(10);
  for (int trial = 0; trial < 500; ++trial) {
    Eigen::MatrixXd M(6, 10);
    Eigen::VectorXd b(6);
    for (Eigen::Index i = 0; i < M.size(); ++i) M.data()[i] = gaussian(rng);
    for (int j = 0; j < 10; ++j) M.col(j) *= std::pow(10.0, exponent(rng));
    for (int i = 0; i < 6; ++i) b[i] = gaussian(rng);
    ASSERT_EQ(nnls.compute(M, b).info(), SolverInfo::kSuccess);
    EXPECT_NEAR(nnls.residual_norm(), ExhaustiveResidual(M, b), 1e-7) << "trial " << trial;
  }
}

TEST(NonNegativeLeastSquaresTest, HandlesDependentAndRepeatedColumns) {
  // Columns of a 3-D subspace of R^6, repeated: the degenerate shape of a point contact's cone.
  std::mt19937_64 rng(5);
  std::normal_distribution<double> gaussian;
  Eigen::MatrixXd basis(6, 3);
  for (Eigen::Index i = 0; i < basis.size(); ++i) basis.data()[i] = gaussian(rng);
  NonNegativeLeastSquares nnls(16);
  for (int trial = 0; trial < 100; ++trial) {
    Eigen::MatrixXd M(6, 16);
    for (int j = 0; j < 8; ++j) {
      M.col(j) = basis * Eigen::Vector3d(gaussian(rng), gaussian(rng), gaussian(rng));
      M.col(8 + j) = 2.0 * M.col(j);
    }
    Eigen::VectorXd b(6);
    for (int i = 0; i < 6; ++i) b[i] = gaussian(rng);
    ASSERT_EQ(nnls.compute(M, b).info(), SolverInfo::kSuccess);
    ExpectKkt(M, b, nnls.solution());
  }
}

TEST(NonNegativeLeastSquaresTest, ColumnsDependentUpToRoundingAreTreatedAsDependent) {
  // Problem 26725 of the agreement campaign (`cfid_agreement nnls --seed 1 --first 26725
  // --count 1`): M = U V of rank 2, formed in double, so that exactly its three columns are
  // independent by a singular value about 1e-17 of the largest, and the exact optimum (0.5697)
  // needs coefficients near 1e17. The solver's answer is the exact optimum of the rank-2 matrix
  // that the data cannot tell from M (the smallest singular direction removed), and satisfies
  // M's KKT conditions.
  Eigen::MatrixXd M(4, 3);
  M << 3.3663430415204858, -0.10456559473804294, 2.9586492353938465,
       1.434820931115331, -0.043868079565406018, -0.31076073744732452,
       1.8243793523927392, -0.055868429348863977, -0.19310667104592422,
       2.5009266840472462, -0.077018830349538686, 0.70543553341435061;
  Eigen::VectorXd b(4);
  b << -1.2510020671596314, -0.10162858849156671, -1.5246354838314693, 0.82262087209779777;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::VectorXd sigma = svd.singularValues();
  ASSERT_LT(sigma[2], 1e-15 * sigma[0]);
  const Eigen::MatrixXd rank2 = M - sigma[2] * svd.matrixU().col(2) * svd.matrixV().col(2).transpose();

  NonNegativeLeastSquares nnls(3);
  ASSERT_EQ(nnls.compute(M, b).info(), SolverInfo::kSuccess);
  const double residual = nnls.residual_norm();
  const Eigen::VectorXd c = nnls.solution();
  EXPECT_NEAR(residual, 1.8489176986592621, 1e-12);
  ExpectKkt(M, b, c);
  ASSERT_EQ(nnls.compute(rank2, b).info(), SolverInfo::kSuccess);
  EXPECT_NEAR(nnls.residual_norm(), residual, 1e-12);
  EXPECT_NEAR(ExhaustiveResidual(rank2, b), residual, 1e-12);
}

TEST(NonNegativeLeastSquaresTest, PointInsideTheConeHasZeroResidual) {
  Eigen::MatrixXd M = Eigen::MatrixXd::Identity(6, 6);
  Eigen::VectorXd b(6);
  b << 1, 2, 3, 4, 5, 6;
  NonNegativeLeastSquares nnls(6);
  EXPECT_NEAR(nnls.compute(M, b).residual_norm(), 0.0, kTolerance);
  b[2] = -3;  // the nearest point drops the negative component
  EXPECT_NEAR(nnls.compute(M, b).residual_norm(), 3.0, kTolerance);
  EXPECT_EQ(nnls.solution()[2], 0.0);
}

TEST(NonNegativeLeastSquaresTest, RejectsProblemsLargerThanItsSize) {
  NonNegativeLeastSquares nnls(4);
  EXPECT_THROW(nnls.compute(Eigen::MatrixXd::Identity(6, 5), Eigen::VectorXd::Zero(6)), Error);
  EXPECT_THROW(nnls.compute(Eigen::MatrixXd::Identity(9, 4), Eigen::VectorXd::Zero(9)), Error);
}

}  // namespace
}  // namespace cfid
