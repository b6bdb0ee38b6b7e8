#include "cfid/membership.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <Eigen/SVD>

#include "cfid/error.hpp"
#include "vector_lanes.hpp"

namespace cfid {
namespace {

// Slack of every inequality row, in error boxes: a reading exactly on a facet stays in the cone
// despite rounding (so that a formation's sub-formation on its boundary is never in it alone).
constexpr double kFacetSlackBoxes = 1e-9;
// How many inequality rows are applied between two checks for an empty block.
constexpr std::size_t kRowsPerExitCheck = 4;
// ... and after each of the first rows, where most passes over spatially ordered samples end.
constexpr std::size_t kRowsCheckedEach = 8;
// EnclosingCircularCone: no bound past 89.9 degrees (it would be nearly useless), and its margins,
// a thousand times the facet slack for facets that meet at angles above a milliradian.
const double kLeastBoundedCosine = std::cos(89.9 * 3.14159265358979323846 / 180);
constexpr double kBoundRelativeMargin = 1e-9;
constexpr double kBoundAbsoluteMargin = 1e-6;
// Relative singular-value threshold of the numerical rank (the LP route's hulls).
constexpr double kRankThreshold = 1e-9;

using internal::kLanes;
using internal::LaneMask;
using internal::Lanes;
// Groups of kLanes samples tested together per pass over the rows: 6 kGroups sample registers
// and kGroups running maxima must fit the register file, or the pass spills.
constexpr int kGroups = internal::kVectorRegisters >= 32 ? 4 : 2;
constexpr Eigen::Index kPassSamples = kLanes * kGroups;

// By reference: returning a vector type by value changes the ABI on targets without AVX-512.
void Load(const double* p, Lanes& v) { std::memcpy(&v, p, sizeof v); }

// Whether some lane of some group is <= 0 (a NaN lane is not: it has failed).
template <int G>
bool AnyNonPositive(const Lanes (&w)[G]) {
  LaneMask any = w[0] <= 0;
  for (int g = 1; g < G; ++g) any |= w[g] <= 0;
  for (int l = 0; l < kLanes; ++l) {
    if (any[l] != 0) return true;
  }
  return false;
}

// The rows one pass applies: kRowStride doubles each (6 coefficients, then the offset), first
// the hull's complement rows (their squares are summed), then the inequality rows.
struct Rows {
  const double* complement;
  std::size_t complement_rows;
  const double* inequalities;
  std::size_t inequality_rows;
  double squared_tolerance;
};

// Per lane of kGroups groups of samples x: the largest excess over the tests of a BatchedFaceForm
// (the squared hull distance less τ², then every inequality row's value plus its offset), <= 0
// iff the sample passes; NaN (never <= 0) for a non-finite sample. Stops once every lane has
// failed. The one routine behind Contains (G = 1) and the counts (G = kGroups): the same
// expressions on the same vector type, never inlined (inlined into Contains, whose lanes all hold
// one sample, GCC computed the squares in scalar and without fusing them, which changed answers
// at the tolerance's edge; a test checks that the two agree there).
template <int G>
__attribute__((noinline)) void Excess(const Rows& rows, const Lanes (&samples)[G][6], Lanes (&result)[G]) {
  // Local copies: through the references the compiler would have to assume that storing a
  // maximum may change a sample, and keep both in memory.
  Lanes x[G][6];
  for (int g = 0; g < G; ++g) {
    for (int i = 0; i < 6; ++i) x[g][i] = samples[g][i];
  }
  Lanes worst[G];
  Lanes squared[G] = {};
  for (std::size_t r = 0; r < rows.complement_rows; ++r) {
    const double* c = rows.complement + r * BatchedFaceForm::kRowStride;
    for (int g = 0; g < G; ++g) {
      const Lanes v = c[6] + c[0] * x[g][0] + c[1] * x[g][1] + c[2] * x[g][2] + c[3] * x[g][3] +
                      c[4] * x[g][4] + c[5] * x[g][5];
      squared[g] += v * v;
    }
  }
  // 0 x (sum of the components) is NaN exactly for a non-finite sample: such a sample starts at
  // NaN, which no row's maximum replaces (v > NaN is false) and which is never <= 0.
  for (int g = 0; g < G; ++g) {
    const Lanes poison = 0.0 * (x[g][0] + x[g][1] + x[g][2] + x[g][3] + x[g][4] + x[g][5]);
    worst[g] = squared[g] - rows.squared_tolerance + poison;
  }
  bool alive = AnyNonPositive(worst);
  for (std::size_t r = 0; alive && r < rows.inequality_rows; ++r) {
    const double* c = rows.inequalities + r * BatchedFaceForm::kRowStride;
    for (int g = 0; g < G; ++g) {
      const Lanes v = c[6] + c[0] * x[g][0] + c[1] * x[g][1] + c[2] * x[g][2] + c[3] * x[g][3] +
                      c[4] * x[g][4] + c[5] * x[g][5];
      worst[g] = v > worst[g] ? v : worst[g];  // not std::max: a select GCC turns into vmaxpd
    }
    if (r < kRowsCheckedEach || (r + 1) % kRowsPerExitCheck == 0) alive = AnyNonPositive(worst);
  }
  for (int g = 0; g < G; ++g) result[g] = worst[g];
}

// Applies `rows` to every sample of F, kPassSamples at a time, and hands each pass's excesses to
// `consume(start, n, worst)` (samples start..start+n-1; lanes beyond n repeat the last sample).
template <typename Consume>
void ForEachPass(const MonteCarloSet& F, const Rows& rows, Consume consume) {
  const double* component[6];
  for (int i = 0; i < 6; ++i) component[i] = F.component(i);
  for (Eigen::Index start = 0; start < F.size(); start += kPassSamples) {
    const Eigen::Index n = std::min(kPassSamples, F.size() - start);
    Lanes x[kGroups][6];
    if (n == kPassSamples) {
      for (int g = 0; g < kGroups; ++g) {
        for (int i = 0; i < 6; ++i) Load(component[i] + start + g * kLanes, x[g][i]);
      }
    } else {  // the last, partial pass: the missing lanes repeat the last sample
      for (int g = 0; g < kGroups; ++g) {
        for (int l = 0; l < kLanes; ++l) {
          const Eigen::Index k = start + std::min<Eigen::Index>(g * kLanes + l, n - 1);
          for (int i = 0; i < 6; ++i) x[g][i][l] = component[i][k];
        }
      }
    }
    Lanes worst[kGroups];
    Excess<kGroups>(rows, x, worst);
    consume(start, n, worst);
  }
}

Eigen::Index CountPasses(const MonteCarloSet& F, const Rows& rows) {
  Eigen::Index count = 0;
  ForEachPass(F, rows, [&](Eigen::Index, Eigen::Index n, const Lanes (&worst)[kGroups]) {
    for (int g = 0; g < kGroups; ++g) {
      for (int l = 0; l < kLanes && g * kLanes + l < n; ++l) count += worst[g][l] <= 0;
    }
  });
  return count;
}

// Copies row `from` to `to` with its offset raised by row . shift (unchanged for a zero shift).
void ShiftRow(const double* from, const Wrench& shift, double* to) {
  std::copy(from, from + BatchedFaceForm::kRowStride, to);
  to[6] = from[6] + (from[0] * shift[0] + from[1] * shift[1] + from[2] * shift[2] +
                     from[3] * shift[3] + from[4] * shift[4] + from[5] * shift[5]);
}

// ShiftRow for every row of `from`; returns the end of what it wrote.
double* ShiftedRows(const std::vector<double>& from, const Wrench& shift, double* to) {
  for (std::size_t r = 0; r < from.size(); r += BatchedFaceForm::kRowStride) {
    ShiftRow(&from[r], shift, to);
    to += BatchedFaceForm::kRowStride;
  }
  return to;
}

// A box [lower, upper] as its centre c, half widths h and largest magnitudes |c| + h.
struct Box {
  explicit Box(const MonteCarloSet& F)
      : centre(0.5 * (F.lower() + F.upper())),
        half(0.5 * (F.upper() - F.lower())),
        magnitude(centre.cwiseAbs() + half) {}
  Wrench centre;
  Wrench half;
  Wrench magnitude;
};

// The range of `row . x + row[6]` over the box, `row . c + row[6] ± |row| . h`, widened by a
// bound on the rounding of both this computation (with that of c and h, at most 10 units in the
// last place of the largest magnitude involved, |row[6]| + |row| . (|c| + h)) and the kernel's
// (at most 7): 32 of them.
struct RowRange {
  double low;
  double high;
};
RowRange RangeOverBox(const double* row, const Box& box) {
  double middle = row[6], spread = 0, magnitude = std::abs(row[6]);
  for (int i = 0; i < 6; ++i) {
    const double a = std::abs(row[i]);
    middle += row[i] * box.centre[i];
    spread += a * box.half[i];
    magnitude += a * box.magnitude[i];
  }
  const double margin = 32 * 0x1p-53 * magnitude + std::numeric_limits<double>::denorm_min();
  return RowRange{middle - spread - margin, middle + spread + margin};
}

// The count of CountPasses over the rows `row(r, out)` writes (kRowStride doubles each; the
// complement rows first, then the inequality rows), after deciding what F's bounding box settles
// for the whole set (F finite): the hull distance when its squares' sum is below τ² everywhere
// or above it everywhere (the kernel's sum of squares rounds by at most 7 ulps more), and each
// inequality row that every sample satisfies (dropped) or violates (the count is 0, found
// before the rows after it are even written: most cones a reading cannot reach end at one of
// their first rows). The rows kept go to `scratch`, the complement rows first.
template <typename WriteRow>
Eigen::Index CountDecidingRows(const MonteCarloSet& F, std::size_t complement_rows, std::size_t inequality_rows,
                               double squared_tolerance, WriteRow row, double* scratch) {
  constexpr std::size_t kStride = BatchedFaceForm::kRowStride;
  const Box box(F);
  double least = 0, most = 0;
  for (std::size_t r = 0; r < complement_rows; ++r) {
    row(r, scratch + r * kStride);
    const RowRange range = RangeOverBox(scratch + r * kStride, box);
    const double nearest = range.low > 0 ? range.low : range.high < 0 ? -range.high : 0.0;
    least += nearest * nearest;
    most += std::max(range.low * range.low, range.high * range.high);
  }
  const double sum_rounding = 1 + 16 * 0x1p-53 * static_cast<double>(complement_rows + 1);
  if (least > squared_tolerance * sum_rounding) return 0;
  const std::size_t kept_complement = most * sum_rounding < squared_tolerance ? 0 : complement_rows;
  double* const inequalities = scratch + complement_rows * kStride;
  std::size_t kept = 0;
  for (std::size_t r = 0; r < inequality_rows; ++r) {
    double* const to = inequalities + kept * kStride;
    row(complement_rows + r, to);
    const RowRange range = RangeOverBox(to, box);
    if (range.low > 0) return 0;
    kept += range.high > 0;
  }
  if (kept_complement == 0 && kept == 0) return F.size();
  return CountPasses(F, Rows{scratch, kept_complement, inequalities, kept, squared_tolerance});
}

}  // namespace

WeightedHull::WeightedHull(const GeneratorMatrix& generators, const Weight& Q, int dimension) {
  const Eigen::LLT<Weight> llt(Q);
  CFID_THROW_UNLESS(llt.info() == Eigen::Success, "Q must be positive definite");
  const Eigen::Matrix<double, 6, 6> Lt = llt.matrixU();  // ‖w‖_Q = ‖L^T w‖
  // In whitened coordinates z = L^T w the Q-orthogonal projection is the Euclidean one onto the
  // column space of L^T H, spanned by its leading left singular vectors.
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Lt * generators, Eigen::ComputeFullU);
  if (dimension < 0) {
    const Eigen::VectorXd& s = svd.singularValues();
    dimension = 0;
    while (dimension < s.size() && s[dimension] > kRankThreshold * s[0]) ++dimension;
  }
  CFID_DEMAND(dimension >= 0 && dimension <= 6);
  const Eigen::MatrixXd U = svd.matrixU();
  const Eigen::MatrixXd range = U.leftCols(dimension);
  projector_ = Lt.inverse() * range * range.transpose() * Lt;
  complement_ = U.rightCols(6 - dimension).transpose() * Lt;
  basis_ = Lt.inverse() * range;
}

