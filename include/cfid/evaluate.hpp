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
  std::size_t readings = 0;             ///< readings of this true formation
  std::size_t correct = 0;              ///< of those, identified as it
  std::size_t ambiguous = 0;            ///< of those, inherently ambiguous
  std::size_t unambiguous_correct = 0;  ///< correct and not ambiguous
};

/// Readings whose best formation's confidence fell in [min, max) (the last bin includes 1).
struct CalibrationBin {
  double min = 0;             ///< lower edge
  double max = 0;             ///< upper edge
  std::size_t readings = 0;   ///< readings in the bin
  std::size_t correct = 0;    ///< of those, identified correctly
  double confidence_sum = 0;  ///< sum of their confidences (mean = confidence_sum / readings)
};

/// The result of an evaluation. Formation indices are the library's.
struct Evaluation {
  /// The formations, in library order.
  std::vector<std::string> names;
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
  /// Readings binned by the best formation's confidence (those that have one): all of them, and
  /// those that are not inherently ambiguous. Calibrated confidences have accuracy near the
  /// mean confidence in every bin.
  std::vector<CalibrationBin> calibration;
  std::vector<CalibrationBin> unambiguous_calibration;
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
