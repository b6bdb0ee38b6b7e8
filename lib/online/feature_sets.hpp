#pragma once
// Ranking answers by confidence: the feature sets (FeatureSetName) of an answer, shared by the
// single-reading answer and the tracker's, and the sort both rankings use.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <utility>
#include <vector>

#include "cfid/online/identify.hpp"

namespace cfid::internal {

// Stable, in place and without allocating (std::stable_sort takes a buffer), and linear in the
// items and their inversions.
template <typename T, typename Before>
void InsertionSort(std::vector<T>& items, Before before) {
  for (std::size_t k = 1; k < items.size(); ++k) {
    T item = items[k];
    std::size_t m = k;
    for (; m > 0 && before(item, items[m - 1]); --m) items[m] = items[m - 1];
    items[m] = item;
  }
}

// The buckets of SortByConfidence, best first: a confidence in [0, 1] by its binade and the
// first kBucketMantissaBits of its mantissa (the 2^kBucketMantissaBits buckets of [1/2, 1)
// first, ..., zero and the subnormals in the last but one), and last a negative one, which
// stands for none. A stream's small posteriors crowd into a few binades (those of the jump
// term's share), so a binade alone would leave a dozen keys in each.
inline constexpr int kBucketMantissaBits = 4;
inline constexpr std::uint32_t kConfidenceBuckets = (1024u << kBucketMantissaBits) + 1;
inline std::uint32_t ConfidenceBucket(double x) {
  if (x < 0) return kConfidenceBuckets - 1;
  std::uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  constexpr std::uint64_t kLargest = (1023u << kBucketMantissaBits) - 1;  // [1/2, 1)'s last
  return static_cast<std::uint32_t>(kLargest - std::min(bits >> (52 - kBucketMantissaBits), kLargest));
}

// Sorts `items` best first: a stable counting sort by ConfidenceBucket(confidence(item)), then an
// insertion sort by `before` (a strict weak order that sorts a higher confidence first). The
// insertion sort alone makes the order right, and is stable; the buckets leave it only the
// inversions within each, so that it is fast: the confidences of a stream's answers reorder at
// every reading, and a comparison sort of them is bound by its mispredicted branches.
// `buffer` and `starts` are scratch; once they hold items.size() and kConfidenceBuckets + 1
// entries, nothing allocates.
template <typename T, typename Confidence, typename Before>
void SortByConfidence(std::vector<T>& items, std::vector<T>& buffer, std::vector<std::uint32_t>& starts,
                      Confidence confidence, Before before) {
  buffer.resize(items.size());
  starts.resize(kConfidenceBuckets + 1);
  std::uint32_t first = kConfidenceBuckets, last = 0;
  for (const T& item : items) {
    const std::uint32_t b = ConfidenceBucket(confidence(item));
    first = std::min(first, b);
    last = std::max(last, b);
  }
  if (items.empty()) return;
  std::fill(starts.begin() + first, starts.begin() + last + 2, 0);
  for (const T& item : items) ++starts[ConfidenceBucket(confidence(item)) + 1];
  for (std::uint32_t b = first + 1; b <= last; ++b) starts[b] += starts[b - 1];
  for (const T& item : items) buffer[starts[ConfidenceBucket(confidence(item))]++] = item;
  std::swap(items, buffer);
  InsertionSort(items, before);
}

// Fills `sets` with every feature set, best first by confidence, ties (and sets without one) in
// the order of their best formation. The `count` hypotheses, best first, are `hypothesis(k)`,
// each in `feature_set(h)` with `confidence(k)` (an optional: empty when it has none);
// `combine(set, c)` folds a formation's confidence into its set's. `position` has a slot per set;
// `buffer` and `starts` are SortByConfidence's.
template <typename Hypothesis, typename FeatureSet, typename Confidence, typename Combine>
void RankFeatureSets(std::size_t count, Hypothesis hypothesis, FeatureSet feature_set, Confidence confidence,
                     Combine combine, std::vector<FeatureSetResult>& sets, std::vector<std::size_t>& position,
                     std::vector<FeatureSetResult>& buffer, std::vector<std::uint32_t>& starts) {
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
  // In the order they were seen, so that the stable sort leaves ties in that order.
  const auto value = [](const FeatureSetResult& s) { return s.confidence.value_or(-1.0); };
  SortByConfidence(sets, buffer, starts, value,
                   [&](const FeatureSetResult& a, const FeatureSetResult& b) { return value(a) > value(b); });
}

// Posteriors add up, capped at 1 (rounded posteriors can sum to 1 + 2^-52).
inline double SumOfPosteriors(double set, double c) { return std::min(1.0, set + c); }

}  // namespace cfid::internal
