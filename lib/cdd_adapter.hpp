#pragma once
// The one place cfid talks to cddlib. cddlib's C types, its global constants and its lack of
// thread safety (0.94m keeps global state) stay behind these functions: each call takes a
// process-wide lock, and the constants are set once on first use.

#include <array>
#include <vector>

#include <gmpxx.h>

#include "cfid/cone.hpp"

namespace cfid::internal {

/// An exact rational 6-vector (a wrench generator or a face-form row).
using RationalVector6 = std::array<mpq_class, 6>;

/// A face form with exact rows, meaning `a . w <= 0` for each inequality and `e . w = 0` for each
/// equality.
struct RationalFaceRows {
  std::vector<RationalVector6> inequalities;
  std::vector<RationalVector6> equalities;
};

/// Span form to face form by cddlib's double description method in GMP rational arithmetic.
/// @pre `generators` is non-empty and has no zero vector.
[[nodiscard]] RationalFaceRows ExactDoubleDescription(const std::vector<RationalVector6>& generators);

/// Span form to face form by cddlib's double description method in double precision (cddlib's
/// zero is an absolute 1e-7, so the columns of `generators` should have unit norm).
/// Rows are returned as cddlib computed them, not normalised.
/// @param[out] inequalities rows `a` with `a . w <= 0`
/// @param[out] equalities rows `e` with `e . w = 0`
void FloatingDoubleDescription(const GeneratorMatrix& generators, RowMatrix& inequalities,
                               RowMatrix& equalities);

}  // namespace cfid::internal

namespace cfid::internal {

/// The Farkas test of `w` in `{ H c : c >= 0 }`: `max { y . w : H^T y <= 0, |y_i| <= 1 }`, solved
/// by cddlib's dual simplex in double precision. Zero iff `w` is in the cone; otherwise `y` is a
/// separating direction and the value is positive. Columns of `H` should have unit norm.
[[nodiscard]] double FloatingFarkasSeparation(const GeneratorMatrix& generators, const Wrench& w);

}  // namespace cfid::internal
