#include "offline/integer_double_description.hpp"

#include <algorithm>
#include <cstdint>
#include <utility>

#include "cfid/common/error.hpp"

namespace cfid::internal {
namespace {

// A set of generator indices, a bit each: the zero sets the adjacency test intersects and
// compares for every pair of rays.
class IndexSet {
 public:
  explicit IndexSet(std::size_t universe) : words_((universe + 63) / 64, 0) {}

  void Insert(std::size_t i) { words_[i / 64] |= std::uint64_t{1} << (i % 64); }
  [[nodiscard]] bool Contains(std::size_t i) const { return (words_[i / 64] >> (i % 64)) & 1; }

  [[nodiscard]] IndexSet Intersection(const IndexSet& other) const {
    IndexSet result = *this;
    for (std::size_t w = 0; w < words_.size(); ++w) result.words_[w] &= other.words_[w];
    return result;
  }

  [[nodiscard]] bool IsSubsetOf(const IndexSet& other) const {
    for (std::size_t w = 0; w < words_.size(); ++w) {
      if ((words_[w] & ~other.words_[w]) != 0) return false;
    }
    return true;
  }

  [[nodiscard]] int Count() const {
    int count = 0;
    for (const std::uint64_t w : words_) count += __builtin_popcountll(w);
    return count;
  }

 private:
  std::vector<std::uint64_t> words_;
};

// An extreme ray of the polar cone, `a . g <= 0` for every generator processed so far, with the
// processed generators tight on it.
struct Ray {
  IntegerVector6 a;
  IndexSet zeros;
};

IntegerVector6 Negated(const IntegerVector6& v) {
  std::array<mpz_class, 6> negated;
  for (int i = 0; i < 6; ++i) negated[i] = -v.exact()[i];
  return IntegerVector6(std::move(negated));
}

// The ray of `positive` and `negative` (on either side of the hyperplane of `g`, with
// `positive . g > 0 > negative . g`) on that hyperplane: `(p.g) n - (n.g) p`, both weights
// positive, so it keeps every inequality the two keep; made primitive (it is not zero: two
// extreme rays of a pointed cone are independent).
IntegerVector6 Combination(const IntegerVector6& positive, const IntegerVector6& negative,
                           const IntegerVector6& g) {
  const mpz_class p_dot = ExactDot(positive, g);
  const mpz_class n_dot = ExactDot(negative, g);
  std::array<mpz_class, 6> v;
  for (int i = 0; i < 6; ++i) v[i] = p_dot * negative.exact()[i] - n_dot * positive.exact()[i];
  return PrimitiveInteger(std::move(v));
}

}  // namespace

std::optional<std::vector<std::vector<int>>> IntegerConeFacets(
    const std::vector<const IntegerVector6*>& generators,
    const std::vector<const IntegerVector6*>& equalities) {
  CFID_DEMAND(!generators.empty() && equalities.size() < 6);
  const std::size_t dimension = 6 - equalities.size();
  const std::size_t count = generators.size();

  // A basis of the subspace among the generators, the first independent ones.
  std::vector<std::size_t> basis;
  std::vector<const IntegerVector6*> spanned = equalities;
  for (std::size_t k = 0; k < count && basis.size() < dimension; ++k) {
    spanned.push_back(generators[k]);
    if (static_cast<std::size_t>(IntegerRank(spanned)) == spanned.size()) {
      basis.push_back(k);
    } else {
      spanned.pop_back();
    }
  }
  CFID_DEMAND(basis.size() == dimension);

  // The polar of the basis's cone is simplicial: ray i is orthogonal to every basis generator
  // but the i-th, and negative on that one.
  std::vector<Ray> rays;
  for (std::size_t i = 0; i < dimension; ++i) {
    std::vector<const IntegerVector6*> orthogonal = equalities;
    IndexSet zeros(count);
    for (std::size_t j = 0; j < dimension; ++j) {
      if (j == i) continue;
      orthogonal.push_back(generators[basis[j]]);
      zeros.Insert(basis[j]);
    }
    std::optional<IntegerVector6> a = IntegerNullVector(orthogonal);
    CFID_DEMAND(a.has_value());
    if (DotSign(*a, *generators[basis[i]]) > 0) a = Negated(*a);
    rays.push_back(Ray{std::move(*a), std::move(zeros)});
  }

  // Each further generator cuts the polar by its half-space.
  std::vector<int> signs;
  for (std::size_t k = 0; k < count; ++k) {
    if (std::find(basis.begin(), basis.end(), k) != basis.end()) continue;
    signs.resize(rays.size());
    bool cuts = false;
    for (std::size_t r = 0; r < rays.size(); ++r) {
      signs[r] = DotSign(rays[r].a, *generators[k]);
      cuts = cuts || signs[r] > 0;
    }
    std::vector<Ray> next;
    for (std::size_t r = 0; r < rays.size(); ++r) {
      if (signs[r] < 0) next.push_back(rays[r]);
      if (signs[r] == 0) {
        next.push_back(rays[r]);
        next.back().zeros.Insert(k);
      }
    }
    if (cuts) {
      for (std::size_t p = 0; p < rays.size(); ++p) {
        if (signs[p] <= 0) continue;
        for (std::size_t n = 0; n < rays.size(); ++n) {
          if (signs[n] >= 0) continue;
          IndexSet common = rays[p].zeros.Intersection(rays[n].zeros);
          // Adjacent rays share dimension - 2 independent tight generators, so at least that many.
          if (common.Count() + 2 < static_cast<int>(dimension)) continue;
          bool adjacent = true;
          for (std::size_t q = 0; q < rays.size() && adjacent; ++q) {
            adjacent = q == p || q == n || !common.IsSubsetOf(rays[q].zeros);
          }
          if (!adjacent) continue;
          common.Insert(k);
          next.push_back(Ray{Combination(rays[p].a, rays[n].a, *generators[k]), std::move(common)});
        }
      }
    }
    rays = std::move(next);
  }

  // The polar is full-dimensional in the subspace exactly when the cone is pointed; only then
  // are its extreme rays the cone's facets.
  std::vector<const IntegerVector6*> span = equalities;
  for (const Ray& ray : rays) span.push_back(&ray.a);
  if (rays.empty() || IntegerRank(span) != 6) return std::nullopt;
  std::vector<std::vector<int>> facets;
  for (const Ray& ray : rays) {
    std::vector<int> tight;
    for (std::size_t k = 0; k < count; ++k) {
      if (ray.zeros.Contains(k)) tight.push_back(static_cast<int>(k));
    }
    facets.push_back(std::move(tight));
  }
  return facets;
}

}  // namespace cfid::internal
