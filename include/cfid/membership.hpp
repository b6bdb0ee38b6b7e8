#pragma once
/// @file
/// Face-form membership of readings, one at a time and batched over the Monte Carlo set F
/// (paper section 5.2, step 4: `G_i x <= 0`).

#include <vector>

#include <Eigen/Core>

#include "cfid/cone.hpp"
#include "cfid/monte_carlo.hpp"
#include "cfid/wrench.hpp"

namespace cfid {

/// A face form laid out for testing readings g (external wrenches at C; g is consistent iff
/// `-g` is in K): rows `r` with `r . g <= t_r`, the equalities first (as the pair `±E_j`, since a
/// lower-dimensional cone rejects most samples there), then the inequalities.
///
/// **Tolerance.** Each row gets the slack `t_r = tolerance * sum_j |r_j| δg_C_j`: `tolerance` is in
/// units of the error box, and `t_r` is how much row r's value can change when g moves within
/// `tolerance` error boxes. So `tolerance = 0` is exact membership, and `tolerance = τ` accepts g
/// when, for every row separately, some wrench within τ error boxes of g satisfies it. (This
/// is exact for a single facet and slightly more accepting than "the τ-box around g meets the
/// cone" within τ boxes of a ridge, where the LP test of lp.hpp is the exact one.)
///
/// Immutable once built: one instance serves every thread.
class BatchedFaceForm {
 public:
  /// Number of samples processed per block: 6 component arrays of kBlock doubles stay in L1.
  static constexpr Eigen::Index kBlock = 256;

  BatchedFaceForm() = default;
  /// @param half_widths δg_C of the sensor's error box
  /// @param tolerance membership tolerance in error-box units, >= 0
  BatchedFaceForm(const FaceForm& face, const Wrench& half_widths, double tolerance);

  /// Whether `g` passes every row.
  [[nodiscard]] bool Contains(const Wrench& g) const;

  /// The number of samples of F that pass every row, by blocks of kBlock samples: each row is
  /// applied to a whole block (a loop the compiler vectorises) and a block stops early once no
  /// sample in it is left. `scratch` must hold kBlock doubles.
  [[nodiscard]] Eigen::Index CountContained(const MonteCarloSet& F, double* scratch) const;

  [[nodiscard]] Eigen::Index rows() const { return static_cast<Eigen::Index>(tolerances_.size()); }

 private:
  // Row r's coefficients are coefficients_[6 r .. 6 r + 5] (negated face-form rows: r . g <= t).
  std::vector<double> coefficients_;
  std::vector<double> tolerances_;
};

}  // namespace cfid
