#include "cfid/evaluation/evaluate.hpp"

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cmath>
#include <map>
#include <sstream>

#include "cfid/common/error.hpp"
#include "cfid/online/distance.hpp"

namespace cfid {
namespace {

// Whether the noise-free wrench of each reading lies within `radius` of the cone of another
// formation of the same or lower dimension.
std::vector<bool> Ambiguity(const Library& library, const SensorModel& sensor,
                            const std::vector<TruthRecord>& truth,
                            const std::vector<std::size_t>& true_index, double radius) {
  std::vector<WeightedCone> cones;
  std::vector<int> dimensions;
  Eigen::Index max_generators = 0, max_rows = 0;
  for (const CompiledFormation& f : library.formations()) {
    cones.emplace_back(f.span, &f.face, sensor.Q);
    dimensions.push_back(f.face.dimension());
    max_generators = std::max(max_generators, cones.back().generator_count());
    max_rows = std::max(max_rows, cones.back().face_row_count());
  }
  DistanceWorkspace workspace(max_generators, max_rows);
  std::vector<bool> ambiguous(truth.size(), false);
  for (std::size_t k = 0; k < truth.size(); ++k) {
    const Wrench g = sensor.frame.ToC(*truth[k].noise_free_S);
    const std::size_t t = true_index[k];
    for (std::size_t other = 0; other < cones.size() && !ambiguous[k]; ++other) {
      if (other == t || dimensions[other] > dimensions[t]) continue;
      ambiguous[k] = cones[other].Distance(g, workspace) <= radius;
    }
  }
  return ambiguous;
}

// Refuses an empty set of readings, or one whose number differs from the truth's.
void CheckCounts(const std::vector<Wrench>& readings_S, const std::vector<TruthRecord>& truth) {
  CFID_THROW_UNLESS(!readings_S.empty(), "there are no readings to evaluate");
  CFID_THROW_UNLESS(readings_S.size() == truth.size(),
                    "the readings (" + std::to_string(readings_S.size()) +
                        ") and the truth records (" + std::to_string(truth.size()) +
                        ") differ in number");
}

// The library index of each truth record's formation.
std::vector<std::size_t> TrueFormations(const Identifier& identifier,
                                        const std::vector<TruthRecord>& truth) {
  std::map<std::string, std::size_t> index_of;
  for (std::size_t i = 0; i < identifier.size(); ++i) index_of[identifier.name(i)] = i;
  std::vector<std::size_t> true_index(truth.size());
  for (std::size_t k = 0; k < truth.size(); ++k) {
    const auto found = index_of.find(truth[k].name);
    CFID_THROW_UNLESS(found != index_of.end(), "truth record " + std::to_string(k) +
                                                   ": formation '" + truth[k].name +
                                                   "' is not in the library");
    true_index[k] = found->second;
  }
  return true_index;
}

// The CheckReading of an Identifier or a Tracker, its message naming reading k.
template <typename Checker>
void CheckReadingNumbered(const Checker& checker, const Wrench& g_hat_S, std::size_t k) {
  try {
    checker.CheckReading(g_hat_S);
  } catch (const Error& e) {
    throw Error("reading " + std::to_string(k) + ": " + e.what());
  }
}

}  // namespace

double Scores::accuracy() const {
  return readings == 0 ? 0.0 : static_cast<double>(correct) / static_cast<double>(readings);
}

double Scores::unique_precision() const {
  return unique == 0 ? 1.0 : static_cast<double>(unique_correct) / static_cast<double>(unique);
}

std::size_t Scores::binned() const {
  std::size_t n = 0;
  for (const CalibrationBin& b : bins) n += b.readings;
  return n;
}

Scores Score(const std::vector<std::size_t>& predicted,
             const std::vector<std::optional<double>>& confidence,
             const std::vector<std::size_t>& truth,
             const std::vector<std::optional<double>>& true_confidence,
             const std::vector<bool>& unique, const std::vector<bool>& include) {
  const std::size_t n = predicted.size();
  CFID_THROW_UNLESS(confidence.size() == n && truth.size() == n && true_confidence.size() == n &&
                        unique.size() == n && include.size() == n,
                    "the answers, confidences, truth and flags to score differ in number");
  auto check = [](const std::optional<double>& c) {
    CFID_THROW_UNLESS(!c.has_value() || (*c >= 0 && *c <= 1),
                      "a confidence to score is outside [0, 1]");
  };
  Scores s;
  for (int b = 0; b < kCalibrationBins; ++b) {
    s.bins.push_back(CalibrationBin{static_cast<double>(b) / kCalibrationBins,
                                    static_cast<double>(b + 1) / kCalibrationBins, 0, 0, 0});
  }
  double log_loss_sum = 0;
  for (std::size_t k = 0; k < n; ++k) {
    check(confidence[k]);
    check(true_confidence[k]);
    if (!include[k]) continue;
    const bool right = predicted[k] == truth[k];
    ++s.readings;
    s.correct += right;
    s.unique += unique[k];
    s.unique_correct += unique[k] && right;
    if (confidence[k].has_value()) {
      const int b = std::min(kCalibrationBins - 1, static_cast<int>(*confidence[k] * kCalibrationBins));
      ++s.bins[b].readings;
      s.bins[b].correct += right;
      s.bins[b].confidence_sum += *confidence[k];
    }
    if (true_confidence[k].has_value()) {
      ++s.log_loss_readings;
      log_loss_sum -= std::log(std::max(*true_confidence[k], kLogLossFloor));
    }
  }
  const std::size_t binned = s.binned();
  for (const CalibrationBin& b : s.bins) {
    if (b.readings == 0) continue;
    const double count = static_cast<double>(b.readings);
    s.expected_calibration_error += count / static_cast<double>(binned) *
                                    std::abs(static_cast<double>(b.correct) / count - b.confidence_sum / count);
  }
  if (s.log_loss_readings > 0) s.log_loss = log_loss_sum / static_cast<double>(s.log_loss_readings);
  return s;
}

double SequenceScores::accuracy() const {
  return readings == 0 ? 0.0 : static_cast<double>(correct) / static_cast<double>(readings);
}

double SequenceScores::settled_accuracy() const {
  return settled_readings == 0
             ? 0.0
             : static_cast<double>(settled_correct) / static_cast<double>(settled_readings);
}

double SequenceScores::settled_error_rate() const {
  return settled_readings == 0 ? 0.0
                               : static_cast<double>(settled_readings - settled_correct) /
                                     static_cast<double>(settled_readings);
}

double SequenceScores::false_switches_per_10k() const {
  return readings == 0 ? 0.0 : 1e4 * static_cast<double>(false_switches) / static_cast<double>(readings);
}

std::optional<std::size_t> NearestRankPercentile(std::vector<std::size_t> values, double p) {
  CFID_THROW_UNLESS(p >= 0 && p <= 100, "a percentile must be in [0, 100]");
  if (values.empty()) return std::nullopt;
  // p m / 100 with the product first: exact for whole p, so that 95 of 20 values is rank 19.
  const double rank = std::ceil(p * static_cast<double>(values.size()) / 100);
  const std::size_t k = std::max<std::size_t>(1, static_cast<std::size_t>(rank)) - 1;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

SequenceScores ScoreSequence(const std::vector<std::size_t>& predicted,
                             const std::vector<std::size_t>& truth, std::size_t settle) {
  CFID_THROW_UNLESS(!truth.empty(), "there is no reading in the sequence to score");
  CFID_THROW_UNLESS(predicted.size() == truth.size(),
                    "the answers (" + std::to_string(predicted.size()) + ") and the true formations (" +
                        std::to_string(truth.size()) + ") of the sequence differ in number");
  SequenceScores s;
  s.readings = truth.size();
  std::size_t segment_start = 0;
  bool found = false;  // whether the segment has had a right answer yet
  for (std::size_t t = 0; t < truth.size(); ++t) {
    if (t > 0 && truth[t] != truth[t - 1]) {
      ++s.switches;
      segment_start = t;
      found = false;
    }
    const bool right = predicted[t] == truth[t];
    const bool settled = t - segment_start >= settle;
    s.correct += right;
    s.settled_readings += settled;
    s.settled_correct += settled && right;
    const bool changed = t > 0 && predicted[t] != predicted[t - 1];
    if (changed && !(right && !found)) ++s.false_switches;
    if (right && !found) {
      found = true;
      // The first segment starts with the sequence, not with a switch: it has no delay.
      if (segment_start > 0) s.delays.push_back(t - segment_start);
    }
  }
  s.median_delay = NearestRankPercentile(s.delays, 50);
  s.p95_delay = NearestRankPercentile(s.delays, 95);
  return s;
}

std::size_t Evaluation::correct() const {
  std::size_t n = 0;
  for (const FormationScore& f : formations) n += f.correct;
  return n;
}

std::size_t Evaluation::ambiguous_count() const {
  std::size_t n = 0;
  for (const FormationScore& f : formations) n += f.ambiguous;
  return n;
}

std::size_t Evaluation::unambiguous_correct() const {
  std::size_t n = 0;
  for (const FormationScore& f : formations) n += f.unambiguous_correct;
  return n;
}

Evaluation Evaluate(const Library& library, const SensorModel& sensor,
                    const std::vector<Wrench>& readings_S, const std::vector<TruthRecord>& truth,
                    const EvaluationOptions& options) {
  CheckCounts(readings_S, truth);
  if (!(std::isfinite(options.ambiguity_radius) && options.ambiguity_radius > 0)) {
    std::ostringstream out;
    out << "the ambiguity radius must be finite and > 0 (got " << options.ambiguity_radius << ")";
    throw Error(out.str());
  }
  const Identifier identifier(library, {}, sensor, options.identify);
  Evaluation result;
  for (std::size_t i = 0; i < identifier.size(); ++i) {
    result.names.push_back(identifier.name(i));
    result.labels.push_back(identifier.label(i));
  }
  const std::size_t n = identifier.size();
  result.confusion.assign(n, std::vector<std::size_t>(n, 0));
  result.formations.assign(n, FormationScore{});
  const std::vector<std::size_t> true_index = TrueFormations(identifier, truth);
  bool has_noise_free = !truth.empty();
  for (std::size_t k = 0; k < truth.size(); ++k) {
    CFID_THROW_UNLESS(truth[k].noise_free_S.has_value() == truth.front().noise_free_S.has_value(),
                      "truth record " + std::to_string(k) +
                          ": either every record has its noise-free wrench or none has");
    has_noise_free = has_noise_free && truth[k].noise_free_S.has_value();
    CheckReadingNumbered(identifier, readings_S[k], k);
    if (truth[k].noise_free_S.has_value()) {
      try {
        identifier.CheckReading(*truth[k].noise_free_S);
      } catch (const Error& e) {
        throw Error("truth record " + std::to_string(k) + ": the noise-free wrench: " + e.what());
      }
    }
  }
  if (has_noise_free) {
    result.ambiguous = Ambiguity(library, sensor, truth, true_index, options.ambiguity_radius);
  }

  Workspace workspace(identifier);
  std::vector<std::size_t> true_set(truth.size());
  std::vector<std::optional<double>> true_set_confidence(truth.size());
  const auto start = std::chrono::steady_clock::now();
  for (std::size_t k = 0; k < readings_S.size(); ++k) {
    const IdentifyResult& r = Identify(identifier, workspace, readings_S[k], k);
    const HypothesisResult& best = r.ranked.front();
    result.predicted.push_back(best.hypothesis);
    result.confidence.push_back(best.confidence);
    result.cases.push_back(r.identify_case);
    std::optional<double> true_confidence;
    for (const HypothesisResult& h : r.ranked) {
      if (h.hypothesis == true_index[k]) true_confidence = h.confidence;
    }
    result.true_confidence.push_back(true_confidence);
    result.predicted_feature_set.push_back(r.feature_sets.front().feature_set);
    result.feature_set_confidence.push_back(r.feature_sets.front().confidence);
    true_set[k] = identifier.feature_set(true_index[k]);
    for (const FeatureSetResult& f : r.feature_sets) {
      if (f.feature_set == true_set[k]) true_set_confidence[k] = f.confidence;
    }
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  for (std::size_t k = 0; k < identifier.feature_set_count(); ++k) {
    result.feature_sets.push_back(identifier.feature_set_name(k));
  }

  for (std::size_t k = 0; k < readings_S.size(); ++k) {
    const std::size_t t = true_index[k];
    const bool right = result.predicted[k] == t;
    const bool ambiguous = has_noise_free && result.ambiguous[k];
    ++result.confusion[t][result.predicted[k]];
    FormationScore& score = result.formations[t];
    ++score.readings;
    score.correct += right;
    score.ambiguous += ambiguous;
    score.unambiguous_correct += right && !ambiguous;
  }
  std::vector<bool> unique(readings_S.size());
  for (std::size_t k = 0; k < unique.size(); ++k) unique[k] = result.cases[k] == IdentifyCase::kUnique;
  const std::vector<bool> all(readings_S.size(), true);
  std::vector<bool> unambiguous(readings_S.size(), false);
  if (has_noise_free) {
    for (std::size_t k = 0; k < unambiguous.size(); ++k) unambiguous[k] = !result.ambiguous[k];
  }
  auto pose = [&](const std::vector<bool>& include) {
    return Score(result.predicted, result.confidence, true_index, result.true_confidence, unique, include);
  };
  auto formation = [&](const std::vector<bool>& include) {
    return Score(result.predicted_feature_set, result.feature_set_confidence, true_set,
                 true_set_confidence, unique, include);
  };
  result.pose = LevelScores{pose(all), pose(unambiguous)};
  result.formation = LevelScores{formation(all), formation(unambiguous)};
  return result;
}

SequenceEvaluation EvaluateSequence(const Library& library, const SensorModel& sensor,
                                    const std::vector<Wrench>& readings_S,
                                    const std::vector<TruthRecord>& truth,
                                    const SequenceEvaluationOptions& options) {
  CheckCounts(readings_S, truth);
  CheckTrackOptions(options.track);
  const Identifier identifier(library, {}, sensor, options.identify);
  SequenceEvaluation result;
  for (std::size_t i = 0; i < identifier.size(); ++i) result.names.push_back(identifier.name(i));
  for (std::size_t k = 0; k < identifier.feature_set_count(); ++k) {
    result.feature_sets.push_back(identifier.feature_set_name(k));
  }
  result.truth = TrueFormations(identifier, truth);
  for (const std::size_t t : result.truth) result.true_feature_set.push_back(identifier.feature_set(t));
  Tracker tracker(identifier, options.track);
  // Every reading before the first: a bad one late in a long sequence fails at once, by number.
  for (std::size_t k = 0; k < readings_S.size(); ++k) CheckReadingNumbered(tracker, readings_S[k], k);
  auto record = [&result](const TrackResult& r) {
    CFID_DEMAND(r.index == result.tracked.predicted.size());
    result.tracked.predicted.push_back(r.ranked.front());
    result.tracked.predicted_feature_set.push_back(r.feature_sets.front().feature_set);
    result.single.predicted.push_back(r.single->ranked.front().hypothesis);
    result.single.predicted_feature_set.push_back(r.single->feature_sets.front().feature_set);
  };
  const auto start = std::chrono::steady_clock::now();
  for (const Wrench& reading : readings_S) {
    if (const TrackResult* r = tracker.Update(reading)) record(*r);
  }
  while (const TrackResult* r = tracker.Flush()) record(*r);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  CFID_DEMAND(result.tracked.predicted.size() == readings_S.size());

  for (SequenceAnswers* answers : {&result.tracked, &result.single}) {
    answers->pose = ScoreSequence(answers->predicted, result.truth, options.settle);
    answers->formation = ScoreSequence(answers->predicted_feature_set, result.true_feature_set, options.settle);
  }
  return result;
}

}  // namespace cfid
