#include "cfid/online/membership.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <Eigen/SVD>

#include "cfid/common/error.hpp"
#include "online/vector_lanes.hpp"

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
using internal::kSingleLanes;
using internal::Lanes;
using internal::Load;
using internal::SingleLaneMask;
using internal::SingleLanes;
// Groups of kLanes samples tested together per pass over the rows: 6 kGroups sample registers
// and kGroups running maxima must fit the register file, or the pass spills.
constexpr int kGroups = internal::kVectorRegisters >= 32 ? 4 : 2;
constexpr Eigen::Index kPassSamples = kLanes * kGroups;

// Whether some lane of a 16-, 32- or 64-byte mask is set, ORing its halves down to two words
// (extracting 16 lanes one by one cost more than the rows between two checks).
using Words2 = unsigned long long __attribute__((vector_size(16)));
using Words4 = unsigned long long __attribute__((vector_size(32)));
template <typename Mask>
bool AnyLane(const Mask& mask) {
  static_assert(sizeof(Mask) == 16 || sizeof(Mask) == 32 || sizeof(Mask) == 64);
  const auto* bytes = reinterpret_cast<const unsigned char*>(&mask);
  Words2 words;
  if constexpr (sizeof(Mask) == 64) {
    Words4 low, high;
    std::memcpy(&low, bytes, sizeof low);
    std::memcpy(&high, bytes + sizeof low, sizeof high);
    const Words4 both = low | high;
    Words2 a, b;
    std::memcpy(&a, &both, sizeof a);
    std::memcpy(&b, reinterpret_cast<const unsigned char*>(&both) + sizeof a, sizeof b);
    words = a | b;
  } else if constexpr (sizeof(Mask) == 32) {
    Words2 a, b;
    std::memcpy(&a, bytes, sizeof a);
    std::memcpy(&b, bytes + sizeof a, sizeof b);
    words = a | b;
  } else {
    std::memcpy(&words, bytes, sizeof words);
  }
  return (words[0] | words[1]) != 0;
}

