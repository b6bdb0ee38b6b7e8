#pragma once
/// @file
/// Membership of readings in a formation's cone within a tolerance, one at a time and batched
/// over the Monte Carlo set F (paper section 5.2, step 4: `G_i x <= 0`).
///
/// **Tolerance.** A lower-dimensional cone (one point contact spans 3 of the 6 wrench dimensions,
/// two span 5) contains a noisy reading with probability zero, so membership takes a tolerance
/// τ in units of the error box. A contact wrench w is in K within τ when
///   1. its weighted distance to K's linear hull, `min { ‖w - v‖_Q : v in span(K) }`, is at most
///      τ (with the default `Q = diag(1/δg_C²)`, τ error boxes), and
///   2. its Q-orthogonal projection onto the hull lies in K exactly.
/// For a full-dimensional cone this is plain membership; for a lower-dimensional one it is a
/// slab of half-width τ around the cone. It depends only on the cone and Q (not on how the hull
/// is written down), so the face-form route and the LP route (lp.hpp) compute the same test.

#include <vector>

#include <Eigen/Core>

#include "cfid/model/cone.hpp"
#include "cfid/model/wrench.hpp"
#include "cfid/online/distance.hpp"
#include "cfid/online/monte_carlo.hpp"

namespace cfid {

/// Where the batched kernel gathers the rows a count applies, in double precision and as
/// single-precision copies (BatchedFaceForm::kRowStride values per row in each). One per thread:
/// a Workspace holds one. Grows on first use only.
struct KernelScratch {
  /// Makes room for `rows` rows (allocates only if there is less).
  void Reserve(std::size_t rows);
  std::vector<double> rows;
  std::vector<float> single_rows;
};

/// The linear hull of a cone and the Q-orthogonal split of a wrench against it.
class WeightedHull {
 public:
  WeightedHull() = default;
  /// @param generators H, whose column space is the hull
  /// @param Q the weight (symmetric positive definite)
  /// @param dimension the hull's dimension when it is known exactly (from a face form); -1 to
  ///   take the numerical rank of the whitened generators (relative threshold 1e-9)
  WeightedHull(const GeneratorMatrix& generators, const Weight& Q, int dimension = -1);

  /// `P w`, the Q-orthogonal projection of `w` onto the hull.
  [[nodiscard]] Wrench Project(const Wrench& w) const { return projector_ * w; }
  /// `‖w - P w‖_Q`.
  [[nodiscard]] double Distance(const Wrench& w) const { return (complement_ * w).norm(); }
  [[nodiscard]] int dimension() const { return 6 - static_cast<int>(complement_.rows()); }
  /// `P` (6 x 6).
  [[nodiscard]] const Eigen::Matrix<double, 6, 6>& projector() const { return projector_; }
  /// Rows `B` with `‖B w‖ = ‖w - P w‖_Q`, one per missing dimension.
  [[nodiscard]] const RowMatrix& complement() const { return complement_; }
  /// A basis of the hull, 6 x dimension(), orthonormal in Q: coordinates ξ with ‖basis ξ‖_Q = |ξ|.
  [[nodiscard]] const Eigen::Matrix<double, 6, Eigen::Dynamic>& basis() const { return basis_; }

 private:
  Eigen::Matrix<double, 6, 6> projector_ = Eigen::Matrix<double, 6, 6>::Identity();
  RowMatrix complement_ = RowMatrix(0, 6);
  Eigen::Matrix<double, 6, Eigen::Dynamic> basis_ = Eigen::Matrix<double, 6, 6>::Identity();
};

/// A circular cone around a cone K in the coordinates of K's linear hull (orthonormal in the
/// hull's weight): its axis is the mean of K's unit generators, its half-angle the largest angle
/// between the axis and a generator. It contains K, so the distance to it bounds the distance
/// to K from below in a few dozen operations, without touching K's face form: what lets
/// identification skip the cones a reading cannot reach (docs/identification.md, "Pruning").
///
/// Immutable once built: one instance serves every thread.
class EnclosingCircularCone {
 public:
  /// Bounds nothing: WithinHull is always 0.
  EnclosingCircularCone() = default;
  /// @param generators K's generators, in `hull`
  /// @param hull K's WeightedHull. A cone whose generators are not within 89.9 degrees of their
  ///   mean direction (one that holds a line, or nearly) gets no bound.
  EnclosingCircularCone(const GeneratorMatrix& generators, const WeightedHull& hull);

