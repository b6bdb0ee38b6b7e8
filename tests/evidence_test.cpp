// The specific method's statistics (evidence.hpp): the chi-square upper tail against published
// quantiles and its own identities, the residual degrees of freedom, the dimension penalty and
// the log evidence.

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "cfid/evidence.hpp"

namespace cfid {
namespace {

const double kSqrt2Pi = std::sqrt(2 * M_PI);

// Quantiles of the chi-square distribution for 1..6 degrees of freedom (standard tables, six
// decimals): P(X >= x) = 0.05 and 0.001.
constexpr double kQuantile05[6] = {3.841459, 5.991465, 7.814728, 9.487729, 11.070498, 12.591587};
constexpr double kQuantile001[6] = {10.827566, 13.815511, 16.266236, 18.466827, 20.515006,
                                    22.457744};

TEST(EvidenceTest, ChiSquareUpperTailMatchesTabulatedQuantiles) {
  for (int dof = 1; dof <= 6; ++dof) {
    SCOPED_TRACE(::testing::Message() << "dof " << dof);
    // The quantiles are rounded to 5e-7; the density there is below 0.2, so the tail is
    // known to 1e-7.
    EXPECT_NEAR(ChiSquareUpperTail(dof, kQuantile05[dof - 1]), 0.05, 2e-7);
    EXPECT_NEAR(ChiSquareUpperTail(dof, kQuantile001[dof - 1]), 0.001, 2e-8);
  }
}

TEST(EvidenceTest, ChiSquareUpperTailIsOneAtAndBelowZero) {
  for (int dof = 1; dof <= 6; ++dof) {
    EXPECT_EQ(ChiSquareUpperTail(dof, 0.0), 1.0) << dof;
    EXPECT_EQ(ChiSquareUpperTail(dof, -0.0), 1.0) << dof;
    EXPECT_EQ(ChiSquareUpperTail(dof, -3.0), 1.0) << dof;
    EXPECT_EQ(ChiSquareUpperTail(dof, -std::numeric_limits<double>::infinity()), 1.0) << dof;
    // Continuous at zero from the right.
    EXPECT_NEAR(ChiSquareUpperTail(dof, 1e-12), 1.0, 1e-6) << dof;
  }
}

TEST(EvidenceTest, ChiSquareUpperTailDecreasesMonotonicallyToZero) {
  for (int dof = 1; dof <= 6; ++dof) {
    SCOPED_TRACE(::testing::Message() << "dof " << dof);
    double previous = 1.0;
    for (double x = 0.01; x <= 200; x *= 1.05) {
      const double p = ChiSquareUpperTail(dof, x);
      EXPECT_GE(p, 0.0) << x;
      EXPECT_LE(p, 1.0) << x;
      EXPECT_LT(p, previous) << x;
      previous = p;
    }
    EXPECT_LT(previous, 1e-30);
    // Far in the tail: zero, never negative or NaN. (x = d² of a reading within the largest
    // accepted, kMaxReadingBoxes, stays below 1e30; beyond about 1e200, and at infinity, the
    // series gives 0 * inf = NaN for dof >= 3: reported, not asserted here.)
    for (double x : {2e3, 1e6, 1e30, 1e100}) EXPECT_EQ(ChiSquareUpperTail(dof, x), 0.0) << x;
  }
}

TEST(EvidenceTest, ChiSquareUpperTailHasTheClosedFormsOfOneAndTwoDegrees) {
  for (double x : {0.1, 0.5, 1.0, 2.0, 5.0, 10.0, 30.0}) {
    EXPECT_NEAR(ChiSquareUpperTail(1, x), std::erfc(std::sqrt(x / 2)), 1e-15) << x;
    EXPECT_NEAR(ChiSquareUpperTail(2, x), std::exp(-x / 2), 1e-15) << x;
  }
}

// Q(k + 2, x) = Q(k, x) + (x/2)^{k/2} e^{-x/2} / Γ(k/2 + 1): each step adds one term of the
// density's series, an identity independent of how the function sums it.
TEST(EvidenceTest, ChiSquareUpperTailSatisfiesTheRecurrenceInTheDegrees) {
  for (int dof = 1; dof <= 4; ++dof) {
    for (double x : {0.2, 1.0, 3.0, 7.5, 15.0}) {
      const double step = std::pow(x / 2, dof / 2.0) * std::exp(-x / 2) / std::tgamma(dof / 2.0 + 1);
      EXPECT_NEAR(ChiSquareUpperTail(dof + 2, x), ChiSquareUpperTail(dof, x) + step, 1e-14)
          << "dof " << dof << ", x " << x;
    }
  }
}

// The mean of a chi-square variable with k degrees of freedom is k = ∫_0^∞ P(X >= x) dx.
TEST(EvidenceTest, ChiSquareUpperTailIntegratesToTheMean) {
  for (int dof = 1; dof <= 6; ++dof) {
    // Simpson's rule on x = u² (dx = 2u du), which removes the 1/sqrt(x) edge of dof 1.
    const int n = 20000;
    const double u_max = 12;  // x up to 144: the tail beyond is below 1e-25
    const double h = u_max / n;
    double sum = 0;
    for (int i = 0; i <= n; ++i) {
      const double u = i * h;
      const double f = 2 * u * ChiSquareUpperTail(dof, u * u);
      sum += f * (i == 0 || i == n ? 1 : (i % 2 == 1 ? 4 : 2));
    }
    EXPECT_NEAR(sum * h / 3, dof, 1e-6) << dof;
  }
}

TEST(EvidenceTest, ResidualDegreesOfFreedomIsSixMinusTheDimensionButAtLeastOne) {
  EXPECT_EQ(ResidualDegreesOfFreedom(6), 1);
  EXPECT_EQ(ResidualDegreesOfFreedom(5), 1);
  EXPECT_EQ(ResidualDegreesOfFreedom(4), 2);
  EXPECT_EQ(ResidualDegreesOfFreedom(3), 3);
  EXPECT_EQ(ResidualDegreesOfFreedom(2), 4);
  EXPECT_EQ(ResidualDegreesOfFreedom(1), 5);
  EXPECT_EQ(ResidualDegreesOfFreedom(0), 6);
}

TEST(EvidenceTest, DimensionPenaltyIsTheClippedLogOfTheNormOverRootTwoPi) {
  EXPECT_EQ(DimensionPenalty(0.0), 0.0);
  EXPECT_EQ(DimensionPenalty(1.0), 0.0);
  EXPECT_EQ(DimensionPenalty(kSqrt2Pi), 0.0);
  EXPECT_NEAR(DimensionPenalty(kSqrt2Pi * std::exp(1.0)), 1.0, 1e-14);
  EXPECT_NEAR(DimensionPenalty(kSqrt2Pi * std::exp(7.5)), 7.5, 1e-13);
  for (double s : {0.5, 2.0, 2.6, 10.0, 393.0, 1e6}) {
    EXPECT_NEAR(DimensionPenalty(s), std::max(0.0, std::log(s / kSqrt2Pi)), 1e-14) << s;
    EXPECT_GE(DimensionPenalty(s), 0.0) << s;
  }
  // Increasing in s beyond sqrt(2π).
  EXPECT_LT(DimensionPenalty(3.0), DimensionPenalty(30.0));
}

TEST(EvidenceTest, LogEvidenceIsMinusHalfTheSquaredDistanceMinusThePenaltyPerDimension) {
  EXPECT_EQ(LogEvidence(0.0, 0, 5.0), 0.0);
  EXPECT_DOUBLE_EQ(LogEvidence(2.0, 0, 5.0), -2.0);
  EXPECT_DOUBLE_EQ(LogEvidence(0.0, 3, 1.5), -4.5);
  EXPECT_DOUBLE_EQ(LogEvidence(3.0, 6, 0.25), -4.5 - 1.5);
  EXPECT_DOUBLE_EQ(LogEvidence(1.0, 5, 0.0), -0.5);
  // The dimension trade: with penalty λ, a cone one dimension larger must be closer by
  // d² difference 2λ to tie.
  const double lambda = 2.0;
  EXPECT_DOUBLE_EQ(LogEvidence(std::sqrt(2 * lambda), 3, lambda), LogEvidence(0.0, 4, lambda));
}

}  // namespace
}  // namespace cfid
