#pragma once
/// @file
/// Span form to face form (paper section 5.2, steps 1–3, eqs. 45–47): exact by default (cddlib's
/// double description in GMP rationals, or a floating conversion certified exactly), or in
/// floating point (qhull).

#include <vector>

#include "cfid/model/cone.hpp"
#include "cfid/model/contact.hpp"

namespace cfid {

/// The number system of a conversion.
enum class Arithmetic {
  /// GMP rationals throughout: every input double converts exactly, each generator
  /// `[d ; r x d]` is formed in rational arithmetic, and the result is exact before it is rounded
  /// once to unit double rows. Lower-dimensional cones keep their exact dimension.
  kExact,
  /// qhull in double precision on unit-scaled generators (the facets through the origin of the hull
  /// of the origin and the generators, found on a section of the cone when it is pointed),
  /// checked numerically with a tolerance of 1e-7. For speed when the exact path is too slow.
  kFloating,
};

/// "exact" or "floating".
[[nodiscard]] const char* to_string(Arithmetic arithmetic);

/// The face form of a contact formation's wrench cone `K = { H c : c >= 0 }` (H of
/// MakeSpanForm), minimal (no redundant inequality; for kFloating within rounding, below), with
/// the equalities of a lower-dimensional cone kept apart and every row scaled to unit norm.
///
/// The result is verified before it is returned: every generator satisfies every row, the
/// equalities are independent and their number is 6 minus the rank of H, and each inequality is
/// tight on generators spanning `dimension - 1` dimensions (so it is a facet). For kExact the
/// check is exact, no two inequalities are tight on the same set, and the certificate or the
/// double description shows that no facet is missing; for kFloating the rows are the merged
/// facets of a hull, which closes up around its points, and differ from the exact facets within
/// rounding only: facets that meet at angles below about 1e-11 may be one row, and a facet may
/// come as several rows within about 1e-10 of each other.
///
/// @throws cfid::Error if the floating-point result fails its check (use kExact then).
/// @throws cfid::InternalError if an exact result fails its check (a bug, never expected).
[[nodiscard]] FaceForm ComputeFaceForm(const ContactFormation& formation,
                                       Arithmetic arithmetic = Arithmetic::kExact);

/// The face form of a dominant-contact cone (MakeDominantSpanForm): the floating conversion
/// checked as Arithmetic::kFloating's is and of its generators' exact rank, or, when either check
/// fails, the exact face form (as Arithmetic::kExact computes it for a formation).
/// These cones shape the identifier's prior (docs/identification.md) rather than decide what is
/// consistent, so the floating result is kept when it passes.
/// @throws cfid::Error as MakeDominantSpanForm does.
[[nodiscard]] FaceForm ComputeDominantFaceForm(const ContactFormation& formation, std::size_t dominant,
                                               double share);

/// ComputeDominantFaceForm for every contact of `formation`, in order, with the work that
/// depends on the formation alone (its exact rank and the directions in which it is thin by
/// rounding) done once. A formation of one contact is its own contact's cone and has none (its
/// `share` is then not checked).
/// @throws cfid::Error as ComputeDominantFaceForm does, for a formation of two or more contacts.
[[nodiscard]] std::vector<FaceForm> ComputeDominantFaceForms(const ContactFormation& formation, double share);

}  // namespace cfid
