// The specific method's model (evidence.hpp): the chi-square upper tail against published
// quantiles and its own identities, the residual degrees of freedom, the prior's mixture weights
// and the densities the likelihood is made of.

#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "cfid/online/evidence.hpp"

namespace cfid {
namespace {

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

// The weights of a formation's prior mixture (docs/identification.md, "The model").
double WeightOf(const std::vector<MixtureTerm>& terms, std::size_t component) {
  for (const MixtureTerm& t : terms) {
    if (t.component == component) return t.weight;
  }
  return 0;
}

double Total(const std::vector<MixtureTerm>& terms) {
  double sum = 0;
  for (const MixtureTerm& t : terms) sum += t.weight;
  return sum;
}

TEST(EvidenceTest, LoadMixtureOfTheFaceFaceFormation) {
  // Four contacts (cones 1..4), their dominant-contact cones (11..14), the own cone 0, four
  // vertex-faces (the contacts' own cones, one contact each) and four edge-faces (5..8, two
  // contacts each) inside it.
  const double eta1 = 0.1, eta2 = 0.15, q = 0.03;
  const std::vector<std::pair<std::size_t, int>> nested = {{1, 1}, {2, 1}, {3, 1}, {4, 1},
                                                           {5, 2}, {6, 2}, {7, 2}, {8, 2}};
  const std::vector<MixtureTerm> terms = LoadMixture({eta1, eta2, q}, 0, {1, 2, 3, 4}, {11, 12, 13, 14}, nested);
  EXPECT_EQ(terms.size(), 13u);  // the contacts' cones merged with the vertex-faces
  const double rest = 1 - eta1 - eta2;
  const double some = 1 - std::pow(q, 4);
  const double corner = eta1 / 4 + rest * std::pow(q, 3) * (1 - q) / some;
  const double edge = rest * q * q * (1 - q) * (1 - q) / some;
  for (std::size_t c = 1; c <= 4; ++c) EXPECT_NEAR(WeightOf(terms, c), corner, 1e-15) << c;
  for (std::size_t c = 11; c <= 14; ++c) EXPECT_NEAR(WeightOf(terms, c), eta2 / 4, 1e-15) << c;
  for (std::size_t c = 5; c <= 8; ++c) EXPECT_NEAR(WeightOf(terms, c), edge, 1e-15) << c;
  EXPECT_NEAR(WeightOf(terms, 0), 1 - 4 * corner - eta2 - 4 * edge, 1e-15);
  EXPECT_NEAR(Total(terms), 1.0, 1e-15);
}

TEST(EvidenceTest, LoadMixtureOfOneContactIsItsOwnConeAndWithoutPriorsTheOwnConeAlone) {
  const std::vector<MixtureTerm> one = LoadMixture({0.1, 0.1, 0.03}, 7, {7}, {}, {});
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].component, 7u);
  EXPECT_EQ(one[0].weight, 1.0);
  // η₁ = η₂ = q = 0: nothing but the formation's own cone carries weight.
  const std::vector<MixtureTerm> plain = LoadMixture({0, 0, 0}, 0, {1, 2}, {3, 4}, {{1, 1}, {2, 1}});
  EXPECT_EQ(WeightOf(plain, 0), 1.0);
  EXPECT_EQ(WeightOf(plain, 1), 0.0);
  EXPECT_EQ(WeightOf(plain, 3), 0.0);
}

TEST(EvidenceTest, LoadMixtureScalesTooManyNestedConesDown) {
  // Ten formations of one contact fewer inside a two-contact one: their weights would sum past
  // what the own cone can spare, and are scaled down so that it keeps
  // (1 - η₁ - η₂)(1 - q)^2/(1 - q^2).
  const double eta1 = 0.2, eta2 = 0.1, q = 0.3;
  std::vector<std::pair<std::size_t, int>> nested;
  for (std::size_t c = 10; c < 20; ++c) nested.emplace_back(c, 1);
  const std::vector<MixtureTerm> terms = LoadMixture({eta1, eta2, q}, 0, {1, 2}, {3, 4}, nested);
  EXPECT_NEAR(WeightOf(terms, 0), (1 - eta1 - eta2) * (1 - q) * (1 - q) / (1 - q * q), 1e-15);
  EXPECT_NEAR(WeightOf(terms, 1), eta1 / 2, 1e-15);
  EXPECT_NEAR(WeightOf(terms, 4), eta2 / 2, 1e-15);
  EXPECT_NEAR(Total(terms), 1.0, 1e-14);
  for (const MixtureTerm& t : terms) EXPECT_GE(t.weight, 0.0);
}

TEST(EvidenceTest, ConeAndBallDensities) {
  // An orthant of R^3 (an eighth of the sphere of area 4π): density 2 / π per unit area.
  EXPECT_NEAR(LogConeDensity(3, 0.125), -std::log(0.125 * 4 * M_PI), 1e-14);
  EXPECT_NEAR(LogConeDensity(6, 1e-5), -std::log(1e-5 * std::pow(M_PI, 3)), 1e-12);
  EXPECT_NEAR(LogConeDensity(1, 0.5), 0.0, 1e-15);  // a ray: the two points of S^0, one of them
  EXPECT_EQ(LogBallVolume(0, 0.5), 0.0);
  EXPECT_NEAR(LogBallVolume(1, 0.5), std::log(1.0), 1e-15);
  EXPECT_NEAR(LogBallVolume(2, 0.5), std::log(M_PI * 0.25), 1e-15);
  EXPECT_NEAR(LogBallVolume(3, 2.0), std::log(4.0 / 3 * M_PI * 8), 1e-14);
  EXPECT_NEAR(LogGaussianDensity(3, 2.0), -2.0 - 1.5 * std::log(2 * M_PI), 1e-14);
  EXPECT_EQ(LogRadialDensity(3, 0.5), 0.0);  // no scale below one noise standard deviation
  EXPECT_NEAR(LogRadialDensity(3, 100.0), -3 * std::log(100.0), 1e-13);
  EXPECT_NEAR(LogClosedFormLikelihood(1.5, 3, 0.02, 50.0),
              LogGaussianDensity(3, 1.5) + LogConeDensity(3, 0.02) + LogRadialDensity(3, 50.0), 1e-14);
}

}  // namespace
}  // namespace cfid
