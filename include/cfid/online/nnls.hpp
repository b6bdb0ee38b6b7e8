#pragma once
/// @file
/// Non-negative least squares, the solver behind the weighted distance d_min (eqs. 34–39).

#include <Eigen/Core>

namespace cfid {

/// The outcome of a numerical solve, after Eigen's ComputationInfo.
enum class SolverInfo {
  kSuccess,       ///< the KKT conditions hold to the solver's tolerance
  kNotConverged,  ///< the iteration limit was reached; the solution is the last iterate
};

/// `min ‖M c - b‖` over `c >= 0` for a short, wide `M` (at most kMaxRows rows, any number of
/// columns), by the Lawson–Hanson active-set method (Lawson & Hanson, *Solving Least Squares
/// Problems*, ch. 23). Sized once; `compute` then allocates nothing, so one solver object can be
/// kept in a workspace and reused for every reading.
///
/// The passive set holds linearly independent columns, so it never has more than M.rows()
/// members and every least-squares subproblem is at most kMaxRows x kMaxRows. Columns are
/// scaled to unit norm internally (the problem is invariant to positive column scaling), so the
/// optimality tolerance means the same for every column, whatever their relative scales.
class NonNegativeLeastSquares {
 public:
  /// The largest number of rows: 6 for the generator form, 7 for the LDP form of a box distance.
  static constexpr int kMaxRows = 8;

  NonNegativeLeastSquares() = default;
  /// Preallocates for up to `max_columns` columns.
  explicit NonNegativeLeastSquares(Eigen::Index max_columns);

  /// Solves for `M` (rows <= kMaxRows, cols <= max_columns) and `b`; returns *this.
  /// @throws cfid::Error if the sizes exceed the preallocated ones or do not match.
  NonNegativeLeastSquares& compute(const Eigen::Ref<const Eigen::MatrixXd>& M,
                                   const Eigen::Ref<const Eigen::VectorXd>& b);

  /// `c`, of size M.cols(), non-negative.
  [[nodiscard]] Eigen::Ref<const Eigen::VectorXd> solution() const { return c_.head(columns_); }
  /// `M c - b` at the solution.
  [[nodiscard]] Eigen::Ref<const Eigen::VectorXd> residual() const { return r_.head(rows_); }
  /// `‖M c - b‖`.
  [[nodiscard]] double residual_norm() const { return residual().norm(); }
  [[nodiscard]] SolverInfo info() const { return info_; }

 private:
  using SmallMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxRows, kMaxRows>;
  using SmallVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxRows, 1>;

  // Least squares on the passive columns; returns false if they are numerically dependent.
  bool SolvePassive(const Eigen::Ref<const Eigen::MatrixXd>& M,
                    const Eigen::Ref<const Eigen::VectorXd>& b);

  Eigen::Index rows_ = 0;
  Eigen::Index columns_ = 0;
  Eigen::VectorXd c_;        // current iterate
  Eigen::VectorXd gradient_; // M^T (b - M c)
  Eigen::VectorXd r_;        // M c - b (sized kMaxRows)
  Eigen::VectorXi passive_;  // indices of the passive set, first passive_count_ entries
  Eigen::VectorXi is_passive_;
  Eigen::VectorXi rejected_;     // columns found dependent on the current passive set
  Eigen::VectorXd scale_;        // column norms of M
  Eigen::VectorXd normalized_;   // storage of M with unit columns (kMaxRows x max_columns)
  Eigen::Index passive_count_ = 0;
  SmallMatrix Mp_;           // passive columns
  SmallVector z_;            // least-squares solution on the passive set
  SolverInfo info_ = SolverInfo::kSuccess;
};

}  // namespace cfid
