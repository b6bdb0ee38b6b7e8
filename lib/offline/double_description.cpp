#include "cfid/offline/double_description.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include "cfid/common/error.hpp"
#include "offline/cdd_adapter.hpp"
#include "offline/cone_hull.hpp"
#include "offline/exact_face_form.hpp"
#include "offline/exact_predicates.hpp"
#include "offline/integer_double_description.hpp"

namespace cfid {
namespace internal {

mpq_class Dot(const RationalVector6& a, const RationalVector6& b) {
  mpq_class sum = 0;
  for (int i = 0; i < 6; ++i) sum += a[i] * b[i];
  return sum;
}

// Scales v by a positive rational so that it becomes a primitive integer vector: the same ray,
// with the smallest numbers cddlib can work on.
void MakePrimitive(RationalVector6& v) {
  mpz_class denominators = 1;
  for (const mpq_class& x : v) mpz_lcm(denominators.get_mpz_t(), denominators.get_mpz_t(), x.get_den_mpz_t());
  mpz_class numerators = 0;
  for (mpq_class& x : v) {
    x *= denominators;
    mpz_gcd(numerators.get_mpz_t(), numerators.get_mpz_t(), x.get_num_mpz_t());
  }
  if (numerators == 0) return;
  for (mpq_class& x : v) x /= numerators;
}

// Generators [d ; r x d] in exact arithmetic from the exact r and the (dyadic) pyramid edges d.
// Forming r x d in double and converting afterwards would lose the rank of the cone.
std::vector<RationalVector6> ExactGenerators(const ContactFormation& formation) {
  std::vector<RationalVector6> generators;
  generators.reserve(formation.generator_count());
  for (const Contact& contact : formation.contacts()) {
    const mpq_class r[3] = {mpq_class(contact.point.x()), mpq_class(contact.point.y()),
                            mpq_class(contact.point.z())};
    const Eigen::Matrix3Xd edges = FrictionPyramidEdges(contact);
    for (Eigen::Index k = 0; k < edges.cols(); ++k) {
      const mpq_class d[3] = {mpq_class(edges(0, k)), mpq_class(edges(1, k)),
                              mpq_class(edges(2, k))};
      RationalVector6 h = {d[0], d[1], d[2], r[1] * d[2] - r[2] * d[1],
                           r[2] * d[0] - r[0] * d[2], r[0] * d[1] - r[1] * d[0]};
      MakePrimitive(h);
      generators.push_back(std::move(h));
    }
  }
  return generators;
}

// A basis of { y : v . y = 0 for every v in `vectors` }, by reduction to row echelon form in
// exact arithmetic: one basis vector per free column.
std::vector<RationalVector6> NullSpace(std::vector<RationalVector6> vectors) {
  std::vector<int> pivot_columns;
  std::size_t rank = 0;
  for (int column = 0; column < 6 && rank < vectors.size(); ++column) {
    std::size_t pivot = rank;
    while (pivot < vectors.size() && sgn(vectors[pivot][column]) == 0) ++pivot;
    if (pivot == vectors.size()) continue;
    std::swap(vectors[rank], vectors[pivot]);
    const mpq_class lead = vectors[rank][column];
    for (int j = column; j < 6; ++j) vectors[rank][j] /= lead;
    for (std::size_t i = 0; i < vectors.size(); ++i) {
      if (i == rank || sgn(vectors[i][column]) == 0) continue;
      const mpq_class factor = vectors[i][column];
      for (int j = column; j < 6; ++j) vectors[i][j] -= factor * vectors[rank][j];
    }
    pivot_columns.push_back(column);
    ++rank;
  }
  std::vector<RationalVector6> basis;
  for (int free = 0; free < 6; ++free) {
    if (std::find(pivot_columns.begin(), pivot_columns.end(), free) != pivot_columns.end()) continue;
    RationalVector6 y;
    for (mpq_class& x : y) x = 0;
    y[free] = 1;
    for (std::size_t i = 0; i < pivot_columns.size(); ++i) y[pivot_columns[i]] = -vectors[i][free];
    basis.push_back(std::move(y));
  }
  return basis;
}

}  // namespace internal

namespace {

using internal::Dot;
using internal::DotSign;
using internal::ExactDot;
using internal::ExactDominantGenerators;
using internal::ExactGenerators;
using internal::IntegerNullVector;
using internal::IntegerRank;
using internal::IntegerVector6;
using internal::MakePrimitive;
using internal::NullSpace;
using internal::PrimitiveInteger;
using internal::RationalFaceRows;
using internal::RationalVector6;

// Tolerance of the floating path's check, on unit rows and unit generators: far above the rounding
// of the floating rows on the generators they hold (about 1e-15), far below real geometry.
constexpr double kFloatingTolerance = 1e-7;

[[noreturn]] void FailExactCheck(const std::string& formation, const std::string& what) {
  throw InternalError("exact face form of '" + formation + "' failed its check: " + what);
}

std::vector<IntegerVector6> PrimitiveIntegers(const std::vector<RationalVector6>& vectors) {
  std::vector<IntegerVector6> out;
  out.reserve(vectors.size());
  for (const RationalVector6& v : vectors) out.push_back(PrimitiveInteger(v));
  return out;
}

std::vector<const IntegerVector6*> Pointers(const std::vector<IntegerVector6>& vectors) {
  std::vector<const IntegerVector6*> out;
  out.reserve(vectors.size());
  for (const IntegerVector6& v : vectors) out.push_back(&v);
  return out;
}

// Fraction-free (IntegerRank), where rational elimination pays a gcd per operation.
int ExactRank(const std::vector<RationalVector6>& vectors) {
  const std::vector<IntegerVector6> integers = PrimitiveIntegers(vectors);
  return IntegerRank(Pointers(integers));
}

// Every sign and rank here is exact; the rows and generators are taken as primitive integer
// vectors (the same rays and hyperplanes), so the filtered DotSign and fraction-free IntegerRank
// decide them, rational arithmetic being needed nowhere.
void VerifyExact(const std::string& name, const std::vector<RationalVector6>& generator_rows,
                 const RationalFaceRows& face) {
  const std::vector<IntegerVector6> generators = PrimitiveIntegers(generator_rows);
  const std::vector<IntegerVector6> equalities = PrimitiveIntegers(face.equalities);
  const int dimension = 6 - static_cast<int>(equalities.size());
  if (IntegerRank(Pointers(equalities)) != static_cast<int>(equalities.size())) {
    FailExactCheck(name, "dependent equalities");
  }
  if (IntegerRank(Pointers(generators)) != dimension) FailExactCheck(name, "dimension differs from rank(H)");
  for (const IntegerVector6& e : equalities) {
    for (const IntegerVector6& h : generators) {
      if (DotSign(e, h) != 0) FailExactCheck(name, "a generator violates an equality");
    }
  }
  std::set<std::vector<bool>> tight_sets;
  for (const RationalVector6& row : face.inequalities) {
    const IntegerVector6 a = PrimitiveInteger(row);
    std::vector<const IntegerVector6*> tight;
    std::vector<bool> signature(generators.size());
    for (std::size_t k = 0; k < generators.size(); ++k) {
      const int sign = DotSign(a, generators[k]);
      if (sign > 0) FailExactCheck(name, "a generator violates an inequality");
      if (sign == 0) {
        tight.push_back(&generators[k]);
        signature[k] = true;
      }
    }
    if (IntegerRank(tight) != dimension - 1) FailExactCheck(name, "an inequality is not a facet");
    if (!tight_sets.insert(std::move(signature)).second) FailExactCheck(name, "a repeated facet");
  }
}

// Makes the face form canonical: equalities mutually orthogonal (Gram-Schmidt), and every
// inequality orthogonal to them (its part along the equalities is zero on the cone, so removing
// it changes nothing inside the linear hull). Then |E w| is the distance from w to the linear hull
// once rows are unit, and A w is not polluted by it.
void Orthogonalise(RationalFaceRows& face) {
  auto remove_part_along = [](RationalVector6& v, const RationalVector6& q, const mpq_class& qq) {
    const mpq_class factor = Dot(v, q) / qq;
    for (int j = 0; j < 6; ++j) v[j] -= factor * q[j];
  };
  std::vector<mpq_class> squared_norms;
  for (std::size_t i = 0; i < face.equalities.size(); ++i) {
    for (std::size_t p = 0; p < i; ++p) {
      remove_part_along(face.equalities[i], face.equalities[p], squared_norms[p]);
    }
    squared_norms.push_back(Dot(face.equalities[i], face.equalities[i]));
    CFID_DEMAND(sgn(squared_norms.back()) > 0);
  }
  for (RationalVector6& a : face.inequalities) {
    for (std::size_t p = 0; p < face.equalities.size(); ++p) {
      remove_part_along(a, face.equalities[p], squared_norms[p]);
    }
  }
}

// mpq_get_d(x / largest), x / largest truncated toward zero to a double, without the two gcds
// that forming the canonical quotient costs: the integer quotient of |x| 2^s / largest for an s
// that gives it at least 54 bits has the same leading 53 bits, which mpz_get_d truncates to.
// @pre largest > 0, |x| <= largest
double TruncatedRatio(const mpq_class& x, const mpq_class& largest) {
  if (sgn(x) == 0) return 0.0;
  mpz_class numerator = abs(x.get_num()) * largest.get_den();
  const mpz_class denominator = x.get_den() * largest.get_num();
  const auto numerator_bits = static_cast<long>(mpz_sizeinbase(numerator.get_mpz_t(), 2));
  const auto denominator_bits = static_cast<long>(mpz_sizeinbase(denominator.get_mpz_t(), 2));
  // The quotient is at least 2^(numerator_bits - 1 - denominator_bits). Scaling back is exact for
  // a normal double; an entry 300 orders of magnitude below its row's largest is left to mpq.
  if (denominator_bits - numerator_bits > 1000) return mpq_class(x / largest).get_d();
  const long shift = denominator_bits - numerator_bits + 54;
  numerator <<= static_cast<mp_bitcnt_t>(shift);
  mpz_tdiv_q(numerator.get_mpz_t(), numerator.get_mpz_t(), denominator.get_mpz_t());
  const double magnitude = std::ldexp(numerator.get_d(), static_cast<int>(-shift));
  return sgn(x) < 0 ? -magnitude : magnitude;
}

RowMatrix ToUnitRows(const std::vector<RationalVector6>& rows) {
  RowMatrix out(static_cast<Eigen::Index>(rows.size()), 6);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    // Divide by the largest entry in exact arithmetic first, so no entry over- or underflows.
    mpq_class largest = 0;
    for (const mpq_class& x : rows[i]) largest = std::max(largest, mpq_class(abs(x)));
    for (int j = 0; j < 6; ++j) out(i, j) = TruncatedRatio(rows[i][j], largest);
    out.row(i).normalize();
  }
  return out;
}

// The number of singular values of `columns` above kFloatingTolerance times the largest, from
// the eigenvalues of the 6 x 6 Gram matrix (their squares, good to about 1e-16 of the largest
// square, a hundredth of the threshold's), where an SVD of the columns costs several times more.
int NumericalRank(const Eigen::MatrixXd& columns) {
  if (columns.cols() == 0) return 0;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(columns * columns.transpose(), Eigen::EigenvaluesOnly);
  const Eigen::VectorXd squares = eigen.eigenvalues();
  return static_cast<int>((squares.array() > kFloatingTolerance * kFloatingTolerance * squares.maxCoeff()).count());
}

[[noreturn]] void FailFloatingCheck(const std::string& formation, const std::string& what) {
  throw Error("floating-point face form of '" + formation + "' failed its check (" + what +
              "); compile it in exact arithmetic");
}

void VerifyFloating(const std::string& name, const GeneratorMatrix& unit_generators,
                    const RowMatrix& A, const RowMatrix& E) {
  const int dimension = 6 - static_cast<int>(E.rows());
  if (NumericalRank(E.transpose()) != E.rows()) FailFloatingCheck(name, "dependent equalities");
  if (NumericalRank(unit_generators) != dimension) {
    FailFloatingCheck(name, "dimension differs from rank(H)");
  }
  if (E.rows() > 0 && (E * unit_generators).cwiseAbs().maxCoeff() > kFloatingTolerance) {
    FailFloatingCheck(name, "a generator violates an equality");
  }
  const Eigen::MatrixXd products = A * unit_generators;
  for (Eigen::Index i = 0; i < A.rows(); ++i) {
    std::vector<Eigen::Index> tight;
    for (Eigen::Index k = 0; k < unit_generators.cols(); ++k) {
      if (products(i, k) > kFloatingTolerance) {
        FailFloatingCheck(name, "a generator violates an inequality");
      }
      if (products(i, k) >= -kFloatingTolerance) tight.push_back(k);
    }
    if (NumericalRank(unit_generators(Eigen::all, tight)) != dimension - 1) {
      FailFloatingCheck(name, "an inequality is not a facet");
    }
  }
}

// The ridges (as sorted generator indices) of a facet tight on the generators `tight`, when the
// facet is a direct sum of faces of the contacts' pyramids; nullopt otherwise. A face of one
// m-sided pyramid is {0}, one edge, two adjacent edges or the whole pyramid (of dimension 0 to
// 3); the facets of a direct sum replace one summand by one of its own facets.
// `first[j]` is the index of contact j's first generator, `first.back()` their number.
// The dimensions counted are upper bounds of the true ones only if a whole group spans 3
// dimensions, a cone over a convex polygon with its edges in cyclic order: a pyramid does, a
// dominant-contact cone's group (n + kappa g for rounded edges g, not quite coplanar) may span
// 4, and `polygonal[j]` says whether group j does (then the count equal to rank - 1 proves the
// direct sum). Other groups are never taken whole.
std::optional<std::vector<std::vector<int>>> FacetRidges(const std::vector<int>& tight,
                                                         const std::vector<int>& first,
                                                         const std::vector<bool>& polygonal, int rank) {
  std::vector<std::vector<int>> ridges;
  int dimension = 0;
  for (std::size_t j = 0; j + 1 < first.size(); ++j) {
    const int begin = first[j];
    const int m = first[j + 1] - begin;
    std::vector<int> mine;  // contact j's edges in the facet, local indices
    for (const int t : tight) {
      if (t >= begin && t < begin + m) mine.push_back(t - begin);
    }
    std::vector<std::vector<int>> facets_of_mine;
    if (mine.empty()) {
      continue;
    } else if (mine.size() == 1) {
      dimension += 1;
      facets_of_mine = {{}};
    } else if (mine.size() == 2 && m >= 3 &&
               (mine[1] == mine[0] + 1 || (mine[0] == 0 && mine[1] == m - 1))) {
      dimension += 2;
      facets_of_mine = {{mine[0]}, {mine[1]}};
    } else if (static_cast<int>(mine.size()) == m && m >= 3 && polygonal[j]) {
      dimension += 3;
      for (int k = 0; k < m; ++k) facets_of_mine.push_back({k, (k + 1) % m});
    } else {
      return std::nullopt;
    }
    for (const std::vector<int>& facet : facets_of_mine) {
      std::vector<int> ridge;
      for (const int t : tight) {
        if (t < begin || t >= begin + m) ridge.push_back(t);
      }
      for (const int k : facet) ridge.push_back(begin + k);
      std::sort(ridge.begin(), ridge.end());
      ridges.push_back(std::move(ridge));
    }
  }
  if (dimension != rank - 1) return std::nullopt;  // not a direct sum
  return ridges;
}

// The first generator of each contact in a cone's generator list (MakeSpanForm's order, which
// ExactGenerators and ExactDominantGenerators keep), then their number.
std::vector<int> ContactStarts(const ContactFormation& formation) {
  std::vector<int> first = {0};
  for (const Contact& c : formation.contacts()) {
    first.push_back(first.back() + PyramidEdgeCount(c));
  }
  return first;
}

// Facets of a pointed cone of rank >= 3, each certified exactly, with the count of certified
// facets that hold each of their ridges. A facet is certified when every generator satisfies it
// exactly and the generators tight on it span rank - 1 dimensions; its ridges come from the
// pyramids' face structure (FacetRidges) or a small exact conversion (RidgesByDoubleDescription).
//
// Completeness: each ridge of a pointed cone lies in exactly two facets, and the facet-ridge
// graph of a pointed cone of dimension >= 3 is connected. So a non-empty set of distinct facets
// in which every ridge of every member is held by exactly two members is closed under adjacency,
// hence all facets. Complete() gets there by gift wrapping (the exact neighbour across each
// ridge held once), so the floating facets only need to seed it: one that does not certify (a
// sliver facet merged with its neighbours, the generators tight on it of full rank) is dropped,
// and its exact facets are found from the certified ones around it. It borrows its inputs: it
// lives inside one CertifiedFloatingFaceRows call.
class FacetCertificate {
 public:
  enum class Outcome { kAdded, kSkipped, kFailed };

