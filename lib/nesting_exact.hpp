#pragma once
// ComputeNesting with the exact face rows that the compile already has. Private to lib/.

#include <optional>
#include <vector>

#include "cdd_adapter.hpp"
#include "cfid/nesting.hpp"

namespace cfid::internal {

/// ComputeNesting(formations), with `rows[i]` the canonical exact rows of formation i
/// (ExactFaceRows) when at hand, or nullopt to have them computed if they are needed (only for
/// formations compiled in exact arithmetic). When `known` is given, it is the nesting of the
/// first `known->size()` formations, and only the pairs that involve a later one are decided.
/// @pre `rows.size() == formations.size()`, `known` (if given) no larger
[[nodiscard]] Nesting ComputeNesting(const std::vector<CompiledFormation>& formations,
                                     std::vector<std::optional<RationalFaceRows>> rows,
                                     const Nesting* known = nullptr);

}  // namespace cfid::internal
