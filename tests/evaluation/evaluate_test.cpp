// The evaluation (evaluate.hpp): a library run over simulated readings of known formations, its
// confusion matrix, scores, inherent ambiguity and calibration bins, and its refusals; the scores
// of a sequence (ScoreSequence) on sequences made by hand, and a Tracker's scored on one
// (EvaluateSequence).

#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cfid/common/error.hpp"
#include "cfid/evaluation/evaluate.hpp"
#include "cfid/evaluation/simulate.hpp"
#include "cfid/io/hypotheses.hpp"
#include "cfid/io/scene.hpp"
#include "cfid/io/sensor.hpp"
#include "cfid/offline/hypothesize.hpp"
#include "cfid/offline/library.hpp"
#include "cfid/online/identify.hpp"
#include "support/evaluation_sets.hpp"
#include "support/test_files.hpp"

namespace cfid {
namespace {

using testing::PlateHypotheses;
using testing::PlateLibrary;
using testing::kPlateDir;
using testing::ThrowsErrorWith;

const SensorModel& PlateSensor() {
  static const SensorModel sensor =
      LoadSensorModel(kPlateDir + "/sensor-uniform.json");
  return sensor;
}

// Simulated readings of the plate's formations and their truth, as SaveSimulation would write
// them and LoadTruthCsv read them back.
struct Data {
  std::vector<Wrench> readings;
  std::vector<TruthRecord> truth;
};

const Data& PlateData() {
  static const Data data = [] {
    SimulationOptions options;
    options.trials = 300;
    options.seed = 1;
    Data d;
    for (const SimulatedReading& r : Simulate(PlateHypotheses(), PlateSensor(), options)) {
      d.readings.push_back(r.reading_S);
      d.truth.push_back(TruthRecord{PlateHypotheses()[r.formation].name(), r.noise_free_S});
    }
    return d;
  }();
  return data;
}

double UnambiguousAccuracy(const Evaluation& e) {
  const std::size_t unambiguous = e.readings() - e.ambiguous_count();
  return static_cast<double>(e.unambiguous_correct()) / static_cast<double>(unambiguous);
}

// The bookkeeping that holds for every evaluation.
void ExpectConsistent(const Evaluation& e, const std::vector<TruthRecord>& truth) {
  const std::size_t n = e.names.size();
  ASSERT_EQ(n, PlateLibrary().size());
  ASSERT_EQ(e.confusion.size(), n);
  ASSERT_EQ(e.formations.size(), n);
  ASSERT_EQ(e.readings(), truth.size());
  ASSERT_EQ(e.confidence.size(), truth.size());
  for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(e.names[i], PlateLibrary().formations()[i].formation.name());
  std::size_t total = 0, trace = 0;
  for (std::size_t t = 0; t < n; ++t) {
    ASSERT_EQ(e.confusion[t].size(), n);
    const std::size_t row = std::accumulate(e.confusion[t].begin(), e.confusion[t].end(), std::size_t{0});
    std::size_t expected = 0;
    for (const TruthRecord& r : truth) expected += r.name == e.names[t];
    EXPECT_EQ(row, expected) << e.names[t];
    EXPECT_EQ(e.formations[t].readings, expected) << e.names[t];
    EXPECT_EQ(e.formations[t].correct, e.confusion[t][t]) << e.names[t];
    EXPECT_LE(e.formations[t].unambiguous_correct, e.formations[t].correct);
    EXPECT_LE(e.formations[t].ambiguous, e.formations[t].readings);
    total += row;
    trace += e.confusion[t][t];
  }
  EXPECT_EQ(total, truth.size());
  EXPECT_EQ(e.correct(), trace);
  std::size_t correct = 0;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    ASSERT_LT(e.predicted[k], n);
    correct += e.names[e.predicted[k]] == truth[k].name;
  }
  EXPECT_EQ(e.correct(), correct);
  EXPECT_GE(e.seconds, 0.0);

