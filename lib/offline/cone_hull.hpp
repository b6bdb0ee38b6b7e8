#pragma once
// The floating-point conversion of a cone from span form to face form, by qhull: it seeds the
// exact certificate, gives the dominant-contact cones and is the floating path
// (docs/design.md, "The floating conversion: qhull"). A hull closes up around its points by
// construction, where a floating double description can drop facets without failing.

#include "cfid/model/cone.hpp"

namespace cfid::internal {

/// The face form of the cone of the columns of `generators` (of unit norm) in double precision:
/// equalities for the directions in which the generators' singular values are below
/// `rank_tolerance` of the largest, and an inequality `a . w <= 0` for each facet, `a` of unit
/// norm and in the generators' linear hull (orthogonal to the equalities). Facets of the hull that
/// meet at angles within qhull's roundoff are merged into one.
/// Unchecked: the caller verifies the rows.
/// @pre `generators` has at least one column.
/// @throws cfid::Error if a generator is not finite or all are zero (unit vectors formed from
///         numbers beyond double's range), or if qhull fails on them (a precision error, in
///         degenerate input), naming qhull's message.
/// @param[out] inequalities rows `a` with `a . w <= 0`
/// @param[out] equalities rows `e` with `e . w = 0`, orthonormal
void FloatingConeFacets(const GeneratorMatrix& generators, double rank_tolerance, RowMatrix& inequalities,
                        RowMatrix& equalities);

}  // namespace cfid::internal
