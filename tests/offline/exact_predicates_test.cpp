// The filtered predicates against plain rational (mpq) evaluation: random inputs, inputs that
// cancel exactly, and inputs one unit in the last place away from cancelling.

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "offline/exact_face_form.hpp"
#include "offline/exact_predicates.hpp"

namespace cfid::internal {
namespace {

int ExactDotSign(const double* a, const double* b, int n) {
  mpq_class sum = 0;
  for (int i = 0; i < n; ++i) sum += mpq_class(a[i]) * mpq_class(b[i]);
  return sgn(sum);
}

// A filter may decline, but when it decides it must be right.
void ExpectFilterAgrees(const std::array<double, 6>& a, const std::array<double, 6>& b, int* decided) {
  const std::optional<int> filtered = FilteredDotSign(a.data(), b.data(), 6, 0.0);
  if (filtered.has_value()) {
    ++*decided;
    EXPECT_EQ(*filtered, ExactDotSign(a.data(), b.data(), 6));
  }
}

TEST(FilteredDotSign, RandomInputsAgreeWithRationalsAndAreDecided) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> entry(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-40, 40);
  int decided = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    std::array<double, 6> a, b;
    for (int i = 0; i < 6; ++i) {
      a[i] = std::ldexp(entry(rng), exponent(rng));
      b[i] = std::ldexp(entry(rng), exponent(rng));
    }
    ExpectFilterAgrees(a, b, &decided);
  }
  EXPECT_GT(decided, 19900);  // the filter is the fast path: it should decide nearly always
}

TEST(FilteredDotSign, ExactZeroIsNeverDecided) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> entry(-1.0, 1.0);
  for (int trial = 0; trial < 2000; ++trial) {
    // x y - y x, the other terms zero: exactly zero, and its rounding too.
    const double x = entry(rng), y = entry(rng), z = entry(rng);
    const std::array<double, 6> a = {x, y, z, 0.0, 1.0, 0.0};
    const std::array<double, 6> b = {y, -x, 0.0, 7.0, 0.0, 3.0};
    ASSERT_EQ(ExactDotSign(a.data(), b.data(), 6), 0);
    EXPECT_FALSE(FilteredDotSign(a.data(), b.data(), 6, 0.0).has_value());
  }
}

TEST(FilteredDotSign, NearlyZeroIsRightOrUndecided) {
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> entry(-1.0, 1.0);
  int decided = 0;
  for (int trial = 0; trial < 5000; ++trial) {
    const double x = entry(rng), y = entry(rng);
    // One ulp off exact cancellation, and large terms that cancel beside a tiny one.
    std::array<double, 6> a = {x, y, 1e30, -1e30, 1e-30, 0.0};
    std::array<double, 6> b = {y, -x, 1.0, 1.0, entry(rng), 0.0};
    a[0] = std::nextafter(a[0], trial % 2 == 0 ? 2.0 : -2.0);
    ExpectFilterAgrees(a, b, &decided);
  }
  SUCCEED() << decided << " decided";
}

TEST(FilteredDotSign, InputErrorIsAccounted) {
  // 1 + 1e-17 - 1: positive exactly, zero in doubles, so undecided; a product of 1e-12 beside
  // terms of 1 is decided for exact inputs but not for inputs each 1e-12 off.
  const std::array<double, 6> a = {1.0, 1e-17, -1.0, 0, 0, 0};
  const std::array<double, 6> ones = {1.0, 1.0, 1.0, 0, 0, 0};
  ASSERT_EQ(ExactDotSign(a.data(), ones.data(), 6), 1);
  EXPECT_FALSE(FilteredDotSign(a.data(), ones.data(), 6, 0.0).has_value());
  const std::array<double, 6> c = {1.0, 1e-12, -1.0, 0, 0, 0};
  EXPECT_EQ(FilteredDotSign(c.data(), ones.data(), 6, 0.0), 1);
  EXPECT_FALSE(FilteredDotSign(c.data(), ones.data(), 6, 1e-12).has_value());
}

TEST(FilteredDotSign, OverflowAndUnderflowAreUndecidedOrRight) {
  const double huge = std::numeric_limits<double>::max();
  const std::array<double, 6> a = {huge, huge, 0, 0, 0, 0};
  const std::array<double, 6> b = {2.0, -1.0, 0, 0, 0, 0};
  EXPECT_FALSE(FilteredDotSign(a.data(), b.data(), 6, 0.0).has_value());
  const double tiny = std::numeric_limits<double>::denorm_min();
  const std::array<double, 6> c = {tiny, 0, 0, 0, 0, 0};
  const std::array<double, 6> d = {0.25, 0, 0, 0, 0, 0};
  // The product underflows to zero: the exact sign is +1, and the filter must not say 0 or -1.
  const std::optional<int> filtered = FilteredDotSign(c.data(), d.data(), 6, 0.0);
  EXPECT_TRUE(!filtered.has_value() || *filtered == 1);
}

