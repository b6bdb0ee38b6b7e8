#include "cfid/double_description.hpp"

#include <algorithm>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <vector>

#include <Eigen/QR>
#include <Eigen/SVD>

#include "cdd_adapter.hpp"
#include "exact_face_form.hpp"
#include "exact_predicates.hpp"
#include "cfid/error.hpp"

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
using internal::ExactGenerators;
using internal::IntegerNullVector;
using internal::IntegerRank;
using internal::IntegerVector6;
using internal::MakePrimitive;
using internal::NullSpace;
using internal::PrimitiveInteger;
using internal::RationalFaceRows;
using internal::RationalVector6;

// Tolerance of the floating path's check, on unit rows and unit generators: cddlib's own zero.
constexpr double kFloatingTolerance = 1e-7;

int ExactRank(std::vector<RationalVector6> vectors) {
  return 6 - static_cast<int>(NullSpace(std::move(vectors)).size());
}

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

RowMatrix ToUnitRows(const std::vector<RationalVector6>& rows) {
  RowMatrix out(static_cast<Eigen::Index>(rows.size()), 6);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    // Divide by the largest entry in exact arithmetic first, so no entry over- or underflows.
    mpq_class largest = 0;
    for (const mpq_class& x : rows[i]) largest = std::max(largest, mpq_class(abs(x)));
    for (int j = 0; j < 6; ++j) out(i, j) = mpq_class(rows[i][j] / largest).get_d();
    out.row(i).normalize();
  }
  return out;
}

int NumericalRank(const Eigen::MatrixXd& columns) {
  if (columns.cols() == 0) return 0;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(columns);
  svd.setThreshold(kFloatingTolerance);
  return static_cast<int>(svd.rank());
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
  std::set<std::vector<bool>> tight_sets;
  for (Eigen::Index i = 0; i < A.rows(); ++i) {
    std::vector<bool> signature(unit_generators.cols());
    std::vector<Eigen::Index> tight;
    for (Eigen::Index k = 0; k < unit_generators.cols(); ++k) {
      if (products(i, k) > kFloatingTolerance) {
        FailFloatingCheck(name, "a generator violates an inequality");
      }
      if (products(i, k) >= -kFloatingTolerance) {
        tight.push_back(k);
        signature[k] = true;
      }
    }
    if (NumericalRank(unit_generators(Eigen::all, tight)) != dimension - 1) {
      FailFloatingCheck(name, "an inequality is not a facet");
    }
    if (!tight_sets.insert(std::move(signature)).second) FailFloatingCheck(name, "a repeated facet");
  }
}