  FacetCertificate(const std::vector<RationalVector6>& generators, const std::vector<int>& first,
                   const std::vector<RationalVector6>& equalities, int rank)
      : generators_(generators),
        first_(first),
        rank_(rank),
        equalities_(equalities),
        integer_generators_(PrimitiveIntegers(generators)),
        integer_equalities_(PrimitiveIntegers(equalities)) {
    for (std::size_t j = 0; j + 1 < first.size(); ++j) {
      std::vector<const IntegerVector6*> group;
      for (int k = first[j]; k < first[j + 1]; ++k) group.push_back(&integer_generators_[k]);
      polygonal_.push_back(IntegerRank(group) == 3);
    }
  }

  // The facet whose hyperplane holds the generators `through` (tight on a floating facet):
  // skipped when they do not determine one hyperplane or it is not a facet.
  Outcome AddThrough(const std::vector<int>& through) {
    std::vector<const IntegerVector6*> constraints = Pointers(integer_equalities_);
    for (const int k : through) constraints.push_back(&integer_generators_[k]);
    std::optional<IntegerVector6> normal = IntegerNullVector(constraints);
    if (!normal.has_value()) return Outcome::kSkipped;
    return Add(*normal);
  }

  // Gift wrapping across every ridge held by one facet; true when every ridge ends up held by
  // exactly two, which proves the facets complete.
  bool Complete() {
    std::vector<std::vector<int>> pending;
    for (const auto& [ridge, holders] : ridges_) {
      if (holders.count == 1) pending.push_back(ridge);
    }
    while (!pending.empty()) {
      const std::vector<int> ridge = std::move(pending.back());
      pending.pop_back();
      const Holders holders = ridges_.at(ridge);
      if (holders.count != 1) continue;
      // The facet turned about the ridge, away from its own generators, is its neighbour; one
      // that is not new (kSkipped) means the ridges were not what they seemed.
      const std::optional<IntegerVector6> neighbour = Turn(facets_[holders.facet].normal, ridge);
      if (!neighbour.has_value() || Add(*neighbour) != Outcome::kAdded) return false;
      if (ridges_.at(ridge).count != 2) return false;
      for (const std::vector<int>& r : facets_.back().ridges) {
        if (ridges_.at(r).count == 1) pending.push_back(r);
      }
    }
    return std::all_of(ridges_.begin(), ridges_.end(),
                       [](const auto& entry) { return entry.second.count == 2; });
  }

