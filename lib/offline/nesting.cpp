#include "cfid/offline/nesting.hpp"

#include <algorithm>
#include <optional>
#include <utility>

#include "cfid/common/error.hpp"
#include "cfid/offline/library.hpp"
#include "offline/exact_face_form.hpp"
#include "offline/exact_predicates.hpp"
#include "offline/nesting_exact.hpp"

namespace cfid {
namespace {

using internal::DotSign;
using internal::IntegerVector6;
using internal::RationalFaceRows;

// Unit roundoff of binary64.
constexpr double kUnitRoundoff = 0x1p-53;
// |fl(a . h) - (exact unit row) . (exact h)| <= 32 u (|r|_inf |d|_1 + |h|_1) for a stored unit
// row of an exact face form (each entry within 8u of the exact unit row, |a|_1 <= sqrt 6) and a
// generator h = [d ; r x d] formed in double (each moment entry within 3u |r|_inf |d|_1 of the
// exact one), the dot product adding 6u |a| |h|. Twice that, for margin.
constexpr double kErrorBoundFactor = 64 * kUnitRoundoff;
// A floating face form passed a 1e-7 check on unit vectors: a product of one of its rows and a
// generator within this of the generator's norm counts as zero.
constexpr double kFloatingZero = 1e-6;

// A formation's generators as the nesting test uses them: its span form's double columns
// (MakeSpanForm), the bound on each column's products with exact unit rows, and (when first
// needed) the exact generators, primitive integer vectors (ExactGenerators).
class Generators {
 public:
  Generators(const ContactFormation& formation, GeneratorMatrix columns)
      : formation_(formation), columns_(std::move(columns)), error_bound_(columns_.cols()) {
    Eigen::Index k = 0;
    for (const Contact& contact : formation.contacts()) {
      const Eigen::Matrix3Xd edges = FrictionPyramidEdges(contact);
      for (Eigen::Index e = 0; e < edges.cols(); ++e, ++k) {
        error_bound_[k] = kErrorBoundFactor * (contact.point.cwiseAbs().maxCoeff() * edges.col(e).lpNorm<1>() +
                                               columns_.col(k).lpNorm<1>());
      }
    }
    CFID_DEMAND(k == columns_.cols());
  }
  [[nodiscard]] const GeneratorMatrix& columns() const { return columns_; }
  [[nodiscard]] double error_bound(Eigen::Index k) const { return error_bound_[k]; }
  [[nodiscard]] const IntegerVector6& exact(Eigen::Index k) {
    if (exact_.empty()) {
      for (const internal::RationalVector6& h : internal::ExactGenerators(formation_)) exact_.emplace_back(h);
    }
    return exact_[static_cast<std::size_t>(k)];
  }

 private:
  const ContactFormation& formation_;
  GeneratorMatrix columns_;
  Eigen::VectorXd error_bound_;
  std::vector<IntegerVector6> exact_;
};

// A formation's exact face rows beside their rounding, row for row (ToFaceForm), each row scaled
// to a primitive integer vector when first needed: a sign is all the test asks, and integer dot
// products skip the gcds of rational ones.
class ExactRows {
 public:
  explicit ExactRows(RationalFaceRows exact) : ExactRows(std::move(exact), nullptr) {}
  // `online` is the formation's OnlineFaceForm of `exact`, computed by this build: ToFaceForm of
  // the same rows unless the cone is thin by rounding, whose online form has more equalities.
  ExactRows(RationalFaceRows exact, const FaceForm* online)
      : rows_(std::move(exact)),
        unit_(online != nullptr && online->equalities().rows() == static_cast<Eigen::Index>(rows_.equalities.size()) &&
                      online->inequalities().rows() == static_cast<Eigen::Index>(rows_.inequalities.size())
                  ? *online
                  : internal::ToFaceForm(rows_)),
        inequalities_(rows_.inequalities.size()),
        equalities_(rows_.equalities.size()) {}