// Whether some lane of some group is <= bound (a NaN lane is not: it has failed).
template <typename V, typename Scalar, int G>
bool AnyAtMost(const V (&w)[G], Scalar bound) {
  auto any = w[0] <= bound;
  for (int g = 1; g < G; ++g) any |= w[g] <= bound;
  return AnyLane(any);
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
  bool alive = AnyAtMost(worst, 0.0);
  for (std::size_t r = 0; alive && r < rows.inequality_rows; ++r) {
    const double* c = rows.inequalities + r * BatchedFaceForm::kRowStride;
    for (int g = 0; g < G; ++g) {
      const Lanes v = c[6] + c[0] * x[g][0] + c[1] * x[g][1] + c[2] * x[g][2] + c[3] * x[g][3] +
                      c[4] * x[g][4] + c[5] * x[g][5];
      worst[g] = v > worst[g] ? v : worst[g];  // not std::max: a select GCC turns into vmaxpd
    }
    if (r < kRowsCheckedEach || (r + 1) % kRowsPerExitCheck == 0) alive = AnyAtMost(worst, 0.0);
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

// The single-precision first pass. Each straddling row is also written rounded to float
// (kRowStride floats: 6 coefficients, the offset, padding) and applied to F's single-precision
// copy, twice as many samples per instruction. Its value v_f differs from the exact value of
// the double row at the double sample by at most 9.02 u M for the row's magnitude
// M = |offset| + Σ |row_i| |x_i| (u = 2^-24: a rounding of each of the 13 inputs, then at most 7
// of the sum, fused or not), and the double kernel's by at most 7 2^-53 M, so with
// m >= 16 u max M (plus an absolute term for float's subnormals and for flush-to-zero modes,
// 2^-126 per operation, valid while every magnitude is below kSingleMagnitudeLimit): a sample
// with every v_f <= -m passes in double too, one with some v_f > m fails in double too, and
// only the others, within m of a facet, are applied in double, by the double kernel itself.
constexpr double kSingleErrorUnits = 16;
constexpr double kSingleMagnitudeLimit = 0x1p60;
constexpr double kSingleAbsoluteError = 0x1p-60;
constexpr Eigen::Index kSinglePassSamples = kSingleLanes * kGroups;

// One single-precision pass over samples start..start+n-1 of F's single-precision copy
// (`component`; lanes beyond n repeat the last sample): every row's largest value per lane, in
// `worst`, stopping once every lane exceeds `margin` (has certainly failed). Returns how many of
// the n samples certainly pass (every value <= -margin) and whether some are within the margin.
struct SinglePassResult {
  int passed;
  bool undecided;
};
__attribute__((noinline)) SinglePassResult SinglePass(const float* const (&component)[6], Eigen::Index start,
                                                      Eigen::Index n, const float* rows, std::size_t count,
                                                      float margin, SingleLanes (&worst)[kGroups]) {
  float partial[6][kSinglePassSamples];
  const float* from[6];
  for (int i = 0; i < 6; ++i) {
    from[i] = component[i] + start;
    if (n < kSinglePassSamples) {
      for (Eigen::Index k = 0; k < kSinglePassSamples; ++k) partial[i][k] = from[i][std::min(k, n - 1)];
      from[i] = partial[i];
    }
  }
  // Local lanes: through `worst` the compiler would have to assume that the rows may change.
  SingleLanes x[kGroups][6], largest[kGroups];
  for (int g = 0; g < kGroups; ++g) {
    for (int i = 0; i < 6; ++i) Load(from[i] + g * kSingleLanes, x[g][i]);
    largest[g] = SingleLanes{} - std::numeric_limits<float>::infinity();
  }
  bool alive = true;
  for (std::size_t r = 0; alive && r < count; ++r) {
    const float* c = rows + r * BatchedFaceForm::kRowStride;
    for (int g = 0; g < kGroups; ++g) {
      const SingleLanes v = c[6] + c[0] * x[g][0] + c[1] * x[g][1] + c[2] * x[g][2] + c[3] * x[g][3] +
                            c[4] * x[g][4] + c[5] * x[g][5];
      largest[g] = v > largest[g] ? v : largest[g];
    }
    if (r < kRowsCheckedEach || (r + 1) % kRowsPerExitCheck == 0) alive = AnyAtMost(largest, margin);
  }
  // Lanes as masks (-1 or 0): no branch per sample, though half of them pass, at random.
  SingleLaneMask lane;
  for (int l = 0; l < kSingleLanes; ++l) lane[l] = l;
  SingleLaneMask passes = {}, near = {};
  for (int g = 0; g < kGroups; ++g) {
    const SingleLaneMask valid = lane + g * kSingleLanes < static_cast<int>(n);
    passes += (largest[g] <= -margin) & valid;
    near |= (largest[g] > -margin) & (largest[g] <= margin) & valid;
    worst[g] = largest[g];
  }
  SinglePassResult result{0, AnyLane(near)};
  for (int l = 0; l < kSingleLanes; ++l) result.passed -= passes[l];
  return result;
}

// CountPasses for rows with no hull rows to apply (`rows.complement_rows` is 0) whose
// single-precision copies are `single_rows`, through single-precision passes with margin
// `margin`: the same count.
Eigen::Index CountPassesSingleFirst(const MonteCarloSet& F, const Rows& rows, const float* single_rows,
                                    float margin) {
  Eigen::Index count = 0;
  Eigen::Index undecided[kPassSamples];
  int pending = 0;
  // The samples within the margin, through the double kernel (lanes beyond repeat the last).
  auto apply_in_double = [&] {
    Lanes x[kGroups][6];
    for (int g = 0; g < kGroups; ++g) {
      for (int l = 0; l < kLanes; ++l) {
        const Eigen::Index k = undecided[std::min(g * kLanes + l, pending - 1)];
        for (int i = 0; i < 6; ++i) x[g][i][l] = F.component(i)[k];
      }
    }
    Lanes worst[kGroups];
    Excess<kGroups>(rows, x, worst);
    for (int j = 0; j < pending; ++j) count += worst[j / kLanes][j % kLanes] <= 0;
    pending = 0;
  };
  const float* component[6];
  for (int i = 0; i < 6; ++i) component[i] = F.single_component(i);
  for (Eigen::Index start = 0; start < F.size(); start += kSinglePassSamples) {
    const Eigen::Index n = std::min(kSinglePassSamples, F.size() - start);
    SingleLanes worst[kGroups];
    const SinglePassResult pass = SinglePass(component, start, n, single_rows, rows.inequality_rows, margin, worst);
    count += pass.passed;
    if (!pass.undecided) continue;
    for (int g = 0; g < kGroups; ++g) {
      for (int l = 0; l < kSingleLanes && g * kSingleLanes + l < n; ++l) {
        if (worst[g][l] > -margin && worst[g][l] <= margin) {
          undecided[pending++] = start + g * kSingleLanes + l;
          if (pending == kPassSamples) apply_in_double();
        }
      }
    }
  }
  if (pending > 0) apply_in_double();
  return count;
}

// Rows as blocks of kLanes, structure of arrays: per block the lanes of each of the 6
// coefficients, then those of the offset (padding rows are zero), so that the decisions below
// treat kLanes rows at once. The kernel reads the rows themselves (kRowStride doubles each).
constexpr std::size_t kBlockDoubles = 7 * kLanes;

std::vector<double> ToBlocks(const std::vector<double>& rows) {
  const std::size_t count = rows.size() / BatchedFaceForm::kRowStride;
  std::vector<double> blocks((count + kLanes - 1) / kLanes * kBlockDoubles, 0.0);
  for (std::size_t r = 0; r < count; ++r) {
    for (std::size_t j = 0; j < 7; ++j) {
      blocks[r / kLanes * kBlockDoubles + j * kLanes + r % kLanes] = rows[r * BatchedFaceForm::kRowStride + j];
    }
  }
  return blocks;
}

Lanes LoadLanes(const double* p) {
  Lanes v;
  Load(p, v);
  return v;
}

Lanes Abs(const Lanes& v) { return v < 0 ? -v : v; }

// The offsets `offset + row . shift` of a block's rows: the one expression for every path that
// applies shifted rows, so that they all apply the same ones.
Lanes ShiftedOffsets(const double* block, const Wrench& shift) {
  Lanes sum = LoadLanes(block) * shift[0];
  for (int j = 1; j < 6; ++j) sum += LoadLanes(block + j * kLanes) * shift[j];
  return LoadLanes(block + 6 * kLanes) + sum;
}

// Writes the coefficients of lane `lane` of `block` with `offset` to `to` as a kernel row, in
// double or rounded to float (from the block, which the decisions have just read: the rows' own
// copy stays out of cache); returns the end of what it wrote.
template <typename Scalar>
Scalar* WriteRow(const double* block, std::size_t lane, double offset, Scalar* to) {
  for (std::size_t j = 0; j < 6; ++j) to[j] = static_cast<Scalar>(block[j * kLanes + lane]);
  to[6] = static_cast<Scalar>(offset);
  to[7] = 0;
  return to + BatchedFaceForm::kRowStride;
}

// The single-precision pass's margin for rows of magnitude at most `magnitude`, rounded up.
float SingleMargin(double magnitude) {
  const double margin = kSingleErrorUnits * 0x1p-24 * magnitude + kSingleAbsoluteError;
  const float rounded = static_cast<float>(margin);
  return rounded >= margin ? rounded : std::nextafter(rounded, std::numeric_limits<float>::infinity());
}

// The `count` rows of `blocks`, shifted, to `to`; returns the end of what it wrote.
double* ShiftedRows(const std::vector<double>& blocks, std::size_t count, const Wrench& shift, double* to) {
  for (std::size_t b = 0; b * kLanes < count; ++b) {
    const double* block = &blocks[b * kBlockDoubles];
    const Lanes offsets = ShiftedOffsets(block, shift);
    for (std::size_t l = 0; l < kLanes && b * kLanes + l < count; ++l) to = WriteRow(block, l, offsets[l], to);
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

// The range of `row . x + offset` over the box for a block's rows, `row . c + offset ± |row| . h`,
// widened by a bound on the rounding of both this computation (with that of c and h, at most 10
// units in the last place of the largest magnitude involved, |offset| + |row| . (|c| + h)) and
// the kernel's (at most 7): 32 of them.
struct RowRanges {
  Lanes low;
  Lanes high;
  Lanes magnitude;     // |offset| + |row| . (|c| + h), a bound on each term of the row's sum
  Lanes coefficients;  // Σ |row_i|
};
RowRanges RangesOverBox(const double* block, const Lanes& offsets, const Box& box) {
  Lanes middle = offsets, spread = {}, magnitude = Abs(offsets), coefficients = {};
  for (int i = 0; i < 6; ++i) {
    const Lanes a = LoadLanes(block + i * kLanes);
    const Lanes abs_a = Abs(a);
    middle += a * box.centre[i];
    spread += abs_a * box.half[i];
    magnitude += abs_a * box.magnitude[i];
    coefficients += abs_a;
  }
  const Lanes margin = 32 * 0x1p-53 * magnitude + std::numeric_limits<double>::denorm_min();
  return RowRanges{middle - spread - margin, middle + spread + margin, magnitude, coefficients};
}

// A cone's rows as blocks, and how many.
struct RowSet {
  const std::vector<double>& blocks;
  std::size_t rows;
};

// The count of CountPasses over the complement rows and the inequality rows (as blocks, with
// `offsets(block)` the offsets of each block's rows), after deciding what F's
// bounding box settles for the whole set (F finite): the hull distance when its squares' sum is
// below τ² everywhere or above it everywhere (the kernel's sum of squares rounds by at most 7
// ulps more), and each inequality row that every sample satisfies (dropped) or violates (the
// count is 0, found a block at a time: most cones a reading cannot reach end in their first
// block). The rows kept go to `scratch`, the complement rows first, and the inequality rows kept
// also in single precision, for the single-precision first pass when no hull rows are kept.
template <typename ComplementOffsets, typename InequalityOffsets>
Eigen::Index CountDecidingRows(const MonteCarloSet& F, RowSet complement, ComplementOffsets complement_offsets,
                               RowSet inequalities, InequalityOffsets inequality_offsets, double squared_tolerance,
                               KernelScratch& scratch) {
  constexpr std::size_t kStride = BatchedFaceForm::kRowStride;
  const Box box(F);
  const std::size_t complement_rows = complement.rows;
  double least = 0, most = 0;
  double* to = scratch.rows.data();
  for (std::size_t b = 0; b * kLanes < complement_rows; ++b) {
    const Lanes offsets = complement_offsets(b);
    const double* block = &complement.blocks[b * kBlockDoubles];
    const RowRanges range = RangesOverBox(block, offsets, box);
    for (std::size_t l = 0; l < kLanes && b * kLanes + l < complement_rows; ++l) {
      const double nearest = range.low[l] > 0 ? range.low[l] : range.high[l] < 0 ? -range.high[l] : 0.0;
      least += nearest * nearest;
      most += std::max(range.low[l] * range.low[l], range.high[l] * range.high[l]);
      to = WriteRow(block, l, offsets[l], to);
    }
  }
  const double sum_rounding = 1 + 16 * 0x1p-53 * static_cast<double>(complement_rows + 1);
  if (least > squared_tolerance * sum_rounding) return 0;
  const std::size_t kept_complement = most * sum_rounding < squared_tolerance ? 0 : complement_rows;
  double* const kept_inequalities = scratch.rows.data() + kept_complement * kStride;
  to = kept_inequalities;
  const std::size_t inequality_rows = inequalities.rows;
  float* single_to = scratch.single_rows.data();
  double largest_magnitude = 0;
  // (With hull rows kept the single-precision pass does not apply: no float rows then.)
  bool single_in_range = kept_complement == 0 && box.magnitude.maxCoeff() <= kSingleMagnitudeLimit;
  for (std::size_t b = 0; b * kLanes < inequality_rows; ++b) {
    const Lanes offsets = inequality_offsets(b);
    const double* block = &inequalities.blocks[b * kBlockDoubles];
    const RowRanges range = RangesOverBox(block, offsets, box);
    const std::size_t n = std::min<std::size_t>(kLanes, inequality_rows - b * kLanes);
    for (std::size_t l = 0; l < n; ++l) {
      if (range.low[l] > 0) return 0;
    }
    for (std::size_t l = 0; l < n; ++l) {
      if (range.high[l] > 0) {
        // (Beyond the limit a row has no float conversion, and the bound would not hold.)
        single_in_range = single_in_range && range.magnitude[l] <= kSingleMagnitudeLimit &&
                          range.coefficients[l] <= kSingleMagnitudeLimit;
        if (single_in_range) {
          single_to = WriteRow(block, l, offsets[l], single_to);
          largest_magnitude = std::max(largest_magnitude, range.magnitude[l]);
        }
        to = WriteRow(block, l, offsets[l], to);
      }
    }
  }
  const std::size_t kept = static_cast<std::size_t>(to - kept_inequalities) / kStride;
  if (kept_complement == 0 && kept == 0) return F.size();
  const Rows rows{scratch.rows.data(), kept_complement, kept_inequalities, kept, squared_tolerance};
  if (!single_in_range) return CountPasses(F, rows);
  return CountPassesSingleFirst(F, rows, scratch.single_rows.data(), SingleMargin(largest_magnitude));
}

}  // namespace

void KernelScratch::Reserve(std::size_t row_count) {
  const std::size_t values = row_count * BatchedFaceForm::kRowStride;
  if (rows.size() < values) rows.resize(values);
  if (single_rows.size() < values) single_rows.resize(values);
}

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
  complement_blocks_ = ToBlocks(complement_);
  inequality_blocks_ = ToBlocks(inequalities_);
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
                                                     KernelScratch& scratch) const {
  if (!shift.allFinite()) return 0;  // its offsets would be NaN, which the maxima skip
  scratch.Reserve(row_count());
  double* inequalities = ShiftedRows(complement_blocks_, complement_.size() / kRowStride, shift, scratch.rows.data());
  ShiftedRows(inequality_blocks_, inequalities_.size() / kRowStride, shift, inequalities);
  return CountPasses(F, Rows{scratch.rows.data(), complement_.size() / kRowStride, inequalities,
                             inequalities_.size() / kRowStride, squared_tolerance_});
}

Eigen::Index BatchedFaceForm::CountContained(const MonteCarloSet& F, const Wrench& shift,
                                             KernelScratch& scratch) const {
  if (!F.finite() || !shift.allFinite()) return CountContainedEveryRow(F, shift, scratch);
  scratch.Reserve(row_count());
  return CountDecidingRows(
      F, RowSet{complement_blocks_, complement_.size() / kRowStride},
      [&](std::size_t b) { return ShiftedOffsets(&complement_blocks_[b * kBlockDoubles], shift); },
      RowSet{inequality_blocks_, inequalities_.size() / kRowStride},
      [&](std::size_t b) { return ShiftedOffsets(&inequality_blocks_[b * kBlockDoubles], shift); },
      squared_tolerance_, scratch);
}

HullSlice::HullSlice(const FaceForm& face, const Eigen::Matrix<double, 6, Eigen::Dynamic>& basis,
                     const Eigen::Matrix<double, 6, 6>& box, const Wrench& half_widths)
    : cone_(face.inequalities()), box_(box) {
  CFID_DEMAND(basis.cols() == face.dimension() && basis.cols() >= 1 && basis.cols() <= 6);
  std::vector<double> rows;
  auto push = [&](const Eigen::RowVectorXd& coefficients, double offset) {
    for (Eigen::Index j = 0; j < 6; ++j) rows.push_back(j < coefficients.size() ? coefficients[j] : 0.0);
    rows.push_back(offset);
    rows.resize(rows.size() + kRowStride - 7, 0.0);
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
  row_count_ = rows.size() / kRowStride;
  row_blocks_ = ToBlocks(rows);
}

Eigen::Index HullSlice::Count(const MonteCarloSet& points, const Wrench& projection, const Wrench& reading,
                              KernelScratch& scratch) const {
  if (!projection.allFinite() || !reading.allFinite()) return 0;
  scratch.Reserve(row_count());
  // The offsets' reading parts: R (p - ĝ) for the box's rows (with each sign), -A p for the
  // cone's.
  const Wrench off = projection - reading;
  static const std::vector<double> kNoRows;
  return CountDecidingRows(
      points, RowSet{kNoRows, 0}, [](std::size_t) { return Lanes{}; }, RowSet{row_blocks_, row_count_},
      [&](std::size_t b) {
        Lanes offsets = LoadLanes(&row_blocks_[b * kBlockDoubles + 6 * kLanes]);
        for (std::size_t l = 0; l < kLanes && b * kLanes + l < row_count_; ++l) {
          const Eigen::Index i = static_cast<Eigen::Index>(b * kLanes + l);
          if (i < 12) {
            const double v = box_.row(i / 2).dot(off);
            offsets[l] += i % 2 == 0 ? v : -v;
          } else {
            offsets[l] -= cone_.row(i - 12).dot(projection);
          }
        }
        return offsets;
      },
      0.0, scratch);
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
