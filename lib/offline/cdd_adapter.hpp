#pragma once
// The one place cfid talks to cddlib. cddlib's C types, its global constants and its lack of
// thread safety (0.94m keeps global state) stay behind these functions: each call takes a
// process-wide lock, and the constants are set once on first use.

#include <array>
#include <vector>

#include <gmpxx.h>

#include "cfid/model/cone.hpp"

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

/// `max { objective . [1; x] : constraints [1; x] >= 0 }` by cddlib's dual simplex in double
/// precision (cddlib's row form `b - A x >= 0` is a row `[b, -A]` here), or, when that breaks
/// down numerically, in GMP rationals. The caller guarantees a bounded feasible problem.
/// @pre `constraints.cols() == objective.size()`.
[[nodiscard]] double LpMaximum(const Eigen::MatrixXd& constraints,
                                const Eigen::VectorXd& objective);

/// Sets cddlib's global constants for the rest of the process, as the first call of the functions
/// above does: for the one caller of cddlib outside this adapter, the format test's file reader.
void InitializeCddlib();

}  // namespace cfid::internal