  // The bins tile [0, 1] and hold every reading with a confidence.
  std::size_t with_confidence = 0;
  for (const auto& c : e.confidence) with_confidence += c.has_value();
  for (const std::vector<CalibrationBin>* bins : {&e.pose.all.bins, &e.pose.unambiguous.bins,
                                                  &e.formation.all.bins}) {
    ASSERT_EQ(bins->size(), static_cast<std::size_t>(kCalibrationBins));
    EXPECT_EQ(bins->front().min, 0.0);
    EXPECT_EQ(bins->back().max, 1.0);
    for (std::size_t b = 0; b < bins->size(); ++b) {
      const CalibrationBin& bin = (*bins)[b];
      EXPECT_LT(bin.min, bin.max);
      if (b > 0) {
        EXPECT_EQ(bin.min, (*bins)[b - 1].max);
      }
      EXPECT_LE(bin.correct, bin.readings);
      if (bin.readings > 0) {
        const double mean = bin.confidence_sum / static_cast<double>(bin.readings);
        EXPECT_GE(mean, bin.min);
        EXPECT_LE(mean, bin.max);
      }
    }
  }
  std::size_t binned = 0, binned_correct = 0;
  for (const CalibrationBin& bin : e.pose.all.bins) {
    binned += bin.readings;
    binned_correct += bin.correct;
  }
  EXPECT_EQ(binned, with_confidence);
  if (with_confidence == truth.size()) {
    EXPECT_EQ(binned_correct, e.correct());
  }
  std::size_t unambiguous_binned = 0;
  for (const CalibrationBin& bin : e.pose.unambiguous.bins) unambiguous_binned += bin.readings;
  if (!e.ambiguous.empty()) {
    std::size_t expected = 0;
    for (std::size_t k = 0; k < truth.size(); ++k) expected += e.confidence[k].has_value() && !e.ambiguous[k];
    EXPECT_EQ(unambiguous_binned, expected);
  }
  // The levels: all readings, and the pose level's count is the confusion matrix's.
  EXPECT_EQ(e.pose.all.readings, truth.size());
  EXPECT_EQ(e.pose.all.correct, e.correct());
  EXPECT_EQ(e.formation.all.readings, truth.size());
  EXPECT_GE(e.formation.all.correct, e.correct());  // a right pose has the right features
  EXPECT_GE(e.pose.all.expected_calibration_error, 0.0);
  EXPECT_LE(e.pose.all.expected_calibration_error, 1.0);
  ASSERT_EQ(e.cases.size(), truth.size());
  std::size_t unique = 0;
  for (IdentifyCase c : e.cases) unique += c == IdentifyCase::kUnique;
  EXPECT_EQ(e.pose.all.unique, unique);
}

TEST(EvaluateTest, SpecificMethodIsRightOnNearlyEveryUnambiguousReading) {
  const Data& data = PlateData();
  const Evaluation e = Evaluate(PlateLibrary(), PlateSensor(), data.readings, data.truth);
  ExpectConsistent(e, data.truth);
  ASSERT_EQ(e.ambiguous.size(), data.truth.size());
  std::size_t ambiguous = 0;
  for (bool a : e.ambiguous) ambiguous += a;
  EXPECT_EQ(e.ambiguous_count(), ambiguous);
  // Some readings are inherently ambiguous (measured: a fifth), most are not.
  EXPECT_GT(ambiguous, 0u);
  EXPECT_LT(ambiguous, data.truth.size() / 2);
  EXPECT_GE(UnambiguousAccuracy(e), 0.98);
  // Every reading has a confidence with the specific method.
  for (const auto& c : e.confidence) {
    ASSERT_TRUE(c.has_value());
    EXPECT_GE(*c, 0.0);
    EXPECT_LE(*c, 1.0);
  }
}

TEST(EvaluateTest, PredictionsAreWhatIdentifyGives) {
  const Data& data = PlateData();
  EvaluationOptions options;
  options.identify.seed = 9;
  const Evaluation e = Evaluate(PlateLibrary(), PlateSensor(), data.readings, data.truth, options);
  const Identifier identifier(PlateLibrary(), {}, PlateSensor(), options.identify);
  Workspace workspace(identifier);
  for (std::size_t k = 0; k < data.readings.size(); ++k) {
    const IdentifyResult& r = Identify(identifier, workspace, data.readings[k], k);
    EXPECT_EQ(e.predicted[k], r.ranked.front().hypothesis) << k;
    EXPECT_EQ(e.confidence[k], r.ranked.front().confidence) << k;
  }
}

TEST(EvaluateTest, PaperMethodWithLiteralMembershipNamesTheLargestNestedFormation) {
  const Data& data = PlateData();
  EvaluationOptions options;
  options.identify.method = IdentifyMethod::kPaper;
  options.identify.tolerance = 1e-6;
  options.identify.samples = 256;
  const Evaluation paper = Evaluate(PlateLibrary(), PlateSensor(), data.readings, data.truth, options);
  ExpectConsistent(paper, data.truth);
  const Evaluation specific = Evaluate(PlateLibrary(), PlateSensor(), data.readings, data.truth);
  // The ambiguity depends on the truth, not on the method.
  EXPECT_EQ(paper.ambiguous, specific.ambiguous);
  EXPECT_LT(UnambiguousAccuracy(paper), 0.5);
  // The nesting problem: lower-dimensional formations are almost never named; face-face (the
  // largest) takes their readings.
  std::size_t face_face = 0;
  for (std::size_t i = 0; i < paper.names.size(); ++i) {
    if (paper.names[i] == "face-face") face_face = i;
  }
  std::size_t named_face_face = 0;
  for (std::size_t t = 0; t < paper.names.size(); ++t) named_face_face += paper.confusion[t][face_face];
  EXPECT_GT(named_face_face, paper.readings() / 2);
}

TEST(EvaluateTest, TruthWithoutNoiseFreeWrenchesHasNoAmbiguity) {
  const Data& data = PlateData();
  std::vector<TruthRecord> names_only;
  for (const TruthRecord& r : data.truth) names_only.push_back(TruthRecord{r.name, std::nullopt});
  const Evaluation e = Evaluate(PlateLibrary(), PlateSensor(), data.readings, names_only);
  ExpectConsistent(e, names_only);
  EXPECT_TRUE(e.ambiguous.empty());
  EXPECT_EQ(e.ambiguous_count(), 0u);
  EXPECT_EQ(e.unambiguous_correct(), e.correct());
  EXPECT_EQ(e.pose.unambiguous.readings, 0u);
  std::size_t binned = 0;
  for (const CalibrationBin& bin : e.pose.all.bins) binned += bin.readings;
  EXPECT_EQ(binned, data.readings.size());
  // The predictions are those of the evaluation with the noise-free wrenches.
  const Evaluation full = Evaluate(PlateLibrary(), PlateSensor(), data.readings, data.truth);
  EXPECT_EQ(e.predicted, full.predicted);
  EXPECT_EQ(e.confusion, full.confusion);

  // Some records with the wrench and some without are refused, naming the first odd one.
  std::vector<TruthRecord> mixed = data.truth;
  mixed[17].noise_free_S.reset();
  EXPECT_TRUE(ThrowsErrorWith([&] { (void)Evaluate(PlateLibrary(), PlateSensor(), data.readings, mixed); },
                              {"truth record 17", "noise-free"}));
}

TEST(EvaluateTest, LargerAmbiguityRadiusMarksMoreReadings) {
  const Data& data = PlateData();
  EvaluationOptions small, large;
  small.ambiguity_radius = 0.5;
  large.ambiguity_radius = 30;
  const Evaluation a = Evaluate(PlateLibrary(), PlateSensor(), data.readings, data.truth, small);
  const Evaluation b = Evaluate(PlateLibrary(), PlateSensor(), data.readings, data.truth, large);
  for (std::size_t k = 0; k < data.readings.size(); ++k) {
    if (a.ambiguous[k]) {
      EXPECT_TRUE(b.ambiguous[k]) << k;
    }
  }
  EXPECT_LT(a.ambiguous_count(), b.ambiguous_count());
  // Vertex-face formations are the lowest-dimensional: no other formation of the same or lower
  // dimension contains their corner, so only a large radius can make them ambiguous.
  for (std::size_t k = 0; k < data.readings.size(); ++k) {
    if (data.truth[k].name.rfind("vertex-face", 0) == 0) {
      EXPECT_FALSE(a.ambiguous[k]) << k;
    }
  }
}

TEST(EvaluateTest, RefusesMismatchedCounts) {
  const Data& data = PlateData();
  std::vector<Wrench> fewer(data.readings.begin(), data.readings.end() - 1);
  EXPECT_TRUE(ThrowsErrorWith(
      [&] { (void)Evaluate(PlateLibrary(), PlateSensor(), fewer, data.truth); }, {"299", "300"}));
  EXPECT_TRUE(ThrowsErrorWith(
      [&] { (void)Evaluate(PlateLibrary(), PlateSensor(), data.readings, {}); }, {"300", "0"}));
}

TEST(EvaluateTest, RefusesAFormationNotInTheLibrary) {
  const Data& data = PlateData();
  std::vector<TruthRecord> truth = data.truth;
  truth[42].name = "edge-face-z+";
  EXPECT_TRUE(ThrowsErrorWith(
      [&] { (void)Evaluate(PlateLibrary(), PlateSensor(), data.readings, truth); },
      {"truth record 42", "edge-face-z+", "not in the library"}));
}

TEST(EvaluateTest, RefusesAnAmbiguityRadiusThatIsNotPositive) {
  const Data& data = PlateData();
  for (double radius : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN(),
                        std::numeric_limits<double>::infinity()}) {
    EvaluationOptions options;
    options.ambiguity_radius = radius;
    EXPECT_TRUE(ThrowsErrorWith(
        [&] { (void)Evaluate(PlateLibrary(), PlateSensor(), data.readings, data.truth, options); },
        {"ambiguity radius"}))
        << radius;
  }
}

