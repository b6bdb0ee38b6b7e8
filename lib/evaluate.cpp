#include "cfid/evaluate.hpp"

#include <chrono>
#include <cmath>
#include <map>
#include <sstream>

#include "cfid/distance.hpp"
#include "cfid/error.hpp"

namespace cfid {
namespace {

// Confidence bins: the lower edges; the last bin ends at 1 inclusive.
constexpr double kBinEdges[] = {0.0, 0.5, 0.9, 0.99, 0.999};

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

std::vector<CalibrationBin> Calibration(const Evaluation& e, const std::vector<std::size_t>& true_index,
                                        bool unambiguous_only) {
  std::vector<CalibrationBin> bins;
  for (std::size_t b = 0; b < std::size(kBinEdges); ++b) {
    const double max = b + 1 < std::size(kBinEdges) ? kBinEdges[b + 1] : 1.0;
    bins.push_back(CalibrationBin{kBinEdges[b], max, 0, 0, 0});
  }
  for (std::size_t k = 0; k < e.readings(); ++k) {
    if (!e.confidence[k].has_value() || (unambiguous_only && (e.ambiguous.empty() || e.ambiguous[k]))) {
      continue;
    }
    const double c = *e.confidence[k];
    std::size_t b = bins.size() - 1;
    while (b > 0 && c < kBinEdges[b]) --b;
    ++bins[b].readings;
    bins[b].correct += e.predicted[k] == true_index[k];
    bins[b].confidence_sum += c;
  }
  return bins;
}

}  // namespace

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
  CFID_THROW_UNLESS(!readings_S.empty(), "there are no readings to evaluate");
  CFID_THROW_UNLESS(readings_S.size() == truth.size(),
                    "the readings (" + std::to_string(readings_S.size()) +
                        ") and the truth records (" + std::to_string(truth.size()) +
                        ") differ in number");
  if (!(std::isfinite(options.ambiguity_radius) && options.ambiguity_radius > 0)) {
    std::ostringstream out;
    out << "the ambiguity radius must be finite and > 0 (got " << options.ambiguity_radius << ")";
    throw Error(out.str());
  }
  const Identifier identifier(library, {}, sensor, options.identify);
  Evaluation result;
  std::map<std::string, std::size_t> index_of;
  for (std::size_t i = 0; i < identifier.size(); ++i) {
    result.names.push_back(identifier.name(i));
    index_of[identifier.name(i)] = i;
  }
  const std::size_t n = identifier.size();
  result.confusion.assign(n, std::vector<std::size_t>(n, 0));
  result.formations.assign(n, FormationScore{});
  std::vector<std::size_t> true_index(truth.size());
  bool has_noise_free = !truth.empty();
  for (std::size_t k = 0; k < truth.size(); ++k) {
    const auto found = index_of.find(truth[k].name);
    CFID_THROW_UNLESS(found != index_of.end(), "truth record " + std::to_string(k) +
                                                   ": formation '" + truth[k].name +
                                                   "' is not in the library");
    true_index[k] = found->second;
    CFID_THROW_UNLESS(truth[k].noise_free_S.has_value() == truth.front().noise_free_S.has_value(),
                      "truth record " + std::to_string(k) +
                          ": either every record has its noise-free wrench or none has");
    has_noise_free = has_noise_free && truth[k].noise_free_S.has_value();
    try {
      identifier.CheckReading(readings_S[k]);
    } catch (const Error& e) {
      throw Error("reading " + std::to_string(k) + ": " + e.what());
    }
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
  const auto start = std::chrono::steady_clock::now();
  for (std::size_t k = 0; k < readings_S.size(); ++k) {
    const IdentifyResult& r = Identify(identifier, workspace, readings_S[k], k);
    const HypothesisResult& best = r.ranked.front();
    result.predicted.push_back(best.hypothesis);
    result.confidence.push_back(best.confidence);
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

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
  result.calibration = Calibration(result, true_index, false);
  result.unambiguous_calibration = Calibration(result, true_index, true);
  return result;
}

}  // namespace cfid
