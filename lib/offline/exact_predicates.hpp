#pragma once
// Exact signs and ranks of integer 6-vectors, cheap where floating point can prove the answer:
// the exact face form's checks (double_description.cpp) ask these questions thousands of times
// per cone, and nearly all of them are far from zero. Private to lib/ (and its tests).

#include <array>
#include <optional>
#include <vector>

#include <gmpxx.h>

#include "offline/cdd_adapter.hpp"

namespace cfid::internal {

/// The sign of `a . b` (n terms) computed in double precision, if the rounding error bound proves
/// it, else nullopt. Each input entry is within `relative_error` of the exact value it stands for
/// (0 when the doubles are the exact inputs). The bound (Higham, Accuracy and Stability of
/// Numerical Algorithms, 2nd ed., eq. 3.5): |fl(a.b) - a.b| <= gamma_n sum |a_i b_i| with
/// gamma_n = n u / (1 - n u), u = 2^-53, plus the inputs' own error (2 e + e^2 per product) and
/// an absolute term for products that underflow. An exact zero is never decided here.
[[nodiscard]] std::optional<int> FilteredDotSign(const double* a, const double* b, int n,
                                                 double relative_error);

/// An exact integer 6-vector with its entries rounded to doubles, for filtered sign tests.
class IntegerVector6 {
 public:
  /// @pre every entry of `v` is an integer
  explicit IntegerVector6(const RationalVector6& v);
  explicit IntegerVector6(std::array<mpz_class, 6> v);

  [[nodiscard]] const std::array<mpz_class, 6>& exact() const { return exact_; }
  [[nodiscard]] const std::array<double, 6>& approx() const { return approx_; }

 private:
  std::array<mpz_class, 6> exact_;
  std::array<double, 6> approx_;  // mpz_get_d truncates: relative error below 2^-52
};

/// `a . b` in integer arithmetic.
[[nodiscard]] mpz_class ExactDot(const IntegerVector6& a, const IntegerVector6& b);

/// The exact sign of `a . b`: FilteredDotSign first, integer (mpz) arithmetic when it cannot
/// decide.
[[nodiscard]] int DotSign(const IntegerVector6& a, const IntegerVector6& b);

/// `v` scaled by a positive rational to a primitive integer vector, as an IntegerVector6.
[[nodiscard]] IntegerVector6 PrimitiveInteger(RationalVector6 v);

/// The integer vector `v` divided by the gcd of its entries, as an IntegerVector6.
/// @pre some entry of `v` is nonzero
[[nodiscard]] IntegerVector6 PrimitiveInteger(std::array<mpz_class, 6> v);

/// The rank of `vectors`, exactly, by fraction-free (Bareiss) elimination: integer arithmetic
/// without the gcds that rational elimination pays on every operation.
[[nodiscard]] int IntegerRank(const std::vector<const IntegerVector6*>& vectors);

/// The one-dimensional null space `{ y : v . y = 0 for every v in vectors }` as a primitive integer
/// vector (of either sign), or nullopt when the rank of `vectors` is not 5.
[[nodiscard]] std::optional<IntegerVector6> IntegerNullVector(
    const std::vector<const IntegerVector6*>& vectors);

}  // namespace cfid::internal
