// The weighted distance d_min: generator form (NNLS) against face form (LDP), the box, and the LP.

#include <random>

#include <gtest/gtest.h>

#include "cfid/distance.hpp"
#include "cfid/double_description.hpp"
#include "cfid/error.hpp"
#include "cfid/lp.hpp"
#include "random_formations.hpp"

namespace cfid {
namespace {

using testing::RandomFormation;

constexpr double kTolerance = 1e-7;

const Wrench kHalfWidths = (Wrench() << 0.0445, 0.0445, 0.0445, 1.356, 1.356, 1.356).finished();

Weight DefaultWeight() { return kHalfWidths.cwiseAbs2().cwiseInverse().asDiagonal(); }

struct Fixture {
  ContactFormation formation;
  SpanForm span;
  FaceForm face;
};

Fixture MakeFixture(int contacts, std::mt19937_64& rng) {
  ContactFormation formation = RandomFormation({contacts, 8, 0.3, M_PI / 3}, rng);
  SpanForm span = MakeSpanForm(formation);
  FaceForm face = ComputeFaceForm(formation);
  return {std::move(formation), std::move(span), std::move(face)};
}

// A reading near the cone of consistent readings -K: minus a contact wrench, plus noise of a few
// error boxes.
Wrench NearbyReading(const SpanForm& span, double spread, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::normal_distribution<double> gaussian;
  Eigen::VectorXd c(span.generators.cols());
  for (Eigen::Index i = 0; i < c.size(); ++i) c[i] = 10 * uniform(rng);
  Wrench noise;
  for (int i = 0; i < 6; ++i) noise[i] = spread * kHalfWidths[i] * gaussian(rng);
  return -(span.generators * c) + noise;
}

TEST(WeightedConeTest, GeneratorFormAndFaceFormDistancesAgree) {
  std::mt19937_64 rng(11);
  DistanceWorkspace workspace(64, 1000);
  for (int contacts = 1; contacts <= 4; ++contacts) {
    for (int cone = 0; cone < 3; ++cone) {
      const Fixture f = MakeFixture(contacts, rng);
      const WeightedCone weighted(f.span, &f.face, DefaultWeight());
      for (int trial = 0; trial < 40; ++trial) {
        const Wrench g = NearbyReading(f.span, 0.5 + trial % 5, rng);
        const double generator_form = weighted.Distance(g, workspace);
        const std::optional<double> face_form = weighted.FaceDistance(g, nullptr, workspace);
        ASSERT_TRUE(face_form.has_value());
        EXPECT_NEAR(generator_form, *face_form, kTolerance * (1 + generator_form))
            << contacts << " contacts, trial " << trial;
      }
    }
  }
}

TEST(WeightedConeTest, DistanceIsZeroInsideAndWeightedOutside) {
  Contact c;
  c.point = Vector3(0, 0, -5);
  c.normal = Vector3::UnitZ();
  c.mu = 0;  // frictionless: -K is the ray of pulls -t [0 0 1 0 0 0]
  const ContactFormation formation("ray", {c});
  const SpanForm span = MakeSpanForm(formation);
  const FaceForm face = ComputeFaceForm(formation);
  const WeightedCone weighted(span, &face, DefaultWeight());
  DistanceWorkspace workspace(8, 16);
  EXPECT_NEAR(weighted.Distance((Wrench() << 0, 0, -10, 0, 0, 0).finished(), workspace), 0, kTolerance);
  // Off the ray by 0.089 N in fx, two error boxes: d = 2.
  EXPECT_NEAR(weighted.Distance((Wrench() << 0.089, 0, -10, 0, 0, 0).finished(), workspace), 2.0,
              kTolerance);
  // A push (fz > 0) is nearest to the apex: d = fz / δ.
  EXPECT_NEAR(weighted.Distance((Wrench() << 0, 0, 0.445, 0, 0, 0).finished(), workspace), 10.0,
              kTolerance);
}

TEST(WeightedConeTest, BoxDistanceIsFeasibleExactlyWhenTheLpSaysSo) {
  std::mt19937_64 rng(13);
  DistanceWorkspace workspace(64, 1000);
  const ErrorBox box = ErrorBox::FromCBounds(kHalfWidths);
  int feasible = 0, infeasible = 0;
  for (int contacts = 1; contacts <= 4; ++contacts) {
    const Fixture f = MakeFixture(contacts, rng);
    const WeightedCone weighted(f.span, &f.face, DefaultWeight());
    for (int trial = 0; trial < 60; ++trial) {
      const Wrench g = NearbyReading(f.span, 0.3 * (1 + trial % 8), rng);
      const double cone_distance = weighted.Distance(g, workspace);
      const double separation = LpBoxSeparation(f.span, box, g);
      const std::optional<double> box_distance = weighted.FaceDistance(g, &box, workspace);
      const double scale = g.cwiseAbs().maxCoeff();
      if (separation > 1e-7 * scale) {
        EXPECT_FALSE(box_distance.has_value()) << "LP separates by " << separation;
        ++infeasible;
      } else if (separation <= 1e-10 * scale) {
        ASSERT_TRUE(box_distance.has_value()) << "the LP finds the box feasible";
        ++feasible;
        // Within the box the distance can only grow; within one box unit (inside the unit ball
        // of the weighted norm, which the box contains) the nearest point is already in the box.
        EXPECT_GE(*box_distance, cone_distance - kTolerance);
        if (cone_distance <= 0.99) {
          EXPECT_NEAR(*box_distance, cone_distance, kTolerance);
        }
      }
    }
  }
  EXPECT_GT(feasible, 20);
  EXPECT_GT(infeasible, 20);
}

TEST(WeightedConeTest, RejectsAWeightThatIsNotPositiveDefinite) {
  std::mt19937_64 rng(17);
  const Fixture f = MakeFixture(1, rng);
  Weight Q = DefaultWeight();
  Q(3, 3) = -1;
  EXPECT_THROW(WeightedCone(f.span, &f.face, Q), Error);
  Q = DefaultWeight();
  Q(0, 1) = 5;
  EXPECT_THROW(WeightedCone(f.span, &f.face, Q), Error);
}

}  // namespace
}  // namespace cfid