EnclosingCircularCone::EnclosingCircularCone(const GeneratorMatrix& generators, const WeightedHull& hull) {
  // ξ = B^-1 P x: the basis is orthonormal in the weight, so ξ's length is P x's weighted norm.
  const Eigen::MatrixXd basis = hull.basis();
  if (basis.cols() == 0) return;
  coordinates_.topRows(basis.cols()) = basis.completeOrthogonalDecomposition().pseudoInverse() * hull.projector();
  Eigen::Matrix<double, 6, Eigen::Dynamic> units(6, generators.cols());
  Eigen::Index n = 0;
  for (Eigen::Index j = 0; j < generators.cols(); ++j) {
    const Wrench xi = coordinates_ * generators.col(j);
    if (xi.norm() > 0) units.col(n++) = xi.normalized();
  }
  if (n == 0) return;
  const Wrench sum = units.leftCols(n).rowwise().sum();
  if (!(sum.norm() > 1e-9 * static_cast<double>(n))) return;
  axis_ = sum.normalized();
  // The cosine less a rounding margin: the circular cone must contain every generator.
  cos_ = (axis_.transpose() * units.leftCols(n)).minCoeff() - 1e-12;
  if (!(cos_ > kLeastBoundedCosine)) return;
  sin_ = std::sqrt(1 - cos_ * cos_);
  bounded_ = true;
}