  // A facet found without a floating conversion: a hyperplane on which every generator is
  // negative (a combination of the generators, so inside the linear hull, from a perceptron in
  // floating point, checked exactly), turned about its tight generators until they span a facet
  // (each turn adds a generator outside their span, so at most rank - 1 turns). nullopt when the
  // perceptron finds none: for a pointed cone it stops after about 1 / margin^2 steps, and the
  // cap of 100 steps per generator gives up on cones that are not pointed, or nearly not.
  // `unit` holds the generators scaled to unit norm, `inverse_norms` the scales.
  std::optional<IntegerVector6> FirstFacet(const GeneratorMatrix& unit, const std::vector<double>& inverse_norms) const {
    const std::size_t n = integer_generators_.size();
    std::vector<long> weights(n, 1);
    Eigen::Matrix<double, 6, 1> w = -unit.rowwise().sum();
    bool separated = false;
    for (std::size_t step = 0; step < 100 * n && !separated; ++step) {
      Eigen::Index worst = 0;
      const double largest = (w.transpose() * unit).maxCoeff(&worst);
      separated = largest < -1e-9 * w.norm();  // a margin the exact check below will not undo
      if (!separated) {
        w -= unit.col(worst);
        ++weights[worst];
      }
    }
    if (!separated) return std::nullopt;
    RationalVector6 start;
    for (mpq_class& x : start) x = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const mpq_class scale = -weights[k] * mpq_class(inverse_norms[k]);
      for (int i = 0; i < 6; ++i) start[i] += scale * generators_[k][i];
    }
    IntegerVector6 a = PrimitiveInteger(std::move(start));
    for (int turns = 0;; ++turns) {
      const std::optional<std::vector<int>> tight = TightOn(a);
      if (!tight.has_value()) return std::nullopt;
      if (SpansFacet(*tight)) return a;
      if (turns == rank_ - 1) return std::nullopt;
      std::optional<IntegerVector6> turned = Turn(a, *tight);
      if (!turned.has_value()) return std::nullopt;
      a = std::move(*turned);
    }
  }

