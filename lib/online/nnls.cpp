#include "cfid/online/nnls.hpp"

#include <Eigen/QR>
#include <cmath>
#include <limits>

#include "cfid/common/error.hpp"

namespace cfid {

NonNegativeLeastSquares::NonNegativeLeastSquares(Eigen::Index max_columns)
    : c_(max_columns),
      gradient_(max_columns),
      r_(kMaxRows),
      passive_(kMaxRows),
      is_passive_(max_columns),
      rejected_(max_columns),
      scale_(max_columns),
      normalized_(kMaxRows * max_columns) {}

bool NonNegativeLeastSquares::SolvePassive(const Eigen::Ref<const Eigen::MatrixXd>& M,
                                           const Eigen::Ref<const Eigen::VectorXd>& b) {
  Mp_.resize(rows_, passive_count_);
  for (Eigen::Index p = 0; p < passive_count_; ++p) Mp_.col(p) = M.col(passive_[p]);
  const Eigen::ColPivHouseholderQR<SmallMatrix> qr(Mp_);
  if (qr.rank() < passive_count_) return false;
  z_ = qr.solve(b);
  return true;
}

NonNegativeLeastSquares& NonNegativeLeastSquares::compute(
    const Eigen::Ref<const Eigen::MatrixXd>& M_raw, const Eigen::Ref<const Eigen::VectorXd>& b) {
  CFID_THROW_UNLESS(M_raw.rows() <= kMaxRows && M_raw.rows() == b.size() && M_raw.cols() <= c_.size(),
                    "NonNegativeLeastSquares: problem larger than the preallocated size");
  rows_ = M_raw.rows();
  columns_ = M_raw.cols();
  // Solve for unit columns, M = M_raw diag(1/scale); c_raw = c / scale at the end.
  Eigen::Map<Eigen::MatrixXd> M(normalized_.data(), rows_, columns_);
  for (Eigen::Index j = 0; j < columns_; ++j) {
    scale_[j] = M_raw.col(j).norm();
    if (scale_[j] > 0) {
      M.col(j) = M_raw.col(j) / scale_[j];
    } else {
      M.col(j).setZero();
    }
  }
  auto rejected = rejected_.head(columns_);
  rejected.setZero();
  info_ = SolverInfo::kSuccess;
  auto c = c_.head(columns_);
  auto gradient = gradient_.head(columns_);
  auto r = r_.head(rows_);
  auto is_passive = is_passive_.head(columns_);
  c.setZero();
  is_passive.setZero();
  passive_count_ = 0;
  r = -b;

  // Optimality tolerance on the gradient, relative to the problem's scale (columns are unit).
  const double scale = std::max(b.cwiseAbs().maxCoeff(), 1e-300);
  const double tolerance = 1e3 * std::numeric_limits<double>::epsilon() * scale * (rows_ + columns_);
  const int max_iterations = static_cast<int>(3 * columns_ + 30);

  for (int iteration = 0;; ++iteration) {
    gradient.noalias() = -M.transpose() * r;  // M^T (b - M c): the descent direction per column
    Eigen::Index entering = -1;
    double best = tolerance;
    for (Eigen::Index j = 0; j < columns_; ++j) {
      if (!is_passive[j] && !rejected[j] && gradient[j] > best) {
        best = gradient[j];
        entering = j;
      }
    }
    if (entering < 0 || passive_count_ == rows_) break;  // KKT hold (or the span is full)
    if (iteration == max_iterations) {
      info_ = SolverInfo::kNotConverged;
      break;
    }
    passive_[passive_count_++] = static_cast<int>(entering);
    is_passive[entering] = 1;

    // Inner loop: move towards the unconstrained solution on the passive set, dropping columns
    // whose coefficient would turn negative.
    while (true) {
      if (!SolvePassive(M, b)) {  // the entering column is dependent: it cannot help now
        is_passive[passive_[--passive_count_]] = 0;
        rejected[entering] = 1;
        break;
      }
      if (z_.minCoeff() > 0) {
        for (Eigen::Index p = 0; p < passive_count_; ++p) c[passive_[p]] = z_[p];
        break;
      }
      double alpha = 1.0;
      for (Eigen::Index p = 0; p < passive_count_; ++p) {
        const double cp = c[passive_[p]];
        if (z_[p] <= 0) alpha = std::min(alpha, cp / (cp - z_[p]));
      }
      for (Eigen::Index p = 0; p < passive_count_; ++p) {
        double& cp = c[passive_[p]];
        cp += alpha * (z_[p] - cp);
      }
      // Columns at (or numerically below) zero leave the passive set.
      Eigen::Index kept = 0;
      for (Eigen::Index p = 0; p < passive_count_; ++p) {
        const int j = passive_[p];
        if (c[j] <= 0 || (z_[p] <= 0 && c[j] <= 1e-14 * std::abs(c.maxCoeff()))) {
          c[j] = 0;
          is_passive[j] = 0;
          rejected.setZero();  // the passive set changed: every column may help again
        } else {
          passive_[kept++] = j;
        }
      }
      passive_count_ = kept;
      if (passive_count_ == 0) break;
    }
    r.noalias() = M * c - b;
  }
  for (Eigen::Index j = 0; j < columns_; ++j) {
    if (scale_[j] > 0) c[j] /= scale_[j];
  }
  r.noalias() = M_raw * c - b;
  return *this;
}

}  // namespace cfid
