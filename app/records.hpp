#pragma once
// The JSON Lines records of `cfid identify` (SPEC §4), one line each without its newline: the one
// writer of their fields, for the command and for the Python module (python/), whose records are
// these lines parsed, so that both give exactly the same fields.

#include <cstddef>
#include <string>

#include <nlohmann/json.hpp>

#include "cfid/online/identify.hpp"
#include "cfid/online/tracker.hpp"

namespace cfid::app {

/// A formation's label as a JSON value of the records and of inspect's and evaluate's JSON: the
/// string, or null for a formation without one.
[[nodiscard]] nlohmann::ordered_json LabelJson(const std::string& label);

/// The record of reading `index`: `index`, `case`, `best`, `also_consistent`,
/// `best_feature_set`, `feature_sets` and `hypotheses` (ranked best first; per hypothesis
/// `name`, `label` (null for a formation without one), `dimension`, `nominal_in_cone`,
/// `box_feasible`, `d_min`, `d_min_box`, `d_noise`, `fit`, `log_likelihood`, `confidence`, null
/// where the case did not compute it). The SPEC's
/// fields, and cfid's additions: also_consistent, best_feature_set, feature_sets, and per
/// hypothesis label, dimension, d_min_box, d_noise, fit and log_likelihood.
/// @param top list only the `top` best hypotheses and feature sets; 0 lists all (with hundreds
///   of formations, writing every one costs more than identifying the reading)
[[nodiscard]] std::string ResultRecord(const Identifier& identifier, const IdentifyResult& result,
                                       std::size_t index, int top);

/// The record of a tracked reading: the same fields, with the case, the ranking and every
/// confidence the tracker's, and beside them the single-reading answer (`single_case`,
/// `single_best`, `single_confidence` of the best, and per hypothesis its `single_confidence`).
/// `tracked` is ranked (TrackOptions::rank).
[[nodiscard]] std::string TrackRecord(const Identifier& identifier, const TrackResult& tracked, int top);

}  // namespace cfid::app