  [[nodiscard]] const FaceForm& unit() const { return unit_; }
  [[nodiscard]] const IntegerVector6& inequality(Eigen::Index r) { return Integer(rows_.inequalities, inequalities_, r); }
  [[nodiscard]] const IntegerVector6& equality(Eigen::Index r) { return Integer(rows_.equalities, equalities_, r); }

 private:
  static const IntegerVector6& Integer(const std::vector<internal::RationalVector6>& rows,
                                       std::vector<std::optional<IntegerVector6>>& integers, Eigen::Index r) {
    std::optional<IntegerVector6>& row = integers[static_cast<std::size_t>(r)];
    if (!row.has_value()) row.emplace(internal::PrimitiveInteger(rows[static_cast<std::size_t>(r)]));
    return *row;
  }

  RationalFaceRows rows_;
  FaceForm unit_;
  std::vector<std::optional<IntegerVector6>> inequalities_;
  std::vector<std::optional<IntegerVector6>> equalities_;
};

enum class Verdict { kInside, kOutside, kUndecided };

// Whether every generator satisfies `face`'s rows. A product beyond its bound has the sign it
// shows; one within it is decided by the exact row of the same index when `exact` is given,
// counts as zero when `floating` (a floating face form has no exact rows), and is otherwise
// left undecided. Without exact rows, an exact face form's equalities decide nothing: they may
// be those of a cone thin by rounding (OnlineFaceForm), whose exact cone leaves their
// hyperplane by up to 1e-12, more than the bound; its inequalities hold on the exact cone too.
Verdict Screen(Generators& generators, const FaceForm& face, ExactRows* exact, bool floating) {
  const RowMatrix& A = face.inequalities();
  const RowMatrix& E = face.equalities();
  bool undecided = false;
  for (Eigen::Index k = 0; k < generators.columns().cols(); ++k) {
    const Wrench h = generators.columns().col(k);
    const double bound = floating ? kFloatingZero * h.norm() : generators.error_bound(k);
    for (Eigen::Index r = 0; r < E.rows(); ++r) {
      if (exact == nullptr && !floating) {
        undecided = true;
        continue;
      }
      if (std::abs(E.row(r).dot(h)) > bound) return Verdict::kOutside;
      if (exact != nullptr && DotSign(exact->equality(r), generators.exact(k)) != 0) {
        return Verdict::kOutside;
      }
    }
    for (Eigen::Index r = 0; r < A.rows(); ++r) {
      const double v = A.row(r).dot(h);
      if (v > bound) return Verdict::kOutside;
      if (v < -bound) continue;
      if (exact != nullptr) {
        if (DotSign(exact->inequality(r), generators.exact(k)) > 0) return Verdict::kOutside;
      } else {
        undecided = undecided || !floating;
      }
    }
  }
  return undecided ? Verdict::kUndecided : Verdict::kInside;
}

// Whether every generator of a cone of dimension `inner_dimension` satisfies the face form of
// `outer`. `outer_rows` are outer's exact rows, computed here if missing and needed. The stored
// rows screen first; where they cannot decide, the exact rows and their own rounding do, since a
// library written by another build need not list its facets in the order the exact conversion
// here produces.
bool Inside(int inner_dimension, Generators& inner_generators, const CompiledFormation& outer,
            std::optional<ExactRows>& outer_rows) {
  if (inner_dimension > outer.face.dimension()) return false;
  if (outer.arithmetic == Arithmetic::kFloating) {
    return Screen(inner_generators, outer.face, nullptr, true) == Verdict::kInside;
  }
  if (!outer_rows.has_value()) {
    const Verdict verdict = Screen(inner_generators, outer.face, nullptr, false);
    if (verdict != Verdict::kUndecided) return verdict == Verdict::kInside;
    outer_rows.emplace(*internal::ExactFaceRows(outer.formation, internal::ExactMethod::kAuto));
  }
  return Screen(inner_generators, outer_rows->unit(), &*outer_rows, false) == Verdict::kInside;
}

}  // namespace

namespace internal {

Nesting ComputeNesting(const std::vector<CompiledFormation>& formations,
                       std::vector<std::optional<RationalFaceRows>> rows, const Nesting* known) {
  CFID_DEMAND(rows.size() == formations.size());
  const std::size_t settled = known != nullptr ? known->size() : 0;
  CFID_DEMAND(settled <= formations.size());
  std::vector<Generators> generators;
  generators.reserve(formations.size());
  for (const CompiledFormation& f : formations) generators.emplace_back(f.formation, f.span.generators);
  std::vector<std::optional<ExactRows>> exact_rows(formations.size());
  for (std::size_t j = 0; j < formations.size(); ++j) {
    if (rows[j].has_value()) exact_rows[j].emplace(std::move(*rows[j]), &formations[j].face);
  }
  std::vector<std::vector<std::uint32_t>> containers(formations.size());
  for (std::size_t i = 0; i < formations.size(); ++i) {
    for (std::size_t j = 0; j < formations.size(); ++j) {
      const bool inside = i < settled && j < settled
                              ? i != j && known->Contains(j, i)
                              : i != j && Inside(formations[i].face.dimension(), generators[i], formations[j],
                                                 exact_rows[j]);
      if (inside) containers[i].push_back(static_cast<std::uint32_t>(j));
    }
  }
  return Nesting(std::move(containers));
}

std::vector<std::vector<std::uint32_t>> ComputeNestedIn(const std::vector<ContactFormation>& formations,
                                                        const std::vector<int>& dimensions,
                                                        std::vector<NestingColumn> columns) {
  CFID_DEMAND(dimensions.size() == formations.size());
  std::vector<Generators> generators;
  generators.reserve(formations.size());
  for (const ContactFormation& f : formations) generators.emplace_back(f, MakeSpanForm(f).generators);
  std::vector<std::vector<std::uint32_t>> nested(columns.size());
  for (std::size_t c = 0; c < columns.size(); ++c) {
    const std::size_t j = columns[c].index;
    CFID_DEMAND(j < formations.size() && columns[c].outer != nullptr);
    const CompiledFormation& outer = *columns[c].outer;
    std::optional<ExactRows> exact_rows;
    if (columns[c].rows.has_value()) exact_rows.emplace(std::move(*columns[c].rows), &outer.face);
    for (std::size_t i = 0; i < formations.size(); ++i) {
      if (i != j && Inside(dimensions[i], generators[i], outer, exact_rows)) {
        nested[c].push_back(static_cast<std::uint32_t>(i));
      }
    }
  }
  return nested;
}

}  // namespace internal

Nesting::Nesting(std::vector<std::vector<std::uint32_t>> containers)
    : containers_(std::move(containers)), nested_(containers_.size()) {
  for (std::size_t i = 0; i < containers_.size(); ++i) {
    const std::vector<std::uint32_t>& list = containers_[i];
    for (std::size_t k = 0; k < list.size(); ++k) {
      CFID_THROW_UNLESS(list[k] < containers_.size(),
                        "nesting: cone " + std::to_string(i) + " lists container " +
                            std::to_string(list[k]) + ", beyond the " +
                            std::to_string(containers_.size()) + " cones");
      CFID_THROW_UNLESS(list[k] != i, "nesting: cone " + std::to_string(i) + " lists itself");
      CFID_THROW_UNLESS(k == 0 || list[k - 1] < list[k],
                        "nesting: the containers of cone " + std::to_string(i) +
                            " are not strictly increasing");
      nested_[list[k]].push_back(static_cast<std::uint32_t>(i));
    }
  }
}

bool Nesting::Contains(std::size_t outer, std::size_t inner) const {
  if (outer == inner) return true;
  const std::vector<std::uint32_t>& list = containers_[inner];
  return std::binary_search(list.begin(), list.end(), static_cast<std::uint32_t>(outer));
}

Nesting ComputeNesting(const std::vector<CompiledFormation>& formations) {
  return internal::ComputeNesting(formations, std::vector<std::optional<RationalFaceRows>>(formations.size()));
}

}  // namespace cfid