// The ridges (as sorted generator indices) of a facet tight on the generators `tight`, when the
// facet is a direct sum of faces of the contacts' pyramids; nullopt otherwise. A face of one
// m-sided pyramid is {0}, one edge, two adjacent edges or the whole pyramid (of dimension 0 to
// 3); the facets of a direct sum replace one summand by one of its own facets.
// `first[j]` is the index of contact j's first generator, `first.back()` their number.
std::optional<std::vector<std::vector<int>>> FacetRidges(const std::vector<int>& tight,
                                                         const std::vector<int>& first,
                                                         int rank) {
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
    } else if (static_cast<int>(mine.size()) == m && m >= 3) {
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

// The ridges of a facet tight on `tight`, in general: the facets of the facet's own cone, by an
// exact double description of its few generators; nullopt if that cone is not pointed (its
// facet hyperplanes and hull then meet in more than the origin).
std::optional<std::vector<std::vector<int>>> RidgesByDoubleDescription(
    const std::vector<int>& tight, const std::vector<RationalVector6>& generators) {
  std::vector<RationalVector6> facet_generators;
  for (const int t : tight) facet_generators.push_back(generators[t]);
  const RationalFaceRows facet = internal::ExactDoubleDescription(facet_generators);
  std::vector<RationalVector6> all_rows = facet.inequalities;
  all_rows.insert(all_rows.end(), facet.equalities.begin(), facet.equalities.end());
  if (ExactRank(std::move(all_rows)) != 6) return std::nullopt;
  std::vector<std::vector<int>> ridges;
  for (const RationalVector6& a : facet.inequalities) {
    std::vector<int> ridge;
    for (std::size_t i = 0; i < tight.size(); ++i) {
      if (sgn(Dot(a, facet_generators[i])) == 0) ridge.push_back(tight[i]);
    }
    ridges.push_back(std::move(ridge));
  }
  return ridges;
}

// The exact face form from a floating-point conversion and an exact certificate (SPEC §5: exact
// answers near floating speed), or nullopt when the certificate does not apply or fails; then
// the exact double description runs instead.
//
// The floating facets only guide. For each, take the generators tight on it (to 1e-7 on unit
// vectors); its exact normal is the rational null space of those generators and of the exact
// equalities, which must be one-dimensional; every generator must satisfy it exactly, and be
// tight exactly when it was tight in floating point. That makes each row a genuine facet.
// Completeness: each ridge (a face of dimension r - 2, r = rank H >= 3) of a pointed cone lies in
// exactly two facets, and the facet-ridge graph of a pointed cone of dimension >= 3 is connected.
// So if every ridge of every certified facet lies in exactly two certified facets, none is
// missing and none is repeated. The cone is pointed when its facets are (a line would lie in
// every facet), and each facet is checked to be pointed.
std::optional<RationalFaceRows> CertifiedFloatingFaceRows(
    const ContactFormation& formation, const std::vector<RationalVector6>& generators) {
  RationalFaceRows face;
  face.equalities = NullSpace(generators);
  const int rank = 6 - static_cast<int>(face.equalities.size());
  if (rank < 3) return std::nullopt;
  std::vector<int> first = {0};
  for (const Contact& c : formation.contacts()) {
    first.push_back(first.back() + (c.mu == 0 ? 1 : c.pyramid_sides));
  }

  GeneratorMatrix unit(6, static_cast<Eigen::Index>(generators.size()));
  for (std::size_t k = 0; k < generators.size(); ++k) {
    for (int i = 0; i < 6; ++i) unit(i, k) = generators[k][i].get_d();
  }
  unit.colwise().normalize();
  RowMatrix A;
  RowMatrix E;
  try {
    internal::FloatingDoubleDescription(unit, A, E);
  } catch (const Error&) {
    return std::nullopt;
  }
  // No facet would make the ridge count vacuous: only the exact conversion may say so.
  if (E.rows() != 6 - rank || A.rows() == 0) return std::nullopt;
  A.rowwise().normalize();

  const std::vector<IntegerVector6> integer_generators = PrimitiveIntegers(generators);
  const std::vector<IntegerVector6> integer_equalities = PrimitiveIntegers(face.equalities);
  const std::vector<const IntegerVector6*> equality_pointers = Pointers(integer_equalities);
  std::map<std::vector<int>, int> ridge_count;
  for (Eigen::Index f = 0; f < A.rows(); ++f) {
    std::vector<int> tight;
    for (Eigen::Index k = 0; k < unit.cols(); ++k) {
      if (std::abs(A.row(f).dot(unit.col(k))) <= kFloatingTolerance) {
        tight.push_back(static_cast<int>(k));
      }
    }
    // A facet's ridges: by the pyramids' face structure when it is a direct sum of their faces,
    // else from a small exact conversion of the facet's own generators.
    std::optional<std::vector<std::vector<int>>> ridges = FacetRidges(tight, first, rank);
    if (!ridges.has_value()) ridges = RidgesByDoubleDescription(tight, generators);
    if (!ridges.has_value()) return std::nullopt;
    std::vector<const IntegerVector6*> constraints = equality_pointers;
    for (const int k : tight) constraints.push_back(&integer_generators[k]);
    std::optional<IntegerVector6> normal = IntegerNullVector(constraints);
    if (!normal.has_value()) return std::nullopt;
    // Orient the normal outward (a . h <= 0), then check every generator exactly.
    std::vector<int> signs(integer_generators.size());
    for (std::size_t k = 0; k < integer_generators.size(); ++k) signs[k] = DotSign(*normal, integer_generators[k]);
    const auto outside = std::find_if(signs.begin(), signs.end(), [](int sign) { return sign != 0; });
    if (outside == signs.end()) return std::nullopt;
    const int orientation = -*outside;
    RationalVector6 a;
    for (int i = 0; i < 6; ++i) a[i] = orientation * normal->exact()[i];
    for (std::size_t k = 0; k < signs.size(); ++k) {
      const int sign = orientation * signs[k];
      const bool is_tight = std::binary_search(tight.begin(), tight.end(), static_cast<int>(k));
      if (sign > 0 || is_tight != (sign == 0)) return std::nullopt;
    }
    for (const std::vector<int>& ridge : *ridges) ++ridge_count[ridge];
    face.inequalities.push_back(std::move(a));
  }
  for (const auto& [ridge, count] : ridge_count) {
    if (count != 2) return std::nullopt;
  }
  return face;
}


// The floating-point face form of the cone of `generators`, checked (VerifyFloating) and made
// canonical as Orthogonalise does exactly.
FaceForm FloatingFaceForm(const std::string& name, const GeneratorMatrix& generators) {
  // cddlib's floating zero is absolute, so the generators are scaled to unit norm first.
  const GeneratorMatrix unit_generators = generators.colwise().normalized();
  RowMatrix A;
  RowMatrix E;
  internal::FloatingDoubleDescription(unit_generators, A, E);
  A.rowwise().normalize();
  E.rowwise().normalize();
  VerifyFloating(name, unit_generators, A, E);
  if (E.rows() > 0) {
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(E.transpose());
    const Eigen::MatrixXd basis = qr.householderQ() * Eigen::MatrixXd::Identity(6, E.rows());
    E = basis.transpose();
    A -= (A * E.transpose()) * E;
    A.rowwise().normalize();
  }
  return FaceForm(std::move(A), std::move(E));
}

// The dominant-contact cone's generators (MakeDominantSpanForm) in exact arithmetic.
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
  const RationalVector6 normal = wrench(exact(c.normal), exact(c.point));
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

}  // namespace