TEST(EvaluateTest, RefusesABadReadingNamingItsRecord) {
  const Data& data = PlateData();
  std::vector<Wrench> readings = data.readings;
  readings[7][4] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(ThrowsErrorWith(
      [&] { (void)Evaluate(PlateLibrary(), PlateSensor(), readings, data.truth); },
      {"reading 7", "my"}));
  std::vector<TruthRecord> truth = data.truth;
  (*truth[11].noise_free_S)[0] = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(ThrowsErrorWith(
      [&] { (void)Evaluate(PlateLibrary(), PlateSensor(), data.readings, truth); },
      {"truth record 11", "noise-free wrench", "fx"}));
}

TEST(EvaluateTest, RefusesBadIdentifyOptions) {
  const Data& data = PlateData();
  EvaluationOptions options;
  options.identify.significance = 0;
  EXPECT_THROW((void)Evaluate(PlateLibrary(), PlateSensor(), data.readings, data.truth, options), Error);
  EXPECT_THROW((void)Evaluate(Library(), PlateSensor(), data.readings, data.truth), Error);
}

TEST(EvaluateTest, RefusesAnEmptySetOfReadings) {
  EXPECT_TRUE(ThrowsErrorWith([&] { (void)Evaluate(PlateLibrary(), PlateSensor(), {}, {}); },
                              {"no readings"}));
}

