// The weighted distance d_min: generator form (NNLS) against face form (LDP), the box, and the LP.

#include <random>

#include <Eigen/Cholesky>
#include <gtest/gtest.h>

#include "cfid/common/error.hpp"
#include "cfid/offline/double_description.hpp"
#include "cfid/online/distance.hpp"
#include "cfid/online/lp.hpp"
#include "support/random_formations.hpp"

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

// Found by the NNLS agreement campaign (scripts/agreement.sh nnls, seed 7, problem 11): three
// contacts with large friction whose cone is the whole wrench space, a face form with no rows.
// Every reading is consistent, at distance zero, with or without the box.
TEST(WeightedConeTest, AConeThatFillsTheSpaceIsAtDistanceZero) {
  const auto contact = [](Vector3 point, Vector3 normal, double mu) {
    Contact c;
    c.point = point;
    c.normal = normal.normalized();
    c.mu = mu;
    c.pyramid_sides = 3;
    return c;
  };
  const ContactFormation formation(
      "whole-space",
      {contact({3.3049245519965065, -3.955107182641235, -1.2473673673788943},
               {-0.55452002930264344, -0.65715774739855948, 0.51054013763488426}, 73.357651623156116),
       contact({2.5463409149571872, -4.5963309306626279, 4.6346082302529199},
               {0.74863024825649616, 0.054980550599443727, 0.66070408690365989}, 524.98791994745329),
       contact({-4.9257799568217377, 2.7698473002845669, -1.9944956702138477},
               {-0.25620083814377803, -0.33326866514730019, 0.90735501727017653}, 179.13813739458055)});
  const SpanForm span = MakeSpanForm(formation);
  const FaceForm face = ComputeFaceForm(formation);
  ASSERT_EQ(face.inequalities().rows() + face.equalities().rows(), 0);
  const WeightedCone weighted(span, &face, DefaultWeight());
  ASSERT_TRUE(weighted.has_face_form());
  DistanceWorkspace workspace(span.generators.cols(), 0);
  const ErrorBox box = ErrorBox::FromCBounds(kHalfWidths);
  const Wrench g = (Wrench() << -0.2699, 0.1152, 0.2446, 0.2227, 0.1298, 0.1057).finished();
  EXPECT_NEAR(weighted.Distance(g, workspace), 0, kTolerance);
  EXPECT_EQ(weighted.FaceDistance(g, nullptr, workspace), std::optional<double>(0.0));
  EXPECT_EQ(weighted.FaceDistance(g, &box, workspace), std::optional<double>(0.0));
}

// Found by the NNLS agreement campaign (`cfid_agreement nnls --seed 1 --first 7715 --count 1`):
// two contacts of mu below 1e-6, a cone 5-dimensional and about 1e-6 thick, so pairs of its facets
// are nearly opposite. The LDP's dual cannot hold both facets of such a pair (their columns are
// nearly dependent in R^7) and its z was off by 1.8e-6 of d; the polish (an active-set method
// whose last solve is in long double) gives the generator form's distance to 1e-10 of |ĝ|.
TEST(WeightedConeTest, AConeOfTinyFrictionHasTheGeneratorFormsDistance) {
  const auto contact = [](Vector3 point, Vector3 normal, double mu) {
    Contact c;
    c.point = point;
    c.normal = normal;
    c.mu = mu;
    c.pyramid_sides = 3;
    return c;
  };
  const ContactFormation formation(
      "tiny-mu",
      {contact({2.2322955793904731, -2.177853955646905, 2.6291252273138674},
               {0.61332414584737849, -0.44990542209481205, 0.6491676234149949}, 8.789054768094642e-07),
       contact({-3.7705746338206785, -3.8316524288232903, -0.52907384111401778},
               {0.67492160530472811, -0.080993539560604233, 0.73343089193347566}, 7.63823727697362e-07)});
  const SpanForm span = MakeSpanForm(formation);
  const FaceForm face = ComputeFaceForm(formation);
  const Weight Q = (Wrench() << 9.0840296593068999, 0.10858103915944978, 42.676577095960667, 0.31017312467404196,
                    16.926972609602807, 2.9491135515472231)
                       .finished()
                       .asDiagonal();
  const WeightedCone weighted(span, &face, Q);
  DistanceWorkspace workspace(span.generators.cols(), face.inequalities().rows() + 2 * face.equalities().rows());
  const Wrench g = (Wrench() << -0.53336054507335673, -4.534051723311082, 0.21021480332029197, -2.2697253237954893,
                    0.24099967637752595, 0.35187025894514268)
                       .finished();
  const double scale = (Q.llt().matrixU() * g).norm();
  const double generator_form = weighted.Distance(g, workspace);
  EXPECT_NEAR(generator_form, 3.1061870119540451, 1e-12 * scale);
  const std::optional<double> face_form = weighted.FaceDistance(g, nullptr, workspace);
  ASSERT_TRUE(face_form.has_value());
  EXPECT_NEAR(*face_form, generator_form, 1e-10 * scale);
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
