#pragma once
/// @file
/// How often identification is right: a library run over readings of known formations
/// (docs/evaluation.md).

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "cfid/evaluation/simulate.hpp"
#include "cfid/io/sensor.hpp"
#include "cfid/model/wrench.hpp"
#include "cfid/offline/library.hpp"
#include "cfid/online/identify.hpp"
#include "cfid/online/tracker.hpp"

namespace cfid {

/// The default radius, in error-box units, within which a reading counts as inherently
/// ambiguous: beyond the √6 ≈ 2.45 that noise bounded by the box can move a wrench.
inline constexpr double kDefaultAmbiguityRadius = 3.0;

/// Parameters of an evaluation.
struct EvaluationOptions {
  /// How each reading is identified.
  IdentifyOptions identify;
  /// A reading is inherently ambiguous when its noise-free wrench lies within this weighted
  /// distance (error-box units, the sensor's Q) of the cone of another formation of the same or
  /// lower dimension; > 0.
  double ambiguity_radius = kDefaultAmbiguityRadius;
};

/// Counts for one true formation.
struct FormationScore {
  std::size_t readings = 0;             ///< readings of this true formation
  std::size_t correct = 0;              ///< of those, identified as it
  std::size_t ambiguous = 0;            ///< of those, inherently ambiguous
  std::size_t unambiguous_correct = 0;  ///< correct and not ambiguous
};

/// Readings whose best answer's confidence fell in [min, max) (the last bin includes 1).
struct CalibrationBin {
  double min = 0;             ///< lower edge
  double max = 0;             ///< upper edge
  std::size_t readings = 0;   ///< readings in the bin
  std::size_t correct = 0;    ///< of those, identified correctly
  double confidence_sum = 0;  ///< sum of their confidences (mean = confidence_sum / readings)
};

/// The number of equal-width confidence bins of the expected calibration error.
inline constexpr int kCalibrationBins = 10;

/// Confidences below this count as this in the log loss, so that one reading the model rules out
/// costs -ln(1e-15) ≈ 34.5 instead of infinity.
inline constexpr double kLogLossFloor = 1e-15;

/// How right and how calibrated a set of answers is, at one level (a formation at its pose, or
/// its feature set, FeatureSetName).
struct Scores {
  /// Readings scored.
  std::size_t readings = 0;
  /// Readings whose best answer is the true one.
  std::size_t correct = 0;
  /// The readings by their best answer's confidence in kCalibrationBins equal-width bins; a
  /// reading whose answer has no confidence (the paper method's `unique` and `none`) is in none.
  std::vector<CalibrationBin> bins;
  /// `Σ_b (n_b / n) |accuracy_b - mean confidence_b|` over the bins, n the readings in them; 0
  /// when no reading has a confidence.
  double expected_calibration_error = 0;
  /// Readings whose true answer has a confidence, and the mean of `-ln max(P(true), 1e-15)` over
  /// them (0 when there are none).
  std::size_t log_loss_readings = 0;
  double log_loss = 0;
  /// Readings answered with case `unique`, and how many of those are right.
  std::size_t unique = 0;
  std::size_t unique_correct = 0;

  /// correct / readings (0 for no reading).
  [[nodiscard]] double accuracy() const;
  /// unique_correct / unique (1 when nothing was `unique`: no claim, no wrong claim).
  [[nodiscard]] double unique_precision() const;
  /// The readings with a confidence.
  [[nodiscard]] std::size_t binned() const;
};

/// One level's scores over all readings and over those that are not inherently ambiguous.
struct LevelScores {
  Scores all;
  /// Empty (zero readings) when the truth has no noise-free wrenches.
  Scores unambiguous;
};

/// The result of an evaluation. Formation indices are the library's.
struct Evaluation {
  /// The formations, in library order.
  std::vector<std::string> names;
  /// Their short labels (ContactFormation::label), empty for those without one.
  std::vector<std::string> labels;
  /// confusion[t][p]: readings of true formation t identified as p.
  std::vector<std::vector<std::size_t>> confusion;
  /// Per true formation, in library order.
  std::vector<FormationScore> formations;
  /// Per reading: the best formation.
  std::vector<std::size_t> predicted;
  /// Per reading: whether it is inherently ambiguous; empty when the truth has no noise-free
  /// wrenches.
  std::vector<bool> ambiguous;
  /// Per reading: the best formation's confidence, when the result has one.
  std::vector<std::optional<double>> confidence;
  /// Per reading: the true formation's confidence, when the result has one.
  std::vector<std::optional<double>> true_confidence;
  /// Per reading: the case.
  std::vector<IdentifyCase> cases;
  /// The feature sets (FeatureSetName), numbered as Identifier::feature_set_name numbers them.
  std::vector<std::string> feature_sets;
  /// Per reading: the best feature set (by summed confidence), and its summed confidence.
  std::vector<std::size_t> predicted_feature_set;
  std::vector<std::optional<double>> feature_set_confidence;
  /// Scores of the formation at its pose (the name as given) and of the feature set.
  LevelScores pose;
  LevelScores formation;
  /// Wall time spent identifying, seconds.
  double seconds = 0;