double EnclosingCircularCone::WithinHull(const Wrench& x) const {
  if (!bounded_) return 0;
  const Wrench xi = coordinates_ * x;
  const double length = xi.norm();
  const double t = axis_.dot(xi);                            // along the axis
  const double r = std::sqrt(std::max(0.0, length * length - t * t));  // across it
  // With φ the angle from the axis and θ the half-angle: 0 for φ <= θ, |ξ| sin(φ - θ) up to a
  // right angle beyond the boundary, |ξ| (the apex is nearest) past it.
  const double beyond = r * cos_ - t * sin_;
  if (!(beyond > 0)) return 0;
  const double distance = t * cos_ + r * sin_ >= 0 ? beyond : length;
  return std::max(0.0, distance - kBoundRelativeMargin * length - kBoundAbsoluteMargin);
}

BatchedFaceForm::BatchedFaceForm(const FaceForm& face, const WeightedHull& hull,
                                 const Wrench& half_widths, double tolerance)
    : squared_tolerance_(tolerance * tolerance) {
  CFID_THROW_UNLESS(std::isfinite(tolerance) && tolerance >= 0,
                    "the membership tolerance must be finite and >= 0");
  CFID_DEMAND(hull.dimension() == face.dimension());
  for (Eigen::Index r = 0; r < hull.complement().rows(); ++r) {
    for (int j = 0; j < 6; ++j) complement_.push_back(hull.complement()(r, j));
    complement_.resize(complement_.size() + kRowStride - 6, 0.0);
  }
  // -g in K after projection: A P (-g) <= 0, as row . g - slack <= 0.
  const RowMatrix rows = -(face.inequalities() * hull.projector());
  for (Eigen::Index r = 0; r < rows.rows(); ++r) {
    for (int j = 0; j < 6; ++j) inequalities_.push_back(rows(r, j));
    inequalities_.push_back(-kFacetSlackBoxes * rows.row(r).cwiseAbs().dot(half_widths.transpose()));
    inequalities_.resize(inequalities_.size() + kRowStride - 7, 0.0);
  }
}

