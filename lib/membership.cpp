#include "cfid/membership.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/SVD>

#include "cfid/error.hpp"

namespace cfid {
namespace {

// Slack of every inequality row, in error boxes: a reading exactly on a facet stays in the cone
// despite rounding (so that a formation's sub-formation on its boundary is never in it alone).
constexpr double kFacetSlackBoxes = 1e-9;
// How many inequality rows are applied between two checks for an empty block.
constexpr Eigen::Index kRowsPerExitCheck = 4;
// Relative singular-value threshold of the numerical rank (the LP route's hulls).
constexpr double kRankThreshold = 1e-9;

double Dot6(const double* c, const Wrench& g) {
  return c[0] * g[0] + c[1] * g[1] + c[2] * g[2] + c[3] * g[3] + c[4] * g[4] + c[5] * g[5];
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
}

BatchedFaceForm::BatchedFaceForm(const FaceForm& face, const WeightedHull& hull,
                                 const Wrench& half_widths, double tolerance)
    : squared_tolerance_(tolerance * tolerance) {
  CFID_THROW_UNLESS(std::isfinite(tolerance) && tolerance >= 0,
                    "the membership tolerance must be finite and >= 0");
  CFID_DEMAND(hull.dimension() == face.dimension());
  for (Eigen::Index r = 0; r < hull.complement().rows(); ++r) {
    for (int j = 0; j < 6; ++j) complement_.push_back(hull.complement()(r, j));
  }
  // -g in K after projection: A P (-g) <= 0.
  const RowMatrix rows = -(face.inequalities() * hull.projector());
  for (Eigen::Index r = 0; r < rows.rows(); ++r) {
    for (int j = 0; j < 6; ++j) inequalities_.push_back(rows(r, j));
    slacks_.push_back(kFacetSlackBoxes * rows.row(r).cwiseAbs().dot(half_widths.transpose()));
  }
}

bool BatchedFaceForm::Contains(const Wrench& g) const {
  double squared_distance = 0;
  for (std::size_t r = 0; r < complement_.size(); r += 6) {
    const double v = Dot6(&complement_[r], g);
    squared_distance += v * v;
  }
  if (squared_distance > squared_tolerance_) return false;
  for (std::size_t r = 0; r < inequalities_.size(); r += 6) {
    if (Dot6(&inequalities_[r], g) - slacks_[r / 6] > 0) return false;
  }
  return true;
}

Eigen::Index BatchedFaceForm::CountContained(const MonteCarloSet& F,
                                             Eigen::Ref<Eigen::VectorXd> scratch) const {
  CFID_THROW_UNLESS(scratch.size() >= kScratchSize, "BatchedFaceForm: scratch too small");
  const double* __restrict x0 = F.component(0);
  const double* __restrict x1 = F.component(1);
  const double* __restrict x2 = F.component(2);
  const double* __restrict x3 = F.component(3);
  const double* __restrict x4 = F.component(4);
  const double* __restrict x5 = F.component(5);
  double* __restrict worst = scratch.data();             // per sample: the largest excess so far
  double* __restrict squared = scratch.data() + kBlock;  // per sample: squared hull distance
  const std::size_t complement_end = complement_.size();
  const std::size_t inequality_end = inequalities_.size();
  Eigen::Index count = 0;
  for (Eigen::Index start = 0; start < F.size(); start += kBlock) {
    const Eigen::Index n = std::min(kBlock, F.size() - start);
    std::fill(squared, squared + n, 0.0);
    for (std::size_t r = 0; r < complement_end; r += 6) {
      const double* c = &complement_[r];
      const double c0 = c[0], c1 = c[1], c2 = c[2], c3 = c[3], c4 = c[4], c5 = c[5];
      for (Eigen::Index b = 0; b < n; ++b) {
        const Eigen::Index k = start + b;
        const double v = c0 * x0[k] + c1 * x1[k] + c2 * x2[k] + c3 * x3[k] + c4 * x4[k] + c5 * x5[k];
        squared[b] += v * v;
      }
    }
    for (Eigen::Index b = 0; b < n; ++b) worst[b] = squared[b] - squared_tolerance_;
    bool alive = *std::min_element(worst, worst + n) <= 0;
    for (std::size_t r = 0, row = 1; alive && r < inequality_end; r += 6, ++row) {
      const double* c = &inequalities_[r];
      const double c0 = c[0], c1 = c[1], c2 = c[2], c3 = c[3], c4 = c[4], c5 = c[5];
      const double slack = slacks_[row - 1];
      for (Eigen::Index b = 0; b < n; ++b) {
        const Eigen::Index k = start + b;
        const double v =
            c0 * x0[k] + c1 * x1[k] + c2 * x2[k] + c3 * x3[k] + c4 * x4[k] + c5 * x5[k] - slack;
        const double w = worst[b];
        worst[b] = v > w ? v : w;  // not std::max: a select on values is what GCC vectorises
      }
      if (row % kRowsPerExitCheck == 0) alive = *std::min_element(worst, worst + n) <= 0;
    }
    for (Eigen::Index b = 0; b < n; ++b) count += worst[b] <= 0;
  }
  return count;
}

}  // namespace cfid