// Scores on answers made by hand, against values computed by hand.
TEST(ScoreTest, CalibrationErrorLogLossAndUniquePrecisionByHand) {
  // Five readings of truth 0. Answers: right at 0.95 (unique), right at 0.95, wrong at 0.91
  // (unique, the truth then had 0.05), right at 0.55, and one left out.
  const std::vector<std::size_t> predicted = {0, 0, 1, 0, 1};
  const std::vector<std::optional<double>> confidence = {0.95, 0.95, 0.91, 0.55, 0.9};
  const std::vector<std::size_t> truth(5, 0);
  const std::vector<std::optional<double>> true_confidence = {0.95, 0.95, 0.05, 0.55, 0.1};
  const std::vector<bool> unique = {true, false, true, false, true};
  const std::vector<bool> include = {true, true, true, true, false};
  const Scores s = Score(predicted, confidence, truth, true_confidence, unique, include);
  EXPECT_EQ(s.readings, 4u);
  EXPECT_EQ(s.correct, 3u);
  EXPECT_EQ(s.binned(), 4u);
  // Bin [0.9, 1): three readings, mean confidence 0.27/... = (0.95 + 0.95 + 0.91) / 3, accuracy
  // 2/3; bin [0.5, 0.6): one, confidence 0.55, accuracy 1.
  EXPECT_EQ(s.bins[9].readings, 3u);
  EXPECT_EQ(s.bins[5].readings, 1u);
  const double ece = 3.0 / 4 * std::abs(2.0 / 3 - 2.81 / 3) + 1.0 / 4 * std::abs(1 - 0.55);
  EXPECT_NEAR(s.expected_calibration_error, ece, 1e-12);
  EXPECT_NEAR(s.log_loss, -(2 * std::log(0.95) + std::log(0.05) + std::log(0.55)) / 4, 1e-12);
  EXPECT_EQ(s.unique, 2u);
  EXPECT_EQ(s.unique_correct, 1u);
  EXPECT_DOUBLE_EQ(s.unique_precision(), 0.5);
  EXPECT_DOUBLE_EQ(s.accuracy(), 0.75);
}

TEST(ScoreTest, ZeroProbabilityOfTheTruthCostsTheFloorAndConfidenceOneIsInTheLastBin) {
  const Scores s = Score({1, 0}, {1.0, 1.0}, {0, 0}, {0.0, 1.0}, {true, true}, {true, true});
  EXPECT_EQ(s.bins[9].readings, 2u);
  EXPECT_NEAR(s.expected_calibration_error, 0.5, 1e-12);
  EXPECT_NEAR(s.log_loss, -std::log(kLogLossFloor) / 2, 1e-12);
  EXPECT_DOUBLE_EQ(s.unique_precision(), 0.5);
  // No unique answer claims nothing, so none is wrong.
  EXPECT_DOUBLE_EQ(Score({0}, {0.5}, {0}, {0.5}, {false}, {true}).unique_precision(), 1.0);
}