bool BatchedFaceForm::Contains(const Wrench& g) const {
  Lanes x[1][6];
  for (int i = 0; i < 6; ++i) x[0][i] = g[i] - Lanes{};
  Lanes worst[1];
  Excess<1>(Rows{complement_.data(), complement_.size() / kRowStride, inequalities_.data(),
                 inequalities_.size() / kRowStride, squared_tolerance_},
            x, worst);
  return worst[0][0] <= 0;
}

Eigen::Index BatchedFaceForm::CountContainedEveryRow(const MonteCarloSet& F, const Wrench& shift,
                                                     std::vector<double>& scratch) const {
  if (!shift.allFinite()) return 0;  // its offsets would be NaN, which the maxima skip
  if (scratch.size() < scratch_size()) scratch.resize(scratch_size());
  double* inequalities = ShiftedRows(complement_, shift, scratch.data());
  ShiftedRows(inequalities_, shift, inequalities);
  return CountPasses(F, Rows{scratch.data(), complement_.size() / kRowStride, inequalities,
                             inequalities_.size() / kRowStride, squared_tolerance_});
}

Eigen::Index BatchedFaceForm::CountContained(const MonteCarloSet& F, const Wrench& shift,
                                             std::vector<double>& scratch) const {
  if (!F.finite() || !shift.allFinite()) return CountContainedEveryRow(F, shift, scratch);
  if (scratch.size() < scratch_size()) scratch.resize(scratch_size());
  const std::size_t complement_rows = complement_.size() / kRowStride;
  return CountDecidingRows(
      F, complement_rows, inequalities_.size() / kRowStride, squared_tolerance_,
      [&](std::size_t r, double* to) {
        ShiftRow(r < complement_rows ? &complement_[r * kRowStride] : &inequalities_[(r - complement_rows) * kRowStride],
                 shift, to);
      },
      scratch.data());
}

