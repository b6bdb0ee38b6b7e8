#include "cfid/double_description.hpp"

#include <set>
#include <sstream>
#include <vector>

#include <Eigen/QR>
#include <Eigen/SVD>

#include "cdd_adapter.hpp"
#include "cfid/error.hpp"

namespace cfid {
namespace {

using internal::RationalFaceRows;
using internal::RationalVector6;

// Tolerance of the floating path's check, on unit rows and unit generators: cddlib's own zero.
constexpr double kFloatingTolerance = 1e-7;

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

// The rank of a set of rational 6-vectors, by Gaussian elimination in exact arithmetic.
int ExactRank(std::vector<RationalVector6> vectors) {
  int rank = 0;
  for (int column = 0; column < 6 && rank < static_cast<int>(vectors.size()); ++column) {
    std::size_t pivot = rank;
    while (pivot < vectors.size() && sgn(vectors[pivot][column]) == 0) ++pivot;
    if (pivot == vectors.size()) continue;
    std::swap(vectors[rank], vectors[pivot]);
    for (std::size_t i = rank + 1; i < vectors.size(); ++i) {
      if (sgn(vectors[i][column]) == 0) continue;
      const mpq_class factor = vectors[i][column] / vectors[rank][column];
      for (int j = column; j < 6; ++j) vectors[i][j] -= factor * vectors[rank][j];
    }
    ++rank;
  }
  return rank;
}

[[noreturn]] void FailExactCheck(const std::string& formation, const std::string& what) {
  throw InternalError("exact face form of '" + formation + "' failed its check: " + what);
}

void VerifyExact(const std::string& name, const std::vector<RationalVector6>& generators,
                 const RationalFaceRows& face) {
  const int dimension = 6 - static_cast<int>(face.equalities.size());
  if (ExactRank(face.equalities) != static_cast<int>(face.equalities.size())) {
    FailExactCheck(name, "dependent equalities");
  }
  if (ExactRank(generators) != dimension) FailExactCheck(name, "dimension differs from rank(H)");
  for (const RationalVector6& e : face.equalities) {
    for (const RationalVector6& h : generators) {
      if (sgn(Dot(e, h)) != 0) FailExactCheck(name, "a generator violates an equality");
    }
  }
  std::set<std::vector<bool>> tight_sets;
  for (const RationalVector6& a : face.inequalities) {
    std::vector<RationalVector6> tight;
    std::vector<bool> signature(generators.size());
    for (std::size_t k = 0; k < generators.size(); ++k) {
      const int sign = sgn(Dot(a, generators[k]));
      if (sign > 0) FailExactCheck(name, "a generator violates an inequality");
      if (sign == 0) {
        tight.push_back(generators[k]);
        signature[k] = true;
      }
    }
    if (ExactRank(std::move(tight)) != dimension - 1) FailExactCheck(name, "an inequality is not a facet");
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

FaceForm ExactFaceForm(const ContactFormation& formation) {
  const std::vector<RationalVector6> generators = ExactGenerators(formation);
  RationalFaceRows face = internal::ExactDoubleDescription(generators);
  VerifyExact(formation.name(), generators, face);
  Orthogonalise(face);
  return FaceForm(ToUnitRows(face.inequalities), ToUnitRows(face.equalities));
}

FaceForm FloatingFaceForm(const ContactFormation& formation) {
  // cddlib's floating zero is absolute, so the generators are scaled to unit norm first.
  const GeneratorMatrix unit_generators = MakeSpanForm(formation).generators.colwise().normalized();
  RowMatrix A;
  RowMatrix E;
  internal::FloatingDoubleDescription(unit_generators, A, E);
  A.rowwise().normalize();
  E.rowwise().normalize();
  VerifyFloating(formation.name(), unit_generators, A, E);
  // As Orthogonalise does exactly: orthonormal equalities, inequalities orthogonal to them.
  if (E.rows() > 0) {
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(E.transpose());
    const Eigen::MatrixXd basis = qr.householderQ() * Eigen::MatrixXd::Identity(6, E.rows());
    E = basis.transpose();
    A -= (A * E.transpose()) * E;
    A.rowwise().normalize();
  }
  return FaceForm(std::move(A), std::move(E));
}

}  // namespace

const char* to_string(Arithmetic arithmetic) {
  return arithmetic == Arithmetic::kExact ? "exact" : "floating";
}

FaceForm ComputeFaceForm(const ContactFormation& formation, Arithmetic arithmetic) {
  return arithmetic == Arithmetic::kExact ? ExactFaceForm(formation) : FloatingFaceForm(formation);
}

}  // namespace cfid