namespace internal {

std::optional<RationalFaceRows> ExactFaceRows(const ContactFormation& formation, ExactMethod method) {
  const std::vector<RationalVector6> generators = ExactGenerators(formation);
  std::optional<RationalFaceRows> certified;
  if (method != ExactMethod::kDoubleDescription) {
    certified = CertifiedFloatingFaceRows(formation, generators);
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

std::optional<FaceForm> ExactFaceForm(const ContactFormation& formation, ExactMethod method) {
  const std::optional<RationalFaceRows> rows = ExactFaceRows(formation, method);
  if (!rows.has_value()) return std::nullopt;
  return ToFaceForm(*rows);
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

FaceForm ComputeDominantFaceForm(const ContactFormation& formation, std::size_t dominant, double share) {
  const SpanForm span = MakeDominantSpanForm(formation, dominant, share);
  const std::string name = "the dominant-contact cone of contact " + std::to_string(dominant) + " of '" +
                           formation.name() + "'";
  const std::vector<RationalVector6> generators = ExactDominantGenerators(formation, dominant, share);
  try {
    // A sliver (the other contacts scaled by the share) can look lower-dimensional to the
    // floating rank: the result is kept only with the exact rank of its generators, the
    // formation's dimension.
    FaceForm face = FloatingFaceForm(name, span.generators);
    if (face.dimension() == ExactRank(generators)) return face;
  } catch (const Error&) {
    // The floating result failed its check: the exact double description decides.
  }
  RationalFaceRows face = internal::ExactDoubleDescription(generators);
  VerifyExact(name, generators, face);
  Orthogonalise(face);
  return internal::ToFaceForm(face);
}

}  // namespace cfid