HullSlice::HullSlice(const FaceForm& face, const Eigen::Matrix<double, 6, Eigen::Dynamic>& basis,
                     const Eigen::Matrix<double, 6, 6>& box, const Wrench& half_widths)
    : cone_(face.inequalities()), box_(box) {
  CFID_DEMAND(basis.cols() == face.dimension() && basis.cols() >= 1 && basis.cols() <= 6);
  auto push = [&](const Eigen::RowVectorXd& coefficients, double offset) {
    for (Eigen::Index j = 0; j < 6; ++j) rows_.push_back(j < coefficients.size() ? coefficients[j] : 0.0);
    rows_.push_back(offset);
    rows_.resize(rows_.size() + kRowStride - 7, 0.0);
  };
  // In the box: |R_i (p + basis ξ - ĝ)| <= 1, a row for each sign; first, as the box rejects
  // most of the ball's points.
  for (int i = 0; i < 6; ++i) {
    push(box_.row(i) * basis, -1.0);
    push(-(box_.row(i) * basis), -1.0);
  }
  // -g in K: -a . (p + basis ξ) <= slack, as (-a basis) . ξ + (-a . p - slack) <= 0.
  for (Eigen::Index r = 0; r < cone_.rows(); ++r) {
    push(-(cone_.row(r) * basis), -kFacetSlackBoxes * cone_.row(r).cwiseAbs().dot(half_widths.transpose()));
  }
}

Eigen::Index HullSlice::Count(const MonteCarloSet& points, const Wrench& projection, const Wrench& reading,
                              std::vector<double>& scratch) const {
  if (!projection.allFinite() || !reading.allFinite()) return 0;
  if (scratch.size() < rows_.size()) scratch.resize(rows_.size());
  // The offsets' reading parts: R (p - ĝ) for the box's rows (with each sign), -A p for the
  // cone's, added as each row is written.
  const Wrench off = projection - reading;
  return CountDecidingRows(
      points, 0, rows_.size() / kRowStride, 0.0,
      [&](std::size_t r, double* to) {
        std::copy(&rows_[r * kRowStride], &rows_[(r + 1) * kRowStride], to);
        const Eigen::Index i = static_cast<Eigen::Index>(r);
        if (i < 12) {
          const double v = box_.row(i / 2).dot(off);
          to[6] += i % 2 == 0 ? v : -v;
        } else {
          to[6] -= cone_.row(i - 12).dot(projection);
        }
      },
      scratch.data());
}

BatchedFaceForm::WeightedCount BatchedFaceForm::SumContained(const MonteCarloSet& F, const double* weights) const {
  WeightedCount count;
  ForEachPass(F,
              Rows{complement_.data(), complement_.size() / kRowStride, inequalities_.data(),
                   inequalities_.size() / kRowStride, squared_tolerance_},
              [&](Eigen::Index start, Eigen::Index n, const Lanes (&worst)[kGroups]) {
                for (int g = 0; g < kGroups; ++g) {
                  for (int l = 0; l < kLanes && g * kLanes + l < n; ++l) {
                    if (worst[g][l] <= 0) {
                      const double w = weights[start + g * kLanes + l];
                      count.sum += w;
                      count.sum_of_squares += w * w;
                    }
                  }
                }
              });
  return count;
}

}  // namespace cfid