  /// A lower bound on the distance from `P x` (x's projection onto the hull) to K, in the
  /// hull's weight: 0 inside the circular cone, else the distance to it, less a margin of
  /// 1e-9 relative and 1e-6 absolute that covers the rounding of this bound and the facet slack
  /// the membership tests give (BatchedFaceForm). Never above the true distance; 0 when there
  /// is no bound.
  [[nodiscard]] double WithinHull(const Wrench& x) const;

 private:
  // ξ = M x in the first rows (the hull's dimension), zero rows after: fixed sizes, so that a
  // bound allocates nothing.
  Eigen::Matrix<double, 6, 6> coordinates_ = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> axis_ = Eigen::Matrix<double, 6, 1>::Zero();  // unit, in ξ
  double cos_ = 1;
  double sin_ = 0;
  bool bounded_ = false;
};

/// A face form laid out for testing readings g (external wrenches at C; g is consistent iff
/// `-g` is in K) within a tolerance (see the file comment): first the hull distance, from the
/// rows of B (a lower-dimensional cone rejects most samples there), then the inequality rows
/// `A P`, which act on the projection.
///
/// Immutable once built: one instance serves every thread.
class BatchedFaceForm {
 public:
  /// Doubles per stored row: 6 coefficients, an offset, and padding to 64 bytes (one cache line,
  /// one AVX-512 register).
  static constexpr std::size_t kRowStride = 8;

  BatchedFaceForm() = default;
  /// @param hull the cone's WeightedHull (of the same dimension as `face`)
  /// @param half_widths δg_C; each inequality gets a slack of 1e-9 error boxes, so that a reading
  ///   exactly on a facet is not lost to rounding
  /// @param tolerance τ, in error-box units with the default Q, >= 0
  /// @throws cfid::Error if the tolerance is negative or not finite.
  BatchedFaceForm(const FaceForm& face, const WeightedHull& hull, const Wrench& half_widths,
                  double tolerance);

  /// Whether `-g` is in K within the tolerance (false for a non-finite g).
  [[nodiscard]] bool Contains(const Wrench& g) const;

  /// The number of samples x of F with `-(x + shift)` in K within the tolerance, each row
  /// evaluated as `row . x + (offset + row . shift)`; with a zero shift, exactly the count of
  /// Contains over the samples (one compiled routine computes both).
  ///
  /// Rows are first decided once for the whole set from F's bounding box (a row's largest value
  /// over a box is its value at the centre plus |row| times the half widths): a row that every
  /// sample satisfies is skipped, one that every sample violates makes the count 0, and only
  /// the rows that straddle the box are applied sample by sample; margins of a few units in the
  /// last place keep every decision identical to the sample-by-sample one
  /// (CountContainedEveryRow). Samples are taken into vector registers, 32 at a time with
  /// AVX-512 (4 groups of 8; 8 with AVX, 4 otherwise), each row is applied to all of them, and a
  /// pass stops as soon as every sample in it has failed a row. When no hull rows are left, a
  /// first pass applies the rows in single precision to twice as many samples at once, with a
  /// proven bound on its rounding; the samples it cannot decide (within the bound of a facet)
  /// are applied in double, so the count stays exactly the double one. A non-finite sample is
  /// never contained.
  /// @param scratch where the straddling rows are gathered; allocates only if it has room for
  ///   fewer than row_count() rows
  [[nodiscard]] Eigen::Index CountContained(const MonteCarloSet& F, const Wrench& shift,
                                            KernelScratch& scratch) const;

