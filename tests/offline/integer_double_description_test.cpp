// The integer double description against cddlib's exact one: random cones of every dimension in
// random integer subspaces, full of the degeneracies the certificate meets (generators repeated,
// inside the cone, many on one facet), more generators than one word of the zero sets holds, and
// cones that are not pointed.

#include <algorithm>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "offline/cdd_adapter.hpp"
#include "offline/exact_predicates.hpp"
#include "offline/integer_double_description.hpp"

namespace cfid::internal {
namespace {

using IntegerMatrix = std::array<std::array<long, 6>, 6>;

IntegerMatrix Identity() {
  IntegerMatrix m{};
  for (int i = 0; i < 6; ++i) m[i][i] = 1;
  return m;
}

// A random unimodular U and its inverse, as a product of row operations, so that U [c ; 0] with
// c in Z^d spans an integer subspace of dimension d whose equalities (the last 6 - d rows of
// U^-1) are integer too.
std::pair<IntegerMatrix, IntegerMatrix> RandomUnimodular(std::mt19937_64& rng) {
  IntegerMatrix u = Identity(), inverse = Identity();
  std::uniform_int_distribution<int> index(0, 5), factor(-2, 2);
  for (int step = 0; step < 12; ++step) {
    const int i = index(rng), j = index(rng), f = factor(rng);
    if (i == j || f == 0) continue;
    // U <- U (I + f e_j e_i^T): column i of U gains f times column j; the inverse's row j loses f
    // times its row i.
    for (int r = 0; r < 6; ++r) u[r][i] += f * u[r][j];
    for (int c = 0; c < 6; ++c) inverse[j][c] -= f * inverse[i][c];
  }
  return {u, inverse};
}

RationalVector6 Apply(const IntegerMatrix& u, const std::array<long, 6>& c) {
  RationalVector6 v;
  for (int r = 0; r < 6; ++r) {
    v[r] = 0;
    for (int k = 0; k < 6; ++k) v[r] += u[r][k] * c[k];
  }
  return v;
}

struct Cone {
  std::vector<RationalVector6> generators;
  std::vector<IntegerVector6> integer_generators;
  std::vector<IntegerVector6> equalities;
};

// `count` generators U [c ; 0] with small random c in dimension `dimension` (c_0 > 0 when
// `pointed`, which keeps the cone pointed), regenerated until they span the subspace.
Cone RandomCone(std::mt19937_64& rng, int dimension, int count, bool pointed, int range) {
  const auto [u, inverse] = RandomUnimodular(rng);
  std::uniform_int_distribution<long> entry(-range, range), positive(1, range);
  Cone cone;
  for (;;) {
    cone = Cone{};
    for (int k = 0; k < count; ++k) {
      std::array<long, 6> c{};
      for (int i = 0; i < dimension; ++i) c[i] = entry(rng);
      if (pointed) c[0] = positive(rng);
      if (std::all_of(c.begin(), c.end(), [](long x) { return x == 0; })) c[0] = 1;
      cone.generators.push_back(Apply(u, c));
    }
    for (const RationalVector6& g : cone.generators) cone.integer_generators.emplace_back(g);
    std::vector<const IntegerVector6*> pointers;
    for (const IntegerVector6& g : cone.integer_generators) pointers.push_back(&g);
    if (IntegerRank(pointers) == dimension) break;
  }
  for (int row = dimension; row < 6; ++row) {
    RationalVector6 e;
    for (int c = 0; c < 6; ++c) e[c] = inverse[row][c];
    cone.equalities.emplace_back(e);
  }
  return cone;
}

std::vector<const IntegerVector6*> Pointers(const std::vector<IntegerVector6>& vectors) {
  std::vector<const IntegerVector6*> out;
  for (const IntegerVector6& v : vectors) out.push_back(&v);
  return out;
}

// cddlib's facets as the sets of generators tight on them, or nullopt when the cone is not
// pointed (its rows and equalities span less than everything).
std::optional<std::set<std::vector<int>>> ReferenceFacets(const Cone& cone) {
  const RationalFaceRows face = ExactDoubleDescription(cone.generators);
  std::vector<IntegerVector6> rows;
  for (const RationalVector6& r : face.inequalities) rows.push_back(PrimitiveInteger(r));
  for (const RationalVector6& r : face.equalities) rows.push_back(PrimitiveInteger(r));
  if (IntegerRank(Pointers(rows)) != 6) return std::nullopt;
  std::set<std::vector<int>> facets;
  for (std::size_t f = 0; f < face.inequalities.size(); ++f) {
    std::vector<int> tight;
    for (std::size_t k = 0; k < cone.integer_generators.size(); ++k) {
      if (DotSign(rows[f], cone.integer_generators[k]) == 0) tight.push_back(static_cast<int>(k));
    }
    facets.insert(tight);
  }
  return facets;
}

void ExpectAgreesWithCddlib(const Cone& cone, int* pointed) {
  const std::optional<std::set<std::vector<int>>> expected = ReferenceFacets(cone);
  const std::optional<std::vector<std::vector<int>>> facets =
      IntegerConeFacets(Pointers(cone.integer_generators), Pointers(cone.equalities));
  ASSERT_EQ(facets.has_value(), expected.has_value());
  if (!facets.has_value()) return;
  ++*pointed;
  const std::set<std::vector<int>> found(facets->begin(), facets->end());
  EXPECT_EQ(found.size(), facets->size()) << "a facet listed twice";
  EXPECT_EQ(found, *expected);
}

TEST(IntegerConeFacetsTest, RandomPointedConesHaveCddlibsFacets) {
  std::mt19937_64 rng(11);
  int pointed = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int dimension = 1 + trial % 6;
    const int count = dimension + static_cast<int>(rng() % 10);
    // Entries in [-1, 1] put many generators on one facet and repeat some outright.
    ExpectAgreesWithCddlib(RandomCone(rng, dimension, count, true, trial % 2 == 0 ? 1 : 4), &pointed);
  }
  EXPECT_EQ(pointed, 300);
}

TEST(IntegerConeFacetsTest, ConesThatAreNotPointedAreRefusedAsCddlibSees) {
  std::mt19937_64 rng(12);
  int pointed = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int dimension = 2 + trial % 5;
    ExpectAgreesWithCddlib(RandomCone(rng, dimension, dimension + 1 + static_cast<int>(rng() % 8), false, 3),
                           &pointed);
  }
  // Both kinds occur: wide random cones hold a line, narrow ones do not.
  EXPECT_GT(pointed, 0);
  EXPECT_LT(pointed, 200);
}