  // `normal` (of either sign) as a facet: added when every generator satisfies it (oriented
  // outward) and those tight on it span rank - 1 dimensions, skipped when not or when it is
  // already certified; kFailed only when its ridges cannot be listed (its cone is not pointed),
  // which no face form by this route can get past.
  Outcome Add(const IntegerVector6& normal) {
    int orientation = 0;
    for (std::size_t k = 0; k < integer_generators_.size() && orientation == 0; ++k) {
      orientation = -DotSign(normal, integer_generators_[k]);
    }
    if (orientation == 0) return Outcome::kSkipped;
    RationalVector6 outward;
    for (int i = 0; i < 6; ++i) outward[i] = orientation * normal.exact()[i];
    IntegerVector6 a(outward);
    std::optional<std::vector<int>> tight = TightOn(a);
    if (!tight.has_value()) return Outcome::kSkipped;
    if (tight_sets_.count(*tight) > 0) return Outcome::kSkipped;  // already certified
    if (!SpansFacet(*tight)) return Outcome::kSkipped;
    std::optional<std::vector<std::vector<int>>> ridges = FacetRidges(*tight, first_, polygonal_, rank_);
    if (!ridges.has_value()) ridges = RidgesByDoubleDescription(a, *tight);
    if (!ridges.has_value()) return Outcome::kFailed;
    // A ridge listed twice would pass for one held by two facets.
    std::sort(ridges->begin(), ridges->end());
    if (std::adjacent_find(ridges->begin(), ridges->end()) != ridges->end()) return Outcome::kFailed;
    tight_sets_.insert(*tight);
    for (const std::vector<int>& ridge : *ridges) {
      Holders& holders = ridges_[ridge];
      if (holders.count++ == 0) holders.facet = static_cast<int>(facets_.size());
    }
    facets_.push_back(Facet{std::move(a), std::move(*tight), std::move(*ridges)});
    return Outcome::kAdded;
  }