RationalVector6 RandomInteger(std::mt19937_64& rng, int bits) {
  RationalVector6 v;
  std::uniform_int_distribution<long> digit(-(1L << 30), 1L << 30);
  for (mpq_class& x : v) {
    mpz_class z = 0;
    for (int b = 0; b < bits; b += 30) z = z * (mpz_class(1) << 30) + digit(rng);
    x = z;
  }
  return v;
}

TEST(DotSign, IntegersOfManySizesAgreeWithRationals) {
  std::mt19937_64 rng(17);
  for (const int bits : {10, 50, 60, 120, 400, 1200}) {
    SCOPED_TRACE(bits);
    for (int trial = 0; trial < 500; ++trial) {
      const RationalVector6 a = RandomInteger(rng, bits);
      RationalVector6 b = RandomInteger(rng, bits);
      EXPECT_EQ(DotSign(IntegerVector6(a), IntegerVector6(b)), sgn(Dot(a, b)));
      // Make the product exactly zero, then one away from zero, by adjusting b along a unit axis
      // where a is +-1.
      RationalVector6 a1 = a;
      a1[5] = 1;
      mpq_class rest = 0;
      for (int i = 0; i < 5; ++i) rest += a1[i] * b[i];
      b[5] = -rest;
      ASSERT_EQ(sgn(Dot(a1, b)), 0);
      EXPECT_EQ(DotSign(IntegerVector6(a1), IntegerVector6(b)), 0);
      b[5] += trial % 2 == 0 ? 1 : -1;
      EXPECT_EQ(DotSign(IntegerVector6(a1), IntegerVector6(b)), sgn(Dot(a1, b)));
    }
  }
}

std::vector<const IntegerVector6*> Pointers(const std::vector<IntegerVector6>& v) {
  std::vector<const IntegerVector6*> out;
  for (const IntegerVector6& x : v) out.push_back(&x);
  return out;
}

TEST(IntegerRank, MatchesRationalNullSpace) {
  std::mt19937_64 rng(19);
  std::uniform_int_distribution<int> small(-3, 3);
  for (int trial = 0; trial < 500; ++trial) {
    // Rows that are integer combinations of a few random ones: every rank from 0 to 6, with
    // zero columns and repeated rows among them.
    const int base_count = trial % 7;
    std::vector<RationalVector6> base;
    for (int i = 0; i < base_count; ++i) base.push_back(RandomInteger(rng, 40));
    if (trial % 5 == 0 && !base.empty()) {
      for (RationalVector6& v : base) v[2] = 0;
    }
    std::vector<RationalVector6> rows;
    for (int r = 0; r < 8; ++r) {
      RationalVector6 v;
      for (mpq_class& x : v) x = 0;
      for (const RationalVector6& b : base) {
        const int c = small(rng);
        for (int i = 0; i < 6; ++i) v[i] += c * b[i];
      }
      rows.push_back(v);
    }
    std::vector<IntegerVector6> integers;
    for (const RationalVector6& v : rows) integers.emplace_back(v);
    const int expected = 6 - static_cast<int>(NullSpace(rows).size());
    EXPECT_EQ(IntegerRank(Pointers(integers)), expected);
    const std::optional<IntegerVector6> normal = IntegerNullVector(Pointers(integers));
    EXPECT_EQ(normal.has_value(), expected == 5);
    if (normal.has_value()) {
      RationalVector6 n;
      for (int i = 0; i < 6; ++i) n[i] = normal->exact()[i];
      for (const RationalVector6& v : rows) EXPECT_EQ(sgn(Dot(n, v)), 0);
      mpz_class divisor = 0;  // primitive: the smallest integer vector on the line
      for (const mpz_class& x : normal->exact()) mpz_gcd(divisor.get_mpz_t(), divisor.get_mpz_t(), x.get_mpz_t());
      EXPECT_EQ(divisor, 1);
      const std::vector<RationalVector6> reference = NullSpace(rows);
      // The same line: n is a multiple of the rational basis vector.
      RationalVector6 cross_check = reference.front();
      int pivot = 0;
      while (sgn(n[pivot]) == 0) ++pivot;
      const mpq_class ratio = cross_check[pivot] / n[pivot];
      for (int i = 0; i < 6; ++i) EXPECT_EQ(cross_check[i], ratio * n[i]);
    }
  }
}

}  // namespace
}  // namespace cfid::internal
