#pragma once
// ComputeNesting with the exact face rows that the compile already has. Private to lib/.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "cfid/model/contact.hpp"
#include "cfid/offline/library.hpp"
#include "cfid/offline/nesting.hpp"
#include "offline/cdd_adapter.hpp"

namespace cfid::internal {

/// ComputeNesting(formations), with `rows[i]` the canonical exact rows of formation i
/// (ExactFaceRows) when at hand, or nullopt to have them computed if they are needed (only for
/// formations compiled in exact arithmetic). When `known` is given, it is the nesting of the
/// first `known->size()` formations, and only the pairs that involve a later one are decided.
/// @pre `rows.size() == formations.size()`, `known` (if given) no larger; a formation given with
/// its rows has the face form this build makes of them, `OnlineFaceForm(formation, rows)`, whose
/// rows the test reads beside the exact ones (as a compile or an Identifier's conversion makes it)
[[nodiscard]] Nesting ComputeNesting(const std::vector<CompiledFormation>& formations,
                                     std::vector<std::optional<RationalFaceRows>> rows,
                                     const Nesting* known = nullptr);

/// One exact face form's column of the nesting: the outer formation, compiled, its index among
/// the compile's formations, and its exact rows (as in ComputeNesting: nullopt to have them
/// computed if needed).
struct NestingColumn {
  const CompiledFormation* outer;
  std::size_t index;
  std::optional<RationalFaceRows> rows;
};

/// For each column, the formations i != index of `formations` with `K_i ⊆ K_outer`, ascending:
/// the pairs ComputeNesting decides for those outer formations, decided the same way, so that
/// processes that each hold some formations' exact rows can decide their columns apart. Of the
/// others a process needs only what it read, the hypotheses, and their cones' dimensions: the
/// test reads an inner formation's span form (MakeSpanForm) and exact generators, both made from
/// its contacts.
/// @pre `dimensions.size() == formations.size()`, `dimensions[i]` the dimension of formation i's
/// compiled cone; every column's `index` below `formations.size()` and its `outer` the compiled
/// `formations[index]`; an outer formation given with its rows has the face form
/// `OnlineFaceForm(formation, rows)`, as in ComputeNesting
[[nodiscard]] std::vector<std::vector<std::uint32_t>> ComputeNestedIn(const std::vector<ContactFormation>& formations,
                                                                      const std::vector<int>& dimensions,
                                                                      std::vector<NestingColumn> columns);

}  // namespace cfid::internal