TEST(IntegerConeFacetsTest, MoreGeneratorsThanAWordOfTheZeroSets) {
  std::mt19937_64 rng(13);
  int pointed = 0;
  for (int trial = 0; trial < 6; ++trial) {
    ExpectAgreesWithCddlib(RandomCone(rng, 3 + trial % 3, 70 + 10 * trial, true, 2), &pointed);
  }
  EXPECT_EQ(pointed, 6);
}

TEST(IntegerConeFacetsTest, AGeneratorInsideTheConeIsOnNoFacetOfItsOwn) {
  // The square pyramid over (+-1, +-1, 1) and its axis (0, 0, 1): four facets of two edges each.
  std::vector<RationalVector6> generators = {{1, 1, 1, 0, 0, 0}, {1, -1, 1, 0, 0, 0}, {-1, -1, 1, 0, 0, 0},
                                             {-1, 1, 1, 0, 0, 0}, {0, 0, 1, 0, 0, 0}};
  std::vector<IntegerVector6> integer(generators.begin(), generators.end());
  std::vector<IntegerVector6> equalities = {IntegerVector6(RationalVector6{0, 0, 0, 1, 0, 0}),
                                            IntegerVector6(RationalVector6{0, 0, 0, 0, 1, 0}),
                                            IntegerVector6(RationalVector6{0, 0, 0, 0, 0, 1})};
  const auto facets = IntegerConeFacets(Pointers(integer), Pointers(equalities));
  ASSERT_TRUE(facets.has_value());
  const std::set<std::vector<int>> found(facets->begin(), facets->end());
  EXPECT_EQ(found, (std::set<std::vector<int>>{{0, 1}, {1, 2}, {2, 3}, {0, 3}}));
}

}  // namespace
}  // namespace cfid::internal
