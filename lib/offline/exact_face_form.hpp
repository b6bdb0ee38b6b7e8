#pragma once
// The two ways to an exact face form, behind ComputeFaceForm(formation, Arithmetic::kExact).
// Private to lib/ (and its tests, which compare the two).

#include <optional>
#include <vector>

#include "cfid/model/cone.hpp"
#include "cfid/model/contact.hpp"
#include "offline/cdd_adapter.hpp"

namespace cfid::internal {

/// `a . b` in exact arithmetic.
[[nodiscard]] mpq_class Dot(const RationalVector6& a, const RationalVector6& b);

/// The generators `[d ; r x d]` of `formation` in exact arithmetic, from its exact points and
/// (dyadic) pyramid edges, each scaled by a positive rational to a primitive integer vector (the
/// same rays as MakeSpanForm's columns, in the same order).
[[nodiscard]] std::vector<RationalVector6> ExactGenerators(const ContactFormation& formation);

/// The generators of `formation`'s dominant-contact cone (MakeDominantSpanForm) in exact
/// arithmetic, from the exact points, normals and pyramid edges, each made a primitive integer
/// vector (the same order as MakeDominantSpanForm's columns).
[[nodiscard]] std::vector<RationalVector6> ExactDominantGenerators(const ContactFormation& formation,
                                                                   std::size_t dominant, double share);

/// Scales `v` by a positive rational to a primitive integer vector (the same ray).
void MakePrimitive(RationalVector6& v);

/// A basis of `{ y : v . y = 0 for every v in vectors }`, exactly.
[[nodiscard]] std::vector<RationalVector6> NullSpace(std::vector<RationalVector6> vectors);

enum class ExactMethod {
  /// cddlib's double description in GMP rationals, then the exact check.
  kDoubleDescription,
  /// The floating conversion (qhull), each facet then rebuilt and certified in exact arithmetic, the
  /// facets it misses found by exact gift wrapping, the set proved complete by its ridges (see
  /// double_description.cpp). Gives the double description's rows, in another order.
  kCertifiedFloating,
  /// kCertifiedFloating, falling back to kDoubleDescription when the certificate fails.
  /// Measured (bench/compile_bench.cpp, CPU time on one core, docs/results.md): 54-76 ms against
  /// 15-21 ms for the floating conversion on 8 random contacts (1.5 s by kDoubleDescription); on
  /// the paper's symmetric face-face cone nearly all of it is the small exact conversions that
  /// list the ridges of its facets that are not direct sums of pyramid faces
  /// (RidgesByDoubleDescription).
  kAuto,
};

/// The exact, verified face form of `formation` by `method` with its rational rows, made
/// canonical (equalities orthogonal, inequalities orthogonal to them, as FaceForm documents);
/// nullopt only for kCertifiedFloating when its certificate fails.
[[nodiscard]] std::optional<RationalFaceRows> ExactFaceRows(const ContactFormation& formation,
                                                            ExactMethod method);

/// The FaceForm of canonical exact rows: each row rounded once to doubles and scaled to unit
/// norm, in the same order.
[[nodiscard]] FaceForm ToFaceForm(const RationalFaceRows& rows);

/// The face form that the online tests use for `formation`, given its exact rows `rows`
/// (ExactFaceRows): ToFaceForm(rows), unless the formation's cone is lower-dimensional but for
/// rounding (contacts collinear or coplanar in the user's geometry, whose coordinates rounded to
/// doubles make its exact generators span one more dimension, by about 1e-16: fewer singular
/// values of its unit generators, moments taken about the contacts' centroid, above 1e-12 of the
/// largest than its exact rank). Double rows
/// cannot hold such a sliver: they round to plus or minus one vector, a slab that holds the
/// whole hyperplane. The face form is then the exact one of the generators moved exactly onto
/// the complement of those thin directions, which become its equalities: the cone the
/// contacts describe, to rounding, of the dimension they describe. `rows` stay the exact
/// cone's (the nesting is decided on them).
[[nodiscard]] FaceForm OnlineFaceForm(const ContactFormation& formation, const RationalFaceRows& rows);

/// `OnlineFaceForm(formation, ExactFaceRows(formation, method))`.
[[nodiscard]] std::optional<FaceForm> ExactFaceForm(const ContactFormation& formation,
                                                    ExactMethod method);

}  // namespace cfid::internal
