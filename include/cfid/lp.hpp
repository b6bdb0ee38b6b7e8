#pragma once
/// @file
/// Cone membership by linear programming (paper eqs. 19–21 and 51–53), for hypotheses that have
/// no face form yet, and as the independent check of the face forms.

#include "cfid/cone.hpp"
#include "cfid/wrench.hpp"

namespace cfid {

/// How far `w` is from being in `K = { H c : c >= 0 }` by the Farkas alternative of the LP
/// `H c = w, c >= 0` (eqs. 51–53): `max { y . w : y . h_k <= 0 for every generator, |y|_inf <= 1 }`
/// with the generators scaled to unit norm. Zero when `w` is in K; positive otherwise, and then
/// at least the face form's `Violation(w)` (a unit facet row scaled to |y|_inf = 1 is feasible).
/// In the units of `w`.
/// Solved by cddlib's dual simplex in double precision (cheaper than the primal form, which
/// needs a phase 1 over all generators).
[[nodiscard]] double LpSeparation(const SpanForm& span, const Wrench& w);

/// `LpSeparation(span, w) <= tolerance`.
[[nodiscard]] inline bool LpContains(const SpanForm& span, const Wrench& w, double tolerance) {
  return LpSeparation(span, w) <= tolerance;
}

}  // namespace cfid