  /// CountContained(F, shift, scratch) with every row applied to every sample: the same count,
  /// the reference it is tested and timed against.
  [[nodiscard]] Eigen::Index CountContainedEveryRow(const MonteCarloSet& F, const Wrench& shift,
                                                    KernelScratch& scratch) const;

  /// The sums of `weights[k]` and of `weights[k]²` over the samples k of F that Contains holds
  /// (every row applied), in one pass.
  /// @pre `weights` has F.size() entries.
  struct WeightedCount {
    double sum = 0;
    double sum_of_squares = 0;
  };
  [[nodiscard]] WeightedCount SumContained(const MonteCarloSet& F, const double* weights) const;

  /// The number of rows (what CountContained's scratch needs room for): the hull's complement
  /// rows and the inequality rows.
  [[nodiscard]] std::size_t row_count() const { return (complement_.size() + inequalities_.size()) / kRowStride; }

 private:
  // Row r occupies [kRowStride r, kRowStride (r + 1)): the complement rows (offset 0), then the
  // inequality rows for g (that is, -A P, offset minus the facet slack, so the test reads
  // row . g + offset <= 0).
  std::vector<double> complement_;
  std::vector<double> inequalities_;
  // The same rows as blocks of vector-width many, structure of arrays (coefficient by
  // coefficient, then the offsets), for the decisions over a bounding box.
  std::vector<double> complement_blocks_;
  std::vector<double> inequality_blocks_;
  double squared_tolerance_ = 0;
};

/// For bounded noise, the part of a cone's hull that a reading's error box reaches, inside the
/// cone: the points `g = p + basis ξ` of the hull (p the reading's projection onto it) with
/// `-g` in K and g in the box `|R (g - ĝ)|_i <= 1` (R the box's rows). Counts which points ξ of
/// a fixed set (a ball of the hull's coordinates, the same for every reading) lie there, through
/// the batched kernel, with the rows the set's bounding box settles decided once.
///
/// Immutable once built: one instance serves every thread.
class HullSlice {
 public:
  HullSlice() = default;
  /// @param face the cone's face form, of dimension k
  /// @param basis 6 x k: the hull's coordinates (wrench offsets per unit of ξ)
  /// @param box the rows R of the error box: `|R e|_i <= 1` for every error e it holds
  /// @param half_widths δg_C: each cone row gets the slack BatchedFaceForm gives it
  HullSlice(const FaceForm& face, const Eigen::Matrix<double, 6, Eigen::Dynamic>& basis,
            const Eigen::Matrix<double, 6, 6>& box, const Wrench& half_widths);

  /// The number of points ξ of `points` (k coordinates, then zeros) whose `g = projection +
  /// basis ξ` lies in the cone (as `-g`) and in the box around `reading`. 0 for a non-finite
  /// projection or reading.
  /// @param scratch allocates only if it has room for fewer than row_count() rows
  [[nodiscard]] Eigen::Index Count(const MonteCarloSet& points, const Wrench& projection,
                                   const Wrench& reading, KernelScratch& scratch) const;

  /// The number of rows (what Count's scratch needs room for): the box's 12 and the cone's.
  [[nodiscard]] std::size_t row_count() const { return row_count_; }

 private:
  static constexpr std::size_t kRowStride = BatchedFaceForm::kRowStride;
  RowMatrix cone_;                                              // A
  Eigen::Matrix<double, 6, 6> box_ = Eigen::Matrix<double, 6, 6>::Zero();  // R
  // The box's rows (each of R's rows, then its negation) then the cone's, their offsets before
  // the reading's part, as BatchedFaceForm's blocks of vector-width many rows.
  std::vector<double> row_blocks_;
  std::size_t row_count_ = 0;
};

}  // namespace cfid
