#pragma once
/// @file
/// cddlib's own file formats for a formation's cone (cddlib's manual, "Polyhedra format"): its
/// face form as an H-representation (`.ine`) and its generators as a V-representation (`.ext`),
/// in exact rationals, so that cddlib, lrs, pycddlib or Polymake read the very cone cfid
/// converts: the generators `[d ; r x d]` from the exact contact points and the dyadic pyramid
/// edges (contact.hpp), not their rounding to doubles (which breaks the cone's exact
/// degeneracies: the paper's face-face cone has 132 facets, its double generators 172).

#include <string>

#include "cfid/model/contact.hpp"

namespace cfid {

/// The exact face form of `formation` (computed again, as `cfid compile` does with exact
/// arithmetic) as an H-representation in cddlib's row form `b - A x >= 0`: a row `[0, -a]` per
/// facet `a . w <= 0`, then a row `[0, -e]` per equality `e . w = 0`, which the `linearity` line
/// marks, each scaled to a primitive integer vector. Rows in the library's order; each, rounded
/// to doubles and scaled to unit norm, is the exactly compiled library's row, except for a cone
/// thin by rounding (contacts collinear only to the rounding of their coordinates), whose
/// library face form is the flattened one (docs/design.md, "Face form") and whose exact sliver
/// this writes. A comment line names the formation.
[[nodiscard]] std::string CddInequalities(const ContactFormation& formation);

/// The generators of `formation` as a V-representation: a ray `[0, h]` per column h of
/// MakeSpanForm's H, in its order, each scaled to a primitive integer vector.
[[nodiscard]] std::string CddGenerators(const ContactFormation& formation);

}  // namespace cfid
