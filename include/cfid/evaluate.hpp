#pragma once
/// @file
/// How often identification is right: a library run over readings of known formations
/// (docs/evaluation.md).

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "cfid/identify.hpp"
#include "cfid/library.hpp"
#include "cfid/sensor.hpp"
#include "cfid/simulate.hpp"
#include "cfid/wrench.hpp"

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
  std::size_t readings = 0;
  std::size_t correct = 0;
  std::size_t ambiguous = 0;
  std::size_t unambiguous_correct = 0;
};

/// Readings whose best formation's confidence fell in [min, max).
struct CalibrationBin {
  double min = 0;
  double max = 0;
  std::size_t readings = 0;
  std::size_t correct = 0;
  double confidence_sum = 0;
};

/// The result of an evaluation. Formation indices are the library's.
struct Evaluation {
  std::vector<std::string> names;
  /// confusion[t][p]: readings of true formation t identified as p.
  std::vector<std::vector<std::size_t>> confusion;
  std::vector<FormationScore> formations;
  /// Per reading: the best formation.
  std::vector<std::size_t> predicted;
  /// Per reading: whether it is inherently ambiguous; empty when the truth has no noise-free
  /// wrenches.
  std::vector<bool> ambiguous;
  /// Per reading: the best formation's confidence, when the result has one.
  std::vector<std::optional<double>> confidence;
  /// Readings binned by the best formation's confidence (those that have one): all of them, and
  /// those that are not inherently ambiguous. Calibrated confidences have accuracy near the
  /// mean confidence in every bin.
  std::vector<CalibrationBin> calibration;
  std::vector<CalibrationBin> unambiguous_calibration;
  /// Wall time spent identifying, seconds.
  double seconds = 0;

  [[nodiscard]] std::size_t readings() const { return predicted.size(); }
  [[nodiscard]] std::size_t correct() const;
  [[nodiscard]] std::size_t ambiguous_count() const;
  [[nodiscard]] std::size_t unambiguous_correct() const;
};

/// Identifies every reading with `library` and scores it against `truth`.
/// @throws cfid::Error if the counts differ, a truth name is not in the library, an option is out
///   of range, or a reading is refused (Identifier::CheckReading), naming the record.
[[nodiscard]] Evaluation Evaluate(const Library& library, const SensorModel& sensor,
                                  const std::vector<Wrench>& readings_S,
                                  const std::vector<TruthRecord>& truth,
                                  const EvaluationOptions& options = {});

}  // namespace cfid