  // The generators tight on the outward hyperplane `a` (sorted), or nullopt when one lies
  // outside it.
  [[nodiscard]] std::optional<std::vector<int>> TightOn(const IntegerVector6& a) const {
    std::vector<int> tight;
    for (std::size_t k = 0; k < integer_generators_.size(); ++k) {
      const int sign = DotSign(a, integer_generators_[k]);
      if (sign > 0) return std::nullopt;
      if (sign == 0) tight.push_back(static_cast<int>(k));
    }
    return tight;
  }

  // Whether the generators `tight` span rank - 1 dimensions (a facet's).
  [[nodiscard]] bool SpansFacet(const std::vector<int>& tight) const {
    std::vector<const IntegerVector6*> vectors;
    vectors.reserve(tight.size());
    for (const int k : tight) vectors.push_back(&integer_generators_[k]);
    return IntegerRank(vectors) == rank_ - 1;
  }

  // The ridges of the facet `a` tight on `tight`, in general: the facets of the facet's own cone
  // (of its tight generators, in the cone's linear hull and on a's hyperplane) by an exact
  // double description; nullopt if that cone is not pointed (its facet hyperplanes and hull
  // then meet in more than the origin).
  [[nodiscard]] std::optional<std::vector<std::vector<int>>> RidgesByDoubleDescription(
      const IntegerVector6& a, const std::vector<int>& tight) const {
    std::vector<const IntegerVector6*> facet_generators;
    facet_generators.reserve(tight.size());
    for (const int k : tight) facet_generators.push_back(&integer_generators_[k]);
    std::vector<const IntegerVector6*> hyperplanes = Pointers(integer_equalities_);
    hyperplanes.push_back(&a);
    std::optional<std::vector<std::vector<int>>> ridges = IntegerConeFacets(facet_generators, hyperplanes);
    if (!ridges.has_value()) return std::nullopt;
    for (std::vector<int>& ridge : *ridges) {
      for (int& k : ridge) k = tight[k];
    }
    return ridges;
  }

  [[nodiscard]] bool empty() const { return facets_.empty(); }

  // The certified facets' rows, outward (a . h <= 0), in the order they were found.
  [[nodiscard]] std::vector<RationalVector6> Rows() const {
    std::vector<RationalVector6> rows;
    rows.reserve(facets_.size());
    for (const Facet& f : facets_) {
      RationalVector6 a;
      for (int i = 0; i < 6; ++i) a[i] = f.normal.exact()[i];
      rows.push_back(std::move(a));
    }
    return rows;
  }

 private:
  struct Facet {
    IntegerVector6 normal;           // outward
    std::vector<int> tight;          // sorted
    std::vector<std::vector<int>> ridges;
  };
  struct Holders {
    int count = 0;
    int facet = 0;  // the first facet holding the ridge
  };

