#include "cfid/membership.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include <Eigen/Cholesky>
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

// The range of `row . x + row[6]` over the box [lower, upper], widened by a bound on the
// rounding of both this computation and the kernel's (16 units in the last place of the largest
// magnitude involved, against at most 7 roundings in either).
struct RowRange {
  double low;
  double high;
};
RowRange RangeOverBox(const double* row, const Wrench& lower, const Wrench& upper) {
  double low = row[6], high = row[6], magnitude = std::abs(row[6]);
  for (int i = 0; i < 6; ++i) {
    const double a = row[i] * lower[i], b = row[i] * upper[i];
    low += std::min(a, b);
    high += std::max(a, b);
    magnitude += std::max(std::abs(a), std::abs(b));
  }
  const double margin = 16 * 0x1p-53 * magnitude + std::numeric_limits<double>::denorm_min();
  return RowRange{low - margin, high + margin};
}

// The count of CountPasses(F, rows), after deciding what F's bounding box settles for the whole
// set (F finite): the hull distance when its squares' sum is below τ² everywhere or above it
// everywhere (the kernel's sum of squares rounds by at most 7 ulps more), and each inequality row
// that every sample satisfies (dropped) or violates (the count is 0). The rows kept are moved
// to the front of `inequalities`.
Eigen::Index CountDecidingRows(const MonteCarloSet& F, double* complement, std::size_t complement_rows,
                               double* inequalities, std::size_t inequality_rows, double squared_tolerance) {
  const Wrench& lower = F.lower();
  const Wrench& upper = F.upper();
  double least = 0, most = 0;
  for (std::size_t r = 0; r < complement_rows; ++r) {
    const RowRange range = RangeOverBox(complement + r * BatchedFaceForm::kRowStride, lower, upper);
    const double nearest = range.low > 0 ? range.low : range.high < 0 ? -range.high : 0.0;
    least += nearest * nearest;
    most += std::max(range.low * range.low, range.high * range.high);
  }
  const double sum_rounding = 1 + 16 * 0x1p-53 * static_cast<double>(complement_rows + 1);
  if (least > squared_tolerance * sum_rounding) return 0;
  const std::size_t kept_complement = most * sum_rounding < squared_tolerance ? 0 : complement_rows;
  std::size_t kept = 0;
  for (std::size_t r = 0; r < inequality_rows; ++r) {
    const double* row = inequalities + r * BatchedFaceForm::kRowStride;
    const RowRange range = RangeOverBox(row, lower, upper);
    if (range.low > 0) return 0;
    if (range.high > 0) {
      if (kept != r) std::copy(row, row + BatchedFaceForm::kRowStride, inequalities + kept * BatchedFaceForm::kRowStride);
      ++kept;
    }
  }
  if (kept_complement == 0 && kept == 0) return F.size();
  return CountPasses(F, Rows{complement, kept_complement, inequalities, kept, squared_tolerance});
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
  double* const complement = scratch.data();
  double* const inequalities = ShiftedRows(complement_, shift, complement);
  ShiftedRows(inequalities_, shift, inequalities);
  return CountDecidingRows(F, complement, complement_.size() / kRowStride, inequalities,
                           inequalities_.size() / kRowStride, squared_tolerance_);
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
  std::copy(rows_.begin(), rows_.end(), scratch.begin());
  double* offset = scratch.data() + 6;
  const Wrench off = projection - reading;
  for (int i = 0; i < 6; ++i) {
    const double v = box_.row(i).dot(off);
    *offset += v;
    offset += kRowStride;
    *offset -= v;
    offset += kRowStride;
  }
  for (Eigen::Index r = 0; r < cone_.rows(); ++r, offset += kRowStride) *offset -= cone_.row(r).dot(projection);
  return CountDecidingRows(points, nullptr, 0, scratch.data(), rows_.size() / kRowStride, 0.0);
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
