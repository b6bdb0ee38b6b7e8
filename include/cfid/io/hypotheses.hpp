#pragma once
/// @file
/// The hypotheses file, `cfid-hypotheses/1` (SPEC §4; fields in docs/file-formats.md).

#include <string>
#include <vector>

#include "cfid/model/contact.hpp"

namespace cfid {

/// The `format` value of a hypotheses file.
inline constexpr const char* kHypothesesFormat = "cfid-hypotheses/1";
/// The pyramid side count used when neither a contact nor the file's defaults give one.
inline constexpr int kDefaultPyramidSides = 8;

/// Reads and validates a hypotheses file. Every contact must have a friction coefficient, its own
/// or `defaults.mu`.
/// @throws cfid::Error as `PATH: FIELD: problem` for a missing or unreadable file, malformed JSON,
///   a wrong or missing format tag, an unknown field, a value of the wrong type or shape, a
///   non-finite number, a non-unit normal, a negative friction coefficient, a pyramid with fewer
///   than 3 sides, a tangent parallel to its normal, an empty list, or a duplicate name.
[[nodiscard]] std::vector<ContactFormation> LoadHypotheses(const std::string& path);

}  // namespace cfid