TEST(ScoreTest, RefusesMismatchedLengthsAndConfidencesOutsideTheUnitInterval) {
  EXPECT_TRUE(ThrowsErrorWith([] { (void)Score({0, 1}, {0.5}, {0, 1}, {0.5, 0.5}, {false, false}, {true, true}); },
                              {"differ in number"}));
  EXPECT_TRUE(ThrowsErrorWith([] { (void)Score({0}, {1.5}, {0}, {0.5}, {false}, {true}); },
                              {"outside [0, 1]"}));
}

// ---------------------------------------------------------------------------------------------
// ScoreSequence on sequences made by hand, against values computed by hand.

// `count` copies of `value`, appended to `v`.
void Append(std::vector<std::size_t>& v, std::size_t count, std::size_t value) { v.insert(v.end(), count, value); }

TEST(ScoreSequenceTest, OneSwitchDetectedAfterThreeReadings) {
  // Six readings of 0, then six of 1 (the switch at 6); the answer follows at 9.
  const std::vector<std::size_t> truth = {0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 1};
  const std::vector<std::size_t> predicted = {0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1};
  const SequenceScores s = ScoreSequence(predicted, truth, 2);
  EXPECT_EQ(s.readings, 12u);
  EXPECT_EQ(s.correct, 9u);
  EXPECT_DOUBLE_EQ(s.accuracy(), 0.75);
  EXPECT_EQ(s.switches, 1u);
  EXPECT_EQ(s.delays, std::vector<std::size_t>{3});
  EXPECT_EQ(s.missed(), 0u);
  EXPECT_EQ(s.median_delay, 3u);
  EXPECT_EQ(s.p95_delay, 3u);
  // The one change, at 9, is the detection.
  EXPECT_EQ(s.false_switches, 0u);
  EXPECT_DOUBLE_EQ(s.false_switches_per_10k(), 0.0);
  // Settled: 2..5 (right) and 8..11 (8 wrong).
  EXPECT_EQ(s.settled_readings, 8u);
  EXPECT_EQ(s.settled_correct, 7u);
  EXPECT_DOUBLE_EQ(s.settled_accuracy(), 7.0 / 8);
  EXPECT_DOUBLE_EQ(s.settled_error_rate(), 1.0 / 8);
}

TEST(ScoreSequenceTest, ASwitchNeverAnsweredIsMissedAndAWrongChangeIsFalse) {
  // 0 0 0 0 | 1 1 1 1 | 2 2 2 2: the answer goes to 3 at the first switch (false, and the switch
  // to 1 is missed), and to 2 at once at the second (detected with delay 0).
  std::vector<std::size_t> truth, predicted;
  for (const std::size_t t : {0, 1, 2}) Append(truth, 4, t);
  for (const std::size_t p : {0, 3, 2}) Append(predicted, 4, p);
  const SequenceScores s = ScoreSequence(predicted, truth, 0);
  EXPECT_EQ(s.switches, 2u);
  EXPECT_EQ(s.delays, std::vector<std::size_t>{0});
  EXPECT_EQ(s.missed(), 1u);
  EXPECT_EQ(s.false_switches, 1u);
  EXPECT_EQ(s.correct, 8u);
  // settle 0: every reading is settled.
  EXPECT_EQ(s.settled_readings, 12u);
  EXPECT_EQ(s.settled_correct, 8u);

  // Missed at the end of the sequence; no delay at all.
  const SequenceScores end = ScoreSequence({0, 0, 0, 0}, {0, 0, 1, 1}, 0);
  EXPECT_EQ(end.switches, 1u);
  EXPECT_EQ(end.missed(), 1u);
  EXPECT_TRUE(end.delays.empty());
  EXPECT_FALSE(end.median_delay.has_value());
  EXPECT_FALSE(end.p95_delay.has_value());
  EXPECT_EQ(end.false_switches, 0u);
}

TEST(ScoreSequenceTest, FlickerCountsEveryChangeAsFalse) {
  // One formation throughout; the answer leaves it twice and comes back twice.
  const std::vector<std::size_t> truth(10, 0);
  const std::vector<std::size_t> predicted = {0, 0, 1, 0, 0, 2, 2, 0, 0, 0};
  const SequenceScores s = ScoreSequence(predicted, truth, 0);
  EXPECT_EQ(s.switches, 0u);
  EXPECT_EQ(s.false_switches, 4u);
  EXPECT_DOUBLE_EQ(s.false_switches_per_10k(), 4000.0);
  EXPECT_EQ(s.correct, 7u);

  // Within a segment: a wrong change before the detection is false, the detection is not.
  const SequenceScores late = ScoreSequence({0, 0, 0, 0, 2, 1, 1}, {0, 0, 0, 1, 1, 1, 1}, 0);
  EXPECT_EQ(late.delays, std::vector<std::size_t>{2});
  EXPECT_EQ(late.false_switches, 1u);
}

