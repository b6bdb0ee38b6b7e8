#include "records.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "cfid/common/error.hpp"

namespace cfid::app {
namespace {

template <typename T>
nlohmann::ordered_json OrNull(const std::optional<T>& value) {
  return value.has_value() ? nlohmann::ordered_json(*value) : nlohmann::ordered_json(nullptr);
}

// A number, or null when it is absent or not finite (JSON has no infinity).
nlohmann::ordered_json FiniteOrNull(const std::optional<double>& value) {
  return value.has_value() && std::isfinite(*value) ? nlohmann::ordered_json(*value)
                                                    : nlohmann::ordered_json(nullptr);
}

// How many of `size` items a record lists: the `top` first (all for 0). With hundreds of
// formations, writing every one costs more than identifying the reading.
std::size_t Listed(std::size_t size, int top) {
  return top == 0 ? size : std::min(size, static_cast<std::size_t>(top));
}

// A hypothesis's entry in a record, with the confidence the record ranks it by.
nlohmann::ordered_json HypothesisJson(const Identifier& identifier, const HypothesisResult& h,
                                      const std::optional<double>& confidence) {
  return {{"name", identifier.name(h.hypothesis)},
          {"label", LabelJson(identifier.label(h.hypothesis))},
          {"dimension", h.dimension},
          {"nominal_in_cone", h.nominal_in_cone},
          {"box_feasible", OrNull(h.box_feasible)},
          {"d_min", OrNull(h.d_min)},
          {"d_min_box", OrNull(h.d_min_box)},
          {"d_noise", OrNull(h.d_noise)},
          {"fit", OrNull(h.fit)},
          {"log_likelihood", FiniteOrNull(h.log_likelihood)},
          {"confidence", OrNull(confidence)}};
}

nlohmann::ordered_json FeatureSetsJson(const Identifier& identifier, const std::vector<FeatureSetResult>& sets,
                                       int top) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (std::size_t k = 0; k < Listed(sets.size(), top); ++k) {
    out.push_back({{"name", identifier.feature_set_name(sets[k].feature_set)}, {"confidence", OrNull(sets[k].confidence)}});
  }
  return out;
}

std::string Dump(const nlohmann::ordered_json& line) {
  return line.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}

}  // namespace

nlohmann::ordered_json LabelJson(const std::string& label) {
  return label.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(label);
}

std::string ResultRecord(const Identifier& identifier, const IdentifyResult& result,
                       std::size_t index, int top) {
  std::vector<std::size_t> rank(identifier.size());
  for (std::size_t k = 0; k < result.ranked.size(); ++k) rank[result.ranked[k].hypothesis] = k;
  nlohmann::ordered_json hypotheses = nlohmann::ordered_json::array();
  for (std::size_t k = 0; k < Listed(result.ranked.size(), top); ++k) {
    hypotheses.push_back(HypothesisJson(identifier, result.ranked[k], result.ranked[k].confidence));
  }
  nlohmann::ordered_json also = nlohmann::ordered_json::array();
  for (std::size_t j : result.also_consistent) {
    also.push_back({{"name", identifier.name(j)}, {"confidence", OrNull(result.ranked[rank[j]].confidence)}});
  }
  return Dump({{"index", index},
               {"case", to_string(result.identify_case)},
               {"best", identifier.name(result.ranked.front().hypothesis)},
               {"also_consistent", std::move(also)},
               {"best_feature_set", identifier.feature_set_name(result.feature_sets.front().feature_set)},
               {"feature_sets", FeatureSetsJson(identifier, result.feature_sets, top)},
               {"hypotheses", std::move(hypotheses)}});
}

std::string TrackRecord(const Identifier& identifier, const TrackResult& tracked, int top) {
  CFID_DEMAND(tracked.ranked.size() == identifier.size());
  const IdentifyResult& single = *tracked.single;
  std::vector<std::size_t> rank(identifier.size());
  for (std::size_t k = 0; k < single.ranked.size(); ++k) rank[single.ranked[k].hypothesis] = k;
  auto confidence = [&](std::size_t h) { return tracked.confidence[static_cast<Eigen::Index>(h)]; };
  nlohmann::ordered_json hypotheses = nlohmann::ordered_json::array();
  for (std::size_t k = 0; k < Listed(tracked.ranked.size(), top); ++k) {
    const HypothesisResult& h = single.ranked[rank[tracked.ranked[k]]];
    nlohmann::ordered_json item = HypothesisJson(identifier, h, confidence(h.hypothesis));
    item["single_confidence"] = OrNull(h.confidence);
    hypotheses.push_back(std::move(item));
  }
  nlohmann::ordered_json also = nlohmann::ordered_json::array();
  for (std::size_t j : tracked.also_consistent) {
    also.push_back({{"name", identifier.name(j)}, {"confidence", confidence(j)}});
  }
  const HypothesisResult& single_best = single.ranked.front();
  return Dump({{"index", tracked.index},
               {"case", to_string(tracked.identify_case)},
               {"best", identifier.name(tracked.best)},
               {"also_consistent", std::move(also)},
               {"best_feature_set", identifier.feature_set_name(tracked.feature_sets.front().feature_set)},
               {"feature_sets", FeatureSetsJson(identifier, tracked.feature_sets, top)},
               {"hypotheses", std::move(hypotheses)},
               {"single_case", to_string(single.identify_case)},
               {"single_best", identifier.name(single_best.hypothesis)},
               {"single_confidence", OrNull(single_best.confidence)}});
}

}  // namespace cfid::app
