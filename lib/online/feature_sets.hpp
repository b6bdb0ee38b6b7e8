#pragma once
// Ranking the feature sets (FeatureSetName) of an answer, shared by the single-reading answer
// and the tracker's.

#include <algorithm>
#include <cstddef>
#include <optional>
#include <vector>

#include "cfid/online/identify.hpp"

namespace cfid::internal {

// Fills `sets` with every feature set, best first by confidence, ties (and sets without one) in
// the order of their best formation. The `count` hypotheses, best first, are `hypothesis(k)`,
// each in `feature_set(h)` with `confidence(k)` (an optional: empty when it has none);
// `combine(set, c)` folds a formation's confidence into its set's. `position` has a slot per set.
template <typename Hypothesis, typename FeatureSet, typename Confidence, typename Combine>
void RankFeatureSets(std::size_t count, Hypothesis hypothesis, FeatureSet feature_set, Confidence confidence,
                     Combine combine, std::vector<FeatureSetResult>& sets, std::vector<std::size_t>& position) {
  std::fill(position.begin(), position.end(), sets.size());  // not seen yet
  std::size_t seen = 0;
  for (std::size_t r = 0; r < count; ++r) {
    const std::size_t k = feature_set(hypothesis(r));
    if (position[k] == sets.size()) {
      position[k] = seen;
      sets[seen++] = FeatureSetResult{k, std::nullopt};
    }
    const std::optional<double> c = confidence(r);
    if (c.has_value()) {
      std::optional<double>& set = sets[position[k]].confidence;
      set = set.has_value() ? combine(*set, *c) : *c;
    }
  }
  std::sort(sets.begin(), sets.end(), [&](const FeatureSetResult& a, const FeatureSetResult& b) {
    const double x = a.confidence.value_or(-1.0), y = b.confidence.value_or(-1.0);
    if (x != y) return x > y;
    return position[a.feature_set] < position[b.feature_set];
  });
}

// Posteriors add up, capped at 1 (rounded posteriors can sum to 1 + 2^-52).
inline double SumOfPosteriors(double set, double c) { return std::min(1.0, set + c); }

}  // namespace cfid::internal