  /// The number of readings evaluated.
  [[nodiscard]] std::size_t readings() const { return predicted.size(); }
  /// Readings whose best formation is the true one.
  [[nodiscard]] std::size_t correct() const;
  /// Readings that are inherently ambiguous (0 without noise-free wrenches).
  [[nodiscard]] std::size_t ambiguous_count() const;
  /// Readings that are correct and not ambiguous.
  [[nodiscard]] std::size_t unambiguous_correct() const;
};

/// The scores of answers `predicted` (with `confidence` each, when they have one) against
/// `truth`, with `true_confidence` the confidence each answer gives the truth and `unique`
/// whether the case was `unique`; readings with `include[k]` false are left out.
/// @throws cfid::Error if the lengths differ or a confidence is outside [0, 1].
[[nodiscard]] Scores Score(const std::vector<std::size_t>& predicted,
                           const std::vector<std::optional<double>>& confidence,
                           const std::vector<std::size_t>& truth,
                           const std::vector<std::optional<double>>& true_confidence,
                           const std::vector<bool>& unique, const std::vector<bool>& include);

/// The default number of readings after a true switch (or the start of the sequence) that the
/// settled scores leave out: a twentieth of a second at 1 kHz, about what a filter with the
/// default switch rate needs to follow a change (docs/evaluation.md).
inline constexpr std::size_t kDefaultSettle = 50;

/// How a sequence of answers follows a sequence of true formations (docs/evaluation.md,
/// "Scoring a sequence"). Readings are numbered t = 0..n-1 in order.
///
/// - A **true switch** is a reading t >= 1 with truth[t] != truth[t-1]. The switches and the
///   start of the sequence cut it into **segments**; reading t's segment starts at s(t), the
///   last switch at or before t, or 0.
/// - Reading t is **settled** when t - s(t) >= settle: the first `settle` readings of every
///   segment, the first segment's included, are left out of the settled scores.
/// - A switch at t is **detected** at the first t' of its segment with predicted[t'] ==
///   truth[t]; its **delay** is t' - t (0 when the answer was right at once). A switch whose
///   segment has no such reading is **missed**.
/// - A **change of the answer** is a reading t >= 1 with predicted[t] != predicted[t-1]. It is a
///   detection when predicted[t] == truth[t] and no earlier reading of its segment was answered
///   right (in the first segment: the filter finding the first formation); every other change is
///   a **false switch**: a change to a wrong answer, or back to the right one after it had
///   been found (flicker costs two false switches per excursion).
struct SequenceScores {
  /// n, the readings scored.
  std::size_t readings = 0;
  /// Readings with predicted[t] == truth[t].
  std::size_t correct = 0;
  /// Settled readings, and how many of those are right.
  std::size_t settled_readings = 0;
  std::size_t settled_correct = 0;
  /// The true switches.
  std::size_t switches = 0;
  /// The detected switches' delays, in readings, in the order of the switches; the others are
  /// missed (switches - delays.size()).
  std::vector<std::size_t> delays;
  /// The nearest-rank median and 95th percentile of `delays` (the ceil(p m / 100)-th smallest
  /// of m delays); empty when no switch was detected.
  std::optional<std::size_t> median_delay;
  std::optional<std::size_t> p95_delay;
  /// Changes of the answer that are not detections.
  std::size_t false_switches = 0;