  // The hyperplane `a` (valid, a . g <= 0 for every generator) turned about the generators
  // `fixed` (tight on it) until it meets another generator, exactly: valid again, and tight on
  // `fixed` and on at least one generator outside their span. The normals of the hyperplanes
  // through `fixed` (inside the linear hull) that matter here form the plane spanned by a and
  // some c; in the coordinates (a . g, c . g) the generators not tight on a lie in the open half
  // plane x < 0, and the result holds the most counter-clockwise of them. When generators off
  // `fixed` are tight on a (a facet's, turned about one of its ridges), c is oriented so that
  // they have c . g > 0: the turn leaves them, and the result is the neighbouring facet.
  std::optional<IntegerVector6> Turn(const IntegerVector6& a, const std::vector<int>& fixed) const {
    std::vector<RationalVector6> constraints = equalities_;
    for (const int k : fixed) constraints.push_back(generators_[k]);
    const std::vector<RationalVector6> plane = NullSpace(std::move(constraints));
    std::optional<IntegerVector6> c;
    for (const RationalVector6& v : plane) {
      IntegerVector6 candidate = PrimitiveInteger(v);
      if (IntegerRank({&a, &candidate}) == 2) {
        c = std::move(candidate);
        break;
      }
    }
    if (!c.has_value()) return std::nullopt;
    std::vector<int> a_signs(integer_generators_.size());
    int c_sign = 0;
    for (std::size_t k = 0; k < integer_generators_.size(); ++k) {
      a_signs[k] = DotSign(a, integer_generators_[k]);
      if (a_signs[k] != 0 || std::binary_search(fixed.begin(), fixed.end(), static_cast<int>(k))) continue;
      const int sign = DotSign(*c, integer_generators_[k]);
      if (sign == 0 || (c_sign != 0 && sign != c_sign)) return std::nullopt;  // `fixed` is no face of a's
      c_sign = sign;
    }
    if (c_sign == 0) c_sign = 1;
    std::optional<std::pair<mpz_class, mpz_class>> extreme;
    for (std::size_t k = 0; k < integer_generators_.size(); ++k) {
      if (a_signs[k] == 0) continue;
      mpz_class x = ExactDot(a, integer_generators_[k]);
      mpz_class y = c_sign * ExactDot(*c, integer_generators_[k]);
      if (!extreme.has_value() || sgn(extreme->first * y - extreme->second * x) > 0) {
        extreme.emplace(std::move(x), std::move(y));
      }
    }
    if (!extreme.has_value()) return std::nullopt;
    // b = -y* a + x* c (in the oriented c): b . g is the cross product of the extreme (x*, y*)
    // with g's (x, y), zero on the extreme and negative on every other generator.
    const mpz_class alpha = -extreme->second;
    const mpz_class beta = c_sign * extreme->first;
    RationalVector6 b;
    for (int i = 0; i < 6; ++i) b[i] = alpha * a.exact()[i] + beta * c->exact()[i];
    return PrimitiveInteger(std::move(b));
  }

  const std::vector<RationalVector6>& generators_;
  const std::vector<int>& first_;
  const int rank_;
  const std::vector<RationalVector6>& equalities_;
  const std::vector<IntegerVector6> integer_generators_;
  const std::vector<IntegerVector6> integer_equalities_;
  std::vector<bool> polygonal_;  // per contact: its generators span 3 dimensions (FacetRidges)
  std::vector<Facet> facets_;
  std::set<std::vector<int>> tight_sets_;
  std::map<std::vector<int>, Holders> ridges_;
};

// The exact face form of the cone of `generators` (contacts starting at `first`) from a
// floating-point conversion and an exact certificate (SPEC §5: exact answers near floating
// speed), or nullopt when the certificate does not apply or fails; then the exact double
// description runs instead. The floating facets only seed the FacetCertificate: the rows are the
// exact facets it certifies and completes.
std::optional<RationalFaceRows> CertifiedFloatingFaceRows(const std::vector<RationalVector6>& generators,
                                                          const std::vector<int>& first) {
  RationalFaceRows face;
  face.equalities = NullSpace(generators);
  const int rank = 6 - static_cast<int>(face.equalities.size());
  if (rank < 3) return std::nullopt;

  GeneratorMatrix unit(6, static_cast<Eigen::Index>(generators.size()));
  std::vector<double> inverse_norms(generators.size());
  for (std::size_t k = 0; k < generators.size(); ++k) {
    for (int i = 0; i < 6; ++i) unit(i, k) = generators[k][i].get_d();
    inverse_norms[k] = 1 / unit.col(static_cast<Eigen::Index>(k)).norm();
    unit.col(static_cast<Eigen::Index>(k)) *= inverse_norms[k];
  }
  RowMatrix A;
  RowMatrix E;
  try {
    internal::FloatingConeFacets(unit, kFloatingTolerance, A, E);
  } catch (const Error&) {
    A.resize(0, 6);  // no seeds: the certificate starts from a facet of its own
  }
  FacetCertificate certificate(generators, first, face.equalities, rank);
  // Floating facets of another dimension than the exact hull's are not near facets of the cone.
  if (E.rows() == 6 - rank) {
    for (Eigen::Index f = 0; f < A.rows(); ++f) {
      std::vector<int> tight;
      for (Eigen::Index k = 0; k < unit.cols(); ++k) {
        if (std::abs(A.row(f).dot(unit.col(k))) <= kFloatingTolerance) {
          tight.push_back(static_cast<int>(k));
        }
      }
      if (certificate.AddThrough(tight) == FacetCertificate::Outcome::kFailed) return std::nullopt;
    }
  }
  if (certificate.empty()) {
    const std::optional<IntegerVector6> facet = certificate.FirstFacet(unit, inverse_norms);
    if (!facet.has_value() || certificate.Add(*facet) != FacetCertificate::Outcome::kAdded) return std::nullopt;
  }
  if (!certificate.Complete()) return std::nullopt;
  face.inequalities = certificate.Rows();
  return face;
}

// Below this share of the largest singular value of a cone's unit generators (moments taken
// about the contacts' centroid), a direction is rounding, not geometry: the generators of
// contacts that are collinear or coplanar in the user's geometry, formed from coordinates
// rounded to doubles, leave that subspace by about 1e-16 of the contacts' spread, and a sliver
// thinner than about 1e-12 has double rows that agree with one another (up to sign) in all
// their digits but the last few: a slab, not the cone.
constexpr double kRoundingThickness = 1e-12;

