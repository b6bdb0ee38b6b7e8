#include "cfid/membership.hpp"

#include <algorithm>

#include "cfid/error.hpp"

namespace cfid {
namespace {

// How many rows are applied between two checks for an empty block.
constexpr Eigen::Index kRowsPerExitCheck = 4;

}  // namespace

BatchedFaceForm::BatchedFaceForm(const FaceForm& face, const Wrench& half_widths,
                                 double tolerance) {
  CFID_THROW_UNLESS(tolerance >= 0 && std::isfinite(tolerance),
                    "the membership tolerance must be finite and >= 0");
  auto add_row = [&](const Eigen::Matrix<double, 1, 6>& row) {
    // g consistent iff -g in K: E(-g) = 0 and A(-g) <= 0, so the row for g is the negated one.
    for (int j = 0; j < 6; ++j) coefficients_.push_back(-row[j]);
    tolerances_.push_back(tolerance * row.cwiseAbs().dot(half_widths.transpose()));
  };
  for (Eigen::Index i = 0; i < face.equalities().rows(); ++i) {
    add_row(face.equalities().row(i));
    add_row(-face.equalities().row(i));
  }
  for (Eigen::Index i = 0; i < face.inequalities().rows(); ++i) add_row(face.inequalities().row(i));
}

bool BatchedFaceForm::Contains(const Wrench& g) const {
  for (std::size_t r = 0; r < tolerances_.size(); ++r) {
    const double* c = &coefficients_[6 * r];
    const double v = c[0] * g[0] + c[1] * g[1] + c[2] * g[2] + c[3] * g[3] + c[4] * g[4] + c[5] * g[5];
    if (v > tolerances_[r]) return false;
  }
  return true;
}

Eigen::Index BatchedFaceForm::CountContained(const MonteCarloSet& F, double* scratch) const {
  const double* __restrict x0 = F.component(0);
  const double* __restrict x1 = F.component(1);
  const double* __restrict x2 = F.component(2);
  const double* __restrict x3 = F.component(3);
  const double* __restrict x4 = F.component(4);
  const double* __restrict x5 = F.component(5);
  double* __restrict worst = scratch;  // per sample: the largest v - t_r seen so far
  const Eigen::Index rows = this->rows();
  Eigen::Index count = 0;
  for (Eigen::Index start = 0; start < F.size(); start += kBlock) {
    const Eigen::Index n = std::min(kBlock, F.size() - start);
    std::fill(worst, worst + n, -1.0);
    for (Eigen::Index r = 0; r < rows; ++r) {
      const double* c = &coefficients_[6 * r];
      const double c0 = c[0], c1 = c[1], c2 = c[2], c3 = c[3], c4 = c[4], c5 = c[5];
      const double t = tolerances_[r];
      for (Eigen::Index b = 0; b < n; ++b) {
        const Eigen::Index k = start + b;
        const double v = c0 * x0[k] + c1 * x1[k] + c2 * x2[k] + c3 * x3[k] + c4 * x4[k] + c5 * x5[k] - t;
        worst[b] = std::max(worst[b], v);
      }
      if ((r + 1) % kRowsPerExitCheck == 0 && *std::min_element(worst, worst + n) > 0) break;
    }
    for (Eigen::Index b = 0; b < n; ++b) count += worst[b] <= 0;
  }
  return count;
}

}  // namespace cfid
