#pragma once
/// @file
/// Cone tests by linear programming (paper eqs. 19–21, 22–25, 29–32 and 51–53): for hypotheses
/// that have no face form yet, to certify that the error box meets a cone, and as the
/// independent check of the face forms. Solved by cddlib's dual simplex in double precision,
/// in GMP rationals on the rare problems where the double precision simplex breaks down.
///
/// Both tests are posed in their Farkas (dual) form, a search for a separating direction y with
/// `|y|_inf <= 1`, over generators scaled to unit norm: that LP has 6 or 12 variables whatever the
/// number of generators, and is much cheaper in cddlib than the primal `H c = w, c >= 0`, which
/// needs a phase 1 over all generators.

#include "cfid/model/cone.hpp"
#include "cfid/model/error_box.hpp"
#include "cfid/model/wrench.hpp"

namespace cfid {

/// How far the contact wrench `w` is from `K = { H c : c >= 0 }` (eqs. 51–53):
/// `max { y . w : y . h_k <= 0 for every generator, |y|_inf <= 1 }`. Zero when `w` is in K;
/// positive otherwise, and then at least the face form's `Violation(w)` (a unit facet row scaled
/// to |y|_inf = 1 is feasible). In the units of `w`.
/// @throws cfid::Error if `w` is not finite or `span` has no generator.
[[nodiscard]] double LpSeparation(const SpanForm& span, const Wrench& w);

/// `LpSeparation(span, w) <= tolerance`.
[[nodiscard]] inline bool LpContains(const SpanForm& span, const Wrench& w, double tolerance) {
  return LpSeparation(span, w) <= tolerance;
}

/// How far the error box around the reading `g_hat_C` (the external wrench at C) is from the
/// cone of consistent readings `-K` (eqs. 29–32):
/// `max { y . ĝ - δg_C . |y| : y . h_k >= 0 for every generator, |y|_inf <= 1 }`, the margin by
/// which a hyperplane separates the box from `-K`. Zero when some `g` in the box has `-g` in K.
/// @throws cfid::Error if `g_hat_C` is not finite or `span` has no generator.
[[nodiscard]] double LpBoxSeparation(const SpanForm& span, const ErrorBox& box,
                                     const Wrench& g_hat_C);

/// Whether the error box meets `-K`: `LpBoxSeparation <= tolerance`.
[[nodiscard]] inline bool LpBoxFeasible(const SpanForm& span, const ErrorBox& box,
                                        const Wrench& g_hat_C, double tolerance) {
  return LpBoxSeparation(span, box, g_hat_C) <= tolerance;
}

}  // namespace cfid
