// The identifier (section 5.3): its three cases, the compiled route against the LP route,
// reproducibility, threads, and no allocation per reading.

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <cstdlib>
#include <new>
#include <random>
#include <thread>

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <gtest/gtest.h>

#include "cfid/common/error.hpp"
#include "cfid/evaluation/simulate.hpp"
#include "cfid/io/hypotheses.hpp"
#include "cfid/io/scene.hpp"
#include "cfid/offline/hypothesize.hpp"
#include "cfid/online/evidence.hpp"
#include "cfid/online/identify.hpp"
#include "cfid/online/solid_angle.hpp"
#include "support/evaluation_sets.hpp"
#include "support/test_files.hpp"

#include "support/count_allocations.hpp"

namespace cfid {
namespace {

using testing::g_allocations;
using testing::g_counting;

using testing::PlateHypotheses;
using testing::PlateLibrary;

// A posterior against the direct integral of its model: the Monte Carlo errors of both.
constexpr double kModelTolerance = 0.02;  // measured: 0.015 at most (bounded noise, a 1% share)

const Wrench kHalfWidths = (Wrench() << 0.0445, 0.0445, 0.0445, 1.356, 1.356, 1.356).finished();

SensorModel PaperSensor() {
  return SensorModel{SensorFrame(), ErrorBox::FromCBounds(kHalfWidths), std::nullopt,
                     std::nullopt, kHalfWidths.cwiseAbs2().cwiseInverse().asDiagonal()};
}

// Section 5.3 with membership as the paper defines it (a numerical tolerance only).
IdentifyOptions PaperMethod() {
  IdentifyOptions options;
  options.method = IdentifyMethod::kPaper;
  options.tolerance = 1e-6;
  return options;
}

// The reading (external wrench at C) of a contact force f applied at r: g = -[f ; r x f].
Wrench ReadingOfForce(const Vector3& r, const Vector3& f) {
  Wrench g;
  g << -f, -r.cross(f);
  return g;
}

const Vector3 kNearCorner(1.25 - 0.04, -4.12 + 0.04, -5);

const std::string& Best(const Identifier& identifier, const IdentifyResult& result) {
  return identifier.name(result.ranked.front().hypothesis);
}

TEST(IdentifyTest, LoadThroughTheCentreIsUniquelyFaceFace) {
  const Identifier identifier(PlateLibrary(), {}, PaperSensor(), PaperMethod());
  Workspace workspace(identifier);
  const IdentifyResult& result =
      Identify(identifier, workspace, ReadingOfForce(Vector3(0.2, -0.3, -5), Vector3(0.5, 0, 40)));
  ASSERT_EQ(result.identify_case, IdentifyCase::kUnique);
  EXPECT_EQ(Best(identifier, result), "face-face");
  EXPECT_TRUE(result.ranked.front().nominal_in_cone);
  for (std::size_t i = 1; i < result.ranked.size(); ++i) {
    EXPECT_FALSE(result.ranked[i].nominal_in_cone);
    EXPECT_FALSE(result.ranked[i].d_min.has_value());
    EXPECT_FALSE(result.ranked[i].confidence.has_value());
  }
}

TEST(IdentifyTest, PullIsInNoConeAndRankedByDistance) {
  const Identifier identifier(PlateLibrary(), {}, PaperSensor(), PaperMethod());
  Workspace workspace(identifier);
  // Lifting the peg: no contact can pull.
  const IdentifyResult& result =
      Identify(identifier, workspace, ReadingOfForce(Vector3(0, 0, -5), Vector3(0, 0, -10)));
  ASSERT_EQ(result.identify_case, IdentifyCase::kNone);
  for (std::size_t i = 0; i < result.ranked.size(); ++i) {
    const HypothesisResult& r = result.ranked[i];
    ASSERT_TRUE(r.box_feasible.has_value() && r.d_min.has_value());
    EXPECT_FALSE(*r.box_feasible);
    EXPECT_FALSE(r.d_min_box.has_value());
    if (i > 0) {
      EXPECT_LE(*result.ranked[i - 1].d_min, *r.d_min);
    }
  }
  // The nearest consistent reading is zero wrench: d = 10 N / 0.0445 N in fz.
  EXPECT_NEAR(*result.ranked.front().d_min, 10 / 0.0445, 1e-6);
}

TEST(IdentifyTest, ReadingJustOutsideAConeIsBoxFeasibleAndRankedFirst) {
  const Identifier identifier(PlateLibrary(), {}, PaperSensor(), PaperMethod());
  Workspace workspace(identifier);
  // A single force at the corner (1.25, -4.12) plus half an error box of moment off every cone.
  Wrench g = ReadingOfForce(Vector3(1.25, -4.12, -5), Vector3(0, 0, 17));
  g[5] += 0.5 * kHalfWidths[5];  // a torsion no point contact can make; face-face barely can
  g[3] += 0.5 * kHalfWidths[3];
  const IdentifyResult& result = Identify(identifier, workspace, g);
  ASSERT_EQ(result.identify_case, IdentifyCase::kNone);
  const HypothesisResult& best = result.ranked.front();
  EXPECT_TRUE(*best.box_feasible);
  ASSERT_TRUE(best.d_min_box.has_value());
  EXPECT_LT(*best.d_min, 1.0);
  EXPECT_NEAR(*best.d_min_box, *best.d_min, 1e-7);  // within one box the nearest point is in it
}

TEST(IdentifyTest, CornerForceWithToleranceIsInSeveralConesRankedByConfidence) {
  IdentifyOptions options = PaperMethod();
  options.tolerance = 1.0;
  options.samples = 2048;
  const Identifier identifier(PlateLibrary(), {}, PaperSensor(), options);
  Workspace workspace(identifier);
  // A force 0.04 cm inside the corner (1.25, -4.12) along the diagonal: inside face-face, and
  // within 0.7 error boxes of the hulls of the corner's vertex-face and edge-face formations.
  const IdentifyResult& result = Identify(
      identifier, workspace, ReadingOfForce(kNearCorner, Vector3(0.1, 0.2, 17)));
  ASSERT_EQ(result.identify_case, IdentifyCase::kSeveral);
  std::vector<std::string> candidates;
  double previous = 1.0;
  for (const HypothesisResult& r : result.ranked) {
    if (!r.nominal_in_cone) {
      EXPECT_FALSE(r.confidence.has_value());
      continue;
    }
    candidates.push_back(identifier.name(r.hypothesis));
    ASSERT_TRUE(r.confidence.has_value());
    EXPECT_GE(*r.confidence, 0.0);
    EXPECT_LE(*r.confidence, previous);
    previous = *r.confidence;
  }
  // The corner belongs to face-face, two edge-face and one vertex-face formations.
  std::sort(candidates.begin(), candidates.end());
  EXPECT_EQ(candidates, (std::vector<std::string>{"edge-face-x+", "edge-face-y-", "face-face",
                                                  "vertex-face-x+y-"}));
}

TEST(IdentifyTest, RejectsNonFiniteReadingsAndBadOptions) {
  const Identifier identifier(PlateLibrary(), {}, PaperSensor(), PaperMethod());
  Workspace workspace(identifier);
  Wrench g = Wrench::Zero();
  g[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(Identify(identifier, workspace, g), Error);
  IdentifyOptions options;
  options.samples = -1;
  EXPECT_THROW(Identifier(PlateLibrary(), {}, PaperSensor(), options), Error);
  // 0 is each method's default N.
  options.samples = 0;
  EXPECT_EQ(Identifier(PlateLibrary(), {}, PaperSensor(), options).options().samples, kDefaultSpecificSamples);
  options.method = IdentifyMethod::kPaper;
  EXPECT_EQ(Identifier(PlateLibrary(), {}, PaperSensor(), options).options().samples, kDefaultPaperSamples);
  options = IdentifyOptions{};
  options.tolerance = -1;
  EXPECT_THROW(Identifier(PlateLibrary(), {}, PaperSensor(), options), Error);
  EXPECT_THROW(Identifier(PlateLibrary(), PlateHypotheses(), PaperSensor()), Error);  // same names
  EXPECT_THROW(Identifier(Library(), {}, PaperSensor()), Error);
}

// Readings around the paper's cones: minus random contact wrenches of each formation in turn,
// plus 0.5 to 1.5 error boxes of noise (never none: a reading exactly on a cone's boundary may
// fall either way on either route).
std::vector<Wrench> RandomReadings(int count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::normal_distribution<double> gaussian;
  std::vector<Wrench> readings;
  for (int i = 0; i < count; ++i) {
    const CompiledFormation& f = PlateLibrary().formations()[i % PlateLibrary().size()];
    Eigen::VectorXd c(f.span.generators.cols());
    for (Eigen::Index k = 0; k < c.size(); ++k) c[k] = uniform(rng) < 0.6 ? 5 * uniform(rng) : 0;
    Wrench noise;
    for (int j = 0; j < 6; ++j) noise[j] = 0.5 * (1 + i % 3) * kHalfWidths[j] * gaussian(rng);
    readings.push_back(-(f.span.generators * c) + noise);
  }
  return readings;
}

TEST(IdentifyTest, LpRouteAgreesWithCompiledRoute) {
  for (const double tolerance : {kDefaultTolerance, 0.5}) {
    IdentifyOptions options = PaperMethod();
    options.tolerance = tolerance;
    options.samples = 128;  // the LP route solves one LP per sample
    const Identifier compiled(PlateLibrary(), {}, PaperSensor(), options);
    const Identifier lp(Library(), PlateHypotheses(), PaperSensor(), options);
    Workspace compiled_workspace(compiled);
    Workspace lp_workspace(lp);
    int compared = 0;
    const std::vector<Wrench> readings = RandomReadings(90, 29);
    for (std::size_t i = 0; i < readings.size(); ++i) {
      SCOPED_TRACE(::testing::Message() << "tolerance " << tolerance << ", reading " << i);
      const IdentifyResult a = Identify(compiled, compiled_workspace, readings[i], i);
      const IdentifyResult b = Identify(lp, lp_workspace, readings[i], i);
      ASSERT_EQ(a.ranked.size(), b.ranked.size());
      EXPECT_EQ(to_string(a.identify_case), std::string(to_string(b.identify_case)));
      EXPECT_EQ(Best(compiled, a), Best(lp, b));
      for (std::size_t k = 0; k < a.ranked.size(); ++k) {
        EXPECT_EQ(compiled.name(a.ranked[k].hypothesis), lp.name(b.ranked[k].hypothesis));
        EXPECT_EQ(a.ranked[k].nominal_in_cone, b.ranked[k].nominal_in_cone);
        if (a.ranked[k].d_min) {
          EXPECT_NEAR(*a.ranked[k].d_min, *b.ranked[k].d_min, 1e-9);
          EXPECT_EQ(*a.ranked[k].box_feasible, *b.ranked[k].box_feasible);
        }
        // Samples on a cone's boundary may fall either way: allow one sample in a hundred.
        if (a.ranked[k].confidence) {
          EXPECT_NEAR(*a.ranked[k].confidence, *b.ranked[k].confidence, 0.01);
        }
      }
      ++compared;
    }
    EXPECT_EQ(compared, 90);
  }
}

TEST(IdentifyTest, ForceExactlyAtACornerIsInEveryFormationThatHasTheCornerOnBothRoutes) {
  // On the boundary of face-face and of both edge-face cones, and in the vertex-face one: the
  // nested formations must all contain it, whatever the rounding (SPEC §3, nesting).
  const Wrench g = ReadingOfForce(Vector3(1.25, -4.12, -5), Vector3(0, 0, 10));
  IdentifyOptions options = PaperMethod();
  options.tolerance = kDefaultTolerance;
  const Identifier compiled(PlateLibrary(), {}, PaperSensor(), options);
  const Identifier lp(Library(), PlateHypotheses(), PaperSensor(), options);
  for (const Identifier* identifier : {&compiled, &lp}) {
    Workspace workspace(*identifier);
    const IdentifyResult& result = Identify(*identifier, workspace, g);
    std::vector<std::string> in;
    for (const HypothesisResult& r : result.ranked) {
      if (r.nominal_in_cone) in.push_back(identifier->name(r.hypothesis));
    }
    std::sort(in.begin(), in.end());
    EXPECT_EQ(in, (std::vector<std::string>{"edge-face-x+", "edge-face-y-", "face-face",
                                            "vertex-face-x+y-"}))
        << (identifier == &lp ? "LP route" : "compiled route");
  }
}

TEST(IdentifyTest, SameSeedReproducesConfidencesAndIndexSelectsTheStream) {
  IdentifyOptions options = PaperMethod();
  options.tolerance = 1.0;
  options.samples = 1024;
  options.seed = 42;
  const Identifier identifier(PlateLibrary(), {}, PaperSensor(), options);
  Workspace w1(identifier), w2(identifier);
  const Wrench g = ReadingOfForce(kNearCorner, Vector3(0.1, 0.2, 17));
  const IdentifyResult a = Identify(identifier, w1, g, 7);
  const IdentifyResult b = Identify(identifier, w2, g, 7);
  const IdentifyResult c = Identify(identifier, w2, g, 8);
  ASSERT_EQ(a.identify_case, IdentifyCase::kSeveral);
  bool differs = false;
  for (std::size_t k = 0; k < a.ranked.size(); ++k) {
    EXPECT_EQ(a.ranked[k].hypothesis, b.ranked[k].hypothesis);
    EXPECT_EQ(a.ranked[k].confidence, b.ranked[k].confidence);
    for (const HypothesisResult& r : c.ranked) {
      if (r.hypothesis == a.ranked[k].hypothesis && r.confidence != a.ranked[k].confidence) differs = true;
    }
  }
  EXPECT_TRUE(differs) << "another reading index should draw another Monte Carlo set";
}

class IdentifyThreadsTest : public ::testing::TestWithParam<IdentifyMethod> {};

TEST_P(IdentifyThreadsTest, TwoThreadsWithTheirOwnWorkspacesMatchTheSerialResults) {
  IdentifyOptions options = PaperMethod();
  options.method = GetParam();
  options.tolerance = 0.5;
  options.samples = 512;
  const Identifier identifier(PlateLibrary(), {}, PaperSensor(), options);
  const std::vector<Wrench> readings = RandomReadings(200, 31);
  std::vector<IdentifyResult> serial;
  {
    Workspace workspace(identifier);
    for (std::size_t i = 0; i < readings.size(); ++i) {
      serial.push_back(Identify(identifier, workspace, readings[i], i));
    }
  }
  std::vector<IdentifyResult> threaded[2];
  auto run = [&](int t) {
    Workspace workspace(identifier);
    for (std::size_t i = 0; i < readings.size(); ++i) {
      threaded[t].push_back(Identify(identifier, workspace, readings[i], i));
    }
  };
  std::thread first(run, 0), second(run, 1);
  first.join();
  second.join();
  for (int t = 0; t < 2; ++t) {
    ASSERT_EQ(threaded[t].size(), serial.size());
    for (std::size_t i = 0; i < serial.size(); ++i) {
      ASSERT_EQ(threaded[t][i].identify_case, serial[i].identify_case) << i;
      for (std::size_t k = 0; k < serial[i].ranked.size(); ++k) {
        EXPECT_EQ(threaded[t][i].ranked[k].hypothesis, serial[i].ranked[k].hypothesis);
        EXPECT_EQ(threaded[t][i].ranked[k].confidence, serial[i].ranked[k].confidence);
        EXPECT_EQ(threaded[t][i].ranked[k].d_min, serial[i].ranked[k].d_min);
      }
      EXPECT_EQ(threaded[t][i].also_consistent, serial[i].also_consistent);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(BothMethods, IdentifyThreadsTest,
                         ::testing::Values(IdentifyMethod::kPaper, IdentifyMethod::kSpecific),
                         [](const auto& info) { return std::string(to_string(info.param)); });

TEST(IdentifyTest, CompiledRouteAllocatesNothingPerReading) {
  IdentifyOptions options = PaperMethod();
  options.tolerance = 1.0;
  const Identifier identifier(PlateLibrary(), {}, PaperSensor(), options);
  Workspace workspace(identifier);
  const Wrench unique = ReadingOfForce(Vector3(0.2, -0.3, -5), Vector3(0.5, 0, 40));
  const Wrench several = ReadingOfForce(kNearCorner, Vector3(0.1, 0.2, 17));
  (void)Identify(identifier, workspace, several);  // warm up
  g_allocations = 0;
  g_counting = true;
  const IdentifyCase a = Identify(identifier, workspace, unique, 1).identify_case;
  const IdentifyCase b = Identify(identifier, workspace, several, 2).identify_case;
  g_counting = false;
  EXPECT_EQ(a, IdentifyCase::kUnique);
  EXPECT_EQ(b, IdentifyCase::kSeveral);
  EXPECT_EQ(g_allocations.load(), 0);
}

// ---------------------------------------------------------------------------------------------
// Method specific, the default (docs/identification.md).

TEST(IdentifyTest, SpecificLoadThroughTheCentreIsUniquelyFaceFace) {
  const Identifier identifier(PlateLibrary(), {}, PaperSensor());
  ASSERT_EQ(identifier.options().method, IdentifyMethod::kSpecific);
  Workspace workspace(identifier);
  const IdentifyResult& result =
      Identify(identifier, workspace, ReadingOfForce(Vector3(0, 0, -5), Vector3(0, 0, 40)));
  ASSERT_EQ(result.identify_case, IdentifyCase::kUnique);
  const HypothesisResult& best = result.ranked.front();
  EXPECT_EQ(Best(identifier, result), "face-face");
  EXPECT_EQ(best.dimension, 6);
  EXPECT_TRUE(best.nominal_in_cone);
  ASSERT_TRUE(best.d_noise && best.fit && best.confidence);
  EXPECT_NEAR(*best.d_noise, 0.0, 1e-9);
  EXPECT_NEAR(*best.fit, 1.0, 1e-9);
  EXPECT_GE(*best.confidence, kDecisiveConfidence);
}

TEST(IdentifyTest, SpecificForceExactlyAtACornerIsTheVertexFormationWithItsContainersBeside) {
  // In the vertex-face cone and, nested, in both edge-face cones and face-face, all at distance
  // zero: the most specific formation, of dimension 3, is the likeliest; the others explain the
  // reading only with their other contacts unloaded, which the prior makes unlikely.
  const Identifier identifier(PlateLibrary(), {}, PaperSensor());
  Workspace workspace(identifier);
  const IdentifyResult& result =
      Identify(identifier, workspace, ReadingOfForce(Vector3(1.25, -4.12, -5), Vector3(0, 0, 1000)));
  const HypothesisResult& best = result.ranked.front();
  EXPECT_EQ(Best(identifier, result), "vertex-face-x+y-");
  EXPECT_EQ(best.dimension, 3);
  EXPECT_EQ(best.dimension, identifier.dimension(best.hypothesis));
  ASSERT_TRUE(best.d_noise && best.fit && best.confidence);
  EXPECT_NEAR(*best.d_noise, 0.0, 1e-6);
  EXPECT_NEAR(*best.fit, 1.0, 1e-6);
  // Every other formation that explains the reading does so through this corner's cone, with
  // its mixture's weight on it: the posterior is the corner's weight over the sum of them all
  // (at 1000 N the spread-out cones, the formations' own and their dominant-contact cones, add
  // below 0.1%).
  double weights = 0;
  for (std::size_t i = 0; i < identifier.size(); ++i) {
    for (const MixtureTerm& t : identifier.mixture(i)) {
      if (identifier.cone_name(t.component) == "vertex-face-x+y-") weights += t.weight;
    }
  }
  EXPECT_NEAR(*best.confidence, 1 / weights, 2e-3);
  EXPECT_EQ(result.identify_case, *best.confidence >= kDecisiveConfidence ? IdentifyCase::kUnique
                                                                          : IdentifyCase::kSeveral);
  // The two edge-face formations (dimension 5) come next, then face-face; all three contain the
  // corner's cone and fit: they are the answer's alternatives, in ranked order.
  ASSERT_GE(result.ranked.size(), 4u);
  for (std::size_t k = 1; k <= 2; ++k) {
    const std::string name = identifier.name(result.ranked[k].hypothesis);
    EXPECT_TRUE(name == "edge-face-x+" || name == "edge-face-y-") << name;
    EXPECT_EQ(result.ranked[k].dimension, 5);
  }
  EXPECT_EQ(identifier.name(result.ranked[3].hypothesis), "face-face");
  ASSERT_EQ(result.also_consistent.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) EXPECT_EQ(result.also_consistent[k], result.ranked[k + 1].hypothesis);
}

TEST(IdentifyTest, SpecificConfidencesSumToOneAndAreSortedDecreasing) {
  IdentifyOptions every_field;
  every_field.prune = false;
  const Identifier identifier(PlateLibrary(), {}, PaperSensor(), every_field);
  Workspace workspace(identifier);
  std::vector<Wrench> readings = RandomReadings(45, 37);
  readings.push_back(ReadingOfForce(Vector3(0, 0, -5), Vector3(0, 0, -10)));  // none
  readings.push_back(ReadingOfForce(kNearCorner, Vector3(0.1, 0.2, 17)));
  for (std::size_t i = 0; i < readings.size(); ++i) {
    SCOPED_TRACE(::testing::Message() << "reading " << i);
    const IdentifyResult& result = Identify(identifier, workspace, readings[i], i);
    ASSERT_EQ(result.ranked.size(), identifier.size());
    double sum = 0;
    std::vector<bool> seen(identifier.size(), false);
    for (std::size_t k = 0; k < result.ranked.size(); ++k) {
      const HypothesisResult& r = result.ranked[k];
      ASSERT_LT(r.hypothesis, identifier.size());
      EXPECT_FALSE(seen[r.hypothesis]) << "listed twice";
      seen[r.hypothesis] = true;
      ASSERT_TRUE(r.confidence && r.d_noise && r.fit);
      EXPECT_GE(*r.confidence, 0.0);
      EXPECT_LE(*r.confidence, 1.0);
      EXPECT_GE(*r.d_noise, 0.0);
      EXPECT_EQ(r.dimension, identifier.dimension(r.hypothesis));
      EXPECT_NEAR(*r.fit,
                  ChiSquareUpperTail(ResidualDegreesOfFreedom(r.dimension), *r.d_noise * *r.d_noise),
                  1e-15);
      if (k > 0) {
        EXPECT_LE(*r.confidence, *result.ranked[k - 1].confidence);
      }
      sum += *r.confidence;
    }
    EXPECT_NEAR(sum, 1.0, 1e-12);
    // The case follows from the best formation's fit and confidence, and whether the Monte Carlo
    // set explains the reading at all.
    const HypothesisResult& best = result.ranked.front();
    bool any_fits = false, any_explained = false;
    for (const HypothesisResult& r : result.ranked) {
      any_fits = any_fits || *r.fit >= kDefaultSignificance;
      ASSERT_TRUE(r.log_likelihood.has_value());
      any_explained = any_explained || std::isfinite(*r.log_likelihood);
    }
    const IdentifyCase expected =
        !(any_fits && any_explained) ? IdentifyCase::kNone
        : (*best.fit >= kDefaultSignificance && *best.confidence >= kDecisiveConfidence)
            ? IdentifyCase::kUnique
            : IdentifyCase::kSeveral;
    EXPECT_EQ(result.identify_case, expected);
  }
}

// One noise set, drawn from the seed when the Identifier is built: a reading's answer does not
// depend on its index in the stream, and another seed moves confidences by Monte Carlo error.
TEST(IdentifyTest, SpecificAnswersDoNotDependOnTheReadingsIndexAndTheSeedIsReproducible) {
  const Identifier identifier(PlateLibrary(), {}, PaperSensor());
  IdentifyOptions other;
  other.seed = 12345;
  const Identifier reseeded(PlateLibrary(), {}, PaperSensor(), other);
  const Identifier again(PlateLibrary(), {}, PaperSensor(), other);
  Workspace a(identifier), b(reseeded), c(again);
  const Wrench g = ReadingOfForce(kNearCorner, Vector3(0.1, 0.2, 17));
  const IdentifyResult first = Identify(identifier, a, g, 0);
  const IdentifyResult later = Identify(identifier, a, g, 987654);
  const IdentifyResult x = Identify(reseeded, b, g, 3);
  const IdentifyResult y = Identify(again, c, g, 3);
  bool moved = false;
  for (std::size_t k = 0; k < first.ranked.size(); ++k) {
    EXPECT_EQ(first.ranked[k].hypothesis, later.ranked[k].hypothesis);
    EXPECT_EQ(first.ranked[k].confidence, later.ranked[k].confidence);
    EXPECT_EQ(x.ranked[k].confidence, y.ranked[k].confidence);
    for (const HypothesisResult& r : x.ranked) {
      if (r.hypothesis != first.ranked[k].hypothesis) continue;
      EXPECT_NEAR(*r.confidence, *first.ranked[k].confidence, 0.05);
      moved = moved || r.confidence != first.ranked[k].confidence;
    }
  }
  EXPECT_TRUE(moved);
}

TEST(IdentifyTest, SpecificRefusesModelOptionsOutOfRange) {
  auto refused = [](auto set, const char* what) {
    IdentifyOptions options;
    set(options);
    EXPECT_TRUE(testing::ThrowsErrorWith([&] { Identifier(PlateLibrary(), {}, PaperSensor(), options); }, {what}));
  };
  for (double p : {-0.1, 1.0, 2.0, std::numeric_limits<double>::quiet_NaN()}) {
    refused([p](IdentifyOptions& o) { o.single_contact_prior = p; }, "single-contact prior");
    refused([p](IdentifyOptions& o) { o.unloaded_probability = p; }, "unloaded probability");
  }
  refused([](IdentifyOptions& o) { o.dominant_contact_prior = -0.1; }, "dominant-contact prior");
  refused([](IdentifyOptions& o) {
    o.single_contact_prior = 0.5;
    o.dominant_contact_prior = 0.5;
  }, "sum to less than 1");
  refused([](IdentifyOptions& o) { o.solid_angle_directions = 15; }, "solid-angle directions");
  IdentifyOptions zero;
  zero.single_contact_prior = 0;
  zero.unloaded_probability = 0;
  EXPECT_NO_THROW(Identifier(PlateLibrary(), {}, PaperSensor(), zero));
}

// The paper method lists the answer's containers that hold the reading too.
TEST(IdentifyTest, PaperMethodListsTheContainersThatHoldTheReading) {
  IdentifyOptions options = PaperMethod();
  options.tolerance = kDefaultTolerance;
  const Identifier identifier(PlateLibrary(), {}, PaperSensor(), options);
  Workspace workspace(identifier);
  const IdentifyResult& result =
      Identify(identifier, workspace, ReadingOfForce(Vector3(1.25, -4.12, -5), Vector3(0, 0, 10)));
  ASSERT_EQ(result.identify_case, IdentifyCase::kSeveral);
  const std::size_t best = result.ranked.front().hypothesis;
  EXPECT_EQ(identifier.containers(best).empty(), result.also_consistent.empty());
  for (std::size_t j : result.also_consistent) {
    EXPECT_NE(std::find(identifier.containers(best).begin(), identifier.containers(best).end(), j),
              identifier.containers(best).end());
    for (const HypothesisResult& r : result.ranked) {
      if (r.hypothesis == j) {
        EXPECT_TRUE(r.nominal_in_cone);
      }
    }
  }
}

// Formations that differ only in their pose are one feature set; confidences sum over them.
TEST(IdentifyTest, FeatureSetsSumTheConfidencesOfTheirPoses) {
  EXPECT_EQ(FeatureSetName("W.v0~plate.f5@o3"), "W.v0~plate.f5");
  EXPECT_EQ(FeatureSetName("face-face"), "face-face");
  EXPECT_EQ(FeatureSetName("a@b@o1"), "a@b");
  // The plate's corner at two poses (the second a hair away) and its edge.
  std::vector<ContactFormation> hypotheses;
  auto renamed = [](const ContactFormation& f, const std::string& name, const Vector3& shift) {
    std::vector<Contact> contacts = f.contacts();
    for (Contact& c : contacts) c.point += shift;
    return ContactFormation(name, contacts);
  };
  hypotheses.push_back(renamed(PlateHypotheses()[6], "corner@o0", Vector3::Zero()));
  hypotheses.push_back(renamed(PlateHypotheses()[6], "corner@o1", Vector3(0.001, 0, 0)));
  hypotheses.push_back(renamed(PlateHypotheses()[1], "edge@o0", Vector3::Zero()));
  const Library library = CompileLibrary(hypotheses);
  const Identifier identifier(library, {}, PaperSensor());
  ASSERT_EQ(identifier.feature_set_count(), 2u);
  EXPECT_EQ(identifier.feature_set_name(0), "corner");
  EXPECT_EQ(identifier.feature_set_name(1), "edge");
  EXPECT_EQ(identifier.feature_set(1), 0u);
  Workspace workspace(identifier);
  const IdentifyResult& result =
      Identify(identifier, workspace, ReadingOfForce(Vector3(1.25, -4.12, -5), Vector3(0, 0, 20)));
  ASSERT_EQ(result.feature_sets.size(), 2u);
  double corner = 0;
  for (const HypothesisResult& r : result.ranked) {
    if (identifier.feature_set(r.hypothesis) == 0) corner += *r.confidence;
  }
  EXPECT_EQ(result.feature_sets[0].feature_set, 0u);
  EXPECT_NEAR(*result.feature_sets[0].confidence, corner, 1e-12);
  EXPECT_NEAR(*result.feature_sets[0].confidence + *result.feature_sets[1].confidence, 1.0, 1e-12);
  // The two poses share the corner nearly evenly.
  EXPECT_GT(*result.ranked[1].confidence, 0.2);

  // The paper method's confidences are shares of F in overlapping cones: the set takes the
  // largest of its poses'.
  IdentifyOptions paper = PaperMethod();
  paper.tolerance = kDefaultTolerance;
  const Identifier shares(library, {}, PaperSensor(), paper);
  Workspace paper_workspace(shares);
  const IdentifyResult& r = Identify(shares, paper_workspace, ReadingOfForce(Vector3(1.25, -4.12, -5), Vector3(0, 0, 20)));
  ASSERT_EQ(r.identify_case, IdentifyCase::kSeveral);
  double largest = 0;
  for (const HypothesisResult& h : r.ranked) {
    if (shares.feature_set(h.hypothesis) == 0 && h.confidence) largest = std::max(largest, *h.confidence);
  }
  for (const FeatureSetResult& f : r.feature_sets) {
    if (f.feature_set == 0) {
      EXPECT_EQ(*f.confidence, largest);
    }
  }
}

// Three poses of one corner hold all the posterior of a corner load (the opposite corner's cone is
// out of the noise's reach): their sum, a sum of normalised posteriors, is a probability all the same
// (rounding once gave 1 + 2^-52, which evaluate refused).
TEST(IdentifyTest, AFeatureSetsConfidenceNeverExceedsOne) {
  std::vector<ContactFormation> hypotheses;
  for (int pose = 0; pose < 3; ++pose) {
    std::vector<Contact> contacts = PlateHypotheses()[6].contacts();
    contacts[0].point.x() += 0.002 * pose;
    hypotheses.emplace_back("corner@o" + std::to_string(pose), contacts);
  }
  hypotheses.push_back(PlateHypotheses()[8]);  // the opposite corner
  const Library library = CompileLibrary(hypotheses);
  const Identifier identifier(library, {}, PaperSensor());
  Workspace workspace(identifier);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::size_t whole = 0;
  for (std::size_t k = 0; k < 400; ++k) {
    const Vector3 f(2 * unit(rng), 2 * unit(rng), 20 + 10 * unit(rng));
    const IdentifyResult& result = Identify(identifier, workspace, ReadingOfForce(Vector3(1.25, -4.12, -5), f), k);
    for (const FeatureSetResult& set : result.feature_sets) {
      ASSERT_TRUE(set.confidence.has_value());
      ASSERT_GE(*set.confidence, 0.0) << k;
      ASSERT_LE(*set.confidence, 1.0) << k;
      whole += *set.confidence == 1.0;
    }
  }
  EXPECT_GT(whole, 100u);  // readings where the three poses share the whole posterior were tested
}

TEST(IdentifyTest, SpecificPullIsNone) {
  const Identifier identifier(PlateLibrary(), {}, PaperSensor());
  Workspace workspace(identifier);
  // The contact wrench would have fz = -10: no contact pulls.
  const IdentifyResult& result =
      Identify(identifier, workspace, ReadingOfForce(Vector3(0, 0, -5), Vector3(0, 0, -10)));
  EXPECT_EQ(result.identify_case, IdentifyCase::kNone);
  for (const HypothesisResult& r : result.ranked) {
    EXPECT_FALSE(r.nominal_in_cone);
    ASSERT_TRUE(r.fit && r.d_noise);
    EXPECT_LT(*r.fit, kDefaultSignificance);
    // 10 N in fz, noise standard deviation 0.0445 / sqrt(3) N: the nearest consistent reading is
    // the zero wrench.
    EXPECT_NEAR(*r.d_noise, 10 / (0.0445 / std::sqrt(3.0)), 1e-6);
  }
}

TEST(IdentifyTest, SpecificRefusesSignificanceOutsideTheOpenUnitInterval) {
  for (double significance : {0.0, 1.0, -0.5, 1.5, std::numeric_limits<double>::quiet_NaN()}) {
    IdentifyOptions options;
    options.significance = significance;
    EXPECT_THROW(Identifier(PlateLibrary(), {}, PaperSensor(), options), Error) << significance;
  }
  IdentifyOptions options;
  options.significance = 0.5;
  EXPECT_NO_THROW(Identifier(PlateLibrary(), {}, PaperSensor(), options));
}

TEST(IdentifyTest, SpecificSignificanceDecidesWhetherAnythingFits) {
  IdentifyOptions strict;
  strict.significance = 0.5;
  const Identifier lenient(PlateLibrary(), {}, PaperSensor());
  const Identifier tight(PlateLibrary(), {}, PaperSensor(), strict);
  Workspace a(lenient), b(tight);
  // A load through the centre plus a growing torsion about z: past what friction can resist,
  // every formation's fit falls. Find the first step (a tenth of a noise standard deviation)
  // where the best fit is below 0.4.
  const double sigma_mz = 1.356 / std::sqrt(3.0);
  Wrench g = ReadingOfForce(Vector3(0, 0, -5), Vector3(0, 0, 20));
  double best_fit = 1;
  for (int step = 0; step < 2000 && best_fit >= 0.4; ++step) {
    g[5] += 0.1 * sigma_mz;
    const IdentifyResult& r = Identify(lenient, a, g);
    best_fit = 0;
    for (const HypothesisResult& h : r.ranked) best_fit = std::max(best_fit, *h.fit);
  }
  ASSERT_LT(best_fit, 0.4);
  ASSERT_GT(best_fit, 1e-3) << "a tenth of a standard deviation should not pass the whole range";
  const IdentifyResult x = Identify(lenient, a, g);
  const IdentifyResult y = Identify(tight, b, g);
  EXPECT_NE(x.identify_case, IdentifyCase::kNone) << "fits at significance 1e-6";
  EXPECT_EQ(y.identify_case, IdentifyCase::kNone) << "fits nothing at significance 0.5";
  // The significance changes the case only, never the ranking.
  ASSERT_EQ(x.ranked.size(), y.ranked.size());
  for (std::size_t k = 0; k < x.ranked.size(); ++k) {
    EXPECT_EQ(x.ranked[k].hypothesis, y.ranked[k].hypothesis);
    EXPECT_EQ(x.ranked[k].confidence, y.ranked[k].confidence);
    EXPECT_EQ(x.ranked[k].fit, y.ranked[k].fit);
  }
}

TEST(IdentifyTest, SpecificRouteAllocatesNothingPerReading) {
  const Identifier identifier(PlateLibrary(), {}, PaperSensor());
  Workspace workspace(identifier);
  const Wrench unique = ReadingOfForce(Vector3(0, 0, -5), Vector3(0.5, 0, 40));
  const Wrench pull = ReadingOfForce(Vector3(0, 0, -5), Vector3(0, 0, -10));
  const Wrench corner = ReadingOfForce(kNearCorner, Vector3(0.1, 0.2, 17));
  const std::vector<Wrench> noisy = RandomReadings(18, 41);
  (void)Identify(identifier, workspace, corner);  // warm up
  g_allocations = 0;
  g_counting = true;
  const IdentifyCase a = Identify(identifier, workspace, unique, 1).identify_case;
  const IdentifyCase b = Identify(identifier, workspace, pull, 2).identify_case;
  (void)Identify(identifier, workspace, corner, 3);
  for (std::size_t i = 0; i < noisy.size(); ++i) (void)Identify(identifier, workspace, noisy[i], 4 + i);
  g_counting = false;
  EXPECT_EQ(a, IdentifyCase::kUnique);
  EXPECT_EQ(b, IdentifyCase::kNone);
  EXPECT_EQ(g_allocations.load(), 0);
}

// Hypotheses without a face form are converted when the Identifier is built, and related to the
// library's cones by the same exact nesting: the same answers as compiled ones.
TEST(IdentifyTest, SpecificHypothesesWithoutAFaceFormGiveTheCompiledRoutesAnswer) {
  const Identifier compiled(PlateLibrary(), {}, PaperSensor());
  const Identifier lp(Library(), PlateHypotheses(), PaperSensor());
  for (std::size_t i = 0; i < lp.size(); ++i) {
    ASSERT_FALSE(lp.compiled(i));
    EXPECT_EQ(lp.dimension(i), compiled.dimension(i)) << lp.name(i);
    EXPECT_EQ(lp.containers(i), compiled.containers(i)) << lp.name(i);
  }
  Workspace compiled_workspace(compiled), lp_workspace(lp);
  std::vector<Wrench> readings = RandomReadings(18, 43);
  readings.push_back(ReadingOfForce(Vector3(0, 0, -5), Vector3(0, 0, 40)));
  readings.push_back(ReadingOfForce(Vector3(1.25, -4.12, -5), Vector3(0, 0, 10)));
  readings.push_back(ReadingOfForce(kNearCorner, Vector3(0.1, 0.2, 17)));
  readings.push_back(ReadingOfForce(Vector3(0, 0, -5), Vector3(0, 0, -10)));
  for (std::size_t i = 0; i < readings.size(); ++i) {
    SCOPED_TRACE(::testing::Message() << "reading " << i);
    const IdentifyResult a = Identify(compiled, compiled_workspace, readings[i], i);
    const IdentifyResult b = Identify(lp, lp_workspace, readings[i], i);
    EXPECT_EQ(a.identify_case, b.identify_case);
    EXPECT_EQ(Best(compiled, a), Best(lp, b));
    EXPECT_EQ(a.also_consistent, b.also_consistent);
    ASSERT_EQ(a.ranked.size(), b.ranked.size());
    for (std::size_t k = 0; k < a.ranked.size(); ++k) {
      // Match by name: near-ties may swap places.
      const HypothesisResult& x = a.ranked[k];
      const HypothesisResult* y = nullptr;
      for (const HypothesisResult& r : b.ranked) {
        if (lp.name(r.hypothesis) == compiled.name(x.hypothesis)) y = &r;
      }
      ASSERT_NE(y, nullptr);
      EXPECT_EQ(x.dimension, y->dimension);
      EXPECT_NEAR(*x.confidence, *y->confidence, 1e-9) << compiled.name(x.hypothesis);
      EXPECT_NEAR(*x.d_noise, *y->d_noise, 1e-9 * (1 + *x.d_noise)) << compiled.name(x.hypothesis);
    }
  }
}


// ---------------------------------------------------------------------------------------------
// The specific method's posterior against a direct numerical integration of its model
// (docs/identification.md): hand-built nested cones, the edge-face x+ and its corner x+y-.

// The model's likelihood of cone c for the contact wrench w0 = -g (C = S here), integrated over
// the cone's hull directly: points z of the hull (whitened coordinates) uniform in a cube around
// the projection of z0, each weighted by the noise density at z0 - z and the prior density
// |z|^-k / (|S^{k-1}| Ω) with the exact radius. No Monte Carlo set, no slab, no closed form.
double DirectLikelihood(const Identifier& identifier, std::size_t c, const SpanForm& span, const FaceForm& face,
                        const SensorModel& sensor, const Wrench& w0, int points, std::uint64_t seed) {
  const Weight weight = NoiseCovariance(sensor).inverse();
  const Eigen::Matrix<double, 6, 6> Lt = Eigen::LLT<Weight>(weight).matrixU();
  const int k = face.dimension();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Lt * span.generators, Eigen::ComputeFullU);
  const Eigen::MatrixXd B = svd.matrixU().leftCols(k);
  const Wrench z0 = Lt * w0;
  const Wrench centre = B * (B.transpose() * z0);
  const bool gaussian = sensor.sigma.has_value();
  // Uniform noise in C: the box |z_i - z0_i| <= sqrt 3 (density (2 sqrt 3)^-6); its slice by the
  // hull lies within sqrt 18 of the projection.
  const double a = gaussian ? 7.0 : std::sqrt(18.0) + 1e-9;
  const double sphere = UnitSphereArea(k);
  const double fraction = identifier.cone_solid_angle(c).fraction;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> cube(-a, a);
  double sum = 0;
  Eigen::VectorXd xi(k);
  for (int s = 0; s < points; ++s) {
    for (int i = 0; i < k; ++i) xi[i] = cube(rng);
    const Wrench z = centre + B * xi;
    const Wrench e = z0 - z;
    const double noise = gaussian ? std::exp(-0.5 * e.squaredNorm()) / std::pow(2 * M_PI, 3)
                                  : (e.cwiseAbs().maxCoeff() <= std::sqrt(3.0) ? std::pow(2 * std::sqrt(3.0), -6) : 0.0);
    if (noise == 0) continue;
    const Wrench w = Lt.inverse() * z;
    if (!face.Contains(w, 1e-9 * w.norm())) continue;
    sum += noise * std::pow(std::max(z.norm(), 1.0), -k) / (sphere * fraction);
  }
  return sum / points * std::pow(2 * a, k);
}

TEST(IdentifyModelTest, PosteriorOfNestedConesIsTheDirectIntegralOfTheModel) {
  const std::vector<ContactFormation> pair = {PlateHypotheses()[1], PlateHypotheses()[6]};
  ASSERT_EQ(pair[0].name(), "edge-face-x+");
  ASSERT_EQ(pair[1].name(), "vertex-face-x+y-");
  const Library library = CompileLibrary(pair);
  ASSERT_TRUE(library.nesting().StrictlyContains(0, 1));
  ASSERT_EQ(library.formations()[0].dominant.size(), 2u);
  SensorModel gaussian = PaperSensor();
  gaussian.sigma = kHalfWidths / 3;
  const Vector3 corner(1.25, -4.12, -5), other(1.25, 4.12, -5);
  for (const SensorModel& sensor : {PaperSensor(), gaussian}) {
    IdentifyOptions options;
    options.samples = 1 << 16;  // the Identifier's Monte Carlo error well below the tolerance
    const Identifier identifier(library, {}, sensor, options);
    Workspace workspace(identifier);
    // The cones: edge-face x+, the corner (vertex-face x+y-), the other contact alone, and the
    // edge-face's two dominant-contact cones.
    ASSERT_EQ(identifier.cone_count(), 5u);
    std::vector<SpanForm> spans;
    std::vector<FaceForm> faces;
    for (const CompiledFormation& f : library.formations()) {
      spans.push_back(f.span);
      faces.push_back(f.face);
    }
    Contact alone = pair[0].contacts()[0];
    ASSERT_EQ(alone.point, other);
    const ContactFormation single("other", {alone});
    spans.push_back(MakeSpanForm(single));
    faces.push_back(ComputeFaceForm(single));
    EXPECT_EQ(identifier.cone_name(2), "contact 0 of edge-face-x+");
    for (std::size_t j = 0; j < 2; ++j) {
      EXPECT_EQ(identifier.cone_name(3 + j), "contact " + std::to_string(j) + " of edge-face-x+ dominant");
      spans.push_back(MakeDominantSpanForm(pair[0], j, library.dominant_share()));
      faces.push_back(library.formations()[0].dominant[j]);
    }
    // 20 N on the corner, and a share s of it on the other contact, normal forces only.
    for (const double share : {0.0, 0.002, 0.01, 0.03, 0.1}) {
      SCOPED_TRACE(::testing::Message() << (sensor.sigma ? "Gaussian" : "uniform") << " noise, share " << share);
      const Wrench g = ReadingOfForce(corner, Vector3(0, 0, 20)) + ReadingOfForce(other, Vector3(0, 0, 20 * share));
      std::vector<double> direct;
      for (std::size_t c = 0; c < spans.size(); ++c) {
        direct.push_back(DirectLikelihood(identifier, c, spans[c], faces[c], sensor, -g, 400000, 7 + c));
      }
      // Each formation's mixture of them, then the posterior.
      std::vector<double> evidence(2, 0.0);
      for (std::size_t i = 0; i < 2; ++i) {
        for (const MixtureTerm& t : identifier.mixture(i)) evidence[i] += t.weight * direct[t.component];
      }
      const double expected = evidence[1] / (evidence[0] + evidence[1]);
      const IdentifyResult& result = Identify(identifier, workspace, g);
      double corner_confidence = -1;
      for (const HypothesisResult& r : result.ranked) {
        if (identifier.name(r.hypothesis) == "vertex-face-x+y-") corner_confidence = *r.confidence;
      }
      EXPECT_NEAR(corner_confidence, expected, kModelTolerance) << "direct " << expected;
    }
  }
}


// Pruning (IdentifyOptions::prune) changes no answer: the case, the ranking with every
// confidence, log-likelihood and nominal test, the alternatives and the feature sets are those
// of the identifier that computes everything, and every d_noise, fit and paper distance it does
// compute is the same number. On the bundled hand-written sets and the formations the bundled
// block-on-plate scene generates, both noise models, both methods, simulated readings (light
// and heavy loads) and readings far from every cone.
void ExpectSameAnswer(const IdentifyResult& pruned, const IdentifyResult& full) {
  EXPECT_EQ(pruned.identify_case, full.identify_case);
  ASSERT_EQ(pruned.ranked.size(), full.ranked.size());
  for (std::size_t k = 0; k < full.ranked.size(); ++k) {
    SCOPED_TRACE(::testing::Message() << "rank " << k);
    const HypothesisResult& a = pruned.ranked[k];
    const HypothesisResult& b = full.ranked[k];
    ASSERT_EQ(a.hypothesis, b.hypothesis);
    EXPECT_EQ(a.dimension, b.dimension);
    EXPECT_EQ(a.nominal_in_cone, b.nominal_in_cone);
    EXPECT_EQ(a.confidence, b.confidence);
    EXPECT_EQ(a.log_likelihood, b.log_likelihood);
    EXPECT_EQ(a.box_feasible, b.box_feasible);
    EXPECT_EQ(a.d_min, b.d_min);
    EXPECT_EQ(a.d_min_box, b.d_min_box);
    EXPECT_EQ(a.d_noise.has_value(), a.fit.has_value());
    if (a.d_noise.has_value()) {
      EXPECT_EQ(a.d_noise, b.d_noise);
      EXPECT_EQ(a.fit, b.fit);
    } else if (b.fit.has_value()) {
      // Left unsolved: proven not to fit, or not needed (not the best, nor one of its containers).
      EXPECT_NE(k, 0u);
    }
  }
  EXPECT_EQ(pruned.also_consistent, full.also_consistent);
  ASSERT_EQ(pruned.feature_sets.size(), full.feature_sets.size());
  for (std::size_t k = 0; k < full.feature_sets.size(); ++k) {
    EXPECT_EQ(pruned.feature_sets[k].feature_set, full.feature_sets[k].feature_set);
    EXPECT_EQ(pruned.feature_sets[k].confidence, full.feature_sets[k].confidence);
  }
}

TEST(IdentifyTest, PruningChangesNoAnswer) {
  std::vector<ContactFormation> generated;
  for (const GeneratedFormation& g :
       Hypothesize(LoadScene(std::string(CFID_SOURCE_DIR) + "/examples/scenes/block-on-plate.json")).formations) {
    generated.push_back(g.formation);
  }
  const Library generated_library = CompileLibrary(generated);
  struct Set {
    const char* name;
    const std::vector<ContactFormation>* formations;
    const Library* library;
    std::string sensors;
  };
  const std::vector<Set> sets = {{"plate", &PlateHypotheses(), &PlateLibrary(), testing::kPlateDir},
                                 {"peg-in-hole", &testing::PegHypotheses(), &testing::PegLibrary(), testing::kPegDir},
                                 {"block-on-plate generated", &generated, &generated_library, testing::kPlateDir}};
  std::size_t pruned_cones = 0;
  for (const Set& set : sets) {
    for (const char* noise : {"uniform", "gaussian"}) {
      const SensorModel sensor = LoadSensorModel(set.sensors + "/sensor-" + noise + ".json");
      SimulationOptions simulation;
      simulation.trials = 150;
      simulation.seed = 11;
      simulation.min_normal_force = 0.5;
      std::vector<Wrench> readings;
      for (const SimulatedReading& r : Simulate(*set.formations, sensor, simulation)) readings.push_back(r.reading_S);
      readings.push_back(Wrench::Zero());
      readings.push_back(ReadingOfForce(Vector3(0, 0, -5), Vector3(0, 0, -10)));  // pulls: none fits
      for (IdentifyMethod method : {IdentifyMethod::kSpecific, IdentifyMethod::kPaper}) {
        SCOPED_TRACE(::testing::Message() << set.name << " " << noise << " " << to_string(method));
        IdentifyOptions options;
        options.method = method;
        const Identifier pruning(*set.library, {}, sensor, options);
        options.prune = false;
        const Identifier full(*set.library, {}, sensor, options);
        Workspace a(pruning), b(full);
        for (std::size_t i = 0; i < readings.size(); ++i) {
          SCOPED_TRACE(::testing::Message() << "reading " << i);
          const IdentifyResult& p = Identify(pruning, a, readings[i], i);
          ExpectSameAnswer(p, Identify(full, b, readings[i], i));
          for (const HypothesisResult& r : p.ranked) pruned_cones += method == IdentifyMethod::kSpecific && !r.d_noise;
          if (::testing::Test::HasFailure()) return;
        }
      }
    }
  }
  EXPECT_GT(pruned_cones, 1000u);  // pruning left most distances unsolved
}

}  // namespace
}  // namespace cfid
