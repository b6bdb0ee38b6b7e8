// Batched face-form membership: the blocked kernel against a direct count, and the meaning of the
// tolerance.

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "cfid/common/error.hpp"
#include "cfid/offline/double_description.hpp"
#include "cfid/online/membership.hpp"
#include "cfid/online/monte_carlo.hpp"
#include "support/quadrant_cone.hpp"
#include "support/random_formations.hpp"

namespace cfid {
namespace {

using testing::RandomFormation;

const Wrench kHalfWidths = (Wrench() << 0.0445, 0.0445, 0.0445, 1.356, 1.356, 1.356).finished();

SensorModel SensorInC(const Wrench& half_widths) {
  const ErrorBox box = ErrorBox::FromCBounds(half_widths);
  return SensorModel{SensorFrame(), box, std::nullopt, std::nullopt,
                     half_widths.cwiseAbs2().cwiseInverse().asDiagonal()};
}

Weight DefaultWeight() { return kHalfWidths.cwiseAbs2().cwiseInverse().asDiagonal(); }

// A random formation of `contacts` contacts (8-sided pyramids, mu 0.3, normals within 60° of +z)
// with its span form, face form and hull in the default weight.
struct RandomCone {
  RandomCone(int contacts, std::mt19937_64& rng, Arithmetic arithmetic = Arithmetic::kExact)
      : formation(RandomFormation({contacts, 8, 0.3, M_PI / 3}, rng)),
        span(MakeSpanForm(formation)),
        face(ComputeFaceForm(formation, arithmetic)),
        hull(span.generators, DefaultWeight(), face.dimension()) {}
  ContactFormation formation;
  SpanForm span;
  FaceForm face;
  WeightedHull hull;
};

// Samples g with -g in K within tolerance, counted with Eigen on the definition, without the
// kernel: the hull distance, then the face form on the projection.
Eigen::Index DirectCount(const FaceForm& face, const WeightedHull& hull, const MonteCarloSet& F,
                         double tolerance) {
  Eigen::Index count = 0;
  for (Eigen::Index k = 0; k < F.size(); ++k) {
    const Wrench w = -F.sample(k);
    count += hull.Distance(w) <= tolerance && face.Violation(hull.Project(w)) <= 1e-11;
  }
  return count;
}

TEST(BatchedFaceFormTest, BlockedCountMatchesDirectCountAndSingleTests) {
  std::mt19937_64 rng(23);
  const SensorModel sensor = SensorInC(kHalfWidths);
  MonteCarloSet F(5000);
  for (int contacts : {1, 2, 4}) {
    const RandomCone cone(contacts, rng);
    // A reading on the cone's boundary region: minus a sparse combination of generators.
    Eigen::VectorXd c = Eigen::VectorXd::Zero(cone.span.generators.cols());
    c[0] = 5;
    c[c.size() - 1] = 3;
    const Wrench g_hat = -(cone.span.generators * c);
    for (const double tolerance : {0.0, 0.5, 2.0}) {
      const BatchedFaceForm batched(cone.face, cone.hull, kHalfWidths, tolerance);
      for (const Eigen::Index n : {1, 255, 256, 257, 1000, 4096}) {
        SCOPED_TRACE(::testing::Message() << contacts << " contacts, tolerance " << tolerance
                                          << ", N " << n);
        F.Draw(sensor, g_hat, n, 99 + n);
        Eigen::Index single = 0;
        for (Eigen::Index k = 0; k < n; ++k) single += batched.Contains(F.sample(k));
        KernelScratch scratch;
        const Eigen::Index blocked = batched.CountContained(F, Wrench::Zero(), scratch);
        EXPECT_EQ(blocked, single);
        EXPECT_EQ(batched.CountContainedEveryRow(F, Wrench::Zero(), scratch), single);
        // The definition computed another way may differ on samples within rounding of a facet.
        EXPECT_NEAR(blocked, DirectCount(cone.face, cone.hull, F, tolerance), 1);
      }
    }
  }
}

// The cone {fx >= 0, fy >= 0, fz = mx = my = mz = 0} of contact wrenches: its face form and
// its hull.
FaceForm Quadrant() { return testing::QuadrantFaceForm(); }

WeightedHull QuadrantHull() {
  GeneratorMatrix H = GeneratorMatrix::Zero(6, 2);
  H(0, 0) = H(1, 1) = 1;
  return WeightedHull(H, DefaultWeight(), 2);
}

TEST(WeightedHullTest, DistanceIsInErrorBoxesAndProjectionStaysInTheHull) {
  const WeightedHull hull = QuadrantHull();
  EXPECT_EQ(hull.dimension(), 2);
  Wrench w = (Wrench() << 3, -2, 0, 0, 0, 0).finished();
  EXPECT_NEAR(hull.Distance(w), 0.0, 1e-12);
  w[2] = 3 * kHalfWidths[2];
  w[4] = 4 * kHalfWidths[4];
  EXPECT_NEAR(hull.Distance(w), 5.0, 1e-12);  // sqrt(3² + 4²) boxes
  const Wrench p = hull.Project(w);
  EXPECT_NEAR(hull.Distance(p), 0.0, 1e-12);
  EXPECT_NEAR(p[0], 3, 1e-12);
  EXPECT_NEAR(p[1], -2, 1e-12);
  // Numerical rank of repeated, scaled generators.
  GeneratorMatrix H(6, 3);
  H << 1, 2, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0;
  EXPECT_EQ(WeightedHull(H, DefaultWeight()).dimension(), 2);
}

TEST(BatchedFaceFormTest, ToleranceIsTheWeightedDistanceToTheHull) {
  constexpr double kTau = 0.5;
  const BatchedFaceForm batched(Quadrant(), QuadrantHull(), kHalfWidths, kTau);
  // Readings g = -w, w = (1, 1, ...) off the hull along one missing axis by a fraction of τ.
  for (int axis = 2; axis < 6; ++axis) {
    SCOPED_TRACE(axis);
    Wrench w = (Wrench() << 1, 1, 0, 0, 0, 0).finished();
    w[axis] = 0.99 * kTau * kHalfWidths[axis];
    EXPECT_TRUE(batched.Contains(-w));
    w[axis] = 1.01 * kTau * kHalfWidths[axis];
    EXPECT_FALSE(batched.Contains(-w));
  }
  // Off along two axes by 0.6 τ each: 0.85 τ in all, inside.
  EXPECT_TRUE(batched.Contains(-(Wrench() << 1, 1, 0.6 * kTau * kHalfWidths[2],
                                 0.6 * kTau * kHalfWidths[3], 0, 0).finished()));
  // The inequalities stay exact, whatever the tolerance.
  EXPECT_TRUE(batched.Contains(-(Wrench() << 0, 1, 0, 0, 0, 0).finished()));  // on a facet
  EXPECT_FALSE(batched.Contains(-(Wrench() << -1e-6, 1, 0, 0, 0, 0).finished()));
}

TEST(BatchedFaceFormTest, ZeroToleranceIsExactMembership) {
  const BatchedFaceForm batched(Quadrant(), QuadrantHull(), kHalfWidths, 0.0);
  EXPECT_TRUE(batched.Contains((Wrench() << -1, -2, 0, 0, 0, 0).finished()));
  EXPECT_TRUE(batched.Contains((Wrench() << 0, -2, 0, 0, 0, 0).finished()));  // on a facet
  EXPECT_FALSE(batched.Contains((Wrench() << -1, -2, 1e-12, 0, 0, 0).finished()));
  EXPECT_FALSE(batched.Contains((Wrench() << 1e-6, -2, 0, 0, 0, 0).finished()));
  // ... up to a slack of 1e-9 error boxes against rounding on a facet.
  EXPECT_TRUE(batched.Contains((Wrench() << 1e-12, -2, 0, 0, 0, 0).finished()));
}

TEST(BatchedFaceFormTest, RejectsANegativeTolerance) {
  EXPECT_THROW(BatchedFaceForm(Quadrant(), QuadrantHull(), kHalfWidths, -0.1), Error);
  EXPECT_THROW(BatchedFaceForm(Quadrant(), QuadrantHull(), kHalfWidths, std::nan("")), Error);
}


// Contains and CountContained run one compiled routine, so they agree bit for bit even for
// readings on the edge of the tolerance: a 1-contact cone (3 complement rows) and readings at
// hull distance τ (1 ± 1e-15), where a different rounding of the squared distance would flip
// answers (it did while Contains was a specialised copy).
TEST(BatchedFaceFormTest, ContainsAndTheBatchedCountAgreeAtTheToleranceEdge) {
  std::mt19937_64 rng(11);
  const RandomCone cone(1, rng, Arithmetic::kFloating);
  const double tolerance = 0.5;
  const BatchedFaceForm batched(cone.face, cone.hull, kHalfWidths, tolerance);
  std::mt19937_64 engine(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Eigen::Index n = 20000;
  Eigen::Matrix<double, 6, Eigen::Dynamic> samples(6, n);
  for (Eigen::Index s = 0; s < n; ++s) {
    Eigen::VectorXd c(cone.span.generators.cols());
    for (Eigen::Index k = 0; k < c.size(); ++k) c[k] = unit(engine);
    const Wrench inside = cone.span.generators * c;
    // A direction off the hull with weighted length 1, then scaled to τ (1 ± 1e-15).
    Wrench off = Wrench::NullaryExpr([&](Eigen::Index) { return unit(engine) - 0.5; });
    off -= cone.hull.Project(off);
    off /= cone.hull.Distance(off);
    samples.col(s) = -(inside + tolerance * (1 + (unit(engine) - 0.5) * 4e-15) * off);
  }
  const MonteCarloSet F = MonteCarloSet::FromSamples(samples);
  Eigen::Index single = 0;
  KernelScratch scratch;
  for (Eigen::Index s = 0; s < n; ++s) {
    const bool in = batched.Contains(F.sample(s));
    single += in;
    // One sample: its bounding box is a point, so the pruned count decides every row from the
    // box, within rounding of the edge.
    const MonteCarloSet one = MonteCarloSet::FromSamples(samples.col(s));
    ASSERT_EQ(batched.CountContained(one, Wrench::Zero(), scratch), in ? 1 : 0) << "sample " << s;
    ASSERT_EQ(batched.CountContainedEveryRow(one, Wrench::Zero(), scratch), in ? 1 : 0) << "sample " << s;
  }
  EXPECT_EQ(batched.CountContained(F, Wrench::Zero(), scratch), single);
  EXPECT_GT(single, 0);  // the edge is really straddled
  EXPECT_LT(single, n);
}

// A non-finite sample is never in a cone, and does not stop the others from being counted or
// rejected correctly (a NaN in the first lane once disabled the early exit and let 31 outside
// samples count).
TEST(BatchedFaceFormTest, NonFiniteSamplesAreNeverContained) {
  std::mt19937_64 rng(12);
  const RandomCone cone(4, rng, Arithmetic::kFloating);
  ASSERT_EQ(cone.face.dimension(), 6);
  const BatchedFaceForm batched(cone.face, cone.hull, kHalfWidths, 0.0);
  const Wrench h0 = cone.span.generators.col(0);
  Eigen::Matrix<double, 6, Eigen::Dynamic> outside(6, 64);
  for (Eigen::Index s = 0; s < outside.cols(); ++s) outside.col(s) = h0;  // g = h0: -g not in K
  ASSERT_FALSE(batched.Contains(h0));
  outside(2, 0) = std::numeric_limits<double>::quiet_NaN();
  KernelScratch scratch;
  EXPECT_EQ(batched.CountContained(MonteCarloSet::FromSamples(outside), Wrench::Zero(), scratch), 0);
  Eigen::Matrix<double, 6, Eigen::Dynamic> inside(6, 64);
  for (Eigen::Index s = 0; s < inside.cols(); ++s) inside.col(s) = -h0;
  inside(0, 5) = std::numeric_limits<double>::infinity();
  inside(3, 40) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(batched.CountContained(MonteCarloSet::FromSamples(inside), Wrench::Zero(), scratch), 62);
  // A non-finite shift contains nothing.
  EXPECT_EQ(batched.CountContained(MonteCarloSet::FromSamples(outside), Wrench::Constant(NAN), scratch), 0);
  EXPECT_FALSE(batched.Contains(Wrench::Constant(std::numeric_limits<double>::quiet_NaN())));
  EXPECT_FALSE(batched.Contains(Wrench::Constant(std::numeric_limits<double>::infinity())));
  EXPECT_FALSE(batched.Contains(-Wrench::Constant(std::numeric_limits<double>::infinity())));
}


// Readings of every kind against cones of every dimension, with and without a shift and for
// several tolerances: the count that decides rows from the set's bounding box is the count that
// applies every row to every sample, exactly.
TEST(BatchedFaceFormTest, PrunedCountIsTheEveryRowCount) {
  std::mt19937_64 rng(31);
  const SensorModel uniform = SensorInC(kHalfWidths);
  SensorModel gaussian = uniform;
  gaussian.sigma = kHalfWidths / 3;
  MonteCarloSet F(2048);
  KernelScratch scratch;
  std::size_t decided_at_once = 0, straddled = 0;
  for (int contacts : {1, 2, 4}) {
    const RandomCone cone(contacts, rng);
    for (const double tolerance : {0.0, 1.0, 2.5}) {
      const BatchedFaceForm batched(cone.face, cone.hull, kHalfWidths, tolerance);
      for (int trial = 0; trial < 40; ++trial) {
        // Inside, on the boundary (one generator), outside (its negation), far, and at zero.
        Eigen::VectorXd c = Eigen::VectorXd::Zero(cone.span.generators.cols());
        std::uniform_real_distribution<double> unit(0.0, 1.0);
        const int kind = trial % 5;
        for (Eigen::Index k = 0; k < c.size(); ++k) c[k] = kind == 0 ? unit(rng) : 0.0;
        c[trial % c.size()] += kind == 4 ? 0.0 : 0.05 + 3 * unit(rng);
        Wrench g_hat = -(cone.span.generators * c);
        if (kind == 2) g_hat = -g_hat;
        if (kind == 3) g_hat *= 1e3;
        const SensorModel& sensor = trial % 2 == 0 ? uniform : gaussian;
        F.Draw(sensor, Wrench::Zero(), 1 + trial * 50, 1000 + trial);
        const Eigen::Index every = batched.CountContainedEveryRow(F, g_hat, scratch);
        const Eigen::Index pruned = batched.CountContained(F, g_hat, scratch);
        ASSERT_EQ(pruned, every) << contacts << " contacts, tolerance " << tolerance << ", trial " << trial;
        (every == 0 || every == F.size() ? decided_at_once : straddled) += 1;
      }
    }
  }
  // Both kinds of sets occur.
  EXPECT_GT(decided_at_once, 50u);
  EXPECT_GT(straddled, 50u);
}

// Samples within 1e-9 of a facet, on both sides: the single-precision first pass cannot tell
// them apart (its margin is about 1e-6 of their magnitude), so each goes to the double kernel,
// and the count is still exactly Contains' (in sets of every size around the pass of 64).
TEST(BatchedFaceFormTest, SamplesWithinRoundingOfAFacetAreDecidedInDouble) {
  std::mt19937_64 rng(34);
  const RandomCone cone(4, rng);
  ASSERT_EQ(cone.face.dimension(), 6);
  const BatchedFaceForm batched(cone.face, cone.hull, kHalfWidths, 0.0);
  // A point of the boundary, bisected between a reading inside (minus an interior point of K)
  // and one outside (minus a point of -K).
  const Wrench interior = cone.span.generators.rowwise().sum();
  Wrench in = -interior, out = interior;
  ASSERT_TRUE(batched.Contains(in));
  ASSERT_FALSE(batched.Contains(out));
  for (int step = 0; step < 200; ++step) {
    const Wrench middle = 0.5 * (in + out);
    (batched.Contains(middle) ? in : out) = middle;
  }
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  KernelScratch scratch;
  for (const Eigen::Index n : {1, 63, 64, 65, 200, 1000}) {
    Eigen::Matrix<double, 6, Eigen::Dynamic> samples(6, n);
    for (Eigen::Index s = 0; s < n; ++s) {
      const Wrench direction = Wrench::NullaryExpr([&](Eigen::Index) { return unit(rng); });
      samples.col(s) = in + 1e-9 * in.norm() * direction;
    }
    const MonteCarloSet F = MonteCarloSet::FromSamples(samples);
    Eigen::Index single = 0;
    for (Eigen::Index s = 0; s < n; ++s) single += batched.Contains(F.sample(s));
    EXPECT_EQ(batched.CountContained(F, Wrench::Zero(), scratch), single) << "N " << n;
    EXPECT_EQ(batched.CountContainedEveryRow(F, Wrench::Zero(), scratch), single) << "N " << n;
    if (n >= 64) {  // both sides of the facet are really there
      EXPECT_GT(single, 0) << "N " << n;
      EXPECT_LT(single, n) << "N " << n;
    }
  }
}

// Readings far beyond float's range (or so small that floats would be subnormal) are counted
// in double alone, with the same result as every row on every sample.
TEST(BatchedFaceFormTest, SetsBeyondSinglePrecisionRangeAreCountedInDouble) {
  std::mt19937_64 rng(35);
  const RandomCone cone(4, rng);
  const BatchedFaceForm batched(cone.face, cone.hull, kHalfWidths, 0.0);
  const Wrench reading = -(cone.span.generators.col(0) + 0.5 * cone.span.generators.col(17));
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  KernelScratch scratch;
  for (const double scale : {1e-40, 1.0, 1e20, 1e300}) {
    Eigen::Matrix<double, 6, Eigen::Dynamic> samples(6, 500);
    for (Eigen::Index s = 0; s < samples.cols(); ++s) {
      const Wrench error = Wrench::NullaryExpr([&](Eigen::Index) { return unit(rng); });
      samples.col(s) = scale * (reading + 0.3 * reading.norm() * error);
    }
    const MonteCarloSet F = MonteCarloSet::FromSamples(samples);
    const Eigen::Index every = batched.CountContainedEveryRow(F, Wrench::Zero(), scratch);
    EXPECT_EQ(batched.CountContained(F, Wrench::Zero(), scratch), every) << "scale " << scale;
    if (scale >= 1) {  // (below, the facets' slack of 1e-9 error boxes takes in every sample)
      EXPECT_GT(every, 0) << "scale " << scale;
      EXPECT_LT(every, samples.cols()) << "scale " << scale;
    }
  }
}

// A shifted set counts as the set of the shifted samples (up to samples within rounding of a
// row, which random draws do not hit).
TEST(BatchedFaceFormTest, AShiftCountsAsTheShiftedSamples) {
  std::mt19937_64 rng(32);
  const RandomCone cone(2, rng);
  const BatchedFaceForm batched(cone.face, cone.hull, kHalfWidths, 2.0);
  MonteCarloSet noise(4096), F(4096);
  const SensorModel sensor = SensorInC(kHalfWidths);
  noise.Draw(sensor, Wrench::Zero(), 4096, 5);
  const Wrench g_hat = -(cone.span.generators.col(0) * 2 + cone.span.generators.col(9) * 0.5);
  F.Draw(sensor, g_hat, 4096, 5);  // the same errors, around g_hat
  KernelScratch scratch;
  const Eigen::Index shifted = batched.CountContained(noise, g_hat, scratch);
  EXPECT_EQ(shifted, batched.CountContained(F, Wrench::Zero(), scratch));
  EXPECT_GT(shifted, 0);
  EXPECT_LT(shifted, 4096);
}

TEST(BatchedFaceFormTest, SumContainedAddsTheWeightsOfTheContainedSamples) {
  std::mt19937_64 rng(33);
  const RandomCone cone(4, rng);
  const BatchedFaceForm batched(cone.face, cone.hull, kHalfWidths, 0.0);
  // Around a reading scaled so that part of the set is inside: the first scale that is.
  MonteCarloSet F(777);
  std::vector<double> weights(777);
  double expected = 0, all = 0;
  for (double scale = 1e-3; scale < 1e3 && (expected == 0 || expected == all); scale *= 1.5) {
    F.Draw(SensorInC(10 * kHalfWidths), -scale * cone.span.generators.rowwise().sum(), 777, 8);
    expected = all = 0;
    for (Eigen::Index k = 0; k < F.size(); ++k) {
      weights[k] = 1.0 + static_cast<double>(k);
      all += weights[k];
      if (batched.Contains(F.sample(k))) expected += weights[k];
    }
  }
  EXPECT_GT(expected, 0);
  EXPECT_LT(expected, all);
  const BatchedFaceForm::WeightedCount sums = batched.SumContained(F, weights.data());
  EXPECT_EQ(sums.sum, expected);
  double squares = 0;
  for (Eigen::Index k = 0; k < F.size(); ++k) {
    if (batched.Contains(F.sample(k))) squares += weights[k] * weights[k];
  }
  EXPECT_EQ(sums.sum_of_squares, squares);
}

}  // namespace
}  // namespace cfid