// The directions in which the cone of `formation`'s exact `generators` (of exact rank `rank`) is
// thin by rounding only, when there are any (fewer singular values above kRoundingThickness
// than `rank`): the normals of the subspace its generators span to that precision.
//
// The singular values are those of the unit generators with their moments about c, the
// contacts' centroid, `[f ; m - c x f] = T g`: about the origin, contacts far from it (1e6 away
// and 1 apart) have moments that swamp their forces and real directions that look as thin as
// rounding. T is exact and invertible, so ranks are unchanged, and a subspace's normal v in that
// frame is `T^T v` in this one; the rows are scaled by their largest entry exactly before they
// are rounded (ToUnitRows), so large integer generators cannot overflow.
std::vector<RationalVector6> RoundingDirections(const ContactFormation& formation,
                                                const std::vector<RationalVector6>& generators, int rank) {
  Vector3 centroid = Vector3::Zero();
  for (const Contact& contact : formation.contacts()) centroid += contact.point;
  centroid /= static_cast<double>(formation.contacts().size());
  const std::array<mpq_class, 3> c = {mpq_class(centroid.x()), mpq_class(centroid.y()), mpq_class(centroid.z())};
  // (c x u) for the force part u of a vector.
  const auto cross = [&c](const RationalVector6& v, int offset) {
    return std::array<mpq_class, 3>{c[1] * v[offset + 2] - c[2] * v[offset + 1], c[2] * v[offset] - c[0] * v[offset + 2],
                                    c[0] * v[offset + 1] - c[1] * v[offset]};
  };
  std::vector<RationalVector6> about_centroid = generators;
  for (RationalVector6& g : about_centroid) {
    const std::array<mpq_class, 3> moment = cross(g, 0);
    for (int i = 0; i < 3; ++i) g[3 + i] -= moment[i];
  }
  const Eigen::MatrixXd unit = ToUnitRows(about_centroid).transpose();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(unit, Eigen::ComputeFullU);
  const Eigen::VectorXd& sigma = svd.singularValues();
  std::vector<RationalVector6> directions;
  if (svd.info() != Eigen::Success || !(sigma[0] > 0)) return directions;
  int numerical_rank = 0;
  while (numerical_rank < sigma.size() && sigma[numerical_rank] > kRoundingThickness * sigma[0]) ++numerical_rank;
  if (numerical_rank >= rank) return directions;
  for (int j = numerical_rank; j < 6; ++j) {
    RationalVector6 v;
    for (int i = 0; i < 6; ++i) v[i] = svd.matrixU()(i, j);
    const std::array<mpq_class, 3> moment = cross(v, 3);  // T^T v = [v_f + c x v_m ; v_m]
    for (int i = 0; i < 3; ++i) v[i] += moment[i];
    directions.push_back(std::move(v));
  }
  return directions;
}

// `generators` moved exactly onto the orthogonal complement of `directions` (each then made
// primitive): a linear map, so each contact's group keeps its exact linear dependencies and the
// certificate its pyramid structure.
std::vector<RationalVector6> Flatten(std::vector<RationalVector6> generators, std::vector<RationalVector6> directions) {
  RationalFaceRows parts{std::move(generators), std::move(directions)};
  Orthogonalise(parts);  // removes each generator's part along the directions, as from a row
  for (RationalVector6& g : parts.inequalities) MakePrimitive(g);
  return std::move(parts.inequalities);
}

// The exact, canonical face form of the cone of `generators`: certified, or by the exact double
// description where the certificate fails.
RationalFaceRows CertifiedOrExactRows(const std::string& name, const std::vector<RationalVector6>& generators,
                                      const std::vector<int>& first) {
  std::optional<RationalFaceRows> face = CertifiedFloatingFaceRows(generators, first);
  if (!face.has_value()) {
    face = internal::ExactDoubleDescription(generators);
    VerifyExact(name, generators, *face);
  }
  Orthogonalise(*face);
  return std::move(*face);
}

// The floating-point face form of the cone of `generators`, checked (VerifyFloating). It is
// canonical as Orthogonalise makes the exact one: FloatingConeFacets gives orthonormal
// equalities and unit rows within the linear hull.
FaceForm FloatingFaceForm(const std::string& name, const GeneratorMatrix& generators) {
  // The check's tolerance is absolute, so the generators are scaled to unit norm first.
  const GeneratorMatrix unit_generators = generators.colwise().normalized();
  RowMatrix A;
  RowMatrix E;
  internal::FloatingConeFacets(unit_generators, kFloatingTolerance, A, E);
  VerifyFloating(name, unit_generators, A, E);
  return FaceForm(std::move(A), std::move(E));
}

}  // namespace