  /// correct / readings (0 for no reading).
  [[nodiscard]] double accuracy() const;
  /// settled_correct / settled_readings (0 when no reading is settled).
  [[nodiscard]] double settled_accuracy() const;
  /// The wrong share of the settled readings (0 when no reading is settled).
  [[nodiscard]] double settled_error_rate() const;
  /// The switches never detected.
  [[nodiscard]] std::size_t missed() const { return switches - delays.size(); }
  /// false_switches per 10,000 readings.
  [[nodiscard]] double false_switches_per_10k() const;
};

/// The nearest-rank p-th percentile of `values`: the ceil(p m / 100)-th smallest of the m values
/// (the smallest for p = 0); empty for no value.
/// @throws cfid::Error if p is outside [0, 100].
[[nodiscard]] std::optional<std::size_t> NearestRankPercentile(std::vector<std::size_t> values,
                                                               double p);

/// Scores the answers `predicted` for a sequence of readings of the formations `truth` (any
/// indices: formations or feature sets), as SequenceScores defines.
/// @throws cfid::Error if the sequence is empty or the lengths differ.
[[nodiscard]] SequenceScores ScoreSequence(const std::vector<std::size_t>& predicted,
                                           const std::vector<std::size_t>& truth,
                                           std::size_t settle = kDefaultSettle);

/// Parameters of a sequence evaluation.
struct SequenceEvaluationOptions {
  /// How each reading is identified; the method must be specific (the Tracker needs its
  /// likelihoods).
  IdentifyOptions identify;
  /// The tracker's model.
  TrackOptions track;
  /// The readings after each true switch (and the start) that the settled scores leave out.
  std::size_t settle = kDefaultSettle;
};

/// One way of answering a sequence, reading by reading, and its scores.
struct SequenceAnswers {
  /// Per reading: the best formation.
  std::vector<std::size_t> predicted;
  /// Per reading: the best feature set (by summed confidence).
  std::vector<std::size_t> predicted_feature_set;
  /// The scores of the formation at its pose (`predicted`) and of the feature set.
  SequenceScores pose;
  SequenceScores formation;
};

/// The result of a sequence evaluation. Formation indices are the library's, feature sets are
/// numbered as Identifier::feature_set_name numbers them.
struct SequenceEvaluation {
  /// The formations, in library order, and the feature sets.
  std::vector<std::string> names;
  std::vector<std::string> feature_sets;
  /// Per reading: the true formation and its feature set.
  std::vector<std::size_t> truth;
  std::vector<std::size_t> true_feature_set;
  /// The Tracker's answers (TrackResult::ranked and feature_sets), and the single-reading ones
  /// for the same readings (TrackResult::single).
  SequenceAnswers tracked;
  SequenceAnswers single;
  /// Wall time spent identifying and tracking, seconds.
  double seconds = 0;

  /// The number of readings evaluated.
  [[nodiscard]] std::size_t readings() const { return truth.size(); }
};

/// Runs `readings_S`, in order, through one new Tracker over `library` (they are one sequence)
/// and scores its answers and the single-reading answers for the same readings against
/// `truth` with ScoreSequence. The noise-free wrenches of `truth` are not used.
/// @throws cfid::Error if there are no readings, the counts differ, a truth name is not in the
///   library, an option is out of range (CheckTrackOptions among them), the method is not
///   specific, or a reading is refused (Identifier::CheckReading), naming the record.
[[nodiscard]] SequenceEvaluation EvaluateSequence(const Library& library, const SensorModel& sensor,
                                                  const std::vector<Wrench>& readings_S,
                                                  const std::vector<TruthRecord>& truth,
                                                  const SequenceEvaluationOptions& options = {});

/// Identifies every reading with `library` and scores it against `truth`.
/// @throws cfid::Error if there are no readings, the counts differ, a truth name is not in the
///   library, some truth records have the noise-free wrench and others not, an option is out of
///   range, or a reading or noise-free wrench is refused (Identifier::CheckReading), naming the
///   record.
[[nodiscard]] Evaluation Evaluate(const Library& library, const SensorModel& sensor,
                                  const std::vector<Wrench>& readings_S,
                                  const std::vector<TruthRecord>& truth,
                                  const EvaluationOptions& options = {});

}  // namespace cfid