TEST(ScoreSequenceTest, FindingTheFirstFormationIsNoFalseSwitchNorADelay) {
  const SequenceScores s = ScoreSequence({1, 1, 0, 0, 0}, {0, 0, 0, 0, 0}, 0);
  EXPECT_EQ(s.switches, 0u);
  EXPECT_TRUE(s.delays.empty());
  EXPECT_EQ(s.false_switches, 0u);
  // An answer already right when the truth switches to it: delay 0, and no change at all.
  const SequenceScores at_once = ScoreSequence({1, 1, 1, 1}, {0, 0, 1, 1}, 0);
  EXPECT_EQ(at_once.delays, std::vector<std::size_t>{0});
  EXPECT_EQ(at_once.false_switches, 0u);
}

TEST(ScoreSequenceTest, SettleLeavesOutTheFirstReadingsOfEverySegmentTheFirstIncluded) {
  // Wrong (9) for the first three readings of each segment, right after.
  const std::vector<std::size_t> truth = {0, 0, 0, 0, 0, 1, 1, 1, 1, 1};
  const std::vector<std::size_t> predicted = {9, 9, 9, 0, 0, 9, 9, 9, 1, 1};
  const SequenceScores s = ScoreSequence(predicted, truth, 3);
  EXPECT_EQ(s.settled_readings, 4u);  // 3, 4, 8, 9
  EXPECT_EQ(s.settled_correct, 4u);
  EXPECT_DOUBLE_EQ(s.settled_accuracy(), 1.0);
  EXPECT_DOUBLE_EQ(s.settled_error_rate(), 0.0);
  EXPECT_DOUBLE_EQ(s.accuracy(), 0.4);
  // Changes: 3 (finds 0), 5 (to 9: false), 8 (detects 1 after 3 readings).
  EXPECT_EQ(s.delays, std::vector<std::size_t>{3});
  EXPECT_EQ(s.false_switches, 1u);
  EXPECT_EQ(ScoreSequence(predicted, truth, 0).settled_readings, 10u);
  EXPECT_EQ(ScoreSequence(predicted, truth, 4).settled_readings, 2u);
  // Longer than every segment: nothing settled, and its scores are 0.
  const SequenceScores none = ScoreSequence(predicted, truth, 100);
  EXPECT_EQ(none.settled_readings, 0u);
  EXPECT_DOUBLE_EQ(none.settled_accuracy(), 0.0);
  EXPECT_DOUBLE_EQ(none.settled_error_rate(), 0.0);
}

TEST(ScoreSequenceTest, NearestRankPercentiles) {
  std::vector<std::size_t> values;
  for (std::size_t v = 20; v >= 1; --v) values.push_back(v);
  EXPECT_EQ(NearestRankPercentile(values, 50), 10u);   // rank ceil(10) = 10
  EXPECT_EQ(NearestRankPercentile(values, 95), 19u);   // rank ceil(19) = 19
  EXPECT_EQ(NearestRankPercentile(values, 100), 20u);
  EXPECT_EQ(NearestRankPercentile(values, 0), 1u);
  EXPECT_EQ(NearestRankPercentile({1, 2, 3}, 50), 2u);   // rank ceil(1.5) = 2
  EXPECT_EQ(NearestRankPercentile({1, 2, 3}, 95), 3u);   // rank ceil(2.85) = 3
  EXPECT_EQ(NearestRankPercentile({4, 1}, 50), 1u);      // rank 1: the lower of two
  EXPECT_EQ(NearestRankPercentile({7}, 95), 7u);
  EXPECT_FALSE(NearestRankPercentile({}, 50).has_value());
  EXPECT_TRUE(ThrowsErrorWith([] { (void)NearestRankPercentile({1}, 101); }, {"[0, 100]"}));

  // 20 switches between 0 and 1, every 30 readings, answered after 0, 1, ..., 19 readings.
  std::vector<std::size_t> truth, predicted;
  Append(truth, 30, 0);
  Append(predicted, 30, 0);
  for (std::size_t k = 1; k <= 20; ++k) {
    const std::size_t delay = k - 1;
    Append(truth, 30, k % 2);
    Append(predicted, delay, (k + 1) % 2);
    Append(predicted, 30 - delay, k % 2);
  }
  const SequenceScores s = ScoreSequence(predicted, truth, 0);
  EXPECT_EQ(s.switches, 20u);
  EXPECT_EQ(s.delays.size(), 20u);
  EXPECT_EQ(s.median_delay, 9u);
  EXPECT_EQ(s.p95_delay, 18u);
  EXPECT_EQ(s.false_switches, 0u);
}