namespace internal {

std::vector<RationalVector6> ExactDominantGenerators(const ContactFormation& formation,
                                                     std::size_t dominant, double share) {
  auto exact = [](const Vector3& v) {
    return std::array<mpq_class, 3>{mpq_class(v.x()), mpq_class(v.y()), mpq_class(v.z())};
  };
  auto wrench = [](const std::array<mpq_class, 3>& d, const std::array<mpq_class, 3>& r) {
    return RationalVector6{d[0], d[1], d[2], r[1] * d[2] - r[2] * d[1], r[2] * d[0] - r[0] * d[2],
                           r[0] * d[1] - r[1] * d[0]};
  };
  const Contact& c = formation.contacts()[dominant];
  const RationalVector6 normal = wrench(exact(PyramidNormal(c)), exact(c.point));
  const mpq_class kappa(share);
  std::vector<RationalVector6> generators;
  for (std::size_t j = 0; j < formation.contacts().size(); ++j) {
    const Contact& contact = formation.contacts()[j];
    const Eigen::Matrix3Xd edges = FrictionPyramidEdges(contact);
    for (Eigen::Index k = 0; k < edges.cols(); ++k) {
      RationalVector6 g = wrench(exact(edges.col(k)), exact(contact.point));
      if (j != dominant) {
        for (int i = 0; i < 6; ++i) g[i] = normal[i] + kappa * g[i];
      }
      MakePrimitive(g);
      generators.push_back(std::move(g));
    }
  }
  return generators;
}

std::optional<RationalFaceRows> ExactFaceRows(const ContactFormation& formation, ExactMethod method) {
  const std::vector<RationalVector6> generators = ExactGenerators(formation);
  std::optional<RationalFaceRows> certified;
  if (method != ExactMethod::kDoubleDescription) {
    certified = CertifiedFloatingFaceRows(generators, ContactStarts(formation));
    if (!certified.has_value() && method == ExactMethod::kCertifiedFloating) return std::nullopt;
  }
  RationalFaceRows face;
  if (certified.has_value()) {
    face = std::move(*certified);  // the certificate is the exact check
  } else {
    face = ExactDoubleDescription(generators);
    VerifyExact(formation.name(), generators, face);
  }
  Orthogonalise(face);
  return face;
}

FaceForm ToFaceForm(const RationalFaceRows& rows) {
  return FaceForm(ToUnitRows(rows.inequalities), ToUnitRows(rows.equalities));
}

FaceForm OnlineFaceForm(const ContactFormation& formation, const RationalFaceRows& rows) {
  const std::vector<RationalVector6> generators = ExactGenerators(formation);
  std::vector<RationalVector6> thin = RoundingDirections(formation, generators, 6 - static_cast<int>(rows.equalities.size()));
  if (thin.empty()) return ToFaceForm(rows);
  return ToFaceForm(CertifiedOrExactRows(formation.name(), Flatten(generators, std::move(thin)), ContactStarts(formation)));
}

std::optional<FaceForm> ExactFaceForm(const ContactFormation& formation, ExactMethod method) {
  const std::optional<RationalFaceRows> rows = ExactFaceRows(formation, method);
  if (!rows.has_value()) return std::nullopt;
  return OnlineFaceForm(formation, *rows);
}

}  // namespace internal

const char* to_string(Arithmetic arithmetic) {
  return arithmetic == Arithmetic::kExact ? "exact" : "floating";
}

FaceForm ComputeFaceForm(const ContactFormation& formation, Arithmetic arithmetic) {
  return arithmetic == Arithmetic::kExact
             ? *internal::ExactFaceForm(formation, internal::ExactMethod::kAuto)
             : FloatingFaceForm(formation.name(), MakeSpanForm(formation).generators);
}

namespace {

// The directions in which a formation's cone is thin by rounding only (RoundingDirections), which
// its dominant-contact cones share: each lies in the formation's cone and spans its hull.
std::vector<RationalVector6> FormationThinDirections(const ContactFormation& formation) {
  const std::vector<RationalVector6> own = ExactGenerators(formation);
  return RoundingDirections(formation, own, ExactRank(own));
}

FaceForm DominantFaceForm(const ContactFormation& formation, std::size_t dominant, double share,
                          const std::vector<RationalVector6>& thin) {
  const SpanForm span = MakeDominantSpanForm(formation, dominant, share);
  const std::string name = "the dominant-contact cone of contact " + std::to_string(dominant) + " of '" +
                           formation.name() + "'";
  const std::vector<RationalVector6> generators = ExactDominantGenerators(formation, dominant, share);
  // Where the formation's hull is thin by rounding only, so is this one's, flattened the same way
  // (OnlineFaceForm).
  if (!thin.empty()) {
    return internal::ToFaceForm(CertifiedOrExactRows(name, Flatten(generators, thin), ContactStarts(formation)));
  }
  try {
    // A sliver (the other contacts scaled by the share) can look lower-dimensional to the
    // floating rank: the result is kept only with the exact rank of its generators, the
    // formation's dimension.
    FaceForm face = FloatingFaceForm(name, span.generators);
    if (face.dimension() == ExactRank(generators)) return face;
  } catch (const Error&) {
    // The floating result failed its check: the exact face form decides.
  }
  return internal::ToFaceForm(CertifiedOrExactRows(name, generators, ContactStarts(formation)));
}

}  // namespace

FaceForm ComputeDominantFaceForm(const ContactFormation& formation, std::size_t dominant, double share) {
  return DominantFaceForm(formation, dominant, share, FormationThinDirections(formation));
}

std::vector<FaceForm> ComputeDominantFaceForms(const ContactFormation& formation, double share) {
  std::vector<FaceForm> faces;
  if (formation.contacts().size() < 2) return faces;
  const std::vector<RationalVector6> thin = FormationThinDirections(formation);
  for (std::size_t c = 0; c < formation.contacts().size(); ++c) faces.push_back(DominantFaceForm(formation, c, share, thin));
  return faces;
}

}  // namespace cfid
