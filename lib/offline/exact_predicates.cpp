#include "offline/exact_predicates.hpp"

#include <cmath>
#include <limits>
#include <utility>

#include "cfid/common/error.hpp"
#include "offline/exact_face_form.hpp"

namespace cfid::internal {
namespace {

constexpr double kUnitRoundoff = 0x1p-53;
// mpz_get_d truncates toward zero: less than one unit in the last place, 2u relative.
constexpr double kIntegerToDoubleError = 0x1p-52;
// Integers wider than this are not rounded to doubles (they would overflow); their signs are
// left to the exact evaluation.
constexpr std::size_t kMaxApproxBits = 1000;

using IntegerRows = std::vector<std::array<mpz_class, 6>>;

double Approximate(const mpz_class& x) {
  return mpz_sizeinbase(x.get_mpz_t(), 2) <= kMaxApproxBits ? x.get_d()
                                                             : std::numeric_limits<double>::quiet_NaN();
}

// Reduces `rows` to row echelon form by Bareiss's fraction-free elimination: after the step on
// pivot column c_s, entry (i, j) is the determinant of the rows {r_1..r_s, i} and columns
// {c_1..c_s, j}, so every division is exact and the numbers grow only as such minors do
// (Bareiss 1968, "Sylvester's identity and multistep integer-preserving Gaussian elimination").
// Returns the pivot columns; the first pivot_columns.size() rows are the echelon rows.
std::vector<int> BareissEchelon(IntegerRows& rows) {
  std::vector<int> pivot_columns;
  mpz_class previous_pivot = 1;
  mpz_class product;
  std::size_t rank = 0;
  for (int column = 0; column < 6 && rank < rows.size(); ++column) {
    std::size_t pivot = rank;
    while (pivot < rows.size() && sgn(rows[pivot][column]) == 0) ++pivot;
    if (pivot == rows.size()) continue;
    std::swap(rows[rank], rows[pivot]);
    const mpz_class& lead = rows[rank][column];
    for (std::size_t i = rank + 1; i < rows.size(); ++i) {
      for (int j = column + 1; j < 6; ++j) {
        mpz_mul(product.get_mpz_t(), rows[i][column].get_mpz_t(), rows[rank][j].get_mpz_t());
        mpz_mul(rows[i][j].get_mpz_t(), rows[i][j].get_mpz_t(), lead.get_mpz_t());
        mpz_sub(rows[i][j].get_mpz_t(), rows[i][j].get_mpz_t(), product.get_mpz_t());
        mpz_divexact(rows[i][j].get_mpz_t(), rows[i][j].get_mpz_t(), previous_pivot.get_mpz_t());
      }
      rows[i][column] = 0;
    }
    previous_pivot = lead;
    pivot_columns.push_back(column);
    ++rank;
  }
  return pivot_columns;
}

IntegerRows Copy(const std::vector<const IntegerVector6*>& vectors) {
  IntegerRows rows;
  rows.reserve(vectors.size());
  for (const IntegerVector6* v : vectors) rows.push_back(v->exact());
  return rows;
}

}  // namespace

std::optional<int> FilteredDotSign(const double* a, const double* b, int n, double relative_error) {
  double sum = 0;
  double magnitude = 0;
  for (int i = 0; i < n; ++i) {
    const double product = a[i] * b[i];
    sum += product;
    magnitude += std::abs(product);
  }
  if (!std::isfinite(sum) || !std::isfinite(magnitude)) return std::nullopt;
  const double gamma = n * kUnitRoundoff / (1 - n * kUnitRoundoff);
  const double e = relative_error;
  const double input_error = (2 * e + e * e) / ((1 - e) * (1 - e));
  // magnitude is itself rounded: the exact sum of |a_i b_i| is at most magnitude / (1 - gamma).
  // The factor (1 + 8u) covers the rounding of this bound's own few operations, and each
  // product that underflows is off by at most half the smallest subnormal.
  const double bound = (gamma + input_error) / (1 - gamma) * magnitude * (1 + 8 * kUnitRoundoff) +
                       2 * n * std::numeric_limits<double>::denorm_min();
  if (std::abs(sum) > bound) return sum > 0 ? 1 : -1;
  return std::nullopt;
}

IntegerVector6::IntegerVector6(const RationalVector6& v) {
  for (int i = 0; i < 6; ++i) {
    CFID_DEMAND(v[i].get_den() == 1);
    exact_[i] = v[i].get_num();
    approx_[i] = Approximate(exact_[i]);
  }
}

IntegerVector6::IntegerVector6(std::array<mpz_class, 6> v) : exact_(std::move(v)) {
  for (int i = 0; i < 6; ++i) approx_[i] = Approximate(exact_[i]);
}

mpz_class ExactDot(const IntegerVector6& a, const IntegerVector6& b) {
  mpz_class sum = 0;
  for (int i = 0; i < 6; ++i) mpz_addmul(sum.get_mpz_t(), a.exact()[i].get_mpz_t(), b.exact()[i].get_mpz_t());
  return sum;
}

int DotSign(const IntegerVector6& a, const IntegerVector6& b) {
  const std::optional<int> filtered =
      FilteredDotSign(a.approx().data(), b.approx().data(), 6, kIntegerToDoubleError);
  if (filtered.has_value()) return *filtered;
  return sgn(ExactDot(a, b));
}

IntegerVector6 PrimitiveInteger(RationalVector6 v) {
  MakePrimitive(v);
  return IntegerVector6(v);
}

IntegerVector6 PrimitiveInteger(std::array<mpz_class, 6> v) {
  mpz_class divisor = 0;
  for (const mpz_class& x : v) mpz_gcd(divisor.get_mpz_t(), divisor.get_mpz_t(), x.get_mpz_t());
  CFID_DEMAND(sgn(divisor) != 0);
  for (mpz_class& x : v) mpz_divexact(x.get_mpz_t(), x.get_mpz_t(), divisor.get_mpz_t());
  return IntegerVector6(std::move(v));
}

int IntegerRank(const std::vector<const IntegerVector6*>& vectors) {
  IntegerRows rows = Copy(vectors);
  return static_cast<int>(BareissEchelon(rows).size());
}

std::optional<IntegerVector6> IntegerNullVector(const std::vector<const IntegerVector6*>& vectors) {
  IntegerRows rows = Copy(vectors);
  const std::vector<int> pivots = BareissEchelon(rows);
  if (pivots.size() != 5) return std::nullopt;
  int free = 0;
  while (free < 5 && pivots[free] == free) ++free;
  // Back substitution in integers: with y_free = |the last pivot|, the 5 x 5 minor of the pivot
  // columns, every y is a 5 x 5 minor too (Cramer's rule), so each division is exact. The same
  // ray as y_free = 1 in rationals, without a gcd per operation.
  std::array<mpz_class, 6> y;
  y[free] = abs(rows[4][pivots[4]]);
  mpz_class rest;
  for (int i = 4; i >= 0; --i) {
    mpz_mul(rest.get_mpz_t(), rows[i][free].get_mpz_t(), y[free].get_mpz_t());
    for (int k = i + 1; k < 5; ++k) {
      mpz_addmul(rest.get_mpz_t(), rows[i][pivots[k]].get_mpz_t(), y[pivots[k]].get_mpz_t());
    }
    mpz_neg(rest.get_mpz_t(), rest.get_mpz_t());
    mpz_divexact(y[pivots[i]].get_mpz_t(), rest.get_mpz_t(), rows[i][pivots[i]].get_mpz_t());
  }
  return PrimitiveInteger(std::move(y));
}

}  // namespace cfid::internal
