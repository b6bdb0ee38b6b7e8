#pragma once
// The facets of a small cone in exact integer arithmetic, by the double description method: the
// exact certificate (double_description.cpp) lists the ridges of each facet it certifies, the
// facets of the facet's own cone of a few generators, about two thousand times in a compile of
// the 61 generated peg formations. cddlib's rational double description cost 0.4-3 ms on each,
// a quarter of that compile; this costs a few null vectors and filtered signs. Private to lib/
// (and its tests).

#include <optional>
#include <vector>

#include "offline/exact_predicates.hpp"

namespace cfid::internal {

/// The facets of the cone of `generators` within the subspace
/// `{ y : e . y = 0 for every e in equalities }`, each as the sorted indices of the generators
/// tight on it, or nullopt when the cone is not pointed. Motzkin's double description on the
/// polar cone inside the subspace, `{ a : a . g <= 0 for every generator }`, starting from the
/// simplicial cone of a basis of generators, with the combinatorial adjacency test (Fukuda and
/// Prodon 1996, "Double description method revisited", Proposition 7): every sign, zero set
/// and ray exact.
/// @pre the equalities are linearly independent, every generator satisfies them, and the
///      generators span the subspace.
[[nodiscard]] std::optional<std::vector<std::vector<int>>> IntegerConeFacets(
    const std::vector<const IntegerVector6*>& generators,
    const std::vector<const IntegerVector6*>& equalities);

}  // namespace cfid::internal