TEST(ScoreSequenceTest, RefusesAnEmptySequenceAndMismatchedLengths) {
  EXPECT_TRUE(ThrowsErrorWith([] { (void)ScoreSequence({}, {}, 0); }, {"no reading"}));
  EXPECT_TRUE(ThrowsErrorWith([] { (void)ScoreSequence({0, 1}, {0, 1, 1}, 0); },
                              {"answers (2)", "true formations (3)", "differ in number"}));
}

// ---------------------------------------------------------------------------------------------
// EvaluateSequence: one Tracker over a sequence, its answers and the single-reading ones scored.

// 150 light-load readings (0.5 to 5 N) of face-face, then 150 of vertex-face-x+y-.
const Data& PlateSequenceData() {
  static const Data data = [] {
    Data d;
    for (const char* name : {"face-face", "vertex-face-x+y-"}) {
      SimulationOptions options;
      options.trials = 150;
      options.seed = 7;
      options.min_normal_force = 0.5;
      options.max_normal_force = 5;
      for (std::size_t i = 0; i < PlateHypotheses().size(); ++i) {
        if (PlateHypotheses()[i].name() == name) options.formations = {i};
      }
      for (const SimulatedReading& r : Simulate(PlateHypotheses(), PlateSensor(), options)) {
        d.readings.push_back(r.reading_S);
        d.truth.push_back(TruthRecord{name, std::nullopt});
      }
    }
    return d;
  }();
  return data;
}

TEST(EvaluateSequenceTest, ScoresTheTrackersAnswersAndTheSingleReadingOnesOfEvaluate) {
  const Data& data = PlateSequenceData();
  SequenceEvaluationOptions options;
  options.settle = 30;
  const SequenceEvaluation e = EvaluateSequence(PlateLibrary(), PlateSensor(), data.readings, data.truth, options);
  ASSERT_EQ(e.readings(), 300u);
  ASSERT_EQ(e.tracked.predicted.size(), 300u);
  ASSERT_EQ(e.single.predicted.size(), 300u);
  EXPECT_EQ(e.names.size(), PlateLibrary().size());
  EXPECT_EQ(e.feature_sets, e.names);  // the plate's names have no pose
  // The single-reading answers are Evaluate's.
  EXPECT_EQ(e.single.predicted, Evaluate(PlateLibrary(), PlateSensor(), data.readings, data.truth).predicted);
  for (const SequenceAnswers* a : {&e.tracked, &e.single}) {
    const SequenceScores expected = ScoreSequence(a->predicted, e.truth, 30);
    EXPECT_EQ(a->pose.correct, expected.correct);
    EXPECT_EQ(a->pose.settled_correct, expected.settled_correct);
    EXPECT_EQ(a->pose.delays, expected.delays);
    EXPECT_EQ(a->pose.false_switches, expected.false_switches);
    EXPECT_EQ(a->pose.switches, 1u);
    EXPECT_EQ(a->pose.settled_readings, 300u - 2 * 30);
    EXPECT_EQ(a->formation.correct, ScoreSequence(a->predicted_feature_set, e.true_feature_set, 30).correct);
  }
  EXPECT_EQ(e.tracked.pose.missed(), 0u);
  EXPECT_GE(e.tracked.pose.settled_accuracy(), e.single.pose.settled_accuracy());
  EXPECT_LE(e.tracked.pose.false_switches, e.single.pose.false_switches);
}

TEST(EvaluateSequenceTest, Refusals) {
  const Data& data = PlateSequenceData();
  EXPECT_TRUE(ThrowsErrorWith([] { (void)EvaluateSequence(PlateLibrary(), PlateSensor(), {}, {}); },
                              {"no readings"}));
  const std::vector<TruthRecord> short_truth(data.truth.begin(), data.truth.begin() + 5);
  EXPECT_TRUE(ThrowsErrorWith(
      [&] { (void)EvaluateSequence(PlateLibrary(), PlateSensor(), data.readings, short_truth); },
      {"readings (300)", "truth records (5)"}));
  std::vector<TruthRecord> unknown = data.truth;
  unknown[4].name = "no-such-formation";
  EXPECT_TRUE(ThrowsErrorWith(
      [&] { (void)EvaluateSequence(PlateLibrary(), PlateSensor(), data.readings, unknown); },
      {"truth record 4", "'no-such-formation'"}));
  std::vector<Wrench> bad = data.readings;
  bad[250](2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(ThrowsErrorWith(
      [&] { (void)EvaluateSequence(PlateLibrary(), PlateSensor(), bad, data.truth); }, {"reading 250"}));
  SequenceEvaluationOptions options;
  options.track.switch_rate = 0;
  EXPECT_TRUE(ThrowsErrorWith(
      [&] { (void)EvaluateSequence(PlateLibrary(), PlateSensor(), data.readings, data.truth, options); },
      {"switch rate"}));
  options = {};
  options.identify.method = IdentifyMethod::kPaper;
  EXPECT_TRUE(ThrowsErrorWith(
      [&] { (void)EvaluateSequence(PlateLibrary(), PlateSensor(), data.readings, data.truth, options); },
      {"specific method"}));
}

// Hand-built noise-free readings: a face-face load with 98% of its normal force on one corner is,
// within the noise, a vertex-face load (ambiguous); an even load through the centre is not.
TEST(EvaluateTest, AmbiguityOfHandBuiltLoads) {
  const std::vector<Vector3> corners = {{1.25, 4.12, -5}, {1.25, -4.12, -5}, {-1.25, -4.12, -5},
                                        {-1.25, 4.12, -5}};
  auto reading = [&](const std::vector<double>& shares) {
    Wrench w = Wrench::Zero();  // contact wrench, normal forces only, 30 N in all
    for (std::size_t j = 0; j < corners.size(); ++j) {
      const Vector3 f(0, 0, 30 * shares[j]);
      w.head<3>() += f;
      w.tail<3>() += corners[j].cross(f);
    }
    return Wrench(-w);  // the sensor is at C with identity rotation
  };
  const std::vector<Wrench> readings = {reading({0.98, 0.02 / 3, 0.02 / 3, 0.02 / 3}),
                                        reading({0.25, 0.25, 0.25, 0.25})};
  const std::vector<TruthRecord> truth = {{"face-face", readings[0]}, {"face-face", readings[1]}};
  const Evaluation e = Evaluate(PlateLibrary(), PlateSensor(), readings, truth);
  ASSERT_EQ(e.ambiguous.size(), 2u);
  EXPECT_TRUE(e.ambiguous[0]);
  EXPECT_FALSE(e.ambiguous[1]);
}


// The generated peg-in-hole formations at the nominal orientation that touch the floor: the peg
// on the floor alone, and on the floor against each wall. Their cones nest (the floor's lies in
// every other's) and all have dimension 6: only the prior's Occam factor (smaller cones are the
// likelier where both explain a reading) tells the floor from floor + wall.
TEST(EvaluateTest, FloorAloneIsNamedFloorAndAWallLoadedPegTheFormationWithThatWall) {
  const Scene scene = LoadScene(std::string(CFID_SOURCE_DIR) + "/examples/scenes/peg-in-hole.json");
  std::vector<ContactFormation> formations;
  for (const GeneratedFormation& g : Hypothesize(scene).formations) {
    const std::string& name = g.formation.name();
    if (g.pose.orientation == 0 && name.find("floor") != std::string::npos && g.formation.contacts().size() <= 8) {
      formations.push_back(g.formation);
    }
  }
  ASSERT_EQ(formations.size(), 5u);
  const Library library = CompileLibrary(formations);
  std::size_t floor = formations.size();
  for (std::size_t i = 0; i < formations.size(); ++i) {
    if (formations[i].contacts().size() == 4) floor = i;
  }
  ASSERT_LT(floor, formations.size());
  for (std::size_t i = 0; i < formations.size(); ++i) {
    if (i != floor) {
      EXPECT_TRUE(library.nesting().StrictlyContains(i, floor)) << formations[i].name();
    }
  }
  for (const char* noise : {"uniform", "gaussian"}) {
    const SensorModel sensor = LoadSensorModel(testing::kPegDir + "/sensor-" + noise + ".json");
    for (std::size_t truth = 0; truth < formations.size(); ++truth) {
      SCOPED_TRACE(::testing::Message() << noise << ", " << formations[truth].name());
      // The load spread over all contacts (Dirichlet(4)): on the four corners for the floor,
      // about half on the wall for the others.
      SimulationOptions options;
      options.trials = 200;
      options.seed = 40 + truth;
      options.formations = {truth};
      options.load_sharing = ParseLoadSharing("dirichlet:4");
      std::vector<Wrench> readings;
      std::vector<TruthRecord> records;
      for (const SimulatedReading& r : Simulate(formations, sensor, options)) {
        readings.push_back(r.reading_S);
        records.push_back(TruthRecord{formations[r.formation].name(), r.noise_free_S});
      }
      const Evaluation e = Evaluate(library, sensor, readings, records);
      // The target: at least 95% (measured: 100% for the floor, 99.7-100% with a wall).
      EXPECT_GE(e.pose.all.accuracy(), 0.95);
    }
  }
}

}  // namespace
}  // namespace cfid
